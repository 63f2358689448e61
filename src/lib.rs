//! acroboter: planning for the ACROBOTER ceiling service robot.
//!
//! The flow (see README.md): a [`scene::Scene`] and a [`moves::MovePath`] go into
//! [`plan::plan`], which builds a smooth SU path ([`trajectory`]), solves the
//! closed-form inverse model at every sample ([`inverse`], on [`jet`]s for exact
//! derivatives) and checks every limit ([`feasibility`]). [`export`] writes the
//! plan as CSV and its summary as JSON.
//!
//! Three layers stay apart: dynamics ([`sim`], [`platform`], driven step by step
//! in a [`session::Session`]), plain scene data ([`draw::DrawScene`], no GPU), and
//! the renderer ([`render::Renderer`], which knows nothing of the viewer). The
//! viewer ([`viewer`]) lays egui panels around the renderer's 3D view; the
//! rehearsal ([`program`], [`rehearse`]) replays recorded sessions headless.

// Index loops read like the equations they implement (rows, axes, cables).
#![allow(clippy::needless_range_loop)]

pub mod crawler;
pub mod draw;
pub mod export;
pub mod feasibility;
pub mod inverse;
pub mod jet;
pub mod moves;
pub mod plan;
pub mod platform;
pub mod program;
pub mod rehearse;
pub mod render;
pub mod scene;
pub mod session;
pub mod sim;
pub mod trajectory;
pub mod viewer;
