//! Rehearsal: a move program planned, checked and simulated headless, with a
//! report and the actuator commands exported.
//!
//! How it works: [`rehearse`] starts a [`Session`] at the program's start,
//! lays the program out on its clock ([`MoveProgram::schedule`]) and runs it
//! with [`Session::replay_events`] — the same code path the viewer's live
//! session and its replay take, so a rehearsal and a viewer session of the same
//! program are the same run. Every step is deterministic (fixed step, events at
//! whole steps, no wall-clock input), so the same program and scene give the
//! same bytes out on the same machine.
//!
//! The session records a history sample every `1/rate` s (`rate` must divide
//! the plant's step rate), and the exports are written at exactly those times:
//! `sim.csv` is the history itself; `actuators.csv` evaluates, at each sample's
//! time, the plan that was in force then ([`Session::plans`]: the plan and its
//! start on the session clock) through the plant's own command path
//! ([`PlanCommands`]) and the plan's crawler gait ([`crate::planning::Gait::joints_at`]),
//! and takes the fans' thrusts from the sample (what the stabiliser commanded
//! for the next step). Floats are printed in Rust's shortest round-trip form.
//!
//! [`Rehearsal::report`] gives per move its start, duration, tracking error,
//! residual swing and the plan's violations on the session clock;
//! [`render_rehearsal_frames`] draws the run to PNG frames.

use crate::draw::{Camera, CameraPreset};
use crate::inputs::Model;
use crate::inputs::Scene;
use crate::inputs::{MoveProgram, ProgramError};
use crate::planning::JointState;
use crate::plant::{Active, Session, SessionError};
use crate::plant::{CommandSource, PlanCommands, PlantKind, SimOptions, SimSample};
use crate::plant::{Schedule, ScheduleError};
use crate::render::{self, Headless, RenderError};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors of a rehearsal.
#[derive(Debug, thiserror::Error)]
pub enum RehearseError {
    #[error(transparent)]
    Program(#[from] ProgramError),
    #[error(transparent)]
    Session(#[from] SessionError),
    #[error(transparent)]
    Schedule(#[from] ScheduleError),
    #[error("--rate {rate_hz}: {rule}")]
    Rate { rate_hz: f64, rule: String },
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("frames: {0}")]
    Frames(String),
    #[error("--video {video}: ffmpeg is not on the PATH; install it (`apt-get install -y ffmpeg`) or assemble {frames}/frame_%05d.png yourself")]
    NoFfmpeg { video: String, frames: String },
    #[error("--video {video}: ffmpeg failed ({status})")]
    Ffmpeg { video: String, status: String },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RehearseError + '_ {
    move |cause| RehearseError::Io {
        path: path.display().to_string(),
        cause,
    }
}

/// The default export rate, Hz.
pub const DEFAULT_RATE_HZ: f64 = 200.0;

/// A finished rehearsal: the program, the session it ran in, its schedule.
pub struct Rehearsal {
    pub program: MoveProgram,
    pub session: Session,
    pub schedule: Schedule,
    /// Export rate, Hz (the history's).
    pub rate_hz: f64,
    /// Wall time to schedule, plan and simulate, s.
    pub wall_s: f64,
    /// Of which laying the program out on the clock (planning the moves that
    /// need their durations known), s.
    pub schedule_s: f64,
}

/// Plant steps per export sample at `rate_hz`, if it divides the step rate.
fn steps_per_sample(rate_hz: f64, step_s: f64) -> Result<usize, RehearseError> {
    let bad = |rule: String| RehearseError::Rate { rate_hz, rule };
    let step_hz = 1.0 / step_s;
    if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= step_hz * (1.0 + 1e-9)) {
        return Err(bad(format!(
            "must be a number of hertz in (0, {step_hz}] (the plant's step rate)"
        )));
    }
    let n = (step_hz / rate_hz).round();
    if (n * rate_hz - step_hz).abs() > 1e-6 * step_hz {
        return Err(bad(format!(
            "must divide the plant's step rate of {step_hz} Hz (e.g. 100, 200, 250, 500, 1000 at 1 kHz)"
        )));
    }
    Ok(n as usize)
}

/// Plan, check and simulate `program` on `scene` (on `plant`, else the
/// program's, else rapier), recording a sample every `1/rate_hz` s.
pub fn rehearse(
    scene: Scene,
    program: &MoveProgram,
    plant: Option<PlantKind>,
    rate_hz: f64,
) -> Result<Rehearsal, RehearseError> {
    let started = std::time::Instant::now();
    let mut session = program.start_session(scene, plant)?;
    let every = steps_per_sample(rate_hz, session.step_s())?;
    session.set_history_every(every);
    let schedule = program.schedule(&session)?;
    let schedule_s = started.elapsed().as_secs_f64();
    let samples = schedule.end_s * rate_hz;
    if samples > crate::plant::HISTORY_CAP as f64 {
        return Err(RehearseError::Rate {
            rate_hz,
            rule: format!(
                "{samples:.0} samples over {} s: the history keeps at most {} (lower --rate)",
                schedule.end_s,
                crate::plant::HISTORY_CAP
            ),
        });
    }
    session.replay_events(&schedule.events, schedule.end_s)?;
    Ok(Rehearsal {
        program: program.clone(),
        session,
        schedule,
        rate_hz,
        wall_s: started.elapsed().as_secs_f64(),
        schedule_s,
    })
}

/// A violation of a move's plan, on the session clock.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViolationReport {
    pub rule: String,
    pub what: String,
    pub first_t_s: f64,
    pub last_t_s: f64,
    pub worst_t_s: f64,
    pub worst_value: f64,
    pub limit: f64,
    /// `max` or `min`.
    pub bound: String,
    pub unit: String,
    /// Where the SU (or the CU, for crawler rules) was at the worst, m.
    pub at_worst_m: [f64; 3],
    pub subject: String,
    /// For people: what, against which limit, when.
    pub message: String,
}

