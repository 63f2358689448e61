//! Prints the gait of a waypoint move: `cargo run --example gait_debug -- "x,y,z;…" DURATION`.
#![allow(clippy::unwrap_used)] // a benchmark or example that fails should stop with the error
use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{plan, DurationOverride, PlanOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = Scene::prototype();
    let moves = MovePath::from_waypoint_list(&args[1]).unwrap();
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.durations = Some(DurationOverride::Seconds(args[2].parse().unwrap()));
    let p = plan(&scene, &moves, &opts).unwrap();
    for ph in &p.gait.phases {
        println!(
            "{:8.3} – {:8.3}  anchor {:?}  q1 {:+.3} → {:+.3}",
            ph.t0_s, ph.t1_s, ph.anchor, ph.q1_from_rad, ph.q1_to_rad
        );
    }
    for v in &p.violations {
        println!("{v}");
    }
}
