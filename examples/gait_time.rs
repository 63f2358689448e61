//! How long the crawler gait search takes on the paper's rectangle at 1 kHz (a quick
//! timing loop beside `cargo bench --bench plan`).
#![allow(clippy::unwrap_used)] // a benchmark or example that fails should stop with the error
use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::Gait;
use acroboter::planning::Model;
use acroboter::planning::{plan, PlanOptions};
fn main() {
    let scene = Scene::prototype();
    let moves =
        MovePath::from_ron_str(include_str!("../assets/moves/paper_rectangle.ron"), "r").unwrap();
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.smoothness = Some(6);
    let p = plan(&scene, &moves, &opts).unwrap();
    let n = 200;
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(Gait::plan(&scene, &p.samples[..]).unwrap());
    }
    println!(
        "{:.1} µs per gait",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
}
