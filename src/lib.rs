//! acroboter: plan, rehearse and teleoperate moves of the ACROBOTER ceiling
//! service robot.
//!
//! # Layers
//!
//! The crate has one direction of flow, and its folders show it:
//!
//! ```text
//! inputs ──► planning ──► plant ──► draw ──► render ──► apps
//! (files)    (the plan)   (state    (plain    (wgpu)     (cli, viewer,
//!                          over      frame                rehearse)
//!                          time)     data)
//! ```
//!
//! 1. [`inputs`]: scene, move and program files; the names they share.
//! 2. [`planning`]: trajectories, the four inverse models, feasibility, the
//!    crawler's gait, the plan and its CSV/JSON export.
//! 3. [`plant`]: the `Plant` interface, reference and rapier plants, the
//!    stabiliser, the simulation driver and the live session.
//! 4. [`draw`]: what a frame shows and the camera, as plain data.
//! 5. [`render`]: the wgpu renderer, headless frames, PNG.
//! 6. [`apps`]: the command line, the viewer and the rehearsal.
//!
//! **The rule: a layer imports only the layers before it** (the renderer
//! imports only [`draw`] of them). `tests/layers.rs` checks every `use crate::`
//! path in `src/` against this order.

pub mod apps;
pub mod draw;
pub mod inputs;
pub mod planning;
pub mod plant;
pub mod render;
