//! The one table of ranges: every number a scene, a move, a program, a
//! gamepad configuration or a command-line flag takes has a finite range
//! here, with its unit and the reason for its ends.
//!
//! How it works: [`RANGES`] maps a field's key (the scene's dotted path with
//! `#` for an index, `room.min_xy_m.#`; for moves, programs and flags a key
//! of their own, `move.duration_s`) to a [`Range`]. [`within`] checks a value
//! against the range of its key and returns a [`Bad`] naming the field as the
//! message spells it, the value and the range; NaN and ±∞ fail every range.
//! The scene's checks (`scene/validate.rs`), the move and program rules
//! (`rules.rs`, `program.rs`), the gamepad configuration (`gamepad.rs`) and
//! the command line's value parsers all call it, so the table is the only
//! place a range is written, and README lists it (`acroboter scene --ranges`
//! prints it). Ranges are wide: they bound what makes physical sense for a
//! ceiling robot in a room and what a run can compute; rules that relate two
//! fields (a minimum below its maximum, a part on the plate) stay with the
//! format that has both.

use super::bad::{bad, fmt_num, Bad};
use std::fmt;

/// A closed or half-open interval of finite values with its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The key: a scene field's dotted path (`#` for an index) or a key of
    /// moves, programs and flags (`move.duration_s`).
    pub key: &'static str,
    /// The lower end.
    pub min: f64,
    /// Whether the lower end itself is outside (`> min` rather than `≥ min`).
    pub min_open: bool,
    /// The upper end (always inside).
    pub max: f64,
    /// The unit, as messages print it (`m`, `kg`, `` for a count).
    pub unit: &'static str,
    /// Why the range ends where it does, for README and `--ranges`.
    pub why: &'static str,
}

impl Range {
    /// The rule a value outside the range breaks, as every message words it.
    pub fn rule(&self) -> String {
        format!("must be a finite number {self} ({})", self.why)
    }

    /// Whether `v` lies in the range (never for NaN or ±∞).
    pub fn holds(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.min_open {
                v > self.min
            } else {
                v >= self.min
            })
            && v <= self.max
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        if self.min_open {
            write!(f, "above {} and at most {}{unit}", self.min, self.max)
        } else {
            write!(f, "from {} to {}{unit}", self.min, self.max)
        }
    }
}

const fn r(key: &'static str, min: f64, max: f64, unit: &'static str, why: &'static str) -> Range {
    Range {
        key,
        min,
        min_open: false,
        max,
        unit,
        why,
    }
}

const fn pos(key: &'static str, max: f64, unit: &'static str, why: &'static str) -> Range {
    Range {
        key,
        min: 0.0,
        min_open: true,
        max,
        unit,
        why,
    }
}

const ROOM: &str = "a room a ceiling robot can span";
const ANGLE: &str = "a few turns either way; larger angles lose precision";
const ROBOT_RATE: &str = "the robot's drives";
const GAIN: &str = "a stabiliser gain the fans' thrust can follow";
const SESSION_DAY: &str = "a day on the session clock";