/// One move of the rehearsal.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MoveReport {
    pub index: usize,
    pub name: String,
    pub model: Model,
    pub start_s: f64,
    pub duration_s: f64,
    pub end_s: f64,
    pub target_m: [f64; 3],
    pub feasible: bool,
    /// Whether the next move began before this one ended.
    pub interrupted: bool,
    /// Largest and RMS distance of the SU from the plan while the move was in force, m.
    pub max_err_m: f64,
    pub rms_err_m: f64,
    /// Largest horizontal distance from the target after the move's end, m.
    pub residual_swing_m: f64,
    pub violations: Vec<ViolationReport>,
}

/// A switch between plans where the new plan's crawler gait does not start
/// where the old one was (another anchor or bar angle): the winch point is
/// continuous, the crawler's joints are not.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrawlerJump {
    pub t_s: f64,
    pub move_name: String,
    pub from_anchor: (u32, u32),
    pub to_anchor: (u32, u32),
    pub bar_jump_rad: f64,
}

/// Figures over the whole run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Totals {
    pub moves: usize,
    pub infeasible_moves: usize,
    pub feasible: bool,
    pub simulated_s: f64,
    /// Wall time to schedule, plan and simulate, s (`schedule_s` of it to lay
    /// the program out).
    pub wall_s: f64,
    pub schedule_s: f64,
    pub real_time_factor: f64,
    /// The largest of the moves' (every step) and the recorded samples' errors,
    /// and the RMS over the recorded samples, m.
    pub max_err_m: f64,
    pub rms_err_m: f64,
    pub max_residual_swing_m: f64,
    pub samples: usize,
    pub rate_hz: f64,
}

/// A session warning (slack cable, fan saturation, contact) on the session clock.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WarningReport {
    pub t_s: f64,
    pub kind: String,
    pub text: String,
}

/// What `report.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub program: String,
    pub scene: String,
    pub plant: PlantKind,
    pub plan_model: Model,
    pub stabilise: bool,
    pub moves: Vec<MoveReport>,
    pub totals: Totals,
    pub warnings: Vec<WarningReport>,
    pub crawler_jumps: Vec<CrawlerJump>,
    pub disturbances: Vec<crate::inputs::ProgramDisturbance>,
}

