//! acroboter: plan, rehearse and teleoperate moves of the ACROBOTER ceiling
//! service robot.
//!
//! # Layers
//!
//! The workspace has one direction of flow: a library crate per layer under
//! `crates/`, and this crate, the app, on top.
//!
//! ```text
//! inputs ──► planning ──► plant ──► link ──► log ──► draw ──► render ──► apps
//! (files)    (the plan)   (state    (ROS 2   (MCAP   (plain    (wgpu)     (cli, viewer,
//!                          over      on       files)  frame                rehearse,
//!                          time)     Zenoh)           data)                teleop)
//! ```
//!
//! 1. [`inputs`] (`acroboter-inputs`): scene, move and program files; the names they share.
//! 2. [`planning`] (`acroboter-planning`): trajectories, the four inverse
//!    models, feasibility, the crawler's gait, the plan and its CSV/JSON export.
//! 3. [`plant`] (`acroboter-plant`): the `Plant` interface, reference and
//!    rapier plants, the stabiliser, the simulation driver and the live session.
//! 4. [`link`] (`acroboter-link`): the robot link: ROS 2 messages, the joints a
//!    robot is driven by, the robot-side safety rules, the simulated robot, and
//!    the wire (rmw_zenoh-compatible keys, CDR, attachments, liveliness).
//! 5. [`log`] (`acroboter-log`): runs as MCAP logs of ROS 2 messages, written
//!    while a run goes and read back per channel in time order; CSV export.
//! 6. [`draw`] (`acroboter-draw`): what a frame shows and the camera, as plain data.
//! 7. [`render`] (`acroboter-render`): the wgpu renderer, headless frames, PNG.
//! 8. [`apps`] (this crate): the command line, the viewer, the rehearsal and
//!    teleoperation.
//!
//! **A layer depends only on the layers before it**: each crate's
//! dependencies name only earlier crates (the renderer only `draw`), so Cargo
//! enforces the order; `tests/app/layers.rs` checks what Cargo cannot (the
//! dependency trees stay free of what a layer has no use for, no module cycle
//! inside a crate, clap only in the command line). Each library crate is
//! re-exported here under its layer's name.

pub mod apps;
pub use acroboter_draw as draw;
pub use acroboter_inputs as inputs;
pub use acroboter_link as link;
pub use acroboter_log as log;
pub use acroboter_planning as planning;
pub use acroboter_plant as plant;
pub use acroboter_render as render;