/// Every range, scene fields in file order first, then moves, programs, the
/// gamepad configuration and flags.
pub const RANGES: &[Range] = &[
    // The scene.
    r(
        "gravity_mps2",
        0.1,
        100.0,
        "m/s²",
        "from a small moon to ten Earths",
    ),
    r("room.min_xy_m.#", -1000.0, 1000.0, "m", ROOM),
    r("room.size_x_m", 0.5, 100.0, "m", ROOM),
    r("room.size_y_m", 0.5, 100.0, "m", ROOM),
    r("room.height_m", 0.5, 50.0, "m", ROOM),
    r(
        "room.ceiling_offset_m",
        0.0,
        10.0,
        "m",
        "the CU's height under the anchor plane",
    ),
    r("grid.spacing_m", 0.05, 10.0, "m", "the crawler's bar"),
    r(
        "grid.count_x",
        1.0,
        1000.0,
        "",
        "anchors a planner can search",
    ),
    r(
        "grid.count_y",
        1.0,
        1000.0,
        "",
        "anchors a planner can search",
    ),
    r("grid.missing.#.#", 0.0, 999.0, "", "an anchor index"),
    pos("crawler.arm_min_m", 10.0, "m", "a telescopic arm"),
    pos("crawler.arm_max_m", 10.0, "m", "a telescopic arm"),
    r(
        "crawler.mass_kg",
        0.1,
        1000.0,
        "kg",
        "a crawler a ceiling holds",
    ),
    r(
        "crawler.bar_speed_max_radps",
        0.01,
        100.0,
        "rad/s",
        ROBOT_RATE,
    ),
    r(
        "crawler.bar_accel_max_radps2",
        0.01,
        10000.0,
        "rad/s²",
        ROBOT_RATE,
    ),
    r(
        "crawler.arm_turn_speed_max_radps",
        0.01,
        100.0,
        "rad/s",
        ROBOT_RATE,
    ),
    r(
        "crawler.arm_turn_accel_max_radps2",
        0.01,
        10000.0,
        "rad/s²",
        ROBOT_RATE,
    ),
    r(
        "crawler.arm_extension_speed_max_mps",
        0.001,
        10.0,
        "m/s",
        ROBOT_RATE,
    ),
    r(
        "crawler.arm_extension_accel_max_mps2",
        0.001,
        1000.0,
        "m/s²",
        ROBOT_RATE,
    ),
    r(
        "crawler.arm_margin_m",
        0.0,
        1.0,
        "m",
        "a margin within the arm's range",
    ),
    r("cc.mass_kg", 0.001, 1000.0, "kg", "a cable connector"),
    pos("cc.elevation_m", 10.0, "m", "a cable connector over the SU"),
    r(
        "su.mass_kg",
        0.01,
        1000.0,
        "kg",
        "a load the cables and fans can carry",
    ),
    pos(
        "su.plate_radius_m",
        5.0,
        "m",
        "a plate under a ceiling robot",
    ),
    pos("su.plate_thickness_m", 1.0, "m", "a plate"),
    pos("su.attachment_radius_m", 5.0, "m", "a point on the plate"),
    r("su.attachment_first_angle_rad", -10.0, 10.0, "rad", ANGLE),
    r(
        "su.attachment_height_m",
        0.0,
        5.0,
        "m",
        "a point over the plate",
    ),
    pos("su.planar_a_m", 5.0, "m", "a point on the plate"),
    pos("su.planar_b_m", 5.0, "m", "a point on the plate"),
    r("su.yaw_rad", -10.0, 10.0, "rad", ANGLE),
    r(
        "fans.count",
        3.0,
        6.0,
        "",
        "three fans push in any direction; the drivers take six",
    ),
    pos("fans.radius_m", 5.0, "m", "a fan on the plate"),
    r("fans.first_angle_rad", -10.0, 10.0, "rad", ANGLE),
    pos("fans.thrust_max_n", 1000.0, "N", "a ducted fan"),
    pos("limits.cu_speed_max_mps", 100.0, "m/s", ROBOT_RATE),
    pos("limits.cu_accel_max_mps2", 1000.0, "m/s²", ROBOT_RATE),
    pos("limits.winch_speed_max_mps", 100.0, "m/s", ROBOT_RATE),
    r(
        "limits.cable_tension_min_n",
        0.0,
        10000.0,
        "N",
        "a cable's tension",
    ),
    r(
        "limits.tension_margin_min_mps2",
        0.0,
        100.0,
        "m/s²",
        "below gravity",
    ),
    pos(
        "limits.swing_max_rad",
        1.57,
        "rad",
        "below the horizontal (π/2)",
    ),
    pos("limits.mc_length_min_m", 100.0, "m", "a winch's cable"),
    pos("limits.mc_length_max_m", 100.0, "m", "a winch's cable"),
    r("limits.clearance_min_m", 0.0, 10.0, "m", ROOM),
    pos("limits.outcome_max_err_m", 100.0, "m", ROOM),
    pos("limits.outcome_residual_swing_m", 100.0, "m", ROOM),
    r(
        "planner.rate_hz",
        1.0,
        100_000.0,
        "Hz",
        "from a coarse preview to ten times the robot rate",
    ),
    r(
        "planner.auto_duration_min_s",
        0.001,
        3600.0,
        "s",
        "a move of at most an hour",
    ),
    r(
        "planner.auto_duration_max_s",
        0.001,
        3600.0,
        "s",
        "a move of at most an hour",
    ),
    r(
        "sim.step_s",
        1e-5,
        0.1,
        "s",
        "from 100 kHz to a coarse 10 Hz step",
    ),
    r("sim.settle_window_s", 0.0, 3600.0, "s", "an hour at most"),
    pos("sim.settle_tol_m", 10.0, "m", ROOM),
    r("sim.kp_n_per_m", 0.0, 1e5, "N/m", GAIN),
    r("sim.kd_ns_per_m", 0.0, 1e5, "N·s/m", GAIN),
    r("sim.kp_yaw_nm_per_rad", 0.0, 1e4, "N·m/rad", GAIN),
    r("sim.kd_yaw_nms_per_rad", 0.0, 1e4, "N·m·s/rad", GAIN),
    r(
        "sim.rapier_solver_iterations",
        1.0,
        200.0,
        "",
        "the solver converges by 32; more only costs time",
    ),
    pos(
        "sim.rapier_winch_motor_factor",
        1.0,
        "",
        "the whole length error in one step at most",
    ),
    r("obstacles.#.min_m.#", -1000.0, 1000.0, "m", ROOM),
    r("obstacles.#.max_m.#", -1000.0, 1000.0, "m", ROOM),
    // Moves and programs.
    r(
        "position_m.#",
        -1000.0,
        1000.0,
        "m",
        "a position in a room; the scene's room is checked too",
    ),
    r(
        "move.duration_s",
        0.001,
        3600.0,
        "s",
        "a move of at most an hour",
    ),
    r(
        "rest_s",
        0.0,
        3600.0,
        "s",
        "a dwell or a settling time of at most an hour",
    ),
    r("time_s", 0.0, 86400.0, "s", SESSION_DAY),
    r(
        "force_n.#",
        -1000.0,
        1000.0,
        "N",
        "a push a person or a gust could give",
    ),
    pos("tolerance_m", 100.0, "m", ROOM),
    r(
        "count.waypoints",
        1.0,
        10_000.0,
        "",
        "a move a person writes",
    ),
    r(
        "count.moves",
        1.0,
        10_000.0,
        "",
        "a program a person writes",
    ),
    r(
        "count.disturbances",
        0.0,
        10_000.0,
        "",
        "a program a person writes",
    ),
    r("count.obstacles", 0.0, 1000.0, "", "a room's furniture"),
    r(
        "count.missing_anchors",
        0.0,
        250_000.0,
        "",
        "at most every anchor of a grid",
    ),
    // The gamepad configuration.
    r(
        "gamepad.deadzone",
        0.0,
        0.9,
        "",
        "a share of the stick's deflection; above 0.9 the stick barely jogs",
    ),
    pos(
        "gamepad.jog_speed_mps",
        2.0,
        "m/s",
        "a jog an operator can follow by eye",
    ),
    pos(
        "gamepad.z_speed_mps",
        2.0,
        "m/s",
        "a jog an operator can follow by eye",
    ),
    // Flags.
    r("flag.duration_s", 0.001, 86400.0, "s", SESSION_DAY),
    r("flag.fps", 1.0, 240.0, "frames/s", "a video or a screen"),
    r(
        "flag.frames",
        1.0,
        1e7,
        "",
        "the run budget (--budget-mb) decides how many fit",
    ),
    pos("flag.exit_after_s", 86400.0, "s", SESSION_DAY),
    r(
        "flag.watchdog_ms",
        10.0,
        10_000.0,
        "ms",
        "from ten robot cycles to ten seconds",
    ),
    r(
        "flag.latency_ms",
        0.0,
        10_000.0,
        "ms",
        "an injected delay a link could have",
    ),
    r("flag.loss", 0.0, 1.0, "", "a share of messages"),
    r(
        "flag.noise_mm",
        0.0,
        100.0,
        "mm",
        "a position sensor's noise",
    ),
    pos(
        "flag.tolerance_m",
        10.0,
        "m",
        "the measured SU from the plan",
    ),
    pos(
        "flag.speed_max_mps",
        10.0,
        "m/s",
        "the SU's speed in live moves",
    ),
    pos(
        "flag.budget_mb",
        1e6,
        "MB",
        "a run's memory, up to a terabyte",
    ),
    r(
        "flag.bench_drag",
        1.0,
        100_000.0,
        "",
        "drag steps of a benchmark",
    ),
    r(
        "flag.cable_bias_m",
        -1.0,
        1.0,
        "m",
        "a length error of the orienting cables",
    ),
];

