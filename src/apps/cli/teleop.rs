//! `acroboter teleop`: rehearse a program, then send it to a robot on the
//! link move by move with enable held, watching the measured state.

use super::args::{kind, ranged, SceneSource};
use super::link_args::LinkArgs;
use super::EXIT_OUTCOME;
use crate::apps::live::ros2_control::Ros2ControlMap;
use crate::apps::live::{check_for_teleop, teleop, Interface, TeleopOptions};
use crate::inputs::{MoveProgram, PlantKind, Staged};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Which robot interface a command drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InterfaceKind {
    /// The acroboter robot's topics (`acroboter robot`: enable, stop, reset,
    /// a watchdog on the robot).
    Acroboter,
    /// A stock ros2_control joint_trajectory_controller (Jazzy) and
    /// joint_state_broadcaster, joints mapped by --ros2-control-map; the app
    /// carries out enable and stop (the controller has no watchdog).
    #[value(name = "ros2_control")]
    Ros2Control,
}

/// The robot interface flags of `teleop` and `view --robot`.
#[derive(Args, Clone, Debug)]
pub struct InterfaceArgs {
    /// The robot's interface.
    #[arg(long, value_enum, default_value_t = InterfaceKind::Acroboter)]
    pub interface: InterfaceKind,
    /// With --interface ros2_control: the mapping of the plant's joints onto
    /// the controller's (RON; e.g. assets/ros2_control/cartesian_stage.ron).
    #[arg(long, value_name = "FILE.ron")]
    pub ros2_control_map: Option<PathBuf>,
}

impl InterfaceArgs {
    /// The interface the flags ask for, its mapping file read and checked.
    pub fn interface(&self) -> Result<Interface> {
        match (self.interface, &self.ros2_control_map) {
            (InterfaceKind::Acroboter, None) => Ok(Interface::Acroboter),
            (InterfaceKind::Acroboter, Some(p)) => anyhow::bail!(
                "--ros2-control-map {}: only with --interface ros2_control",
                p.display()
            ),
            (InterfaceKind::Ros2Control, None) => anyhow::bail!(
                "--interface ros2_control: give --ros2-control-map FILE.ron (the controller, its joints and their limits; e.g. assets/ros2_control/cartesian_stage.ron)"
            ),
            (InterfaceKind::Ros2Control, Some(p)) => Ok(Interface::Ros2Control(Box::new(
                Ros2ControlMap::load(p)?,
            ))),
        }
    }
}

/// `acroboter teleop`'s arguments.
#[derive(Args, Debug)]
pub struct TeleopArgs {
    /// Move program (RON).
    #[arg(value_name = "PROGRAM")]
    program: PathBuf,
    #[command(flatten)]
    source: SceneSource,
    /// The robot's endpoint, `tcp/HOST:PORT` or with the TLS files
    /// `quic/HOST:PORT` (`tls/HOST:PORT` for a peer that speaks only TLS);
    /// a shorthand for --connect.
    #[arg(long, value_name = "ENDPOINT")]
    robot: Option<String>,
    #[command(flatten)]
    link: LinkArgs,
    #[command(flatten)]
    interface: InterfaceArgs,
    /// The robot's plant kind (which joints it has).
    #[arg(long, value_parser = kind::<PlantKind>(), default_value_t = PlantKind::Double)]
    plant: PlantKind,
    /// Send without asking.
    #[arg(long)]
    yes: bool,
    /// The largest deviation of a measured joint from the plan, m.
    #[arg(long, value_name = "M", default_value_t = 0.05, value_parser = ranged("flag.tolerance_m"), allow_negative_numbers = true)]
    tolerance: f64,
    /// The live speed limit of the SU, m/s (reduced speed, as teach pendants).
    #[arg(long, value_name = "MPS", default_value_t = 0.25, value_parser = ranged("flag.speed_max_mps"), allow_negative_numbers = true)]
    speed_max_mps: f64,
    /// Write the measured figures here (teleop.json) and record the session
    /// (teleop.mcap, unless --mcap names the file).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Record the session into this MCAP file: what was sent and what was
    /// measured (written whole at the end; FILE.part until then).
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
}

/// Check, confirm, send, watch, report; [`EXIT_OUTCOME`] on a breach.
pub fn run(a: TeleopArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let program = MoveProgram::load_for(&a.program, Some(a.plant))?;
    let interface = a.interface.interface()?;
    let record = a
        .mcap
        .clone()
        .or_else(|| a.out.as_ref().map(|d| d.join("teleop.mcap")));
    if let Some(m) = &a.mcap {
        crate::inputs::check_writable(m)?;
    }
    let opts = TeleopOptions {
        plant: a.plant,
        tolerance_m: a.tolerance,
        speed_max_mps: a.speed_max_mps,
        record,
        interface,
        ..TeleopOptions::default()
    };
    let mut link = a.link.clone();
    if let Some(r) = &a.robot {
        link.connect.push(r.clone());
    }
    let config = link.config("acroboter_teleop")?;
    if let Some(out) = &a.out {
        crate::inputs::make_output_folder(out)
            .map_err(|e| anyhow::anyhow!("--out {}: {}", out.display(), e.cause))?;
        crate::inputs::check_writable(&out.join("teleop.json"))?;
    }
    let plans = check_for_teleop(&scene, &program, &opts)?;
    let moves = plans.len().saturating_sub(1);
    sayln!(
        "teleop: program `{}`, {} checked (plans and simulated outcome pass, SU ≤ {} m/s); robot at {}",
        program.name,
        crate::inputs::counted(moves as u64, "move"),
        opts.speed_max_mps,
        config.connect.join(", ")
    );
    if !a.yes {
        eprint!(
            "send {} to the robot? [y/N] ",
            crate::inputs::counted(moves as u64, "move")
        );
        let mut line = String::new();
        std::io::stdin().read_line(&mut line)?;
        if !matches!(line.trim(), "y" | "Y" | "yes") {
            anyhow::bail!("not confirmed: nothing was sent (--yes sends without asking)");
        }
    }
    let report = teleop(&scene, &program, &plans, config, &opts)?;
    sayln!(
        "  sent {}; max deviation {:.1} mm; SU {:.1} mm from the last target; round trip p50 {:.2} ms, p99 {:.2} ms ({}); robot {}",
        crate::inputs::counted(report.moves_sent as u64, "move"),
        report.max_deviation_m * 1e3,
        report.final_error_m * 1e3,
        report.rtt_p50_s * 1e3,
        report.rtt_p99_s * 1e3,
        crate::inputs::counted(report.pings as u64, "ping"),
        report.robot_state
    );
    if let Some(s) = &report.stop {
        sayln!(
            "  stop trajectory ({}): sent {:.1} ms after, braking over {:.3} s; at rest {}",
            s.why,
            s.latency_ms,
            s.braking_s,
            s.time_to_rest_ms
                .map_or("not seen".into(), |t| format!("{t:.0} ms after"))
        );
    }
    if let Some(rec) = &report.recording {
        match &rec.error {
            None => sayln!(
                "  recorded {} messages in {}",
                rec.messages,
                rec.path.display()
            ),
            Some(e) => sayln!("  the recording stopped early: {e}"),
        }
    }
    if let Some(out) = &a.out {
        let mut outputs = Staged::new();
        outputs.json(&out.join("teleop.json"), &report)?;
        outputs.commit()?;
    }
    if let Some(why) = &report.aborted {
        sayln!("  STOPPED: {why}");
        return Ok(ExitCode::from(EXIT_OUTCOME));
    }
    Ok(ExitCode::SUCCESS)
}
