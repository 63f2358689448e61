#![doc = include_str!("../README.md")]
//!
//! The plant layer (the third of eight): the robot's state over time.
//!
//! How it works: a [`Plant`] (`interface`) is told the actuators' commands
//! (CU point, winch lengths, fan thrusts: [`PlanCommands`] solves them from a
//! plan) and advances the physics one step: the `reference` plants integrate
//! the exact pendulum equations in f64, the `rapier` platform simulates the
//! whole robot. [`new_plant`] builds the one the options name. [`simulate`]
//! (`driver`) drives a plant along a plan with the fan `stabiliser` and
//! disturbances (`options`), a reference plant's RK4 commands solved ahead
//! on a second thread (`ahead`), and records the run (`record`, `csv`); a
//! [`Session`] (`session`) does the same live, with moves switched in while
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

pub use self::csv::{
    write_csv, write_samples_csv, CC_COLUMNS, LINK_TENSION_COLUMN, SAMPLE_COLUMNS,
};
pub(crate) use commands::CommandSolver;
pub use commands::PlanCommands;
pub use driver::{new_plant, simulate, simulate_with_contacts};
pub use fans::FanArray;
pub use guard::{Divergence, Guard, GuardInput, ROOM_MARGIN_M, TENSION_FACTOR, TILT_MAX_RAD};
pub(crate) use interface::dot;
pub use interface::{ActuatorCommand, CommandSource, ContactEvent, Interval, Plant, PlantState};
pub(crate) use options::{check_options, disturbance_at};
pub use options::{Disturbance, SimError, SimOptions};
pub use rapier::RapierPlant;
pub(crate) use record::Recorder;
pub use record::{SimMetrics, SimRun, SimSample};
pub use reference::{point_mass_energy_j, ReferencePlant};
pub use session::{
    plan_from, sim_options, Active, DisturbancesAt, EventKind, MoveCheck, MoveRecord, PlanRequest,
    ProgramSchedule, Schedule, ScheduleError, Session, SessionConfig, SessionError, SessionEvent,
    Warning, WarningKind, HISTORY_CAP, PLANS_CAP, WARNING_MERGE_S,
};
pub use stabiliser::Stabiliser;

/// The plant and integrator names, from the inputs layer.
pub use acroboter_inputs::{Integrator, PlantKind};
