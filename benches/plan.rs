//! Plan latency: path + inverse model + feasibility of the paper's rectangle
//! (four 2 s segments) sampled at 1 kHz, for each model; and with automatic durations.
//!
//! Run: `cargo bench --bench plan`.

use acroboter::inverse::Model;
use acroboter::moves::MovePath;
use acroboter::plan::{plan, DurationOverride, PlanOptions};
use acroboter::scene::Scene;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

const RECTANGLE: &str = include_str!("../assets/moves/paper_rectangle.ron");

fn bench_plan(c: &mut Criterion) {
    let scene = Scene::prototype();
    let moves = MovePath::from_ron_str(RECTANGLE, "paper_rectangle.ron").unwrap();
    for model in [Model::Single, Model::Double, Model::Planar, Model::Spatial] {
        let mut opts = PlanOptions::new(model);
        opts.smoothness = Some(model.required_smoothness());
        opts.rate_hz = Some(1000.0);
        c.bench_function(&format!("plan_rectangle_1khz_{}", model.name()), |b| {
            b.iter(|| black_box(plan(&scene, black_box(&moves), &opts).unwrap()))
        });
    }
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.rate_hz = Some(1000.0);
    opts.durations = Some(DurationOverride::Auto);
    c.bench_function("plan_rectangle_1khz_spatial_auto_duration", |b| {
        b.iter(|| black_box(plan(&scene, black_box(&moves), &opts).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench_plan
}
criterion_main!(benches);
