//! Carry the paper's rectangle out open loop on the reference double
//! pendulum and on the rapier platform, and print how far the SU strays.
//!
//! Run: `cargo run -p acroboter-plant --example open_loop`.

use acroboter_inputs::{Model, MovePath, PlantKind, Scene};
use acroboter_planning::{plan, PlanOptions};
use acroboter_plant::{simulate, SimOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = Scene::prototype();
    let moves = MovePath::load(std::path::Path::new("assets/moves/paper_rectangle.ron"))?;
    let mut opts = PlanOptions::new(Model::Double);
    opts.smoothness = Some(6);
    let p = plan(&scene, &moves, &opts)?;
    for plant in [PlantKind::Double, PlantKind::Rapier] {
        let run = simulate(&scene, &p, &SimOptions::new(&scene, plant))?;
        println!(
            "{plant}: max SU error {:.3} mm, RMS {:.3} mm, residual swing {:.3} mm",
            run.metrics.max_err_m * 1e3,
            run.metrics.rms_err_m * 1e3,
            run.metrics.residual_swing_m * 1e3
        );
    }
    Ok(())
}
