//! `acroboter rehearse`: run a move program headless; write the report and the
//! exports, and optionally the frames (the viewer's window, or the 3D view).

use super::args::{kind, size, SceneSource};
use super::EXIT_INFEASIBLE;
use crate::apps::rehearse::{self, FrameOptions, DEFAULT_RATE_HZ};
use crate::draw::CameraPreset;
use crate::inputs::{MoveProgram, PlantKind};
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
    /// The plant (default: the program's, else rapier).
    #[arg(long, value_parser = kind::<PlantKind>())]
    plant: Option<PlantKind>,
    /// Folder for report.json, report.md, sim.csv, actuators.csv (created if missing).
    #[arg(long, value_name = "DIR", default_value = "rehearsal")]
    out: PathBuf,
    /// Rate of sim.csv and actuators.csv, Hz (must divide the plant's step rate).
    #[arg(long, value_name = "HZ", default_value_t = DEFAULT_RATE_HZ)]
    rate: f64,
    /// With --frames: draw the 3D view only, not the viewer's whole window.
    #[arg(long, requires = "frames")]
    no_ui: bool,
    /// Also render PNG frames into DIR/frames: the viewer's window (panels, plots,
    /// timeline, 3D view) at each instant, or with --no-ui the 3D view alone.
    #[arg(long)]
    frames: bool,
    /// Frame size, WIDTHxHEIGHT (with --frames).
    #[arg(long, default_value = "1280x720", value_parser = size)]
    size: (u32, u32),
    /// Frames per second of session time (with --frames).
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Camera preset (with --frames).
    #[arg(long, value_parser = kind::<CameraPreset>(), default_value_t = CameraPreset::Iso)]
    camera: CameraPreset,
    /// Encode the frames as a video with ffmpeg (with --frames).
    #[arg(long, value_name = "FILE.mp4", requires = "frames")]
    video: Option<PathBuf>,
    /// Print nothing unless a move is infeasible.
    #[arg(long, short)]
    quiet: bool,
}

/// Rehearse, write, print; [`EXIT_INFEASIBLE`] when a move breaks a limit.
pub fn run(a: RehearseArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let program = MoveProgram::load_for(&a.program, a.plant)?;
    let frames = a.frames.then(|| FrameOptions {
        width: a.size.0,
        height: a.size.1,
        fps: a.fps,
        camera: a.camera,
        video: a.video.clone(),
    });
    let run = rehearse::rehearse(scene, &program, a.plant, a.rate)?;
    let report = run.write_outputs(&a.out)?;
    if !a.quiet || !report.totals.feasible {
        print!("{}", rehearse::summary_text(&report));
        println!(
            "  wrote {}/report.json, report.md, sim.csv, actuators.csv",
            a.out.display()
        );
    }
    if let Some(opts) = frames {
        let dir = a.out.join("frames");
        let info = if a.no_ui {
            rehearse::render_rehearsal_frames(&run.session, &opts, &dir)?
        } else {
            crate::apps::viewer::render_rehearsal_ui_frames(run.session, &opts, &dir)?
        };
        if !a.quiet {
            println!(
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
    Ok(if report.totals.feasible {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_INFEASIBLE)
    })
}
