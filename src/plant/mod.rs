//! Layer 3, plant: the robot's state over time.
//!
//! How it works: a [`Plant`] ([`interface`]) is told the actuators' commands
//! (CU point, winch lengths, fan thrusts: [`PlanCommands`] solves them from a
//! plan) and advances the physics one step: the [`reference`] plants integrate
//! the exact pendulum equations in f64, the [`rapier`] platform simulates the
//! whole robot. [`new_plant`] builds the one the options name. [`simulate`]
//! ([`driver`]) drives a plant along a plan with the fan [`stabiliser`] and
//! disturbances ([`options`]), a reference plant's RK4 commands solved ahead
//! on a second thread ([`ahead`]), and records the run ([`record`], [`csv`]); a
//! [`Session`] ([`session`]) does the same live, with moves switched in while
//! others run, and records what happened as events a program can replay.
//!
//! Dependencies inside the layer run one way: the interface, the options and
//! the fans depend on nothing here; the plants on those; the driver on the
//! plants; the session on the driver.

mod ahead;
mod commands;
mod csv;
mod driver;
mod fans;
mod guard;
mod interface;
mod options;
mod rapier;
mod record;
mod reference;
mod session;
mod stabiliser;

pub use commands::*;
pub use csv::*;
pub use driver::*;
pub use fans::*;
pub use guard::*;
pub use interface::*;
pub use options::*;
pub use rapier::*;
pub use record::*;
pub use reference::*;
pub use session::*;
pub(crate) use stabiliser::Stabiliser;

/// The plant and integrator names, from the inputs layer.
pub use crate::inputs::{Integrator, PlantKind};
