#![doc = include_str!("../README.md")]
//!
//! The render layer (the seventh of eight): the wgpu renderer, headless frames and their files.
//!
//! How it works: a long-lived [`Renderer`] owns the pipelines and the
//! procedural meshes (`meshes.rs`) and draws a [`acroboter_draw::DrawScene`] per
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

pub use frames::{
    check_fps, encode_video, find_ffmpeg, parse_size, write_png_frames, FramesError, SizeError,
    MAX_SIDE_PX,
};
pub use headless::{
    encode_png, encode_png_with_text, open_device, target_texture, AdapterDescription, Headless,
    ReadBack, RenderTargets,
};
pub use renderer::{RenderError, Renderer, TargetViews, COLOR_FORMAT, MSAA_SAMPLES};
pub use shadow::{light_fit, light_project, LightFit, KEY_LIGHT_DIR, SHADOW_MAP_PX};
pub use text::{hidden_overlays, path_legend, FrameText, Overlays, TextPainter};