impl Rehearsal {
    /// Whether every move's plan holds every limit.
    pub fn feasible(&self) -> bool {
        self.session.moves().iter().all(|m| m.violations.is_empty())
    }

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
                    interrupted: next.is_some_and(|n| n < end),
                    max_err_m: m.max_err_m,
                    rms_err_m: m.rms_err_m,
                    residual_swing_m: m.residual_swing_m,
                    violations: m
                        .violations
                        .iter()
                        .map(|v| ViolationReport {
                            rule: v.rule.clone(),
                            what: v.what.clone(),
                            first_t_s: m.t0_s + v.first_t_s,
                            last_t_s: m.t0_s + v.last_t_s,
                            worst_t_s: m.t0_s + v.worst_t_s,
                            worst_value: v.worst_value,
                            limit: v.limit,
                            bound: v.bound.into(),
                            unit: v.unit.into(),
                            at_worst_m: v.su_at_worst_m,
                            subject: v.subject.into(),
                            message: format!(
                                "{name}: {} {} {:.6} {} against the {} {} {} from t = {:.3} s to {:.3} s (worst at {:.3} s)",
                                v.what,
                                if v.bound == "max" { "reaches" } else { "falls to" },
                                v.worst_value,
                                v.unit,
                                if v.bound == "max" { "maximum" } else { "minimum" },
                                v.limit,
                                v.unit,
                                m.t0_s + v.first_t_s,
                                m.t0_s + v.last_t_s,
                                m.t0_s + v.worst_t_s
                            ),
                        })
                        .collect(),
                }
            })
            .collect();
        let h = s.history();
        let (mut max_err, mut sum_sq) = (0.0f64, 0.0f64);
        for x in h {
            max_err = max_err.max(x.err_m);
            sum_sq += x.err_m * x.err_m;
        }
        let simulated_s = s.time_s();
        let infeasible = moves.iter().filter(|m| !m.feasible).count();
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
                simulated_s,
                wall_s: self.wall_s,
                schedule_s: self.schedule_s,
                real_time_factor: simulated_s / self.wall_s.max(1e-9),
                max_err_m: moves.iter().map(|m| m.max_err_m).fold(max_err, f64::max),
                rms_err_m: (sum_sq / h.len().max(1) as f64).sqrt(),
                max_residual_swing_m: moves.iter().map(|m| m.residual_swing_m).fold(0.0, f64::max),
                samples: h.len(),
                rate_hz: self.rate_hz,
            },
            moves,
            warnings: s
                .warnings()
                .iter()
                .filter(|w| w.kind != "feasibility")
                .map(|w| WarningReport {
                    t_s: w.t_s,
                    kind: w.kind.into(),
                    text: w.text.clone(),
                })
                .collect(),
            crawler_jumps: crawler_jumps(s),
            disturbances: self.program.disturbances.clone(),
        }
    }

    /// `sim.csv`: the recorded samples (the columns of `acroboter simulate`'s CSV).
    pub fn write_sim_csv(&self, w: impl Write) -> std::io::Result<()> {
        crate::plant::write_samples_csv(self.session.history(), self.session.config().plant, w)
    }

    /// The actuator commands at every recorded sample.
    pub fn actuator_rows(&self) -> Vec<ActuatorRow> {
        actuator_rows(&self.session)
    }

    /// `actuators.csv` (columns: [`ACTUATOR_COLUMNS`]).
    pub fn write_actuators_csv(&self, w: impl Write) -> std::io::Result<()> {
        write_actuators_csv(&self.actuator_rows(), w)
    }

    /// Write `report.json`, `report.md`, `sim.csv` and `actuators.csv` into `dir`
    /// (created if missing), each through a temporary file.
    pub fn write_outputs(&self, dir: &Path) -> Result<Report, RehearseError> {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let report = self.report();
        write_atomic(&dir.join("report.json"), |f| {
            serde_json::to_writer_pretty(&mut *f, &report)?;
            writeln!(f)
        })?;
        write_atomic(&dir.join("report.md"), |f| {
            f.write_all(report_markdown(&report).as_bytes())
        })?;
        write_atomic(&dir.join("sim.csv"), |f| self.write_sim_csv(f))?;
        write_atomic(&dir.join("actuators.csv"), |f| self.write_actuators_csv(f))?;
        Ok(report)
    }
}

fn move_label(i: usize, name: &str) -> String {
    if name.is_empty() {
        format!("move {}", i + 1)
    } else {
        name.to_string()
    }
}

/// Write through a temporary file in the same folder, renamed at the end.
fn write_atomic(
    path: &Path,
    f: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), RehearseError> {
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    let run = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        f(&mut w)?;
        w.flush()?;
        drop(w);
        std::fs::rename(&tmp, path)
    };
    run().map_err(io_err(path))
}

