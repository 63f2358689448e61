//! What a frame of the paper's rectangle shows two seconds in, as plain
//! data: the draw scene the renderer (or any other) draws, and the camera
//! that frames it.
//!
//! Run: `cargo run -p acroboter-draw --example frame`.

use acroboter_draw::{Camera, CameraPreset, DrawScene};
use acroboter_inputs::{Model, MovePath, Scene};
use acroboter_planning::{plan, PlanOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = Scene::prototype();
    let moves = MovePath::load(std::path::Path::new("assets/moves/paper_rectangle.ron"))?;
    let p = plan(&scene, &moves, &PlanOptions::new(Model::Spatial))?;
    let frame = DrawScene::build(&scene, &p, 2.0, None, &[]);
    let camera = Camera::framing(CameraPreset::Iso, &frame, 16.0 / 9.0);
    println!("{frame:#?}");
    println!("{camera:?}");
    Ok(())
}
