//! The `acroboter` command line.

use acroboter::draw::{Camera, CameraPreset};
use acroboter::inputs::{Integrator, Kind, Model, MovePath, PlantKind, Scene};
use acroboter::planning::{self as export, self as plan, DurationOverride, PlanOptions};

use acroboter::plant::{self as sim, Disturbance, SimOptions};
use acroboter::render::{self, Headless};
use anyhow::{Context, Result};
use clap::builder::TypedValueParser;
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// A clap parser for one of the library's closed sets of names.
fn kind<T: Kind>() -> impl TypedValueParser<Value = T> {
    let values = T::all()
        .iter()
        .map(|k| clap::builder::PossibleValue::new(k.name()).help(k.help().trim_end_matches('.')));
    clap::builder::PossibleValuesParser::new(values).try_map(|s| s.parse::<T>())
}

/// Exit code of a plan that breaks a limit (without --allow-infeasible).
const EXIT_INFEASIBLE: u8 = 3;

#[derive(Parser)]
#[command(
    name = "acroboter",
    version,
    about = "Plan moves of the ACROBOTER ceiling service robot"
)]
struct Cli {
    /// What to do; with none, the interactive viewer opens on the default scene.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a move: SU path, CU/winch/cable trajectories, feasibility.
    Plan(PlanArgs),
    /// Validate a scene (with overrides) and print it, or list the fields --set takes.
    Scene(SceneArgs),
    /// Plan a move and simulate the platform's response on a reference plant.
    Simulate(SimulateArgs),
    /// Render a move to PNG frames (and a video) off-screen, no display needed.
    Render(RenderArgs),
    /// Open the interactive viewer: drag the SU target, replan live, watch the response.
    View(ViewArgs),
    /// Rehearse a move program: plan, check and simulate every move; report and export.
    Rehearse(RehearseArgs),
}

