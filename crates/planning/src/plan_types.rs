//! What a plan is: the request ([`PlanOptions`], [`DurationOverride`]), its
//! errors ([`PlanError`]) and the result ([`Plan`] with its samples, per-segment
//! and per-join reports, figures and violations). `plan.rs` makes them.

use crate::inverse::Sample;
use crate::{Gait, Path, SegmentKind, TrajectoryError, Violation, MAX_SMOOTHNESS};
use acroboter_inputs::{Budget, BudgetError, Model};
use serde::Serialize;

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

/// How segment durations are chosen, overriding the move file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DurationOverride {
    /// Every segment this long, s.
    Seconds(f64),
    /// Every segment automatic.
    Auto,
}

/// Options of a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// The inverse model.
    pub model: Model,
    /// Smoothness `k`; `None`: the move file's, else what the model needs (4 single, 6 others).
    pub smoothness: Option<usize>,
    /// Sample rate, Hz; `None`: the scene's.
    pub rate_hz: Option<f64>,
    /// Use the paper's degree-6 least-squares segments instead of rest-to-rest polynomials.
    pub paper_fit: bool,
    /// Segment durations for every segment; `None`: the move file's.
    pub durations: Option<DurationOverride>,
    /// What the plan may hold (checked before its samples are allocated).
    pub budget: Budget,
}

impl PlanOptions {
    /// The defaults for `model`: smoothness, rate and durations from the files.
    pub fn new(model: Model) -> PlanOptions {
        PlanOptions {
            model,
            smoothness: None,
            rate_hz: None,
            paper_fit: false,
            durations: None,
            budget: Budget::DEFAULT,
        }
    }
}

/// One segment of the plan, as reported.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SegmentReport {
    /// Position in the path, from 0.
    pub index: usize,
    /// The waypoint's name.
    pub name: String,
    /// How the segment was made.
    pub kind: SegmentKind,
    /// Start of the SU, world frame, m.
    pub from_m: [f64; 3],
    /// End of the SU, world frame, m.
    pub to_m: [f64; 3],
    /// Start time, s.
    pub t0_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Whether the duration was chosen automatically.
    pub auto: bool,
    /// For automatic durations: the rule that stops the segment from being shorter
    /// (`None` when the shortest allowed duration already satisfies every rule).
    pub limited_by: Option<String>,
    /// Rest at the end, s.
    pub dwell_s: f64,
}

/// What happens to the CU at a join between two segments (zero when the path is
/// smooth enough for the model).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JoinReport {
    /// Time of the join, s.
    pub t_s: f64,
    /// Jump of the CU's position across it, m.
    pub cu_position_jump_m: f64,
    /// Jump of the CU's velocity, m/s.
    pub cu_velocity_jump_mps: f64,
    /// Jump of the CU's acceleration, m/s².
    pub cu_accel_jump_mps2: f64,
}

/// Extremes over a plan.
#[derive(Clone, Debug, PartialEq, Serialize, Default)]
pub struct PlanStats {
    /// The plan's duration, s.
    pub duration_s: f64,
    /// Number of samples.
    pub samples: usize,
    /// Largest swing of the SU's load line from the vertical, rad.
    pub max_swing_rad: f64,
    /// Largest swing of the main cable from the vertical, rad.
    pub max_mc_swing_rad: f64,
    /// Largest CU speed, m/s.
    pub max_cu_speed_mps: f64,
    /// Largest CU acceleration, m/s².
    pub max_cu_accel_mps2: f64,
    /// Largest winch rate (magnitude), m/s.
    pub max_winch_speed_mps: f64,
    /// Largest horizontal distance between the CU and the SU, m.
    pub max_cu_lead_m: f64,
    /// Shortest main cable, m.
    pub mc_length_min_m: f64,
    /// Longest main cable, m.
    pub mc_length_max_m: f64,
    /// Smallest main cable tension, N.
    pub mc_tension_min_n: f64,
    /// Largest main cable tension, N.
    pub mc_tension_max_n: f64,
    /// Smallest orienting-cable (or, in `double`, link) tension, N (`None` in `single`).
    pub cable_tension_min_n: Option<f64>,
    /// Smallest `z̈ + g` of the SU, m/s².
    pub min_tension_margin_mps2: f64,
}

/// A complete plan.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The inverse model.
    pub model: Model,
    /// Smoothness order `k` of the segments.
    pub smoothness: usize,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// The SU's path.
    pub path: Path,
    /// The inverse model's answer at every sample time.
    pub samples: Vec<Sample>,
    /// Each segment, as reported.
    pub segments: Vec<SegmentReport>,
    /// What happens to the CU at each join.
    pub joins: Vec<JoinReport>,
    /// Every limit broken (the crawler's too).
    pub violations: Vec<Violation>,
    /// Extremes over the plan.
    pub stats: PlanStats,
    /// The crawler's gait along the CU path (its violations are in `violations` too).
    pub gait: Gait,
}

/// Jumps smaller than this are rounding, not discontinuities.
const JUMP_TOLERANCE: f64 = 1e-9;

impl Plan {
    /// Whether every limit holds.
    pub fn feasible(&self) -> bool {
        self.violations.is_empty()
    }

    /// Things that are not limits but that an operator should know: CU jumps at
    /// joins, where the path is less smooth than the model needs.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        for j in &self.joins {
            for (what, v, unit) in [
                ("position", j.cu_position_jump_m, "m"),
                ("velocity", j.cu_velocity_jump_mps, "m/s"),
                ("acceleration", j.cu_accel_jump_mps2, "m/s²"),
            ] {
                if v > JUMP_TOLERANCE {
                    w.push(format!(
                        "CU {what} jumps by {v:.6} {unit} at t = {:.3} s: the path (k = {}) is less smooth than the {} model needs (k = {})",
                        j.t_s,
                        self.smoothness,
                        self.model,
                        self.model.required_smoothness()
                    ));
                }
            }
        }
        w
    }
}
