//! Plan latency: path + inverse model + feasibility + crawler gait of the paper's
//! rectangle (four 2 s segments) sampled at 1 kHz, for each model; with automatic
//! durations; and the gait planner alone.
//!
//! Run: `cargo bench --bench plan`.
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::Gait;
use acroboter::planning::Model;
use acroboter::planning::{plan, DurationOverride, PlanOptions};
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
    // The gait alone, on the spatial plan's CU path.
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.rate_hz = Some(1000.0);
    let p = plan(&scene, &moves, &opts).unwrap();
    c.bench_function("gait_rectangle_1khz", |b| {
        b.iter(|| black_box(Gait::plan(&scene, black_box(&p.samples[..])).unwrap()))
    });
    let across =
        MovePath::from_waypoint_list("0.3,0.3,-0.9;3.3,3.9,-1.2;0.3,3.9,-1.0;0.3,0.3,-0.9")
            .unwrap();
    let p = plan(&scene, &across, &opts).unwrap();
    c.bench_function("gait_across_room_4_segments_1khz", |b| {
        b.iter(|| black_box(Gait::plan(&scene, black_box(&p.samples[..])).unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench_plan
}
criterion_main!(benches);
