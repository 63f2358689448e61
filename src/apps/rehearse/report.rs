//! The rehearsal's report: `report.json` (per move its start, duration,
//! tracking error, residual swing and the plan's violations on the session
//! clock; totals; warnings; crawler jumps), `report.md` and the terminal summary.

use super::Rehearsal;
use crate::inputs::{Model, PlantKind};
use crate::planning::{Bound, Violation};
use crate::plant::WarningKind;
use serde::Serialize;

/// A violation of a move's plan, on the session clock: the plan's
/// [`Violation`] with its times shifted by the move's start, and a sentence
/// for people.
#[derive(Clone, Debug, PartialEq)]
pub struct ViolationReport {
    /// The broken rule, its times on the session clock, s.
    pub violation: Violation,
    /// For people: which move, what, against which limit, when.
    pub message: String,
}

impl ViolationReport {
    /// `v`, found in the plan of move `move_name` that started at `t0_s`.
    pub fn new(v: &Violation, t0_s: f64, move_name: &str) -> ViolationReport {
        let mut violation = v.clone();
        violation.first_t_s += t0_s;
        violation.last_t_s += t0_s;
        violation.worst_t_s += t0_s;
        let v = &violation;
        let max = v.bound == Bound::Max;
        let message = format!(
            "{move_name}: {} {} {:.6} {} against the {} {} {} from t = {:.3} s to {:.3} s (worst at {:.3} s)",
            v.what,
            if max { "reaches" } else { "falls to" },
            v.worst_value,
            v.unit,
            if max { "maximum" } else { "minimum" },
            v.limit,
            v.unit,
            v.first_t_s,
            v.last_t_s,
            v.worst_t_s
        );
        ViolationReport { violation, message }
    }
}

/// `report.json`'s shape for a violation: the rule, its times on the session
/// clock, the worst value against the limit, where, and the sentence.
impl Serialize for ViolationReport {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let v = &self.violation;
        let mut st = ser.serialize_struct("ViolationReport", 12)?;
        st.serialize_field("rule", &v.rule)?;
        st.serialize_field("what", &v.what)?;
        st.serialize_field("first_t_s", &v.first_t_s)?;
        st.serialize_field("last_t_s", &v.last_t_s)?;
        st.serialize_field("worst_t_s", &v.worst_t_s)?;
        st.serialize_field("worst_value", &v.worst_value)?;
        st.serialize_field("limit", &v.limit)?;
        st.serialize_field("bound", &v.bound)?;
        st.serialize_field("unit", v.unit)?;
        st.serialize_field("at_worst_m", &v.su_at_worst_m)?;
        st.serialize_field("subject", &v.subject)?;
        st.serialize_field("message", &self.message)?;
        st.end()
    }
}

/// How far the simulated run may stray before a move fails its outcome.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tolerances {
    /// Largest distance of the SU from the plan while the move is in force, m.
    pub max_err_m: f64,
    /// Largest horizontal distance from the target after the move's end, m.
    pub residual_swing_m: f64,
}

impl Rehearsal {
    /// Move `i`'s tolerances: the rehearsal's (the scene's, or the command
    /// line's), refined by the program's `tolerances`, then the move's own.
    pub fn move_tolerances(&self, i: usize) -> Tolerances {
        let mut t = self.tolerances;
        let layers = [
            self.program.tolerances,
            self.program.moves.get(i).and_then(|m| m.tolerances),
        ];
        for o in layers.into_iter().flatten() {
            if let Some(v) = o.max_err_m {
                t.max_err_m = v;
            }
            if let Some(v) = o.residual_swing_m {
                t.residual_swing_m = v;
            }
        }
        t
    }
}

impl Tolerances {
    /// The scene's tolerances (`limits.outcome_max_err_m`, `limits.outcome_residual_swing_m`).
    pub fn of(scene: &crate::inputs::Scene) -> Tolerances {
        Tolerances {
            max_err_m: scene.limits.outcome_max_err_m,
            residual_swing_m: scene.limits.outcome_residual_swing_m,
        }
    }
}

