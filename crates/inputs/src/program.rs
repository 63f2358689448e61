//! Move programs (`assets/programs/*.ron`): an operator's rehearsal as a file.
//!
//! A program is a start position (the SU at rest there), the session's plan
//! model, plant and stabiliser, a list of named moves and optional timed
//! disturbances (gusts, steady forces, fan failures, the stabiliser switched)
//! for what-if runs. Each move goes to a target with its duration (`Seconds(s)`
//! or `Auto`), a dwell after it and, optionally, its own plan model and start
//! time `at_s` on the session clock.
//!
//! How it runs: `acroboter_plant` lays a program out on a session's clock
//! (`MoveProgram::schedule`, `MoveProgram::from_session`); this module only
//! reads, checks and writes the file.
//!
//! Errors name the file, line and column, the field (`moves[1].dwell_s`), its
//! value and the rule: the file goes through the inputs' RON loader, which
//! places RON's own errors and the rules checked after parsing alike.

use super::loader::{parse, read_text, FileKind, LoadError, Origin, Source};
use super::ranges::{count_within, within};
use super::rules::{bad, check_duration, check_force, check_position, check_rest, check_time, Bad};
use crate::{Duration, Model};
use crate::{PlantKind, MAX_SMOOTHNESS};
use serde::{Deserialize, Serialize};

/// A timed disturbance or operator action, on the session clock.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ProgramDisturbance {
    /// A push on the SU: `force_n` (N, world frame) for `duration_s` from `at_s`.
    Gust {
        /// Start on the session clock, s.
        at_s: f64,
        /// How long it pushes, s.
        duration_s: f64,
        /// The force, world frame, N.
        force_n: [f64; 3],
    },
    /// The steady external force on the SU becomes `force_n` at `at_s` (N, world
    /// frame; until the next `Force`; `(0, 0, 0)` ends it).
    Force {
        /// When, on the session clock, s.
        at_s: f64,
        /// The force from then on, world frame, N.
        force_n: [f64; 3],
    },
    /// Fan `fan` (1-based, as `--fail-fan`) fails at `at_s` (or comes back,
    /// with `failed: false`).
    Fan {
        /// When, on the session clock, s.
        at_s: f64,
        /// Which fan, from 1.
        fan: usize,
        /// Whether it fails (`false`: it comes back).
        #[serde(default = "yes")]
        failed: bool,
    },
    /// The fan stabiliser is switched on or off at `at_s`.
    Stabilise {
        /// When, on the session clock, s.
        at_s: f64,
        /// Whether the stabiliser runs from then on.
        on: bool,
    },
}

impl ProgramDisturbance {
    /// When it happens on the session clock, s.
    pub fn at_s(&self) -> f64 {
        match self {
            ProgramDisturbance::Gust { at_s, .. }
            | ProgramDisturbance::Force { at_s, .. }
            | ProgramDisturbance::Fan { at_s, .. }
            | ProgramDisturbance::Stabilise { at_s, .. } => *at_s,
        }
    }

    /// In words, for a report: "gust 5.4 N at 7.00 s for 0.30 s, heading 338°".
    pub fn describe(&self) -> String {
        let force = |f: &[f64; 3]| {
            let horizontal = f[0].hypot(f[1]);
            let heading = f[1].atan2(f[0]).to_degrees().rem_euclid(360.0);
            let up = if f[2] != 0.0 {
                format!(", {:+.1} N vertical", f[2])
            } else {
                String::new()
            };
            format!("{horizontal:.1} N heading {heading:.0}°{up}")
        };
        match self {
            ProgramDisturbance::Gust {
                at_s,
                duration_s,
                force_n,
            } => format!(
                "gust of {} at {at_s:.2} s for {duration_s:.2} s",
                force(force_n)
            ),
            ProgramDisturbance::Force { at_s, force_n } if *force_n == [0.0; 3] => {
                format!("steady force ends at {at_s:.2} s")
            }
            ProgramDisturbance::Force { at_s, force_n } => {
                format!("steady force of {} from {at_s:.2} s", force(force_n))
            }
            ProgramDisturbance::Fan { at_s, fan, failed } => format!(
                "fan {fan} {} at {at_s:.2} s",
                if *failed { "fails" } else { "comes back" }
            ),
            ProgramDisturbance::Stabilise { at_s, on } => format!(
                "stabiliser switched {} at {at_s:.2} s",
                if *on { "on" } else { "off" }
            ),
        }
    }
}

#[cfg(test)]
mod describe_tests {
    use super::ProgramDisturbance;