/// The columns of `actuators.csv`, SI units in their names.
pub const ACTUATOR_COLUMNS: [&str; 19] = [
    "t_s",
    "cu_q1_rad",
    "cu_q2_rad",
    "cu_q3_m",
    "anchor_i",
    "anchor_j",
    "gripper_event",
    "mc_length_m",
    "oc1_length_m",
    "oc2_length_m",
    "oc3_length_m",
    "fan1_thrust_n",
    "fan2_thrust_n",
    "fan3_thrust_n",
    "fan4_thrust_n",
    "fan5_thrust_n",
    "fan6_thrust_n",
    "cu_x_m",
    "cu_y_m",
];

/// What the actuators were told at one recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorRow {
    pub t_s: f64,
    /// The crawler's joints and gripped anchor.
    pub joints: JointState,
    /// `grip i j` at the first row; `swap i j` at the first row on a new anchor
    /// within one plan (the gait clamped `(i, j)` and released the other, at
    /// rest); `regrip i j` where a new plan's gait starts on another anchor; else
    /// empty.
    pub gripper_event: String,
    /// The commanded winch point (z = 0), m.
    pub cu_m: [f64; 2],
    pub mc_length_m: f64,
    pub oc_length_m: [f64; 3],
    pub fan_thrust_n: [f64; 6],
}

/// The index in `plans` of the plan in force at `t` (the last with `t0 ≤ t`).
fn joints(
    cmds: &PlanCommands,
    active: &Active,
    t_s: f64,
) -> (JointState, crate::plant::ActuatorCommand) {
    let tau = active.plan_time_s(t_s);
    let c = cmds.at(tau);
    let j = active.plan.gait.joints_at(
        tau,
        [c.s[0], c.s[1]],
        [c.s_vel[0], c.s_vel[1]],
        [c.s_acc[0], c.s_acc[1]],
    );
    (j, c)
}

/// The actuator commands of `session` at every history sample.
pub fn actuator_rows(session: &Session) -> Vec<ActuatorRow> {
    let scene = session.scene();
    let plans = session.plans();
    let opts = SimOptions::new(scene, session.config().plant);
    let mut rows: Vec<ActuatorRow> = Vec::with_capacity(session.history().len());
    let mut current: Option<(usize, PlanCommands)> = None;
    let mut prev: Option<(usize, crate::planning::JointState)> = None;
    for s in session.history() {
        let k = session.plan_index_at(s.t_s);
        if current.as_ref().is_none_or(|(i, _)| *i != k) {
            current = Some((k, PlanCommands::new(scene, &plans[k].plan, &opts)));
        }
        let (_, cmds) = current.as_ref().expect("set above");
        let active = &plans[k];
        let (j, c) = joints(cmds, active, s.t_s);
        let event = match &prev {
            None => format!("grip {} {}", j.anchor.0, j.anchor.1),
            Some((_, p)) if p.anchor == j.anchor => String::new(),
            // The first row on the new anchor: a swap of the gait within one
            // plan or onto the same bar's other gripper at a plan switch, or a
            // new plan whose gait starts elsewhere.
            Some((k_prev, _)) if *k_prev == k => format!("swap {} {}", j.anchor.0, j.anchor.1),
            Some((_, p)) if same_bar(scene.grid.spacing_m, p, &j) => {
                format!("swap {} {}", j.anchor.0, j.anchor.1)
            }
            Some(_) => format!("regrip {} {}", j.anchor.0, j.anchor.1),
        };
        prev = Some((k, j));
        rows.push(ActuatorRow {
            t_s: s.t_s,
            joints: j,
            gripper_event: event,
            cu_m: [c.s[0], c.s[1]],
            mc_length_m: c.l1[0],
            oc_length_m: c.oc_length_m,
            fan_thrust_n: s.fan_thrust_n,
        });
    }
    rows
}

