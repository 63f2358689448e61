//! Render one frame of the paper's rectangle off-screen and write it as a
//! PNG: no window, no display; on a machine without a GPU it draws on
//! Mesa's software Vulkan (lavapipe).
//!
//! Run: `cargo run -p acroboter-render --example still -- still.png`.

use acroboter_draw::{Camera, CameraPreset, DrawScene};
use acroboter_inputs::{Model, MovePath, Scene};
use acroboter_planning::{plan, PlanOptions};
use acroboter_render::{encode_png, Headless};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "still.png".into());
    let scene = Scene::prototype();
    let moves = MovePath::load(std::path::Path::new("assets/moves/paper_rectangle.ron"))?;
    let p = plan(&scene, &moves, &PlanOptions::new(Model::Spatial))?;
    let frame = DrawScene::build(&scene, &p, 2.0, None, &[]);
    let (w, h) = (960, 540);
    let mut headless = Headless::new(w, h)?;
    let camera = Camera::framing(CameraPreset::Iso, &frame, w as f32 / h as f32);
    let rgba = headless.render_rgba(&frame, &camera)?;
    encode_png(&rgba, w, h, std::fs::File::create(&out)?)?;
    println!("{out}: {w}×{h} on {:?}", headless.adapter);
    Ok(())
}