    #[test]
    fn disturbances_read_as_words() {
        let g = ProgramDisturbance::Gust {
            at_s: 7.0,
            duration_s: 0.3,
            force_n: [5.0, -2.0, 0.0],
        };
        assert_eq!(
            g.describe(),
            "gust of 5.4 N heading 338° at 7.00 s for 0.30 s"
        );
        let f = ProgramDisturbance::Fan {
            at_s: 1.5,
            fan: 3,
            failed: true,
        };
        assert_eq!(f.describe(), "fan 3 fails at 1.50 s");
        let off = ProgramDisturbance::Force {
            at_s: 2.0,
            force_n: [0.0; 3],
        };
        assert_eq!(off.describe(), "steady force ends at 2.00 s");
    }
}

/// Outcome tolerances a program or a move may set (each `None`: the scene's
/// `limits.outcome_max_err_m` / `limits.outcome_residual_swing_m`, or the
/// program's for a move).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutcomeTolerances {
    /// The largest distance of the simulated SU from the plan during the move, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_err_m: Option<f64>,
    /// The largest horizontal distance from the target after the move's end, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual_swing_m: Option<f64>,
}

impl OutcomeTolerances {
    /// Each value set must be a finite length > 0.
    fn check(&self, field: &str) -> Result<(), Bad> {
        for (name, v) in [
            ("max_err_m", self.max_err_m),
            ("residual_swing_m", self.residual_swing_m),
        ] {
            if let Some(v) = v {
                within("tolerance_m", format!("{field}.{name}"), v)?;
            }
        }
        Ok(())
    }
}

/// One move of a program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgramMove {
    /// A name for the report ("shelf").
    #[serde(default)]
    pub name: String,
    /// Where the SU's centre of mass goes, world frame, m.
    pub target_m: [f64; 3],
    /// `Seconds(s)` or `Auto` (the shortest the scene's limits allow).
    #[serde(default = "auto")]
    pub duration: Duration,
    /// Rest at the target before the next move without `at_s`, s.
    #[serde(default)]
    pub dwell_s: f64,
    /// The plan model of this move; `None`: the program's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Model>,
    /// Start on the session clock, s; `None`: when the previous move has ended
    /// plus its dwell (the first: at 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_s: Option<f64>,
    /// Whether it was a keyboard jog in the viewer (for the record).
    #[serde(default, skip_serializing_if = "is_false")]
    pub jog: bool,
    /// This move's outcome tolerances (`None`: the program's, else the scene's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerances: Option<OutcomeTolerances>,
}

/// A move program. See the module notes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoveProgram {
    /// A name for the report.
    #[serde(default)]
    pub name: String,
    /// Free text for people (not used).
    #[serde(default)]
    pub notes: String,
    /// Where the SU starts, at rest, world frame, m.
    pub start_m: [f64; 3],
    /// The plan model of moves that name none (and of the initial hold).
    #[serde(default = "spatial")]
    pub model: Model,
    /// The plant; `None`: rapier (the command line's `--plant` overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<PlantKind>,
    /// Whether the fan stabiliser runs from the start.
    #[serde(default = "yes")]
    pub stabilise: bool,
    /// Smoothness `k`; `None`: what each move's model needs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothness: Option<usize>,
    /// Plan sample rate, Hz; `None`: the scene's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    /// The moves, in order.
    pub moves: Vec<ProgramMove>,
    /// Timed disturbances and operator actions, on the session clock.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub disturbances: Vec<ProgramDisturbance>,
    /// The program's outcome tolerances (`None`: the scene's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerances: Option<OutcomeTolerances>,
    /// Where the run ends on the session clock, s; `None`: the last move's end
    /// plus its dwell plus `settle_s` (and after the last gust).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
    /// How long to keep simulating after the last move when `end_s` is absent, s.
    #[serde(default = "settle_default")]
    pub settle_s: f64,
    /// The file it was read from (none when made in code).
    #[serde(skip)]
    pub source: Source,
}

fn yes() -> bool {
    true
}
fn is_false(b: &bool) -> bool {
    !*b
}
fn auto() -> Duration {
    Duration::Auto
}
fn spatial() -> Model {
    Model::Spatial
}
/// Seconds simulated after the last move when a program gives no `end_s`.
pub const DEFAULT_SETTLE_S: f64 = 1.0;

fn settle_default() -> f64 {
    DEFAULT_SETTLE_S
}

/// What a plan model other than `spatial` on the rapier plant breaks.
const NEEDS_SPATIAL: &str = "the rapier plant needs the spatial plan model (three orienting cables): use `spatial` or another plant";