/// Write `rows` as CSV ([`ACTUATOR_COLUMNS`]; floats in shortest round-trip form).
pub fn write_actuators_csv(rows: &[ActuatorRow], w: impl Write) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(w);
    writeln!(w, "{}", ACTUATOR_COLUMNS.join(","))?;
    for r in rows {
        let q = r.joints.q;
        write!(
            w,
            "{},{},{},{},{},{},{},{}",
            r.t_s,
            q[0],
            q[1],
            q[2],
            r.joints.anchor.0,
            r.joints.anchor.1,
            r.gripper_event,
            r.mc_length_m
        )?;
        for v in r.oc_length_m.iter().chain(&r.fan_thrust_n).chain(&r.cu_m) {
            write!(w, ",{v}")?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// Whether two crawler states are the same bar on the same two anchors, gripped
/// at either end (a new gait that starts on the other gripper swaps at rest).
fn same_bar(
    spacing_m: f64,
    a: &crate::planning::JointState,
    b: &crate::planning::JointState,
) -> bool {
    let mid = |j: &crate::planning::JointState| {
        [
            j.anchor.0 as f64 * spacing_m + 0.5 * spacing_m * j.q[0].cos(),
            j.anchor.1 as f64 * spacing_m + 0.5 * spacing_m * j.q[0].sin(),
        ]
    };
    let (ma, mb) = (mid(a), mid(b));
    let flipped = crate::planning::wrap_angle(b.q[0] - a.q[0] - std::f64::consts::PI).abs() < 1e-6;
    (ma[0] - mb[0]).hypot(ma[1] - mb[1]) < 1e-9 && (flipped || a.anchor == b.anchor)
}

/// Where a new plan's gait does not start where the previous one was.
fn crawler_jumps(session: &Session) -> Vec<CrawlerJump> {
    let scene = session.scene();
    let opts = SimOptions::new(scene, session.config().plant);
    let plans = session.plans();
    let names: Vec<&str> = session.moves().iter().map(|m| m.name.as_str()).collect();
    let mut out = Vec::new();
    for k in 1..plans.len() {
        let (old, new) = (&plans[k - 1], &plans[k]);
        let t = new.t0_s;
        let (a, _) = joints(&PlanCommands::new(scene, &old.plan, &opts), old, t);
        let (b, _) = joints(&PlanCommands::new(scene, &new.plan, &opts), new, t);
        let jump = crate::planning::wrap_angle(b.q[0] - a.q[0]).abs();
        let moved = a.anchor != b.anchor || jump > 1e-6;
        if moved && !same_bar(scene.grid.spacing_m, &a, &b) {
            // plans[k] is the plan of moves[i] (plans keeps the latest ones).
            let i = (k + names.len()).saturating_sub(plans.len());
            out.push(CrawlerJump {
                t_s: t,
                move_name: move_label(i, names.get(i).copied().unwrap_or("")),
                from_anchor: a.anchor,
                to_anchor: b.anchor,
                bar_jump_rad: jump,
            });
        }
    }
    out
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
    s += "| # | move | model | start (s) | duration (s) | max error (mm) | RMS error (mm) | residual swing (mm) | feasible |\n";
    s += "|---|---|---|---:|---:|---:|---:|---:|---|\n";
    for m in &r.moves {
        s += &format!(
            "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {}{} |\n",
            m.index + 1,
            move_label(m.index, &m.name),
            m.model,
            m.start_s,
            m.duration_s,
            m.max_err_m * 1e3,
            m.rms_err_m * 1e3,
            m.residual_swing_m * 1e3,
            if m.feasible { "yes" } else { "**no**" },
            if m.interrupted { " (interrupted)" } else { "" }
        );
    }
    let t = &r.totals;
    s += &format!(
        "| | **total** | | | {:.3} | {:.3} | {:.3} | {:.3} | {} |\n\n",
        t.simulated_s,
        t.max_err_m * 1e3,
        t.rms_err_m * 1e3,
        t.max_residual_swing_m * 1e3,
        if t.feasible {
            "yes".to_string()
        } else {
            format!("**{} of {} infeasible**", t.infeasible_moves, t.moves)
        }
    );
    let broken: Vec<&ViolationReport> = r.moves.iter().flat_map(|m| &m.violations).collect();
    if broken.is_empty() {
        s += "Every move's plan holds every limit of the scene.\n";
    } else {
        s += "## Violations (session clock)\n\n";
        for v in broken {
            s += &format!("- `{}`: {}\n", v.rule, v.message);
        }
    }
    if !r.disturbances.is_empty() {
        s += "\n## Disturbances\n\n";
        for d in &r.disturbances {
            s += &format!("- {d:?}\n");
        }
    }
    if !r.warnings.is_empty() {
        s += "\n## Warnings\n\n";
        for w in &r.warnings {
            s += &format!("- t = {:.3} s, {}: {}\n", w.t_s, w.kind, w.text);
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

/// How to render a rehearsal.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameOptions {
    pub width: u32,
    pub height: u32,
    /// Frames per second of the animation (session seconds).
    pub fps: f64,
    pub camera: CameraPreset,
    /// Encode the frames with ffmpeg to this file.
    pub video: Option<PathBuf>,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions {
            width: 1280,
            height: 720,
            fps: 30.0,
            camera: CameraPreset::Iso,
            video: None,
        }
    }
}

/// What [`render_rehearsal_frames`] did.
#[derive(Clone, Debug, Serialize)]
pub struct FramesInfo {
    pub frames: usize,
    pub width: u32,
    pub height: u32,
    pub fps: f64,
    pub camera: CameraPreset,
    pub adapter: render::AdapterDescription,
    pub wall_s: f64,
    pub frames_per_second: f64,
    pub video: Option<PathBuf>,
}

/// The recorded sample in force at `t` (the last at or before it).
pub fn sample_at(history: &std::collections::VecDeque<SimSample>, t_s: f64) -> Option<&SimSample> {
    let k = history.partition_point(|s| s.t_s <= t_s);
    history.get(k.saturating_sub(1))
}

/// Render `session`'s run, from 0 to its clock, to `dir/frame_00000.png` …
/// (one per `1/fps` s of session time) with the headless renderer, the 3D view
/// only: at each frame the plan in force then (its path, crawler and cables),
/// the simulated SU from the history and its trail. With `opts.video`, ffmpeg
/// encodes them. The viewer's `render_rehearsal_ui_frames` draws its whole window instead.
pub fn render_rehearsal_frames(
    session: &Session,
    opts: &FrameOptions,
    dir: &Path,
) -> Result<FramesInfo, RehearseError> {
    let mut gpu = Headless::new(opts.width, opts.height)?;
    let adapter = gpu.adapter.clone();
    let mut trail: Vec<[f64; 3]> = Vec::new();
    write_frames(session.time_s(), opts, dir, adapter, |t| {
        let active = session.active_at(t);
        let state = sample_at(session.history(), t);
        if let Some(s) = state {
            trail.push(s.su_m);
        }
        let ds = crate::draw::DrawScene::build(
            session.scene(),
            &active.plan,
            active.plan_time_s(t),
            state,
            &trail,
        );
        let cam = Camera::framing(opts.camera, &ds);
        Ok(gpu.render_rgba(&ds, &cam)?)
    })
}

/// Frames `0 … end_s·fps` drawn by `draw(t)`, PNG-encoded on a second thread,
/// then `render.json` and, with `opts.video`, the video.
pub fn write_frames(
    end_s: f64,
    opts: &FrameOptions,
    dir: &Path,
    adapter: render::AdapterDescription,
    mut draw: impl FnMut(f64) -> Result<Vec<u8>, RehearseError>,
) -> Result<FramesInfo, RehearseError> {
    if !(opts.fps.is_finite() && opts.fps > 0.0 && opts.fps <= 1000.0) {
        return Err(RehearseError::Frames(format!(
            "--fps {}: must be a number of frames per second in (0, 1000]",
            opts.fps
        )));
    }
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let (w, h) = (opts.width, opts.height);
    let frames = (end_s * opts.fps + 1e-9).floor() as usize + 1;
    let (tx, rx) = std::sync::mpsc::sync_channel::<(PathBuf, Vec<u8>)>(4);
    let encoder = std::thread::spawn(move || -> Result<(), RehearseError> {
        for (path, rgba) in rx {
            let file = std::fs::File::create(&path).map_err(io_err(&path))?;
            render::encode_png(&rgba, w, h, std::io::BufWriter::new(file)).map_err(|e| {
                RehearseError::Io {
                    path: path.display().to_string(),
                    cause: std::io::Error::other(e),
                }
            })?;
        }
        Ok(())
    });
    let started = std::time::Instant::now();
    let mut result: Result<(), RehearseError> = Ok(());
    for f in 0..frames {
        let t = f as f64 / opts.fps;
        match draw(t) {
            Ok(rgba) => {
                if tx
                    .send((dir.join(format!("frame_{f:05}.png")), rgba))
                    .is_err()
                {
                    break; // the encoder stopped: its error is reported below
                }
            }
            Err(e) => {
                result = Err(e);
                break;
            }
        }
    }
    drop(tx);
    encoder
        .join()
        .map_err(|_| RehearseError::Frames("the PNG encoder thread panicked".into()))??;
    result?;
    let wall_s = started.elapsed().as_secs_f64();
    let info = FramesInfo {
        frames,
        width: w,
        height: h,
        fps: opts.fps,
        camera: opts.camera,
        adapter,
        wall_s,
        frames_per_second: frames as f64 / wall_s.max(1e-9),
        video: opts.video.clone(),
    };
    write_atomic(&dir.join("render.json"), |f| {
        serde_json::to_writer_pretty(&mut *f, &info)?;
        writeln!(f)
    })?;
    if let Some(video) = &opts.video {
        encode_video(dir, opts.fps, video)?;
    }
    Ok(info)
}

/// `WIDTHxHEIGHT` in pixels.
pub fn parse_size(text: &str) -> Result<(u32, u32), RehearseError> {
    text.split_once('x')
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
        .filter(|&(w, h)| w > 0 && h > 0)
        .ok_or_else(|| {
            RehearseError::Frames(format!(
                "--size {text}: expected WIDTHxHEIGHT in pixels, e.g. 1280x720"
            ))
        })
}

/// A few lines for the terminal: one per move, the totals, the violations.
pub fn summary_text(r: &Report) -> String {
    let t = &r.totals;
    let mut s = format!(
        "rehearse: {} moves on plant {:?}, {:.3} s simulated in {:.3} s ({:.1}× real time)\n",
        t.moves, r.plant, t.simulated_s, t.wall_s, t.real_time_factor
    );
    s += &format!(
        "  {:<16}{:>10}{:>10}{:>12}{:>12}{:>12}  feasible\n",
        "move", "start s", "dur s", "max err mm", "RMS mm", "swing mm"
    );
    for m in &r.moves {
        s += &format!(
            "  {:<16}{:>10.3}{:>10.3}{:>12.3}{:>12.3}{:>12.3}  {}\n",
            move_label(m.index, &m.name),
            m.start_s,
            m.duration_s,
            m.max_err_m * 1e3,
            m.rms_err_m * 1e3,
            m.residual_swing_m * 1e3,
            if m.feasible { "yes" } else { "NO" }
        );
    }
    for v in r.moves.iter().flat_map(|m| &m.violations) {
        s += &format!("  - {}: {}\n", v.rule, v.message);
    }
    for w in &r.warnings {
        s += &format!("  warning: {}\n", w.text);
    }
    if t.feasible {
        s += "  feasible: every move holds every limit\n";
    } else {
        s += &format!(
            "  INFEASIBLE: {} of {} moves break a limit\n",
            t.infeasible_moves, t.moves
        );
    }
    s
}

/// `ffmpeg` on `dir/frame_%05d.png` at `fps` into `video`, when ffmpeg is on the PATH.
/// Encode `dir/frame_%05d.png` at `fps` into `video` with ffmpeg from the PATH
/// (H.264-compatible yuv420p, sides padded to even).
pub fn encode_video(dir: &Path, fps: f64, video: &Path) -> Result<(), RehearseError> {
    let ffmpeg = std::env::var_os("PATH").and_then(|p| {
        std::env::split_paths(&p)
            .map(|d| d.join("ffmpeg"))
            .find(|f| f.is_file())
    });
    let Some(ffmpeg) = ffmpeg else {
        return Err(RehearseError::NoFfmpeg {
            video: video.display().to_string(),
            frames: dir.display().to_string(),
        });
    };
    let status = std::process::Command::new(ffmpeg)
        .args(["-y", "-loglevel", "error", "-framerate"])
        .arg(format!("{fps}"))
        .arg("-i")
        .arg(dir.join("frame_%05d.png"))
        .args([
            "-pix_fmt",
            "yuv420p",
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
        ])
        .arg(video)
        .status()
        .map_err(io_err(video))?;
    if !status.success() {
        return Err(RehearseError::Ffmpeg {
            video: video.display().to_string(),
            status: status.to_string(),
        });
    }
    Ok(())
}
