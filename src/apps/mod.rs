//! The apps layer (the last of eight): what a user runs. Only this layer sees every other one.
//!
//! - [`cli`]: one function per command of the `acroboter` binary.
//! - [`gamepad`]: a pad's state mapped to a jog and the safety edges; with the
//!   `gamepad` feature, the gilrs reader.
//! - [`viewer`]: the eframe window around the renderer's 3D view.
//! - [`rehearse`]: a move program replayed headless, its report and exports.
//! - [`live`]: the simulated robot's loop and headless teleoperation on the link.
//! - `stdout`: text for stdout that a closed pipe (`| head`) ends quietly.

pub mod cli;
pub mod gamepad;
pub mod live;
pub mod rehearse;
mod stdout;
pub mod viewer;
