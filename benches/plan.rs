//! Plan latency: path + inverse model + feasibility + crawler gait of the paper's
//! rectangle (four 2 s segments) sampled at 1 kHz, for each model; with automatic
//! durations; the gait planner alone (on the 1 kHz samples, and on the 10 ms
//! CU path a plan plans it on); and the viewer's preview of one move
//! (what its preview thread plans: [`acroboter::plant::PlanRequest::plan`] from a session at
//! rest, spatial at 1 kHz, automatic duration or a given one).
//!
//! Run: `cargo bench --bench plan`.
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::inputs::Scene;
use acroboter::inputs::{Duration, MovePath};
use acroboter::planning::Model;
use acroboter::planning::{plan, DurationOverride, PlanOptions};
use acroboter::planning::{Gait, GAIT_TRACK_S};
use acroboter::plant::{Session, SessionConfig};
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
    // The gait on the CU path a plan plans it on (every GAIT_TRACK_S),
    // checked there: the search's share of a replan.
    let every_10ms = |p: &acroboter::planning::Plan| -> Vec<_> {
        let stride = (GAIT_TRACK_S * p.rate_hz).round() as usize;
        p.samples.iter().step_by(stride).copied().collect()
    };
    let track = every_10ms(&p);
    c.bench_function("gait_rectangle_10ms_track", |b| {
        b.iter(|| black_box(Gait::plan(&scene, black_box(&track[..])).unwrap()))
    });
    let across =
        MovePath::from_waypoint_list("0.3,0.3,-0.9;3.3,3.9,-1.2;0.3,3.9,-1.0;0.3,0.3,-0.9")
            .unwrap();
    let p = plan(&scene, &across, &opts).unwrap();
    c.bench_function("gait_across_room_4_segments_1khz", |b| {
        b.iter(|| black_box(Gait::plan(&scene, black_box(&p.samples[..])).unwrap()))
    });
    let track = every_10ms(&p);
    c.bench_function("gait_across_room_10ms_track", |b| {
        b.iter(|| black_box(Gait::plan(&scene, black_box(&track[..])).unwrap()))
    });
}

fn bench_preview(c: &mut Criterion) {
    // The viewer's session (spatial plans, 1 kHz) at rest, the target 0.3 m away.
    let mut s = Session::new(
        Scene::prototype(),
        [0.6, 0.6, -0.82],
        SessionConfig::default(),
    )
    .unwrap();
    let target = [0.9, 0.6, -0.85];
    let auto = s.plan_request(target, Duration::Auto).unwrap();
    c.bench_function("preview_one_segment_auto_1khz", |b| {
        b.iter(|| black_box(auto.plan().unwrap()))
    });
    let given = s.plan_request(target, Duration::Seconds(1.0)).unwrap();
    c.bench_function("preview_one_segment_1s_1khz", |b| {
        b.iter(|| black_box(given.plan().unwrap()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(3));
    targets = bench_plan, bench_preview
}
criterion_main!(benches);
