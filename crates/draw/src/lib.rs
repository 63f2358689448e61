#![doc = include_str!("../README.md")]
//!
//! The draw layer (the sixth of eight): what a frame shows, as plain data (no GPU types).
//!
//! How it works: [`DrawScene::build`] turns a scene, a plan, its gait and the
//! plant's state into mesh instances and thick line segments in the world
//! frame, coloured from [`palette`]; [`Camera`] holds the orbit camera and its
//! matrices, shared by the renderer and the viewer's picking.

mod camera;
pub mod palette;
mod scene;

pub use camera::{union_bounds, Camera, CameraPreset, CameraShot, DEFAULT_FOV_DEG, FRAME_FILL};
pub use scene::{
    DrawScene, FanMark, GizmoLook, Label, Layer, Layers, LineSegment, MeshInstance, Shape,
    AXES_LEN_M, FORCE_M_PER_N, GIZMO_HEIGHT_HANDLE_M, GIZMO_RING_M, THRUST_M_PER_N,
};