/// A rule the simulated run broke while a move was in force.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutcomeViolation {
    /// `max_error`, `residual_swing`, `contact`, `slack`, `divergence` or
    /// `unfinished` (the run ended before the move did).
    pub rule: String,
    /// When it was first broken, session clock, s.
    pub t_s: f64,
    /// The worst value (for `max_error` and `residual_swing`), m; NaN otherwise.
    pub value: f64,
    /// The tolerance it broke, m; NaN where any occurrence breaks the rule.
    pub limit: f64,
    /// For people.
    pub message: String,
}

/// One move of the rehearsal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MoveReport {
    /// Position in the program, from 0.
    pub index: usize,
    /// The move's name (may be empty).
    pub name: String,
    /// The inverse model its plan was made with.
    pub model: Model,
    /// Start on the session clock, s.
    pub start_s: f64,
    /// Its plan's duration, s.
    pub duration_s: f64,
    /// `start_s + duration_s`, s.
    pub end_s: f64,
    /// Where it takes the SU, world frame, m.
    pub target_m: [f64; 3],
    /// Whether its plan holds every limit.
    pub feasible: bool,
    /// Whether the next move began before this one ended.
    pub interrupted: bool,
    /// Largest distance of the SU from the plan while the move was in force, m.
    pub max_err_m: f64,
    /// RMS distance of the SU from the plan while the move was in force, m.
    pub rms_err_m: f64,
    /// Largest horizontal distance from the target after the move's end, m.
    pub residual_swing_m: f64,
    /// The limits its plan breaks, on the session clock.
    pub violations: Vec<ViolationReport>,
    /// Whether the simulated run kept within the tolerances while the move was in force.
    pub outcome_ok: bool,
    /// What the simulated run broke while the move was in force.
    pub outcome_violations: Vec<OutcomeViolation>,
}

/// A switch between plans where the new plan's crawler gait does not start
/// where the old one was (another anchor or bar angle): the winch point is
/// continuous, the crawler's joints are not.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrawlerJump {
    /// When the new plan takes over, session clock, s.
    pub t_s: f64,
    /// The move whose plan starts there.
    pub move_name: String,
    /// The anchor gripped before.
    pub from_anchor: (u32, u32),
    /// The anchor the new gait grips.
    pub to_anchor: (u32, u32),
    /// How far the bar angle jumps, rad.
    pub bar_jump_rad: f64,
}

/// Figures over the whole run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Totals {
    /// Moves run.
    pub moves: usize,
    /// Of which break a limit.
    pub infeasible_moves: usize,
    /// Whether every move holds every limit.
    pub feasible: bool,
    /// Moves whose simulated outcome broke a tolerance or a rule.
    pub failed_outcomes: usize,
    /// Whether every move's simulated outcome kept within its tolerances.
    pub outcome_ok: bool,
    /// The tolerances the outcome was judged by.
    pub tolerances: Tolerances,
    /// Session time simulated, s.
    pub simulated_s: f64,
    /// Wall time to schedule, plan and simulate, s (`schedule_s` of it to lay
    /// the program out).
    pub wall_s: f64,
    /// Of `wall_s`, laying the program out on the clock, s.
    pub schedule_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// The largest of the moves' (every step) and the recorded samples' errors, m.
    pub max_err_m: f64,
    /// The RMS error over the recorded samples, m.
    pub rms_err_m: f64,
    /// The largest residual swing of any move, m.
    pub max_residual_swing_m: f64,
    /// Recorded samples (rows of sim.csv and actuators.csv).
    pub samples: usize,
    /// Their rate, Hz.
    pub rate_hz: f64,
}

/// A session warning (slack cable, fan saturation, contact) on the session clock.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WarningReport {
    /// Until when, s.
    pub t_end_s: f64,
    /// How many separate times within the interval.
    pub count: usize,
    /// When, session clock, s.
    pub t_s: f64,
    /// `slack`, `saturation`, `contact`, …
    pub kind: String,
    /// For people.
    pub text: String,
}

/// What `report.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The program's name.
    pub program: String,
    /// The scene's name.
    pub scene: String,
    /// The plant it ran on.
    pub plant: PlantKind,
    /// The program's plan model.
    pub plan_model: Model,
    /// Whether the fan stabiliser was on at the start.
    pub stabilise: bool,
    /// Per move.
    pub moves: Vec<MoveReport>,
    /// Over the whole run.
    pub totals: Totals,
    /// Session warnings (feasibility left out: see the moves).
    pub warnings: Vec<WarningReport>,
    /// Plan switches where the crawler's joints are not continuous.
    pub crawler_jumps: Vec<CrawlerJump>,
    /// The program's disturbances, as given.
    pub disturbances: Vec<crate::inputs::ProgramDisturbance>,
}

