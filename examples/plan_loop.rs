//! Plans the paper's rectangle (spatial, 1 kHz) in a loop; for profiling with perf.
#![allow(clippy::unwrap_used)] // a benchmark or example that fails should stop with the error
use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{plan, plan_reusing, PlanOptions};

fn main() {
    let scene = Scene::prototype();
    let moves =
        MovePath::from_ron_str(include_str!("../assets/moves/paper_rectangle.ron"), "r").unwrap();
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.smoothness = Some(6);
    opts.rate_hz = Some(1000.0);
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(300);
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        acc += plan(&scene, &moves, &opts).unwrap().stats.max_cu_speed_mps;
    }
    println!(
        "{:.1} µs per plan, fresh ({acc})",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
    let mut buf = Vec::new();
    let t = std::time::Instant::now();
    for _ in 0..n {
        let p = plan_reusing(&scene, &moves, &opts, buf).unwrap();
        acc += p.stats.max_cu_speed_mps;
        buf = p.samples;
    }
    println!(
        "{:.1} µs per plan, reused buffer ({acc})",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
}
