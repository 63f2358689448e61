//! `acroboter rehearse`: run a move program headless; write the report and the
//! exports, and optionally the frames (the viewer's window, or the 3D view).

use super::args::{kind, ranged, BudgetArgs, SceneSource};
use super::{EXIT_CHECK_FAILED, EXIT_INFEASIBLE, EXIT_OUTCOME};
use crate::apps::rehearse::{self, ExportOptions, FrameOptions, DEFAULT_RATE_HZ};
use crate::draw::CameraPreset;
use crate::inputs::{MoveProgram, PlantKind, Staged};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `acroboter rehearse`'s arguments.
#[derive(Args, Debug)]
pub struct RehearseArgs {
    /// Move program (RON), e.g. assets/programs/demo.ron.
    #[arg(value_name = "PROGRAM")]
    program: PathBuf,
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    budget: BudgetArgs,
    /// The plant (default: the program's, else rapier).
    #[arg(long, value_parser = kind::<PlantKind>())]
    plant: Option<PlantKind>,
    /// Folder for report.json, report.md, report.html, plots/, sim.csv,
    /// actuators.csv (created if missing).
    #[arg(long, value_name = "DIR", default_value = "rehearsal")]
    out: PathBuf,
    /// Rate of sim.csv and actuators.csv, Hz (must divide the plant's step rate).
    #[arg(long, value_name = "HZ", default_value_t = DEFAULT_RATE_HZ, value_parser = ranged("planner.rate_hz"), allow_negative_numbers = true)]
    rate: f64,
    /// With --frames: draw the 3D view only, not the viewer's whole window.
    #[arg(long, requires = "frames")]
    no_ui: bool,
    /// Also render PNG frames into DIR/frames: the viewer's window (panels, plots,
    /// timeline, 3D view) at each instant, or with --no-ui the 3D view alone.
    #[arg(long)]
    frames: bool,
    /// Frame size, WIDTHxHEIGHT (with --frames).
    #[arg(long, default_value = "1280x720", value_parser = crate::render::parse_size)]
    size: (u32, u32),
    /// Frames per second of session time (with --frames).
    #[arg(long, default_value_t = 30.0, value_parser = ranged("flag.fps"), allow_negative_numbers = true)]
    fps: f64,
    /// Camera preset (with --frames).
    #[arg(long, value_parser = kind::<CameraPreset>(), default_value_t = CameraPreset::Iso)]
    camera: CameraPreset,
    /// An orthographic projection, the presets axis-aligned (with --frames).
    #[arg(long)]
    ortho: bool,
    /// Overlays to leave out of the frames, comma-separated: labels, legend,
    /// title, axes, shadows (with --frames).
    #[arg(long, value_name = "LIST", value_parser = crate::render::hidden_overlays, default_value = "")]
    hide: crate::render::Overlays,
    /// Encode the frames as a video with ffmpeg (with --frames).
    #[arg(long, value_name = "FILE.mp4", requires = "frames")]
    video: Option<PathBuf>,
    /// Tolerance on the SU's distance from the plan during a move, m (default:
    /// the scene's limits.outcome_max_err_m).
    #[arg(long, value_name = "M", value_parser = ranged("tolerance_m"), allow_negative_numbers = true)]
    max_error: Option<f64>,
    /// Tolerance on the SU's horizontal distance from the target after a move, m
    /// (default: the scene's limits.outcome_residual_swing_m).
    #[arg(long, value_name = "M", value_parser = ranged("tolerance_m"), allow_negative_numbers = true)]
    max_residual_swing: Option<f64>,
    /// Write actuators.csv/json even when a plan or the simulated outcome fails
    /// (the metadata says so, and `acroboter check` refuses it).
    #[arg(long)]
    allow_infeasible: bool,
    /// Leave the fans' feedforward columns out of actuators.csv.
    #[arg(long)]
    no_fans: bool,
    /// Draw no plots (report.html and plots/ are written by default: per
    /// move, the SU planned against simulated, error, swing, MC, tensions, fans).
    #[arg(long)]
    no_plots: bool,
    /// Print nothing unless a move fails.
    #[arg(long, short)]
    quiet: bool,
}