impl Rehearsal {
    /// The report (see [`Report`]).
    pub fn report(&self) -> Report {
        let s = &self.session;
        let recs = s.moves();
        let moves: Vec<MoveReport> = recs
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let end = m.t0_s + m.duration_s;
                let next = recs.get(i + 1).map(|n| n.t0_s);
                let name = move_label(i, &m.name);
                MoveReport {
                    index: i,
                    name: m.name.clone(),
                    model: m.model,
                    start_s: m.t0_s,
                    duration_s: m.duration_s,
                    end_s: end,
                    target_m: m.target_m,
                    feasible: m.violations.is_empty(),
                    // Cut short by the next move or by the run's end; starts
                    // fall on whole steps, so half a step absorbs rounding.
                    interrupted: next.map_or(s.time_s(), |n| n) < end - 0.5 * s.step_s(),
                    max_err_m: m.max_err_m,
                    rms_err_m: m.rms_err_m,
                    residual_swing_m: m.residual_swing_m,
                    violations: m
                        .violations
                        .iter()
                        .map(|v| ViolationReport::new(v, m.t0_s, &name))
                        .collect(),
                    outcome_ok: true,
                    outcome_violations: Vec::new(),
                }
            })
            .collect();
        let (max_err, sum_sq, samples) = self.history_figures();
        let mut moves = moves;
        let tolerances: Vec<Tolerances> =
            (0..moves.len()).map(|i| self.move_tolerances(i)).collect();
        judge_outcomes(&mut moves, s, &tolerances);
        let simulated_s = s.time_s();
        let infeasible = moves.iter().filter(|m| !m.feasible).count();
        let failed_outcomes = moves.iter().filter(|m| !m.outcome_ok).count();
        Report {
            program: self.program.name.clone(),
            scene: s.scene().name.clone(),
            plant: s.config().plant,
            plan_model: self.program.model,
            stabilise: self.program.stabilise,
            totals: Totals {
                moves: moves.len(),
                infeasible_moves: infeasible,
                feasible: infeasible == 0,
                failed_outcomes,
                outcome_ok: failed_outcomes == 0,
                tolerances: self.tolerances,
                simulated_s,
                wall_s: self.wall_s,
                schedule_s: self.schedule_s,
                real_time_factor: simulated_s / self.wall_s.max(1e-9),
                max_err_m: moves.iter().map(|m| m.max_err_m).fold(max_err, f64::max),
                rms_err_m: (sum_sq / samples.max(1) as f64).sqrt(),
                max_residual_swing_m: moves.iter().map(|m| m.residual_swing_m).fold(0.0, f64::max),
                samples,
                rate_hz: self.rate_hz,
            },
            moves,
            warnings: s
                .warnings()
                .iter()
                .filter(|w| w.kind != WarningKind::Feasibility)
                .map(|w| WarningReport {
                    t_end_s: w.t_end_s,
                    count: w.count,
                    t_s: w.t_s,
                    kind: w.kind.to_string(),
                    text: w.text.clone(),
                })
                .collect(),
            crawler_jumps: self.crawler_jumps(),
            disturbances: self.program.disturbances.clone(),
        }
    }
}

