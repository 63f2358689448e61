//! `acroboter view` (and no command): the interactive viewer.

use super::args::{kind, ranged, BudgetArgs, SceneSource};
use super::link_args::LinkArgs;
use crate::apps::viewer::{self, ViewerOptions};
use crate::inputs::{Model, MovePath, PlantKind, Scene};
use crate::plant::SessionConfig;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Samples per pixel of the 3D view: 1 or 4.
fn msaa(text: &str) -> Result<u32, String> {
    match text.trim().parse::<u32>() {
        Ok(n @ (1 | 4)) => Ok(n),
        _ => Err("must be 1 or 4".into()),
    }
}

/// `acroboter view`'s arguments.
#[derive(Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    budget: BudgetArgs,
    /// A move file: the SU starts at its start and carries out its waypoints.
    #[arg(long, value_name = "FILE")]
    path: Option<PathBuf>,
    /// A move program (`assets/programs/*.ron`): loaded into the Program
    /// panel and replayed from its start, disturbances and all.
    #[arg(long, value_name = "PROGRAM.ron", conflicts_with = "path")]
    program: Option<PathBuf>,
    /// Plan model (the rapier plant needs spatial).
    #[arg(long, value_parser = kind::<Model>(), default_value_t = Model::Spatial)]
    plan_model: Model,
    /// The simulated plant (default rapier; given, it overrides a --program's).
    #[arg(long, value_parser = kind::<PlantKind>())]
    plant: Option<PlantKind>,
    /// Start with the fan stabiliser off.
    #[arg(long)]
    no_stabilise: bool,
    /// The camera preset at start (it frames the robot and its plan).
    #[arg(long, value_parser = kind::<crate::draw::CameraPreset>(), default_value_t = crate::draw::CameraPreset::Iso)]
    camera: crate::draw::CameraPreset,
    /// Start with the orthographic camera (the presets axis-aligned).
    #[arg(long)]
    ortho: bool,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800", value_parser = crate::render::parse_size)]
    size: (u32, u32),
    /// Samples per pixel of the 3D view: 1 or 4 (default 4, or 1 on a software adapter).
    #[arg(long, value_name = "N", value_parser = msaa)]
    msaa: Option<u32>,
    /// Close after this many seconds of wall time.
    #[arg(long, value_name = "S", value_parser = ranged("flag.exit_after_s"), allow_negative_numbers = true)]
    exit_after: Option<f64>,
    /// Save the whole window (with its UI) as PNG just before --exit-after closes it.
    #[arg(long, value_name = "FILE.png", requires = "exit_after")]
    screenshot: Option<PathBuf>,
    /// Write the viewer's state as JSON every second and on exit.
    #[arg(long, value_name = "FILE.json")]
    dump_state: Option<PathBuf>,
    /// Benchmark: drag the target in a circle for N frames, replanning each, then
    /// write frame and planning times (JSON) to --bench-out or stdout and close.
    #[arg(long, value_name = "N")]
    bench_drag: Option<u32>,
    /// Where --bench-drag writes its JSON (default: stdout).
    #[arg(long, value_name = "FILE.json", requires = "bench_drag")]
    bench_out: Option<PathBuf>,
    /// Live mode: drive the robot at this endpoint, `tcp/HOST:PORT` (a
    /// shorthand for --connect).
    #[arg(long, value_name = "ENDPOINT", conflicts_with = "bench_drag")]
    robot: Option<String>,
    #[command(flatten)]
    link: LinkArgs,
    #[command(flatten)]
    interface: super::teleop::InterfaceArgs,
    /// The gamepad's mapping (deadzone, speeds, buttons; RON, see
    /// assets/gamepad.ron). Builds with the `gamepad` feature read the first
    /// pad with the defaults unless --no-gamepad.
    #[arg(long, value_name = "FILE.ron")]
    gamepad_config: Option<PathBuf>,
    /// Replay a recorded log (MCAP: `rehearse`'s run.mcap, `simulate
    /// --mcap`, a live session's recording) instead of simulating.
    #[arg(long, value_name = "FILE.mcap", conflicts_with_all = ["robot", "path", "bench_drag"])]
    log: Option<PathBuf>,
    /// Do not read a gamepad.
    #[arg(long, conflicts_with = "gamepad_config")]
    no_gamepad: bool,
    /// Smoothness order k of the planned paths (polynomial degree 2k+1);
    /// default: what the plan model needs (4 single, 6 the others), or a
    /// move file's if that is higher.
    #[arg(long, value_name = "K", value_parser = super::args::smoothness)]
    smoothness: Option<usize>,
    /// Record the session from the start (live mode records unless
    /// --no-record; the toolbar's Record toggles it).
    #[arg(long, conflicts_with_all = ["no_record", "log"])]
    record: bool,
    /// Do not record a live session from the start.
    #[arg(long)]
    no_record: bool,
    /// Where recordings go: DIR/live-YYYYMMDD-HHMMSSZ.mcap (UTC), or
    /// session-….mcap without a robot.
    #[arg(long, value_name = "DIR", default_value = crate::apps::viewer::RECORD_DIR_DEFAULT)]
    record_dir: PathBuf,
    /// Live mode: the SU's speed limit at start, m/s (reduced speed, as
    /// teach pendants; the link panel can raise it).
    #[arg(long, value_name = "MPS", default_value_t = crate::apps::viewer::LIVE_SPEED_DEFAULT_MPS, value_parser = ranged("flag.speed_max_mps"), allow_negative_numbers = true)]
    speed_max_mps: f64,
}

