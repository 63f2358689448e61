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
//! (`PlanCommands`) and the plan's crawler gait ([`crate::planning::Gait::joints_at`]),
//! and takes the fans' thrusts from the sample (what the stabiliser commanded
//! for the next step). Floats are printed in Rust's shortest round-trip form.
//!
//! The run is also logged as MCAP as it goes ([`LogSpool`], `run.mcap`: see
//! [`crate::log`]), closed with the verdict in its metadata.
//!
//! [`Rehearsal::report`] gives per move its start, duration, tracking error,
//! residual swing and the plan's violations on the session clock;
//! [`render_rehearsal_frames`] draws the run to PNG frames.

mod actuators;
mod check;
mod export;
mod frames;
mod mcap_out;
pub mod plots;
mod report;
mod stream;

pub use actuators::{
    actuator_rows, is_fan_column, write_actuators_csv, ActuatorRow, ACTUATOR_COLUMNS,
};
pub use check::{check_export, check_export_files, meta_path, CheckError, CheckReport};
pub use export::{
    export_meta, hex, program_hash, scene_hash, sha256_hex, Column, ExportLimits, ExportMeta,
    ExportVerdict, HashingWriter, StartState, EXPORT_FORMAT, EXPORT_FORMAT_VERSION,
};
pub use frames::{render_rehearsal_frames, sample_at, write_frames, FrameOptions, FramesInfo};
pub use mcap_out::LogSpool;
pub use report::{
    report_markdown, summary_text, CrawlerJump, MoveReport, OutcomeViolation, Report, Tolerances,
    Totals, ViolationReport, WarningReport,
};
pub use stream::{run_streamed, run_streamed_logged, Spool, StreamError, Streamed, STRETCH_S};

use crate::inputs::{
    Budget, BudgetError, LoadError, MoveProgram, PlantKind, Scene, Staged, WriteError,
};
use crate::plant::ProgramSchedule;
use crate::plant::{Schedule, ScheduleError, Session, SessionError};
use crate::render::{FramesError, RenderError};
use std::io::Write;
use std::path::Path;