impl MoveProgram {
    /// The program with the idle time before its first action cut: every
    /// move's `at_s`, every disturbance's time and `end_s` moved earlier by
    /// the first one's time (the SU rests at the start until then, so the
    /// replay is the same motion, sooner). A program with no action is as it was.
    pub fn starting_at_first_action(mut self) -> MoveProgram {
        let first = self
            .moves
            .iter()
            .filter_map(|m| m.at_s)
            .chain(self.disturbances.iter().map(|d| d.at_s()))
            .fold(f64::INFINITY, f64::min);
        if !(first.is_finite() && first > 0.0) || self.moves.iter().any(|m| m.at_s.is_none()) {
            return self;
        }
        for m in &mut self.moves {
            m.at_s = m.at_s.map(|t| t - first);
        }
        for d in &mut self.disturbances {
            match d {
                ProgramDisturbance::Gust { at_s, .. }
                | ProgramDisturbance::Force { at_s, .. }
                | ProgramDisturbance::Fan { at_s, .. }
                | ProgramDisturbance::Stabilise { at_s, .. } => *at_s -= first,
            }
        }
        self.end_s = self.end_s.map(|e| e - first);
        self
    }

    /// Parse and check a program's text (`file` names it in errors).
    pub fn from_ron_str(text: &str, file: &str) -> Result<MoveProgram, LoadError> {
        MoveProgram::from_ron_str_for(text, file, None)
    }

    /// [`MoveProgram::from_ron_str`] for a run on `plant` (`None`: the
    /// program's own): the rapier plant takes only `spatial` plans.
    pub fn from_ron_str_for(
        text: &str,
        file: &str,
        plant: Option<PlantKind>,
    ) -> Result<MoveProgram, LoadError> {
        let mut p: MoveProgram = parse(text, "MoveProgram").map_err(|e| e.in_file(file))?;
        p.check(plant).map_err(|b| {
            let origin = Origin::place(file, text, &b.field);
            LoadError::invalid(FileKind::Program, origin, b)
        })?;
        p.source = Source::of(file, text);
        Ok(p)
    }

    /// Read a program file.
    pub fn load(path: &std::path::Path) -> Result<MoveProgram, LoadError> {
        MoveProgram::load_for(path, None)
    }

    /// Read a program file for a run on `plant` (see [`MoveProgram::from_ron_str_for`]).
    pub fn load_for(
        path: &std::path::Path,
        plant: Option<PlantKind>,
    ) -> Result<MoveProgram, LoadError> {
        let (file, text) = read_text(path)?;
        MoveProgram::from_ron_str_for(&text, &file, plant)
    }

    /// The program as pretty RON (one line per move and disturbance); every
    /// number in its shortest exact form, so it loads back to an equal program.
    pub fn to_ron_string(&self) -> String {
        let pretty = ron::ser::PrettyConfig::new()
            .depth_limit(2)
            .struct_names(false);
        // Serialising plain data (strings, numbers, enums) cannot fail.
        let body = ron::ser::to_string_pretty(self, pretty)
            .unwrap_or_else(|e| format!("/* cannot serialise: {e} */"));
        format!("MoveProgram{body}\n")
    }

    /// Write the program as pretty RON (through a temporary file, renamed).
    pub fn save(&self, path: &std::path::Path) -> Result<(), LoadError> {
        use std::io::Write;
        let text = self.to_ron_string();
        crate::write_atomic(path, |f| f.write_all(text.as_bytes())).map_err(|e| LoadError::Write {
            file: path.display().to_string(),
            cause: e.cause,
        })
    }

    /// Check every rule that needs no scene, for a run on `plant` (`None`: the
    /// program's own).
    pub fn validate(&self, plant: Option<PlantKind>) -> Result<(), LoadError> {
        self.check(plant).map_err(LoadError::from)
    }

    fn check(&self, plant: Option<PlantKind>) -> Result<(), Bad> {
        let plant = plant.or(self.plant).unwrap_or(PlantKind::Rapier);
        self.check_session(plant)?;
        self.check_moves(plant)?;
        self.check_disturbances()?;
        self.check_end()
    }

    /// Whether the start and every move's target lie inside `scene`'s room
    /// (the first one outside is named by its index).
    pub fn check_in_scene(&self, scene: &crate::Scene) -> Result<(), LoadError> {
        let placed = |b: Bad| {
            if !self.source.is_file() {
                return LoadError::from(b);
            }
            let origin = self
                .source
                .origin_of_position(&b.field, Origin::File(String::new()));
            LoadError::invalid(FileKind::Program, origin, b)
        };
        scene
            .check_in_room("start_m", self.start_m)
            .map_err(placed)?;
        for (i, m) in self.moves.iter().enumerate() {
            scene
                .check_in_room(&format!("moves[{i}].target_m"), m.target_m)
                .map_err(placed)?;
        }
        Ok(())
    }