/// Judge each move's simulated outcome against `tol` and the session's
/// warnings (contacts and slack cables while the move was in force).
fn judge_outcomes(moves: &mut [MoveReport], s: &crate::plant::Session, tols: &[Tolerances]) {
    let n = moves.len();
    for i in 0..n {
        let tol = &tols[i];
        let until = if i + 1 < n {
            moves[i + 1].start_s
        } else {
            f64::INFINITY
        };
        let m = &mut moves[i];
        let label = move_label(m.index, &m.name);
        let mut out = Vec::new();
        if m.max_err_m > tol.max_err_m || m.max_err_m.is_nan() {
            out.push(OutcomeViolation {
                rule: "max_error".into(),
                t_s: m.start_s,
                value: m.max_err_m,
                limit: tol.max_err_m,
                message: format!(
                    "{label}: the SU strayed {:.1} mm from the plan (tolerance {:.1} mm)",
                    m.max_err_m * 1e3,
                    tol.max_err_m * 1e3
                ),
            });
        }
        if m.residual_swing_m > tol.residual_swing_m || m.residual_swing_m.is_nan() {
            out.push(OutcomeViolation {
                rule: "residual_swing".into(),
                t_s: m.end_s,
                value: m.residual_swing_m,
                limit: tol.residual_swing_m,
                message: format!(
                    "{label}: the SU still swung {:.1} mm from the target after the move (tolerance {:.1} mm)",
                    m.residual_swing_m * 1e3,
                    tol.residual_swing_m * 1e3
                ),
            });
        }
        for w in s.warnings() {
            let rule = match w.kind {
                WarningKind::Contact | WarningKind::Slack | WarningKind::Divergence => {
                    w.kind.as_str()
                }
                _ => continue,
            };
            if w.t_s >= m.start_s && w.t_s < until {
                out.push(OutcomeViolation {
                    rule: rule.into(),
                    t_s: w.t_s,
                    value: f64::NAN,
                    limit: f64::NAN,
                    message: format!("{label}: {} at t = {:.2} s", w.text, w.t_s),
                });
            }
        }
        if i + 1 == n && m.end_s > s.time_s() + 0.5 * s.step_s() {
            out.push(OutcomeViolation {
                rule: "unfinished".into(),
                t_s: s.time_s(),
                value: f64::NAN,
                limit: f64::NAN,
                message: format!(
                    "{label}: the run ended at {:.2} s, before the move's end at {:.2} s",
                    s.time_s(),
                    m.end_s
                ),
            });
        }
        m.outcome_ok = out.is_empty();
        m.outcome_violations = out;
    }
}

pub(crate) fn move_label(i: usize, name: &str) -> String {
    if name.is_empty() {
        format!("move {}", i + 1)
    } else {
        name.to_string()
    }
}

/// `report.md`: a table of the moves, their violations, the totals, the warnings.
pub fn report_markdown(r: &Report) -> String {
    let mut s = String::new();
    let title = if r.program.is_empty() {
        "rehearsal"
    } else {
        &r.program
    };
    s += &format!("# Rehearsal: {title}\n\n");
    s += &format!(
        "Scene `{}`, plant `{:?}`, plan model `{}`, stabiliser {}; {:.3} s simulated in {:.3} s ({:.1}× real time); samples at {} Hz.\n\n",
        r.scene,
        r.plant,
        r.plan_model,
        if r.stabilise { "on" } else { "off" },
        r.totals.simulated_s,
        r.totals.wall_s,
        r.totals.real_time_factor,
        r.totals.rate_hz
    );
    s += "| # | move | model | start (s) | duration (s) | max error (mm) | RMS error (mm) | residual swing (mm) | plan feasible | outcome |\n";
    s += "|---|---|---|---:|---:|---:|---:|---:|---|---|\n";
    for m in &r.moves {
        s += &format!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {}{} | {} |\n",
            m.index + 1,
            move_label(m.index, &m.name),
            m.model,
            m.start_s,
            m.duration_s,
            m.max_err_m * 1e3,
            m.rms_err_m * 1e3,
            m.residual_swing_m * 1e3,
            if m.feasible { "yes" } else { "**no**" },
            if m.interrupted { " (interrupted)" } else { "" },
            if m.outcome_ok { "ok" } else { "**failed**" }
        );
    }
    let t = &r.totals;
    s += &format!(
        "| | **total** | | | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |\n\n",
        t.simulated_s,
        t.max_err_m * 1e3,
        t.rms_err_m * 1e3,
        t.max_residual_swing_m * 1e3,
        if t.feasible {
            "yes".to_string()
        } else {
            format!("**{} of {} infeasible**", t.infeasible_moves, t.moves)
        },
        if t.outcome_ok {
            "ok".to_string()
        } else {
            format!("**{} of {} failed**", t.failed_outcomes, t.moves)
        }
    );
    let failed: Vec<&OutcomeViolation> =
        r.moves.iter().flat_map(|m| &m.outcome_violations).collect();
    if !failed.is_empty() {
        s += &format!(
            "## Outcome violations (tolerances: error {:.1} mm, residual swing {:.1} mm)\n\n",
            t.tolerances.max_err_m * 1e3,
            t.tolerances.residual_swing_m * 1e3
        );
        for v in &failed {
            s += &format!("- `{}` at t = {:.3} s: {}\n", v.rule, v.t_s, v.message);
        }
        s += "\n";
    }
    let broken: Vec<&ViolationReport> = r.moves.iter().flat_map(|m| &m.violations).collect();
    if broken.is_empty() {
        s += "Every move's plan holds every limit of the scene.\n";
    } else {
        s += "## Violations (session clock)\n\n";
        for v in broken {
            s += &format!("- `{}`: {}\n", v.violation.rule, v.message);
        }
    }
    if !r.disturbances.is_empty() {
        s += "\n## Disturbances\n\n";
        for d in &r.disturbances {
            s += &format!("- {}\n", d.describe());
        }
    }
    if !r.warnings.is_empty() {
        s += "\n## Warnings\n\n";
        s += "| kind | from (s) | to (s) | times | what |\n|---|---:|---:|---:|---|\n";
        for w in &r.warnings {
            s += &format!(
                "| {} | {:.3} | {:.3} | {} | {} |\n",
                w.kind, w.t_s, w.t_end_s, w.count, w.text
            );
        }
    }
    if !r.crawler_jumps.is_empty() {
        s += "\n## Crawler joints not continuous at a switch\n\n";
        for j in &r.crawler_jumps {
            s += &format!(
                "- t = {:.3} s, {}: anchor {:?} → {:?}, bar angle jumps {:.4} rad\n",
                j.t_s, j.move_name, j.from_anchor, j.to_anchor, j.bar_jump_rad
            );
        }
    }
    s
}

