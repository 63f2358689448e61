//! Layer 3, plant: the robot's state over time.
//!
//! How it works: a [`Plant`] is told the actuators' commands (CU point, winch
//! lengths, fan thrusts) and advances the physics one step: the reference
//! plants integrate the exact pendulum equations in f64, the rapier platform
//! simulates the whole robot. [`simulate`] drives a plant along a plan with
//! the fan stabiliser and disturbances and records the run; a [`Session`]
//! does the same live, with moves switched in while others run, and records
//! what happened as events a program can replay.

mod rapier;
mod schedule;
mod session;
mod sim;

pub use rapier::*;
pub use schedule::*;
pub use session::*;
pub use sim::*;

/// The plant and integrator names, from the inputs layer.
pub use crate::inputs::{Integrator, PlantKind};
