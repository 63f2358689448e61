//! The renderer on a real adapter (lavapipe where there is no GPU), the draw data and the shaders.

#[path = "../common/mod.rs"]
mod common;

mod draw;
mod render;
mod shaders;