/// The range of `key` (an exact key, or a scene path whose index parts match
/// `#`), if there is one.
pub fn range_of(key: &str) -> Option<&'static Range> {
    let pattern: Vec<&str> = key
        .split('.')
        .map(|p| {
            if !p.is_empty() && p.bytes().all(|c| c.is_ascii_digit()) {
                "#"
            } else {
                p
            }
        })
        .collect();
    let pattern = pattern.join(".");
    RANGES.iter().find(|r| r.key == pattern || r.key == key)
}

/// `v` at `field` within the range of `key`.
///
/// # Panics
/// Never for the keys this crate passes (a test checks each); an unknown key
/// is a programming error reported as a broken rule rather than a panic.
pub(crate) fn within(key: &str, field: impl Into<String>, v: f64) -> Result<(), Bad> {
    let field = field.into();
    match range_of(key) {
        Some(r) if r.holds(v) => Ok(()),
        Some(r) => Err(bad(field, fmt_num(v), r.rule())),
        None => Err(bad(field, v, format!("no range is defined for `{key}`"))),
    }
}

/// A count (of waypoints, moves, …) within the range of `key`.
pub(crate) fn count_within(key: &str, field: impl Into<String>, n: usize) -> Result<(), Bad> {
    within(key, field, n as f64)
}

