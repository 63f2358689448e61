//! Layer 5, render: the wgpu renderer, headless frames and their files.
//!
//! How it works: a long-lived [`Renderer`] owns the pipelines and the
//! procedural meshes (`meshes.rs`) and draws a [`crate::draw::DrawScene`] per
//! frame; `headless.rs` holds what every off-screen caller shares: the device,
//! the target textures ([`RenderTargets`]), the read-back ([`ReadBack`]),
//! [`Headless`] and PNG encoding; `text.rs` writes the labels, the legend and
//! the title onto headless frames ([`TextPainter`]); `shadow.rs` draws the
//! key light's shadow map that the renderer's main pass samples. The renderer imports only
//! draw data: it knows nothing of plans, plants or apps.

mod frames;
mod gpu_data;
mod headless;
mod meshes;
mod renderer;
mod shadow;
mod text;

pub use frames::*;
pub use headless::*;
pub use renderer::*;
pub use shadow::{light_fit, light_project, LightFit, KEY_LIGHT_DIR, SHADOW_MAP_PX};
pub use text::*;
