#![doc = include_str!("../README.md")]
//!
//! The planning layer (the second of eight): from a scene and a move to a plan the robot can follow.
//!
//! How it works: `trajectory` builds a smooth SU path (rest-to-rest
//! polynomials of degree 2k+1); `inverse` solves one of the four closed-form
//! inverse models (paper eq. 1–11, on [`Jet`]s for exact derivatives) at every
//! sample; `feasibility` checks every limit, which `dense` feeds at a
//! resolution the trajectory sets (the verdict never depends on the output rate); `crawler` plans the climbing
//! unit's gait over the anchors; [`plan()`] ties them together (with automatic
//! durations, [`auto_duration`]) and `export` writes the CSV and the summary JSON. Planning
//! never sees a plant, a GPU or a screen.

mod auto;
mod crawler;
mod dense;
mod error;
mod export;
mod feasibility;
mod inverse;
mod jet;
mod lengthen;
mod plan;
mod trajectory;

pub use auto::{auto_duration, BRACKET_RATIO, CLEAN_MARGIN, COARSE_STRIDE, PROBE_RATIO};
pub use crawler::{
    forward_kinematics, inverse_kinematics, wrap_angle, Anchor, CuPath, Gait, GaitCheck, GaitPhase,
    GaitStart, JointState, SwapEvent,
};
pub use dense::{
    check_path, check_step_s, check_steps, segment_scalable_violation, PlanStats, Verdict,
    CHECK_POINTS_MAX, CHECK_STEPS_PER_DEGREE, CHECK_STEP_MAX_S, GAIT_TRACK_MAX, GAIT_TRACK_S,
    SCALABLE_BLOCK,
};
pub use error::PlanError;
pub use export::{csv_columns, summary_json, write_csv};
pub use feasibility::{Bound, Checker, Subject, Violation};
pub(crate) use feasibility::{Track, TrackKey, Tracks};
pub use inverse::{norm2, solve, solve3_columns, solve_cu, ModelParams, Sample};
pub use jet::{Jet, FACTORIAL, INV_FACTORIAL};
pub use lengthen::{lengthen_until_feasible, lengthened_s, LENGTHEN_FACTOR, LENGTHEN_MAX_STEPS};
pub use plan::{
    add_samples, check_grid, check_plan_samples, effective_smoothness, evaluate_path,
    evaluate_path_from, evaluate_path_reusing, plan, plan_reusing, DurationOverride, JoinReport,
    Plan, PlanOptions, SegmentReport, GRID_BYTES_PER_CELL, PLAN_BYTES_PER_SAMPLE,
};
pub use trajectory::{
    paper_fit_coefficients, rest_to_rest_coefficients, Derivs, Path, Segment, SegmentKind,
    TrajectoryError, MAX_ORDER, MAX_SMOOTHNESS, NDERIV, PAPER_FIT_DATA,
};

/// The model names, from the inputs layer (files and the command line name them).
pub use acroboter_inputs::Model;
