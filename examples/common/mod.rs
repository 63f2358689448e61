//! What the timing examples share: the paper's rectangle on the prototype
//! scene, and how a loop's time per pass is printed.

use acroboter::inputs::{MovePath, Scene};
use acroboter::planning::{Model, PlanOptions};

/// The prototype scene, the paper's rectangle, and options for a spatial
/// plan of smoothness 6 at the move's own rate.
pub fn paper_rectangle() -> (Scene, MovePath, PlanOptions) {
    let scene = Scene::prototype();
    let moves = MovePath::from_ron_str(include_str!("../../assets/moves/paper_rectangle.ron"), "r")
        .unwrap();
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.smoothness = Some(6);
    (scene, moves, opts)
}

/// Prints the time since `started` per each of `n` passes, µs, then `what`.
pub fn print_per_pass(started: std::time::Instant, n: usize, what: &str) {
    println!(
        "{:.1} µs per {what}",
        started.elapsed().as_secs_f64() / n as f64 * 1e6
    );
}
