//! Plant real-time factors: the paper's rectangle (8 s move + 3 s settle = 11 s
//! simulated at 1 kHz) on each plant, open loop. RTF = 11 s / the time shown.
//!
//! Run: `cargo bench --bench sim`. The peer comparison with MuJoCo is
//! `python3 benches/peer_mujoco.py` (needs `pip install mujoco`).
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{plan, PlanOptions};
use acroboter::plant::{simulate, Integrator, PlantKind, SimOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

const RECTANGLE: &str = include_str!("../assets/moves/paper_rectangle.ron");

fn bench_sim(c: &mut Criterion) {
    let scene = Scene::prototype();
    let moves = MovePath::from_ron_str(RECTANGLE, "paper_rectangle.ron").unwrap();
    for (name, plant, model, k, integrator) in [
        (
            "sim_rectangle_single_rk4",
            PlantKind::Single,
            Model::Single,
            4,
            Integrator::Rk4,
        ),
        (
            "sim_rectangle_double_rk4",
            PlantKind::Double,
            Model::Double,
            6,
            Integrator::Rk4,
        ),
        (
            "sim_rectangle_double_dopri5",
            PlantKind::Double,
            Model::Double,
            6,
            Integrator::Dopri5,
        ),
        (
            "sim_rectangle_rapier",
            PlantKind::Rapier,
            Model::Spatial,
            6,
            Integrator::Rk4,
        ),
    ] {
        let mut opts = PlanOptions::new(model);
        opts.smoothness = Some(k);
        let p = plan(&scene, &moves, &opts).unwrap();
        let mut so = SimOptions::new(&scene, plant);
        so.integrator = integrator;
        let err = simulate(&scene, &p, &so).unwrap().metrics.max_err_m;
        eprintln!("{name}: max SU error {err:.3e} m over 11 s");
        c.bench_function(name, |b| {
            b.iter(|| black_box(simulate(&scene, &p, &so).unwrap()))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(4));
    targets = bench_sim
}
criterion_main!(benches);