/// Errors of a rehearsal.
#[derive(Debug, thiserror::Error)]
pub enum RehearseError {
    /// The program file or one of its rules.
    #[error(transparent)]
    Program(#[from] LoadError),
    /// The session refused the program's configuration or a move.
    #[error(transparent)]
    Session(#[from] SessionError),
    /// Laying the program out on the session clock failed.
    #[error(transparent)]
    Schedule(#[from] ScheduleError),
    /// An export rate that does not fit the plant's step rate.
    #[error("--rate {rate_hz}: {rule}")]
    Rate {
        /// The rate given, Hz.
        rate_hz: f64,
        /// The rule it breaks.
        rule: String,
    },
    /// The output folder could not be made.
    #[error("{path}: {cause}")]
    Io {
        /// The folder.
        path: String,
        /// Why.
        cause: std::io::Error,
    },
    /// An output file could not be written (the old one is left as it was).
    #[error(transparent)]
    Write(#[from] WriteError),
    /// Drawing a frame failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// Writing the frames or the video failed.
    #[error(transparent)]
    Frames(#[from] FramesError),
    /// The export could not be read back for its check.
    #[error(transparent)]
    Check(#[from] CheckError),
    /// The run would hold more than its budget.
    #[error(transparent)]
    Budget(#[from] BudgetError),
    /// Streaming the run out failed.
    #[error(transparent)]
    Stream(#[from] StreamError),
    /// The run's log (`run.mcap`) could not be written.
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
}

/// The default export rate, Hz.
pub const DEFAULT_RATE_HZ: f64 = 200.0;

/// A finished rehearsal: the program, the session it ran in, its schedule.
pub struct Rehearsal {
    /// The program that ran.
    pub program: MoveProgram,
    /// The session it ran in, at its end (history, plans, events, warnings).
    pub session: Session,
    /// The program laid out on the session clock.
    pub schedule: Schedule,
    /// Export rate, Hz (the history's).
    pub rate_hz: f64,
    /// Wall time to schedule, plan and simulate, s.
    pub wall_s: f64,
    /// Of which laying the program out on the clock (planning the moves that
    /// need their durations known), s.
    pub schedule_s: f64,
    /// What the simulated outcome is judged by.
    pub tolerances: Tolerances,
    /// The history and exports streamed out during the run (`None`: the
    /// session kept its whole history and every plan).
    pub streamed: Option<Streamed>,
    /// The run's MCAP log, closed with the verdict when the outputs are
    /// written (`None`: not asked for, [`RehearseOptions::log`]).
    pub log: Option<LogSpool>,
}

/// How a rehearsal runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RehearseOptions {
    /// What the run may hold and do.
    pub budget: Budget,
    /// Stream the history and the exports out as the run goes (memory flat
    /// however long it is), instead of keeping the whole history and every
    /// plan in the session (which drawing frames afterwards needs).
    pub stream: bool,
    /// Log the run as MCAP (`run.mcap` among the outputs), as it goes.
    pub log: bool,
}

impl Default for RehearseOptions {
    fn default() -> Self {
        RehearseOptions {
            budget: Budget::DEFAULT,
            stream: false,
            log: true,
        }
    }
}

/// What [`Rehearsal::write_outputs_with`] writes besides the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExportOptions {
    /// Write the actuator export even for a program that fails its plans or
    /// its outcome (the metadata then says so).
    pub allow_infeasible: bool,
    /// Include the fans' feedforward columns.
    pub fans: bool,
    /// Draw the per-move plots (`plots/`, `report.html`; see [`plots`]).
    pub plots: bool,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            allow_infeasible: false,
            fans: true,
            plots: true,
        }
    }
}

/// What a rehearsal wrote.
#[derive(Clone, Debug)]
pub struct Written {
    /// The report (`report.json`).
    pub report: Report,
    /// The check of the actuator export, when one was written.
    pub export_check: Option<CheckReport>,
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
    rehearse_with(scene, program, plant, rate_hz, &RehearseOptions::default())
}

/// [`rehearse`] with `opts`: its budget, and whether the run is streamed out.
pub fn rehearse_with(
    scene: Scene,
    program: &MoveProgram,
    plant: Option<PlantKind>,
    rate_hz: f64,
    opts: &RehearseOptions,
) -> Result<Rehearsal, RehearseError> {
    let started = std::time::Instant::now();
    let mut session = program.start_session_within(scene, plant, opts.budget)?;
    let every = steps_per_sample(rate_hz, session.step_s())?;
    session.set_history_every(every);
    let schedule = program.schedule(&session)?;
    let schedule_s = started.elapsed().as_secs_f64();
    let mut log = if opts.log {
        Some(LogSpool::new(&session)?)
    } else {
        None
    };
    let streamed = if opts.stream {
        Some(run_streamed_logged(
            &mut session,
            &schedule.events,
            schedule.end_s,
            log.as_mut(),
        )?)
    } else {
        // The whole history and every plan are kept: within the budget.
        let samples = schedule.end_s * rate_hz + 2.0;
        let plan_rate = session
            .config()
            .rate_hz
            .unwrap_or(session.scene().planner.rate_hz);
        let each = std::mem::size_of::<crate::plant::SimSample>() as f64
            + plan_rate / rate_hz * crate::planning::PLAN_BYTES_PER_SAMPLE as f64;
        let n = opts.budget.check(
            "rehearse (whole history and plans kept, as --frames needs)",
            samples,
            "samples",
            each.ceil() as usize,
            "lower --rate or shorten the program",
        )?;
        session.set_history_cap(n);
        session.replay_events(&schedule.events, schedule.end_s)?;
        if let Some(log) = &mut log {
            log.record(&session, session.history(), true)?;
        }
        None
    };
    let tolerances = Tolerances::of(session.scene());
    Ok(Rehearsal {
        program: program.clone(),
        session,
        schedule,
        rate_hz,
        wall_s: started.elapsed().as_secs_f64(),
        schedule_s,
        tolerances,
        streamed,
        log,
    })
}

impl Rehearsal {
    /// The metadata record of `run.mcap`: the scene's and program's hashes,
    /// the version, and the verdict of `report` (`feasible`, `outcome_ok`,
    /// `verdict`: `ok` or `failed`).
    pub fn log_metadata(&self, report: &Report) -> std::collections::BTreeMap<String, String> {
        let t = &report.totals;
        let scene = self.session.scene();
        let ok = t.feasible && t.outcome_ok;
        [
            ("writer", "acroboter rehearse".to_string()),
            ("version", env!("CARGO_PKG_VERSION").to_string()),
            ("scene", scene.name.clone()),
            ("scene_sha256", scene_hash(scene)),
            ("program", self.program.name.clone()),
            ("program_sha256", program_hash(&self.program)),
            ("plant", self.session.config().plant.name().to_string()),
            ("moves", t.moves.to_string()),
            ("simulated_s", t.simulated_s.to_string()),
            ("feasible", t.feasible.to_string()),
            ("outcome_ok", t.outcome_ok.to_string()),
            ("verdict", if ok { "ok" } else { "failed" }.to_string()),
            (
                "clock",
                "simulation, ns from the session's start".to_string(),
            ),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
    }

    /// Whether every move's plan holds every limit.
    pub fn feasible(&self) -> bool {
        self.session.moves().iter().all(|m| m.violations.is_empty())
    }

    /// `sim.csv`: the recorded samples (the columns of `acroboter simulate`'s CSV).
    pub fn write_sim_csv(&self, w: impl Write) -> std::io::Result<()> {
        match &self.streamed {
            Some(st) => st.write_sim_csv(w),
            None => crate::plant::write_samples_csv(
                self.session.history(),
                self.session.config().plant,
                w,
            ),
        }
    }

    /// The actuator commands at every recorded sample (of the history the
    /// session kept: none of a streamed run's).
    pub fn actuator_rows(&self) -> Vec<ActuatorRow> {
        actuator_rows(&self.session)
    }

    /// `actuators.csv` (columns: [`ACTUATOR_COLUMNS`]).
    pub fn write_actuators_csv(&self, w: impl Write) -> std::io::Result<()> {
        self.write_actuators_csv_with(true, w)
    }

    /// `actuators.csv`, the fan columns only with `fans`.
    fn write_actuators_csv_with(&self, fans: bool, w: impl Write) -> std::io::Result<()> {
        match &self.streamed {
            Some(st) => st.write_actuators_csv(fans, w),
            None => write_actuators_csv(&self.actuator_rows(), fans, w),
        }
    }

    /// The first actuator row and the number of rows.
    fn actuator_rows_summary(&self) -> (Option<ActuatorRow>, usize) {
        match &self.streamed {
            Some(st) => (st.first_row.clone(), st.samples),
            None => {
                let rows = self.actuator_rows();
                (rows.first().cloned(), rows.len())
            }
        }
    }

    /// Over the recorded samples: the largest tracking error (m), the sum of
    /// the squared errors (m²) and their number.
    pub(crate) fn history_figures(&self) -> (f64, f64, usize) {
        match &self.streamed {
            Some(st) => (st.max_err_m, st.sum_sq_m2, st.samples),
            None => {
                let h = self.session.history();
                let (mut max_err, mut sum_sq) = (0.0f64, 0.0f64);
                for x in h {
                    max_err = max_err.max(x.err_m);
                    sum_sq += x.err_m * x.err_m;
                }
                (max_err, sum_sq, h.len())
            }
        }
    }

    /// Where a new plan's gait does not start where the previous one was.
    pub(crate) fn crawler_jumps(&self) -> Vec<CrawlerJump> {
        match &self.streamed {
            Some(st) => st.crawler_jumps.clone(),
            None => actuators::crawler_jumps(&self.session),
        }
    }

    /// [`Rehearsal::write_outputs_with`] with the default [`ExportOptions`].
    pub fn write_outputs(&self, dir: &Path) -> Result<Report, RehearseError> {
        Ok(self
            .write_outputs_with(dir, &ExportOptions::default())?
            .report)
    }

    /// Write `report.json`, `report.md`, `sim.csv`, `run.mcap` (when the
    /// run was logged) and, with `opts.plots`, `report.html` and `plots/`
    /// ([`plots::stage_plots`]) into `dir` (created if missing), each through a
    /// temporary file; and `actuators.csv` with
    /// `actuators.json` when the program passes its plans and its outcome (or
    /// `opts.allow_infeasible`), checked by [`check_export`] once written. A
    /// failing program's old export is removed, so nothing stale is left to send.
    pub fn write_outputs_with(
        &self,
        dir: &Path,
        opts: &ExportOptions,
    ) -> Result<Written, RehearseError> {
        let mut outputs = Staged::new();
        let written = self.stage_outputs(dir, opts, &mut outputs)?;
        outputs.commit()?;
        Ok(written)
    }

    /// [`Rehearsal::write_outputs_with`] into `outputs`, which the caller
    /// commits with its other outputs (the frames): nothing is in place
    /// until then. An export that fails [`check_export_files`] is not
    /// written (the old one is removed: nothing unchecked is left to send).
    pub fn stage_outputs(
        &self,
        dir: &Path,
        opts: &ExportOptions,
        outputs: &mut Staged,
    ) -> Result<Written, RehearseError> {
        crate::inputs::make_output_folder(dir).map_err(|e| RehearseError::Io {
            path: dir.display().to_string(),
            cause: e.cause,
        })?;
        let report = self.report();
        outputs.json(&dir.join("report.json"), &report)?;
        let sim_tmp = outputs.file(&dir.join("sim.csv"), |f| self.write_sim_csv(f))?;
        let figures = if opts.plots {
            let fans = self.session.scene().fans.count as usize;
            plots::stage_plots(&report, &sim_tmp, fans.min(6), dir, outputs)?
        } else {
            plots::remove_plots(dir, &[], outputs);
            outputs.remove_at_commit(&dir.join("report.html"));
            Vec::new()
        };
        outputs.file(&dir.join("report.md"), |f| {
            f.write_all(report_markdown(&report).as_bytes())?;
            f.write_all(plots::plots_markdown(&figures).as_bytes())
        })?;
        if let Some(log) = &self.log {
            log.finish(self.log_metadata(&report))?;
            outputs.file(&dir.join("run.mcap"), |f| log.copy_to(f))?;
        }
        let (csv_path, meta_path) = (dir.join("actuators.csv"), dir.join("actuators.json"));
        let passed = report.totals.feasible && report.totals.outcome_ok;
        if !passed && !opts.allow_infeasible {
            outputs.remove_at_commit(&csv_path);
            outputs.remove_at_commit(&meta_path);
            return Ok(Written {
                report,
                export_check: None,
            });
        }
        let (first, rows) = self.actuator_rows_summary();
        let mut hash = String::new();
        let csv_tmp = outputs.file(&csv_path, |f| {
            let mut w = HashingWriter::new(f);
            self.write_actuators_csv_with(opts.fans, &mut w)?;
            hash = w.hex();
            Ok(())
        })?;
        let scene = self.session.scene();
        let meta = export_meta(
            scene,
            &self.program,
            &report,
            (first.as_ref(), rows),
            hash,
            opts.fans,
            !passed,
        );
        let meta_tmp = outputs.json(&meta_path, &meta)?;
        let check = check_export_files(&csv_path, &csv_tmp, &meta_tmp, scene, Some(&self.program))?;
        // Asked for with --allow-infeasible, a failing export is written
        // (its metadata says so and `acroboter check` refuses it); else a
        // failing export is dropped and the old one removed.
        if !(check.passed() || opts.allow_infeasible) {
            outputs.unstage(&csv_path);
            outputs.unstage(&meta_path);
            outputs.remove_at_commit(&csv_path);
            outputs.remove_at_commit(&meta_path);
        }
        Ok(Written {
            report,
            export_check: Some(check),
        })
    }
}
