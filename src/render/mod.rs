//! Layer 5, render: the wgpu renderer, headless frames and their files.
//!
//! How it works: a long-lived [`Renderer`] owns the pipelines and meshes and
//! draws a [`crate::draw::DrawScene`] per frame; [`Headless`] adds an
//! off-screen target and the read-back; PNG encoding lives beside it. The
//! renderer imports only draw data: it knows nothing of plans, plants or apps.

mod frames;
mod renderer;

pub use frames::*;
pub use renderer::*;