    /// The start, the smoothness, the rate and the program's plan model.
    fn check_session(&self, plant: PlantKind) -> Result<(), Bad> {
        check_position("start_m", self.start_m)?;
        if let Some(t) = &self.tolerances {
            t.check("tolerances")?;
        }
        if let Some(k) = self.smoothness {
            if !(1..=MAX_SMOOTHNESS).contains(&k) {
                return Err(bad(
                    "smoothness",
                    format!("Some({k})"),
                    format!("must be 1 … {}", MAX_SMOOTHNESS),
                ));
            }
        }
        if let Some(r) = self.rate_hz {
            within("planner.rate_hz", "rate_hz", r)?;
        }
        if plant == PlantKind::Rapier && self.model != Model::Spatial {
            return Err(bad("model", self.model, NEEDS_SPATIAL));
        }
        Ok(())
    }

    /// At least one move; each with a sound target, duration, dwell and model,
    /// the timed ones in order.
    fn check_moves(&self, plant: PlantKind) -> Result<(), Bad> {
        if self.moves.is_empty() {
            return Err(bad("moves", "[]", "needs at least one move"));
        }
        count_within("count.moves", "moves (count)", self.moves.len())?;
        let mut last_at: Option<(usize, f64)> = None;
        for (i, m) in self.moves.iter().enumerate() {
            check_position(&format!("moves[{i}].target_m"), m.target_m)?;
            check_duration(format!("moves[{i}].duration"), m.duration.seconds())?;
            check_rest(format!("moves[{i}].dwell_s"), m.dwell_s)?;
            if let Some(t) = &m.tolerances {
                t.check(&format!("moves[{i}].tolerances"))?;
            }
            if let Some(model) = m.model {
                if plant == PlantKind::Rapier && model != Model::Spatial {
                    return Err(bad(
                        format!("moves[{i}].model"),
                        format!("Some({model})"),
                        NEEDS_SPATIAL,
                    ));
                }
            }
            if let Some(t) = m.at_s {
                check_time(format!("moves[{i}].at_s"), t)?;
                if let Some((j, tj)) = last_at {
                    if t < tj {
                        return Err(bad(
                            format!("moves[{i}].at_s"),
                            format!("Some({t})"),
                            format!("moves start in order: not before moves[{j}].at_s = {tj} s"),
                        ));
                    }
                }
                last_at = Some((i, t));
            }
        }
        Ok(())
    }

    /// Every disturbance at a time ≥ 0 with sound values.
    fn check_disturbances(&self) -> Result<(), Bad> {
        count_within(
            "count.disturbances",
            "disturbances (count)",
            self.disturbances.len(),
        )?;
        for (i, d) in self.disturbances.iter().enumerate() {
            let f = |name: &str| format!("disturbances[{i}].{name}");
            check_time(f("at_s"), d.at_s())?;
            match d {
                ProgramDisturbance::Gust {
                    duration_s,
                    force_n,
                    ..
                } => {
                    within("move.duration_s", f("duration_s"), *duration_s)?;
                    check_force(f("force_n"), *force_n)?;
                }
                ProgramDisturbance::Force { force_n, .. } => check_force(f("force_n"), *force_n)?,
                ProgramDisturbance::Fan { fan, .. } => {
                    if !(1..=6).contains(fan) {
                        return Err(bad(
                            f("fan"),
                            fan,
                            "fans are numbered from 1 (at most 6 on a plate)",
                        ));
                    }
                }
                ProgramDisturbance::Stabilise { .. } => {}
            }
        }
        Ok(())
    }

    /// The end after every timed event; the settling time.
    fn check_end(&self) -> Result<(), Bad> {
        if let Some(e) = self.end_s {
            check_time("end_s".into(), e)?;
            let last = self
                .moves
                .iter()
                .filter_map(|m| m.at_s)
                .chain(self.disturbances.iter().map(ProgramDisturbance::at_s))
                .fold(0.0, f64::max);
            if e < last {
                return Err(bad(
                    "end_s",
                    format!("Some({e})"),
                    format!("must not be before the last timed event, at {last} s"),
                ));
            }
        }
        check_rest("settle_s".into(), self.settle_s)
    }
}

#[cfg(test)]
mod room_tests {
    use crate::{MoveProgram, Scene};

    #[test]
    fn a_target_outside_the_room_is_named_at_its_line_and_column() {
        let program = MoveProgram::from_ron_str(
            "MoveProgram(\n    start_m: (1.0, 1.0, -0.8),\n    moves: [(name: \"far\", target_m: (1.0, 9.0, -0.8), duration: Auto)],\n)\n",
            "p.ron",
        )
        .expect("parses and checks alone");
        let e = program
            .check_in_scene(&Scene::prototype())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("p.ron:3:37: ") && e.contains("moves[0].target_m[1]"),
            "{e}"
        );
    }
}