/// The table as README and `acroboter scene --ranges` show it: one line a key.
pub fn ranges_table() -> String {
    let mut s = String::from("| field | range | why |\n|---|---|---|\n");
    for r in RANGES {
        s.push_str(&format!("| `{}` | {r} | {} |\n", r.key, r.why));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_range_is_finite_and_ordered() {
        for r in RANGES {
            assert!(r.min.is_finite() && r.max.is_finite(), "{}", r.key);
            assert!(r.min < r.max, "{}", r.key);
        }
        let mut keys: Vec<&str> = RANGES.iter().map(|r| r.key).collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), RANGES.len(), "a key twice");
    }

    #[test]
    fn ends_and_non_finite_values() {
        let r = range_of("su.mass_kg").expect("range");
        assert!(r.holds(0.01) && r.holds(1000.0) && !r.holds(1000.1) && !r.holds(0.0));
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308] {
            assert!(!r.holds(v));
        }
        let p = range_of("cc.elevation_m").expect("range");
        assert!(!p.holds(0.0) && p.holds(1e-9));
        assert_eq!(
            range_of("obstacles.3.min_m.2").map(|r| r.key),
            Some("obstacles.#.min_m.#")
        );
    }

    #[test]
    fn a_broken_range_names_field_value_and_range() {
        let e = within("su.mass_kg", "su.mass_kg", 1e308).expect_err("out of range");
        assert_eq!(e.field, "su.mass_kg");
        assert_eq!(e.value, "1e308");
        assert!(e.rule.contains("from 0.01 to 1000 kg"), "{}", e.rule);
    }
}
