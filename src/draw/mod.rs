//! Layer 4, draw: what a frame shows, as plain data (no GPU types).
//!
//! How it works: [`DrawScene::build`] turns a scene, a plan, its gait and the
//! plant's state into mesh instances and thick line segments in the world
//! frame, coloured from [`palette`]; [`Camera`] holds the orbit camera and its
//! matrices, shared by the renderer and the viewer's picking.

mod camera;
pub mod palette;
mod scene;

pub use camera::*;
pub use scene::*;
