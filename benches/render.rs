//! Headless frames per second at 1280×720 with 4× MSAA for the paper's rectangle:
//! drawing (with the key light's shadow map, and without) and reading back a
//! frame, and with PNG encoding too (the `render`
//! command encodes on a second thread, so its rate is the slower of the two).
//! The first benchmark draws one scene again and again (the viewer at rest:
//! the renderer keeps the shadow map); `..._moving` draws a new instant every
//! frame (playback, `render`: the map is drawn every frame).
//! FPS = 1 / the time shown. Run: `cargo bench --bench render` (on lavapipe
//! without a GPU: `apt-get install -y mesa-vulkan-drivers`).
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::draw::DrawScene;
use acroboter::draw::{Camera, CameraPreset};
use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{plan, PlanOptions};
use acroboter::render::{encode_png, Headless};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

const RECTANGLE: &str = include_str!("../assets/moves/paper_rectangle.ron");

fn bench_render(c: &mut Criterion) {
    let scene = Scene::prototype();
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.smoothness = Some(6);
    let p = plan(
        &scene,
        &MovePath::from_ron_str(RECTANGLE, "r").unwrap(),
        &opts,
    )
    .unwrap();
    let mut gpu = match Headless::new(1280, 720) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("skipping the render benchmark: {e}");
            return;
        }
    };
    eprintln!("adapter: {:?}", gpu.adapter);
    let ds = DrawScene::build(&scene, &p, 3.0, None, &[]);
    let cam = Camera::framing(CameraPreset::Iso, &ds, 1280.0 / 720.0);
    c.bench_function("render_1280x720_msaa4_draw_and_readback", |b| {
        b.iter(|| black_box(gpu.render_rgba(black_box(&ds), &cam).unwrap()))
    });
    // The same frame without the key light's shadow map (its cost is the
    // difference between the two).
    let mut flat = ds.clone();
    flat.layers.shadows = false;
    c.bench_function("render_1280x720_msaa4_draw_and_readback_no_shadows", |b| {
        b.iter(|| black_box(gpu.render_rgba(black_box(&flat), &cam).unwrap()))
    });
    // A new instant every frame (scenes built beforehand): the shadow map is
    // drawn for each.
    let moving: Vec<DrawScene> = (0..30)
        .map(|i| DrawScene::build(&scene, &p, 3.0 + i as f64 / 30.0, None, &[]))
        .collect();
    let mut i = 0;
    c.bench_function("render_1280x720_msaa4_draw_and_readback_moving", |b| {
        b.iter(|| {
            i = (i + 1) % moving.len();
            black_box(gpu.render_rgba(black_box(&moving[i]), &cam).unwrap())
        })
    });
    let rgba = gpu.render_rgba(&ds, &cam).unwrap();
    c.bench_function("png_encode_1280x720", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(1 << 20);
            encode_png(black_box(&rgba), 1280, 720, &mut out).unwrap();
            black_box(out)
        })
    });
    let mut t = 0.0;
    c.bench_function("render_1280x720_scene_build_draw_readback", |b| {
        b.iter(|| {
            t = (t + 1.0 / 30.0) % 8.0;
            let ds = DrawScene::build(&scene, &p, t, None, &[]);
            black_box(gpu.render_rgba(&ds, &cam).unwrap())
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = bench_render
}
criterion_main!(benches);
