//! Plan the paper's slanted rectangle with the spatial model and print what
//! the plan needs of the robot and whether it is feasible.
//!
//! Run: `cargo run -p acroboter-planning --example rectangle`.

use acroboter_inputs::{Model, MovePath, Scene};
use acroboter_planning::{plan, PlanOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = Scene::prototype();
    let moves = MovePath::load(std::path::Path::new("assets/moves/paper_rectangle.ron"))?;
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.smoothness = Some(6);
    let p = plan(&scene, &moves, &opts)?;
    println!(
        "{} samples over {:.2} s; CU at most {:.3} m/s and {:.3} m/s²; winch at most {:.3} m/s",
        p.stats.samples,
        p.stats.duration_s,
        p.stats.max_cu_speed_mps,
        p.stats.max_cu_accel_mps2,
        p.stats.max_winch_speed_mps
    );
    match p.violations.as_slice() {
        [] => println!("feasible"),
        v => println!("{} limits broken", v.len()),
    }
    Ok(())
}
