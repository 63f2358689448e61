//! Load the bundled scene and a move file, change one field the way
//! `--set` does, and print what a planner will get.
//!
//! Run: `cargo run -p acroboter-inputs --example scene`.

use acroboter_inputs::{MovePath, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut scene = Scene::prototype();
    scene.set("su.mass_kg", "3.4")?;
    let moves = MovePath::load(std::path::Path::new("assets/moves/paper_rectangle.ron"))?;
    println!(
        "SU mass {} kg, CC mass {} kg",
        scene.su.mass_kg, scene.cc.mass_kg
    );
    println!(
        "{}: {} waypoints from {:?} m",
        moves.name,
        moves.waypoints.len(),
        moves.start
    );
    // A hostile value is refused with its field, value and rule.
    if let Err(e) = scene.set("su.mass_kg", "-1") {
        println!("refused: {e}");
    }
    Ok(())
}