/// Where the SU hangs at rest when no move file says: under the anchor nearest
/// the room's centre, at the scene's default hang.
fn default_start(scene: &Scene) -> [f64; 3] {
    let d = scene.grid.spacing_m;
    let i = (scene.grid.count_x.saturating_sub(1) / 2) as f64;
    let j = (scene.grid.count_y.saturating_sub(1) / 2) as f64;
    let z = -0.82f64.min(0.9 * (scene.room.height_m - scene.room.ceiling_offset_m));
    [i * d, j * d, z]
}

/// Open the window and run until it closes.
pub fn run(a: ViewArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let live = if a.robot.is_some()
        || !a.link.connect.is_empty()
        || !a.link.listen.is_empty()
        || a.interface.interface != super::teleop::InterfaceKind::Acroboter
    {
        let mut link = a.link.clone();
        link.connect.extend(a.robot.clone());
        Some(viewer::LiveOptions {
            config: link.config("acroboter_app")?,
            speed_max_mps: a.speed_max_mps,
            interface: a.interface.interface()?,
        })
    } else {
        None
    };
    let gamepad = match (&a.gamepad_config, a.no_gamepad) {
        (_, true) => None,
        (Some(p), false) if cfg!(feature = "gamepad") => {
            Some(crate::inputs::GamepadConfig::load(p)?)
        }
        (Some(p), false) => anyhow::bail!(
            "--gamepad-config {}: this build has no gamepad support (build with `--features gamepad`, which needs libudev-dev)",
            p.display()
        ),
        (None, false) if cfg!(feature = "gamepad") => Some(crate::inputs::GamepadConfig::default()),
        (None, false) => None,
    };
    let initial_program = match &a.program {
        Some(p) => {
            let mut p = crate::inputs::MoveProgram::load(p)?;
            p.plant = a.plant.or(p.plant);
            Some(p)
        }
        None => None,
    };
    let (start_m, initial_path) = match (&a.path, &initial_program) {
        (Some(p), _) => {
            let m = MovePath::load(p)?;
            (m.start, Some(m))
        }
        (None, Some(p)) => (p.start_m, None),
        (None, None) => (default_start(&scene), None),
    };
    viewer::run(ViewerOptions {
        scene,
        start_m,
        config: SessionConfig {
            model: a.plan_model,
            plant: a.plant.unwrap_or(PlantKind::Rapier),
            stabilise: !a.no_stabilise,
            smoothness: a.smoothness,
            rate_hz: None,
            budget: a.budget.budget(),
        },
        initial_path,
        initial_program,
        width_pt: a.size.0 as f32,
        height_pt: a.size.1 as f32,
        msaa: a.msaa.unwrap_or(0),
        exit_after_s: a.exit_after,
        camera: a.camera,
        orthographic: a.ortho,
        screenshot: a.screenshot,
        dump_state: a.dump_state,
        bench_drag_frames: a.bench_drag,
        bench_out: a.bench_out,
        live,
        log: a.log,
        gamepad,
        record: match (a.record, a.no_record) {
            (true, _) => Some(true),
            (_, true) => Some(false),
            _ => None,
        },
        record_dir: a.record_dir,
    })?;
    Ok(ExitCode::SUCCESS)
}
