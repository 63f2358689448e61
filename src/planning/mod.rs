//! Layer 2, planning: from a scene and a move to a plan the robot can follow.
//!
//! How it works: [`trajectory`] builds a smooth SU path (rest-to-rest
//! polynomials of degree 2k+1); [`inverse`] solves one of the four closed-form
//! inverse models (paper eq. 1–11, on [`Jet`]s for exact derivatives) at every
//! sample; [`feasibility`] checks every limit, which [`dense`] feeds at a
//! resolution the trajectory sets (the verdict never depends on the output rate); [`crawler`] plans the climbing
//! unit's gait over the anchors; [`plan()`] ties them together (with automatic
//! durations, [`auto_duration`]) and [`export`] writes the CSV and the summary JSON. Planning
//! never sees a plant, a GPU or a screen.

mod auto;
mod crawler;
mod dense;
mod export;
mod feasibility;
mod inverse;
mod jet;
mod lengthen;
mod plan;
mod plan_types;
mod trajectory;

pub use auto::*;
pub use crawler::*;
pub use dense::*;
pub use export::*;
pub use feasibility::*;
pub use inverse::*;
pub use jet::*;
pub use lengthen::*;
pub use plan::*;
pub use plan_types::*;
pub use trajectory::*;

/// The model names, from the inputs layer (files and the command line name them).
pub use crate::inputs::Model;