/// Rehearse, write, print; [`EXIT_INFEASIBLE`] when a move breaks a limit.
pub fn run(a: RehearseArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let program = MoveProgram::load_for(&a.program, a.plant)?;
    // The output folder before the run, so a missing parent fails at once.
    if a.frames {
        a.budget
            .budget()
            .check_frame_size("rehearse --frames", a.size, "lower --size")?;
    }
    crate::inputs::make_output_folder(&a.out)?;
    let frames = a.frames.then(|| FrameOptions {
        width: a.size.0,
        height: a.size.1,
        fps: a.fps,
        camera: a.camera,
        orthographic: a.ortho,
        overlays: a.hide,
        video: a.video.clone(),
        budget: a.budget.budget(),
    });
    // Drawing frames afterwards needs the whole run kept; else it is streamed
    // out as it goes (memory flat however long it is).
    let ropts = rehearse::RehearseOptions {
        budget: a.budget.budget(),
        stream: !a.frames,
        log: true,
    };
    let mut run = rehearse::rehearse_with(scene, &program, a.plant, a.rate, &ropts)?;
    if let Some(m) = a.max_error {
        run.tolerances.max_err_m = m;
    }
    if let Some(m) = a.max_residual_swing {
        run.tolerances.residual_swing_m = m;
    }
    let opts = ExportOptions {
        allow_infeasible: a.allow_infeasible,
        fans: !a.no_fans,
        plots: !a.no_plots,
    };
    let mut outputs = Staged::new();
    let written = run.stage_outputs(&a.out, &opts, &mut outputs)?;
    let report = &written.report;
    let passed = report.totals.feasible && report.totals.outcome_ok;
    let check_failed = written.export_check.as_ref().is_some_and(|c| !c.passed());
    let frames_info = match frames {
        Some(opts) => {
            let dir = a.out.join("frames");
            let info = if a.no_ui {
                rehearse::render_rehearsal_frames(&run.session, &opts, &dir, &mut outputs)?
            } else {
                crate::apps::viewer::render_rehearsal_ui_frames(
                    run.session,
                    &opts,
                    &dir,
                    &mut outputs,
                )?
            };
            Some((opts, dir, info))
        }
        None => None,
    };
    outputs.commit()?;
    let plots = if a.no_plots {
        ""
    } else {
        ", report.html, plots/"
    };
    if !a.quiet || !passed || check_failed {
        say!("{}", rehearse::summary_text(report));
        match &written.export_check {
            Some(c) if c.passed() || a.allow_infeasible => {
                sayln!(
                    "  wrote {}/report.json, report.md{plots}, sim.csv, run.mcap, actuators.csv, actuators.json",
                    a.out.display()
                );
                say!("{}", super::check::check_text(c));
            }
            Some(c) => {
                sayln!(
                    "  wrote {}/report.json, report.md{plots}, sim.csv, run.mcap; the actuator export failed its check and was not written",
                    a.out.display()
                );
                say!("{}", super::check::check_text(c));
            }
            None => sayln!(
                "  wrote {}/report.json, report.md{plots}, sim.csv, run.mcap; no actuator export for a failing program (--allow-infeasible writes one)",
                a.out.display()
            ),
        }
    }
    if let Some((opts, dir, info)) = frames_info {
        if !a.quiet {
            sayln!(
                "  {} frames {}×{} to {} ({:.1} frames/s){}",
                info.frames,
                info.width,
                info.height,
                dir.display(),
                info.frames_per_second,
                opts.video
                    .map_or(String::new(), |v| format!(", video {}", v.display()))
            );
        }
    }
    Ok(if !report.totals.feasible {
        ExitCode::from(EXIT_INFEASIBLE)
    } else if !report.totals.outcome_ok {
        ExitCode::from(EXIT_OUTCOME)
    } else if check_failed {
        ExitCode::from(EXIT_CHECK_FAILED)
    } else {
        ExitCode::SUCCESS
    })
}