#[derive(Args)]
struct ViewArgs {
    /// Scene file (RON); the embedded prototype scene when absent.
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Override a scene field by its dotted name (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// A move file: the SU starts at its start and carries out its waypoints.
    #[arg(long, value_name = "FILE")]
    path: Option<PathBuf>,
    /// Plan model (the rapier plant needs spatial).
    #[arg(long, value_parser = kind::<Model>(), default_value_t = Model::Spatial)]
    plan_model: Model,
    /// The simulated plant.
    #[arg(long, value_parser = kind::<PlantKind>(), default_value_t = PlantKind::Rapier)]
    plant: PlantKind,
    /// Start with the fan stabiliser off.
    #[arg(long)]
    no_stabilise: bool,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800")]
    size: String,
    /// Samples per pixel of the 3D view: 1 or 4 (default 4, or 1 on a software adapter).
    #[arg(long, value_name = "N")]
    msaa: Option<u32>,
    /// Close after this many seconds of wall time.
    #[arg(long, value_name = "S")]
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
    #[arg(long, value_name = "FILE.json", requires = "bench_drag")]
    bench_out: Option<PathBuf>,
}

#[derive(Args)]
struct RehearseArgs {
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
    #[arg(long, value_name = "HZ", default_value_t = acroboter::apps::rehearse::DEFAULT_RATE_HZ)]
    rate: f64,
    /// With --frames: draw the 3D view only, not the viewer's whole window.
    #[arg(long, requires = "frames")]
    no_ui: bool,
    /// Also render PNG frames into DIR/frames: the viewer's window (panels, plots,
    /// timeline, 3D view) at each instant, or with --no-ui the 3D view alone.
    #[arg(long)]
    frames: bool,
    /// Frame size, WIDTHxHEIGHT (with --frames).
    #[arg(long, default_value = "1280x720")]
    size: String,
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

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    moves: MoveSource,
    /// Every segment this long, s.
    #[arg(long, value_name = "S")]
    segment_duration: Option<f64>,
    /// Smoothness order k of the plan.
    #[arg(long, value_name = "K")]
    smoothness: Option<usize>,
    /// The model the plan is made with (default: the plant's own, else spatial).
    #[arg(long, value_parser = kind::<Model>())]
    plan_model: Option<Model>,
    /// Draw the simulated response of this plant (default: the plan itself).
    #[arg(long, value_parser = kind::<PlantKind>())]
    plant: Option<PlantKind>,
    /// Run the fan stabiliser in the simulation.
    #[arg(long)]
    stabilise: bool,
    /// A push on the SU, as for `simulate` (repeatable).
    #[arg(long, value_name = "SPEC")]
    disturb: Vec<String>,
    /// Folder for frame_00000.png … and render.json (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Frames per second of the animation.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Camera preset.
    #[arg(long, value_parser = kind::<CameraPreset>(), default_value_t = CameraPreset::Iso)]
    camera: CameraPreset,
    /// Number of frames (default: the whole move at --fps).
    #[arg(long, value_name = "N", conflicts_with = "duration")]
    frames: Option<usize>,
    /// Seconds of the move to render (default: the whole move).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Also encode the frames as a video with ffmpeg (when it is on the PATH).
    #[arg(long, value_name = "FILE.mp4")]
    video: Option<PathBuf>,
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    moves: MoveSource,
    #[command(flatten)]
    durations: DurationArgs,
    /// The plant.
    #[arg(long, value_parser = kind::<PlantKind>(), default_value_t = PlantKind::Double)]
    plant: PlantKind,
    /// The model the plan is made with (default: the plant's own).
    #[arg(long, value_parser = kind::<Model>())]
    plan_model: Option<Model>,
    /// Smoothness order k of the plan (default as for `plan`).
    #[arg(long, value_name = "K")]
    smoothness: Option<usize>,
    /// Run the fan stabiliser.
    #[arg(long, overrides_with = "no_stabilise")]
    stabilise: bool,
    /// Run open loop (the default).
    #[arg(long)]
    no_stabilise: bool,
    /// A force on the SU over an interval, "t=1.0,dur=0.1,fx=5,fy=0,fz=0" (N; repeatable).
    #[arg(long, value_name = "SPEC")]
    disturb: Vec<String>,
    /// A fan that gives no thrust, 1-based (repeatable).
    #[arg(long, value_name = "N")]
    fail_fan: Vec<usize>,
    /// The plant's SU mass when it differs from the planner's, kg.
    #[arg(long, value_name = "KG")]
    plant_su_mass: Option<f64>,
    /// Added to every cable length the winches realise, m.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    cable_bias: f64,
    /// Integrator of the reference plant.
    #[arg(long, value_parser = kind::<Integrator>(), default_value_t = Integrator::Rk4)]
    integrator: Integrator,
    /// Plant step, s (default: the scene's sim.step_s).
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    /// Total simulated time, s (default: the plan plus the scene's sim.settle_window_s).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Output rate of the CSV, Hz (default 100 Hz; the metrics use every step).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// Write the simulated samples as CSV.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write the metrics as JSON.
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
    /// Run the move twice, open loop and fan-stabilised, and print both side by side
    /// (the CSV and summary are those of the stabilised run; the summary adds `open_loop`).
    #[arg(long, conflicts_with_all = ["stabilise", "no_stabilise"])]
    compare: bool,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args)]
