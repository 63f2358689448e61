//! The app's commands end to end: rehearsal and its report, hostile inputs over every command, the gamepad, the layering.

#[path = "../common/mod.rs"]
mod common;

mod docs;
mod gamepad;
mod hostile;
mod layers;
mod rehearse;
mod report_plots;
