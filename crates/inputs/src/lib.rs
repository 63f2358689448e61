#![doc = include_str!("../README.md")]
//!
//! The inputs layer (the first of eight): the files a user writes and the vocabulary they share.
//!
//! How it works: a scene (`assets/scenes/*.ron`), a move (`assets/moves/*.ron`
//! or `--waypoints`), a move program (`assets/programs/*.ron`) and a gamepad
//! configuration (`assets/gamepad.ron`) are parsed here into plain data and
//! checked for physical and formal sense; every error names the file, line and
//! column, the field, its value and the rule. One RON
//! loader (`loader`, with the `locator` that finds each field's place in the
//! text) serves them all, and one error type ([`LoadError`]) reports for them
//! all; the rules they share live in `rules`. The one percentile the app's
//! reports quote ([`percentile`]) lives here too, the lowest layer all of them
//! read. Nothing here plans, simulates or draws: later layers read these types.

mod atomic;
mod bad;
mod budget;
mod gamepad;
mod kinds;
mod loader;
mod locator;
mod moves;
mod program;
mod ranges;
mod rules;
mod scene;
mod stats;
mod words;

pub use atomic::{
    check_writable, make_output_folder, write_atomic, write_json_atomic, Staged, WriteError,
};
pub use bad::{bad, fmt_num, Bad};
pub use budget::{
    count_of, show_bytes, Budget, BudgetError, DEFAULT_BUDGET_MB, DEFAULT_MAX_FRAMES,
    DEFAULT_MAX_STEPS, FRAME_BYTES_PER_PX,
};
pub use gamepad::{GamepadConfig, PadButton};
pub use kinds::{Integrator, Kind, KindError, Model, PlantKind};
pub use loader::{FileKind, LoadError, Origin, Source};
pub use moves::{Duration, MovePath, Waypoint, MAX_SMOOTHNESS};
pub use program::{
    MoveProgram, OutcomeTolerances, ProgramDisturbance, ProgramMove, DEFAULT_SETTLE_S,
};
pub(crate) use ranges::{count_within, within};
pub use ranges::{range_of, ranges_table, Range, RANGES};
pub use scene::{
    CableConnector, Crawler, Fans, Grid, Limits, Obstacle, PlannerDefaults, Room, Scene,
    SimDefaults, SwingingUnit, DEFAULT_OUTCOME_MAX_ERR_M, DEFAULT_OUTCOME_RESIDUAL_SWING_M,
    PROTOTYPE_RON, SET_ALIASES,
};
pub use stats::percentile;
pub use words::{counted, counted_as, did_you_mean, nearest_names};