struct SceneSource {
    /// Scene file (RON); the embedded prototype scene when absent.
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Override a scene field by its dotted name, e.g. `su.mass_kg=3.0` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl SceneSource {
    fn load(&self) -> Result<Scene> {
        let mut scene = match &self.scene {
            Some(p) => Scene::load(p)?,
            None => Scene::prototype(),
        };
        for kv in &self.set {
            let (k, v) = kv.split_once('=').with_context(|| {
                format!("--set {kv}: expected KEY=VALUE, e.g. --set su.mass_kg=3.0")
            })?;
            scene.set(k.trim(), v.trim())?;
        }
        Ok(scene)
    }
}

/// Where the move comes from.
#[derive(Args)]
struct MoveSource {
    /// Waypoints "x,y,z;x,y,z;…" (m, world frame); the first is the start, at rest.
    #[arg(long, conflicts_with = "path", required_unless_present = "path")]
    waypoints: Option<String>,
    /// Move file (RON), e.g. assets/moves/paper_rectangle.ron.
    #[arg(long, value_name = "FILE")]
    path: Option<PathBuf>,
}

impl MoveSource {
    fn load(&self) -> Result<MovePath> {
        Ok(match (&self.path, &self.waypoints) {
            (Some(p), _) => MovePath::load(p)?,
            (None, Some(w)) => MovePath::from_waypoint_list(w)?,
            (None, None) => anyhow::bail!("give --waypoints or --path"),
        })
    }
}

/// How long the segments take, overriding the move file.
#[derive(Args)]
struct DurationArgs {
    /// Every segment this long, s (overrides the move file).
    #[arg(long, value_name = "S", conflicts_with = "auto_duration")]
    segment_duration: Option<f64>,
    /// Every segment as short as the scene's limits allow (the default for --waypoints).
    #[arg(long)]
    auto_duration: bool,
}

impl DurationArgs {
    fn overrides(&self) -> Option<DurationOverride> {
        match (self.segment_duration, self.auto_duration) {
            (Some(s), _) => Some(DurationOverride::Seconds(s)),
            (None, true) => Some(DurationOverride::Auto),
            (None, false) => None,
        }
    }
}

#[derive(Args)]
struct SceneArgs {
    #[command(flatten)]
    source: SceneSource,
    /// List the numeric fields that --set accepts, with their current values.
    #[arg(long)]
    fields: bool,
}

#[derive(Args)]
struct PlanArgs {
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    moves: MoveSource,
    #[command(flatten)]
    durations: DurationArgs,
    /// Inverse model.
    #[arg(long, value_parser = kind::<Model>(), default_value_t = Model::Spatial)]
    model: Model,
    /// Smoothness order k (polynomial degree 2k+1); default: the move file's, else 4 for
    /// single and 6 for the others.
    #[arg(long, value_name = "K")]
    smoothness: Option<usize>,
    /// Sample rate, Hz (default: the scene's planner.rate_hz).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// Use the paper's 6th-order least-squares segments (not C⁴ at the joins).
    #[arg(long)]
    paper_fit: bool,
    /// Write the samples as CSV.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write the summary as JSON.
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
    /// Exit 0 even when the move breaks a limit.
    #[arg(long)]
    allow_infeasible: bool,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Plan(a)) => run_plan(a),
        Some(Command::Scene(a)) => run_scene(a),
        Some(Command::Simulate(a)) => run_simulate(a),
        Some(Command::Render(a)) => run_render(a),
        Some(Command::View(a)) => run_view(a),
        Some(Command::Rehearse(a)) => run_rehearse(a),
        // No subcommand: the viewer with its defaults.
        None => match Cli::parse_from(["acroboter", "view"]).command {
            Some(Command::View(a)) => run_view(a),
            Some(Command::Rehearse(a)) => run_rehearse(a),
            _ => Err(anyhow::anyhow!("the view command's defaults did not parse")),
        },
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // One line: the chain of causes joined.
            let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("error: {}", msg.join(": "));
            ExitCode::from(1)
        }
    }
}

