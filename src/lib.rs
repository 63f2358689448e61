//! acroboter: plan, rehearse and teleoperate moves of the ACROBOTER ceiling
//! service robot.
//!
//! # Layers
//!
//! The crate has one direction of flow, and its folders show it:
//!
//! ```text
//! inputs ──► planning ──► plant ──► link ──► log ──► draw ──► render ──► apps
//! (files)    (the plan)   (state    (ROS 2   (MCAP   (plain    (wgpu)     (cli, viewer,
//!                          over      on       files)  frame                rehearse,
//!                          time)     Zenoh)           data)                teleop)
//! ```
//!
//! 1. [`inputs`]: scene, move and program files; the names they share.
//! 2. [`planning`]: trajectories, the four inverse models, feasibility, the
//!    crawler's gait, the plan and its CSV/JSON export.
//! 3. [`plant`]: the `Plant` interface, reference and rapier plants, the
//!    stabiliser, the simulation driver and the live session.
//! 4. [`link`]: the robot link: ROS 2 messages, the joints a robot is driven
//!    by, the robot-side safety rules, the simulated robot, and the wire
//!    (rmw_zenoh-compatible keys, CDR, attachments, liveliness).
//! 5. [`log`]: runs as MCAP logs of ROS 2 messages (the link's CDR, `ros2msg`
//!    schemas, zstd chunks, indexes), written while a run goes and read back
//!    per channel in time order; CSV export.
//! 6. [`draw`]: what a frame shows and the camera, as plain data.
//! 7. [`render`]: the wgpu renderer, headless frames, PNG.
//! 8. [`apps`]: the command line, the viewer, the rehearsal and teleoperation.
//!
//! **The rule: a layer imports only the layers before it** (the renderer
//! imports only [`draw`] of them). `tests/layers.rs` checks every `use crate::`
//! path in `src/` against this order.

pub mod apps;
pub mod draw;
pub mod inputs;
pub mod link;
pub mod log;
pub mod planning;
pub mod plant;
pub mod render;
