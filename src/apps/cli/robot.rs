//! `acroboter robot`: the simulated robot on the link — a plant in real time
//! behind the robot's own safety rules, speaking ROS 2 on Zenoh.

use super::args::{kind, ranged, SceneSource};
use super::link_args::LinkArgs;
use crate::inputs::PlantKind;
use crate::link::{RobotOptions, SensorNoise};
use anyhow::Result;
use clap::Args;
use std::process::ExitCode;

/// `acroboter robot`'s arguments.
#[derive(Args, Debug)]
pub struct RobotArgs {
    /// The robot's scene and overrides (`--set` here is the robot only: a
    /// parameter mismatch, e.g. a heavier SU than the app plans with).
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    link: LinkArgs,
    /// The plant the robot runs.
    #[arg(long, value_parser = kind::<PlantKind>(), default_value_t = PlantKind::Double)]
    plant: PlantKind,
    /// Where the SU hangs at the start, "x,y,z" (m, world frame).
    #[arg(
        long,
        value_name = "X,Y,Z",
        default_value = "0.6,0.6,-0.9",
        allow_hyphen_values = true
    )]
    start: String,
    /// The watchdog: the robot moves only while the last enable is younger, ms.
    #[arg(long, value_name = "MS", default_value_t = 200.0, value_parser = ranged("flag.watchdog_ms"), allow_negative_numbers = true)]
    watchdog_ms: f64,
    /// Added to every message the robot receives and sends, ms.
    #[arg(long, value_name = "MS", default_value_t = 0.0, value_parser = ranged("flag.latency_ms"), allow_negative_numbers = true)]
    latency_ms: f64,
    /// Uniform jitter on top of the latency, ms.
    #[arg(long, value_name = "MS", default_value_t = 0.0, value_parser = ranged("flag.latency_ms"), allow_negative_numbers = true)]
    jitter_ms: f64,
    /// Share of messages lost each way, 0 … 1.
    #[arg(long, value_name = "P", default_value_t = 0.0, value_parser = ranged("flag.loss"), allow_negative_numbers = true)]
    loss: f64,
    /// Sensor noise on the reported positions, standard deviation, mm.
    #[arg(long, value_name = "MM", default_value_t = 0.0, value_parser = ranged("flag.noise_mm"), allow_negative_numbers = true)]
    noise_mm: f64,
    /// Seed of the injected jitter, loss and noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Run the fan stabiliser on the robot (damps the swing about the rest position).
    #[arg(long)]
    stabilise: bool,
    /// Accept trajectories whose last point has a non-zero velocity: the
    /// robot then brakes each such joint to rest within its limits after the
    /// last point (default: refused, as ros2_control's
    /// joint_trajectory_controller refuses them).
    #[arg(long)]
    allow_nonzero_final_velocity: bool,
    /// Secure mode: only a peer whose certificate has this common name may
    /// command the robot (joint_trajectory, enable, stop, reset); anyone with a
    /// certificate from the CA still reads its state (repeatable; needs the
    /// TLS files, and secure mode needs at least one).
    #[arg(long, value_name = "CN")]
    operator: Vec<String>,
    /// Stop after this long, s (default: until Ctrl+C).
    #[arg(long, value_name = "S", value_parser = ranged("flag.exit_after_s"), allow_negative_numbers = true)]
    exit_after: Option<f64>,
}

/// Run the robot until Ctrl+C (or `--exit-after`).
pub fn run(a: RobotArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let start_m = crate::inputs::MovePath::from_waypoint_list(&format!("{};{}", a.start, a.start))
        .map_err(|e| anyhow::anyhow!("--start {}: {e}", a.start))?
        .start;
    scene.check_in_room("--start", start_m).map_err(|b| {
        anyhow::anyhow!("--start {}: {} = {}: {}", a.start, b.field, b.value, b.rule)
    })?;
    let mut opts = RobotOptions::new(a.plant, start_m);
    opts.watchdog_ms = a.watchdog_ms;
    opts.stabilise = a.stabilise;
    opts.allow_nonzero_final_velocity = a.allow_nonzero_final_velocity;
    if a.noise_mm > 0.0 {
        opts.noise = Some(SensorNoise {
            position_sd_m: a.noise_mm * 1e-3,
            seed: a.seed,
        });
    }
    let config = a.link.config_with_operators("robot", &a.operator)?;
    let faults = crate::apps::live::Faults {
        latency_s: a.latency_ms * 1e-3,
        jitter_s: a.jitter_ms * 1e-3,
        loss: a.loss,
        seed: a.seed,
    };
    crate::apps::live::serve_robot(scene, opts, config, faults, a.exit_after)?;
    Ok(ExitCode::SUCCESS)
}