fn run_view(a: ViewArgs) -> Result<ExitCode> {
    let source = SceneSource {
        scene: a.scene.clone(),
        set: a.set.clone(),
    };
    let scene = source.load()?;
    let (start_m, initial_path) = match &a.path {
        Some(p) => {
            let m = MovePath::load(p)?;
            (m.start, Some(m))
        }
        None => (default_start(&scene), None),
    };
    let (w, h) = parse_size(&a.size)?;
    let msaa = match a.msaa {
        None => 0,
        Some(n @ (1 | 4)) => n,
        Some(n) => anyhow::bail!("--msaa {n}: must be 1 or 4"),
    };
    acroboter::apps::viewer::run(acroboter::apps::viewer::ViewerOptions {
        scene,
        start_m,
        config: acroboter::plant::SessionConfig {
            model: a.plan_model,
            plant: a.plant,
            stabilise: !a.no_stabilise,
            smoothness: None,
            rate_hz: None,
        },
        initial_path,
        width_pt: w as f32,
        height_pt: h as f32,
        msaa,
        exit_after_s: a.exit_after,
        screenshot: a.screenshot,
        dump_state: a.dump_state,
        bench_drag_frames: a.bench_drag,
        bench_out: a.bench_out,
    })?;
    Ok(ExitCode::SUCCESS)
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

/// Write through a temporary file in the same folder, so a failure never leaves half a file.
fn write_atomic(
    path: &Path,
    f: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().context("output path has no file name")?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let mut file =
        std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    f(&mut file).with_context(|| format!("cannot write {}", path.display()))?;
    drop(file);
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

fn run_scene(a: SceneArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    if a.fields {
        for (name, value) in scene.numeric_fields() {
            println!("{name} = {value}");
        }
        for (alias, path) in acroboter::inputs::SET_ALIASES {
            println!("# alias {alias} = {path}");
        }
    } else {
        println!("{}", scene.to_ron_string());
    }
    Ok(ExitCode::SUCCESS)
}

fn run_plan(a: PlanArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let moves = a.moves.load()?;
    let mut opts = PlanOptions::new(a.model);
    opts.smoothness = a.smoothness;
    opts.rate_hz = a.rate;
    opts.paper_fit = a.paper_fit;
    opts.durations = a.durations.overrides();
    let started = std::time::Instant::now();
    let plan = plan::plan(&scene, &moves, &opts)?;
    let plan_time_s = started.elapsed().as_secs_f64();

    if let Some(out) = &a.out {
        write_atomic(out, |f| export::write_csv(&plan, f))?;
    }
    if let Some(path) = &a.summary {
        let context = serde_json::json!({
            "scene": scene.name,
            "move": moves.name,
            "paper_fit": a.paper_fit,
            "overrides": a.source.set,
            "plan_time_s": plan_time_s,
        });
        let json = export::summary_json(&plan, context);
        write_atomic(path, |f| {
            serde_json::to_writer_pretty(&mut *f, &json)?;
            use std::io::Write;
            writeln!(f)
        })?;
    }

    if !a.quiet || !plan.feasible() {
        let st = &plan.stats;
        println!(
            "plan: model {}, k = {}, {} segments, {:.3} s, {} samples at {} Hz ({:.1} ms to plan)",
            plan.model,
            plan.smoothness,
            plan.segments.len(),
            st.duration_s,
            st.samples,
            plan.rate_hz,
            plan_time_s * 1e3
        );
        for s in &plan.segments {
            let how = match (&s.auto, &s.limited_by) {
                (true, Some(r)) => format!(" (auto, limited by {r})"),
                (true, None) => " (auto, shortest allowed)".to_string(),
                _ => String::new(),
            };
            println!(
                "  segment {} {}: {:?} → {:?} m, {:.3} s{how}",
                s.index + 1,
                s.name,
                s.from_m,
                s.to_m,
                s.duration_s
            );
        }
        println!(
            "  max swing {:.3}°, CU speed ≤ {:.4} m/s, CU accel ≤ {:.4} m/s², winch ≤ {:.4} m/s, MC {:.4}–{:.4} m, MC tension {:.2}–{:.2} N",
            st.max_swing_rad.to_degrees(),
            st.max_cu_speed_mps,
            st.max_cu_accel_mps2,
            st.max_winch_speed_mps,
            st.mc_length_min_m,
            st.mc_length_max_m,
            st.mc_tension_min_n,
            st.mc_tension_max_n
        );
        for w in plan.warnings() {
            println!("  warning: {w}");
        }
        if plan.feasible() {
            println!("  feasible: every limit of scene `{}` holds", scene.name);
        } else {
            println!("  INFEASIBLE: {} rule(s) broken", plan.violations.len());
            for v in &plan.violations {
                println!("  - {v}");
            }
        }
    }
    if !plan.feasible() && !a.allow_infeasible {
        return Ok(ExitCode::from(EXIT_INFEASIBLE));
    }
    Ok(ExitCode::SUCCESS)
}

fn run_simulate(a: SimulateArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let moves = a.moves.load()?;
    let model = a.plan_model.unwrap_or(match a.plant {
        PlantKind::Single => Model::Single,
        PlantKind::Double => Model::Double,
        PlantKind::Rapier => Model::Spatial,
    });
    let mut opts = PlanOptions::new(model);
    opts.smoothness = a.smoothness;
    opts.durations = a.durations.overrides();
    let plan = plan::plan(&scene, &moves, &opts)?;
    let mut so = SimOptions::new(&scene, a.plant);
    so.integrator = a.integrator;
    if let Some(step) = a.step {
        so.step_s = step;
        so.output_every = ((0.01 / step).round() as usize).max(1);
    }
    if let Some(d) = a.duration {
        if !(d.is_finite() && d >= plan.stats.duration_s) {
            anyhow::bail!(
                "--duration {d}: must be at least the plan's {:.3} s (the run simulates the whole move, then settles)",
                plan.stats.duration_s
            );
        }
        so.settle_window_s = d - plan.stats.duration_s;
    }
    so.stabilise = a.stabilise && !a.no_stabilise;
    so.disturbances = a
        .disturb
        .iter()
        .map(|d| Disturbance::parse(d))
        .collect::<Result<_, _>>()?;
    for &f in &a.fail_fan {
        if f == 0 {
            anyhow::bail!("--fail-fan 0: fans are numbered from 1");
        }
        so.failed_fans.push(f - 1);
    }
    if let Some(m) = a.plant_su_mass {
        if !(m.is_finite() && m > 0.0) {
            anyhow::bail!("--plant-su-mass {m}: must be a mass in kg > 0");
        }
        so.plant_su_mass_kg = Some(m);
    }
    if !a.cable_bias.is_finite() {
        anyhow::bail!(
            "--cable-bias {}: must be a finite length in m",
            a.cable_bias
        );
    }
    so.cable_length_bias_m = a.cable_bias;
    if let Some(r) = a.rate {
        if !(r.is_finite() && r > 0.0) {
            anyhow::bail!("--rate {r}: must be a number of hertz > 0");
        }
        so.output_every = ((1.0 / r) / so.step_s).round().max(1.0) as usize;
    }
    let open_loop = if a.compare {
        let mut o = so.clone();
        o.stabilise = false;
        so.stabilise = true;
        Some(sim::simulate(&scene, &plan, &o)?)
    } else {
        None
    };
    let (run, contacts) = sim::simulate_with_contacts(&scene, &plan, &so)?;
    if let Some(out) = &a.out {
        write_atomic(out, |f| sim::write_csv(&run, a.plant, f))?;
    }
    let m = &run.metrics;
    if let Some(path) = &a.summary {
        let json = serde_json::json!({
            "plant": a.plant,
            "plan_model": model.name(),
            "smoothness": plan.smoothness,
            "plan_feasible": plan.feasible(),
            "plan_violations": plan.violations.iter().map(|v| v.to_string()).collect::<Vec<_>>(),
            "options": so,
            "metrics": m,
            "max_err_m": m.max_err_m,
            "rms_err_m": m.rms_err_m,
            "residual_swing_m": m.residual_swing_m,
            "residual_swing_deg": m.residual_swing_deg,
            "settle_s": m.settle_s,
            "real_time_factor": m.real_time_factor,
            "slack": run.slack,
            "fan_saturation": run.saturation,
            "contacts": contacts,
            "open_loop": open_loop.as_ref().map(|r| &r.metrics),
            "scene": scene.name,
            "move": moves.name,
        });
        write_atomic(path, |f| {
            serde_json::to_writer_pretty(&mut *f, &json)?;
            use std::io::Write;
            writeln!(f)
        })?;
    }
    if !a.quiet {
        println!(
            "simulate: plant {:?}, plan {} (k = {}), {}, {:.3} s simulated in {:.3} s ({:.0}× real time)",
            a.plant,
            model,
            plan.smoothness,
            if so.stabilise { "fan-stabilised" } else { "open loop" },
            m.simulated_s,
            m.wall_s,
            m.real_time_factor
        );
        println!(
            "  SU error: max {:.3e} m, RMS {:.3e} m; residual swing {:.3} mm ({:.3}°); settled {:.3} s after the end (to {} mm)",
            m.max_err_m,
            m.rms_err_m,
            m.residual_swing_m * 1e3,
            m.residual_swing_deg,
            m.settle_s,
            m.settle_tol_m * 1e3
        );
        println!(
            "  peak MC tension {:.2} N; fans saturated {:.3} s",
            m.peak_mc_tension_n, m.fan_saturation_s
        );
        if let Some(o) = &open_loop {
            let o = &o.metrics;
            println!("  {:<28}{:>14}{:>14}", "", "open loop", "stabilised");
            for (what, x, y) in [
                ("max SU error (mm)", o.max_err_m * 1e3, m.max_err_m * 1e3),
                ("RMS SU error (mm)", o.rms_err_m * 1e3, m.rms_err_m * 1e3),
                (
                    "residual swing (mm)",
                    o.residual_swing_m * 1e3,
                    m.residual_swing_m * 1e3,
                ),
                (
                    "residual swing (°)",
                    o.residual_swing_deg,
                    m.residual_swing_deg,
                ),
                ("settle time after end (s)", o.settle_s, m.settle_s),
                ("fans saturated (s)", o.fan_saturation_s, m.fan_saturation_s),
            ] {
                println!("  {what:<28}{x:>14.4}{y:>14.4}");
            }
        }
        for iv in &run.slack {
            if a.plant == PlantKind::Rapier {
                println!(
                    "  warning: a cable is slack from t = {:.3} s to {:.3} s",
                    iv.t0_s, iv.t1_s
                );
            } else {
                println!("  warning: a cable would be slack from t = {:.3} s to {:.3} s (the reference plant holds it taut)", iv.t0_s, iv.t1_s);
            }
        }
        for iv in &run.saturation {
            println!(
                "  warning: fans saturated from t = {:.3} s to {:.3} s",
                iv.t0_s, iv.t1_s
            );
        }
        for c in &contacts {
            println!(
                "  warning: the SU touches {} from t = {:.3} s to {:.3} s",
                c.with, c.interval.t0_s, c.interval.t1_s
            );
        }
        if !plan.feasible() {
            println!(
                "  note: the plan breaks {} limit(s); see `acroboter plan`",
                plan.violations.len()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn run_rehearse(a: RehearseArgs) -> Result<ExitCode> {
    use acroboter::apps::rehearse::{self, FrameOptions};
    let scene = a.source.load()?;
    let program = acroboter::inputs::MoveProgram::load_for(&a.program, a.plant)?;
    let frames = if a.frames {
        let (width, height) = rehearse::parse_size(&a.size)?;
        let video = a.video.clone();
        Some(FrameOptions {
            width,
            height,
            fps: a.fps,
            camera: a.camera,
            video,
        })
    } else {
        None
    };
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
            acroboter::apps::viewer::render_rehearsal_ui_frames(run.session, &opts, &dir)?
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

fn run_render(a: RenderArgs) -> Result<ExitCode> {
    use std::io::IsTerminal;
    let scene = a.source.load()?;
    let moves = a.moves.load()?;
    let (w, h) = a
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
        .with_context(|| {
            format!(
                "--size {}: expected WIDTHxHEIGHT in pixels, e.g. 1280x720",
                a.size
            )
        })?;
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 1000.0) {
        anyhow::bail!(
            "--fps {}: must be a number of frames per second in (0, 1000]",
            a.fps
        );
    }
    let model = a.plan_model.unwrap_or(match a.plant {
        Some(PlantKind::Single) => Model::Single,
        Some(PlantKind::Double) => Model::Double,
        _ => Model::Spatial,
    });
    let mut opts = PlanOptions::new(model);
    opts.smoothness = a.smoothness;
    opts.durations = a.segment_duration.map(DurationOverride::Seconds);
    let plan = plan::plan(&scene, &moves, &opts)?;
    let run = match a.plant {
        Some(p) => {
            let mut so = SimOptions::new(&scene, p);
            so.stabilise = a.stabilise;
            so.disturbances = a
                .disturb
                .iter()
                .map(|d| Disturbance::parse(d))
                .collect::<Result<_, _>>()?;
            Some(sim::simulate(&scene, &plan, &so)?)
        }
        None => None,
    };
    let length_s = match a.duration {
        Some(d) if d.is_finite() && d > 0.0 => d,
        Some(d) => anyhow::bail!("--duration {d}: must be a number of seconds > 0"),
        None => run
            .as_ref()
            .map_or(plan.stats.duration_s, |r| r.metrics.simulated_s),
    };
    let frames = a
        .frames
        .unwrap_or((length_s * a.fps).floor() as usize + 1)
        .max(1);
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let mut gpu = Headless::new(w, h)?;
    // PNG encoding on its own thread, off the render loop.
    let (tx, rx) = std::sync::mpsc::sync_channel::<(PathBuf, Vec<u8>)>(4);
    let encoder = std::thread::spawn(move || -> Result<()> {
        for (path, rgba) in rx {
            let file = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            render::encode_png(&rgba, w, h, std::io::BufWriter::new(file))
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(())
    });
    let started = std::time::Instant::now();
    // A progress bar on a terminal; nothing when stderr is a pipe or a file.
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(frames as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "rendering {bar:40} {pos}/{len} frames, {per_sec}, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut trail: Vec<[f64; 3]> = Vec::new();
    for f in 0..frames {
        let t = f as f64 / a.fps;
        let state = run.as_ref().map(|r| {
            let k = r
                .samples
                .partition_point(|s| s.t_s < t)
                .min(r.samples.len() - 1);
            r.samples[k]
        });
        if let Some(s) = &state {
            trail.push(s.su_m);
        }
        let ds = acroboter::draw::DrawScene::build(&scene, &plan, t, state.as_ref(), &trail);
        let cam = Camera::framing(a.camera, &ds);
        let rgba = gpu.render_rgba(&ds, &cam)?;
        let path = a.out.join(format!("frame_{f:05}.png"));
        if tx.send((path, rgba)).is_err() {
            break; // the encoder stopped: its error is reported below
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    drop(tx);
    encoder
        .join()
        .map_err(|_| anyhow::anyhow!("the PNG encoder thread panicked"))??;
    let wall_s = started.elapsed().as_secs_f64();
    let info = serde_json::json!({
        "frames": frames,
        "width": w,
        "height": h,
        "fps_animation": a.fps,
        "camera": a.camera,
        "adapter": gpu.adapter,
        "msaa_samples": render::MSAA_SAMPLES,
        "wall_s": wall_s,
        "frames_per_second": frames as f64 / wall_s,
        "plant": a.plant,
        "plan_model": model.name(),
    });
    write_atomic(&a.out.join("render.json"), |f| {
        serde_json::to_writer_pretty(&mut *f, &info)?;
        use std::io::Write;
        writeln!(f)
    })?;
    println!(
        "render: {frames} frames {w}×{h} to {} on {} ({}), {:.1} frames/s",
        a.out.display(),
        gpu.adapter.name,
        gpu.adapter.device_type,
        frames as f64 / wall_s
    );
    if let Some(video) = &a.video {
        acroboter::apps::rehearse::encode_video(&a.out, a.fps, video)?;
        println!("  video: {}", video.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `WIDTHxHEIGHT` as two whole numbers.
fn parse_size(text: &str) -> Result<(u32, u32)> {
    text.split_once('x')
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
        .with_context(|| format!("--size {text}: expected WIDTHxHEIGHT, e.g. 1280x800"))
}