/// A few lines for the terminal: one per move, the totals, the violations.
pub fn summary_text(r: &Report) -> String {
    let t = &r.totals;
    let mut s = format!(
        "rehearse: {} on plant {:?}, {:.3} s simulated in {:.3} s ({:.1}× real time)\n",
        crate::inputs::counted(t.moves as u64, "move"),
        r.plant,
        t.simulated_s,
        t.wall_s,
        t.real_time_factor
    );
    s += &format!(
        "  {:<16}{:>10}{:>10}{:>12}{:>12}{:>12}  plan   outcome\n",
        "move", "start s", "dur s", "max err mm", "RMS mm", "swing mm"
    );
    for m in &r.moves {
        s += &format!(
            "  {:<16}{:>10.3}{:>10.3}{:>12.3}{:>12.3}{:>12.3}  {}   {}\n",
            move_label(m.index, &m.name),
            m.start_s,
            m.duration_s,
            m.max_err_m * 1e3,
            m.rms_err_m * 1e3,
            m.residual_swing_m * 1e3,
            if m.feasible { "ok  " } else { "NO  " },
            if m.outcome_ok { "ok" } else { "FAILED" }
        );
    }
    for v in r.moves.iter().flat_map(|m| &m.violations) {
        s += &format!("  - {}: {}\n", v.violation.rule, v.message);
    }
    for w in &r.warnings {
        let span = if w.t_end_s > w.t_s {
            format!("t = {:.2}…{:.2} s", w.t_s, w.t_end_s)
        } else {
            format!("t = {:.2} s", w.t_s)
        };
        let times = if w.count > 1 {
            format!(", {}×", w.count)
        } else {
            String::new()
        };
        s += &format!("  warning: {} ({span}{times})\n", w.text);
    }
    for v in r.moves.iter().flat_map(|m| &m.outcome_violations) {
        s += &format!("  - outcome {}: {}\n", v.rule, v.message);
    }
    if t.feasible {
        s += "  plans: every move holds every limit\n";
    } else {
        s += &format!(
            "  plans INFEASIBLE: {} of {} {} a limit\n",
            t.infeasible_moves,
            crate::inputs::counted(t.moves as u64, "move"),
            if t.infeasible_moves == 1 {
                "breaks"
            } else {
                "break"
            }
        );
    }
    if t.outcome_ok {
        s += &format!(
            "  outcome: every move kept within {:.1} mm of its plan and {:.1} mm of residual swing, no contact, no slack cable\n",
            t.tolerances.max_err_m * 1e3,
            t.tolerances.residual_swing_m * 1e3
        );
    } else {
        s += &format!(
            "  outcome FAILED: {} of {} broke a tolerance or a rule of the simulated run\n",
            t.failed_outcomes,
            crate::inputs::counted(t.moves as u64, "move")
        );
    }
    s
}
