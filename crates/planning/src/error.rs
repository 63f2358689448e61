//! What can go wrong making a plan: a bad request, not an infeasible move
//! (that is reported in the plan).

use crate::{TrajectoryError, MAX_SMOOTHNESS};
use acroboter_inputs::BudgetError;

/// Errors making a plan (bad requests; infeasible moves are not errors, they are reported).
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlanError {
    /// A smoothness order outside 1 … [`MAX_SMOOTHNESS`].
    #[error("--smoothness {k}: must be between 1 and {MAX_SMOOTHNESS}")]
    Smoothness {
        /// The order asked for.
        k: usize,
    },
    /// A sample rate outside the range of `planner.rate_hz`.
    #[error("--rate {}: must be a finite number of hertz within the range of planner.rate_hz (acroboter scene --ranges)", acroboter_inputs::fmt_num(*rate_hz))]
    Rate {
        /// The rate asked for, Hz.
        rate_hz: f64,
    },
    /// More than the run's budget would be held (samples, gait tables, grid cells).
    #[error(transparent)]
    Budget(#[from] BudgetError),
    /// A fixed segment duration outside the range of `move.duration_s`.
    #[error("--segment-duration {}: must be a finite number of seconds within the range of move.duration_s (acroboter scene --ranges)", acroboter_inputs::fmt_num(*duration_s))]
    SegmentDuration {
        /// The duration asked for, s.
        duration_s: f64,
    },
    /// A move that does not fit the scene (a waypoint outside the room).
    #[error("{0}")]
    Input(String),
    /// A segment that cannot be built.
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
}
