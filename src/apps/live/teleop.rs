//! Headless teleoperation: a program rehearsed, then sent to a robot on the
//! link move by move while enable is held, with the measured state watched
//! against the plan.
//!
//! How it works: [`teleop`] rehearses the program on the robot's plant kind
//! (the plan and the simulated outcome must pass: nothing is sent otherwise),
//! refuses moves faster than the live speed limit (the SU's peak speed, 0.25
//! m/s by default, as teach pendants reduce speed), and drives the robot
//! through a [`RobotClient`] (the viewer's client: its thread holds enable at
//! 50 Hz, pings at 10 Hz, sends, and records), waiting for the robot's
//! liveliness token and its SU at the program's start. Each carried plan of the rehearsal becomes a
//! `joint_trajectory` ([`crate::link::trajectory_from_plan`]) sent at the
//! plan's start on the rehearsal's clock. While it runs, every `joint_states`
//! is compared with the trajectory at the same time since it was sent; a
//! deviation over the tolerance, or the robot leaving `enabled`/`moving`,
//! sends `stop` and ends the run (exit 4). At the end enable is released
//! (one `false`, then none) and the measured figures are returned. With
//! [`TeleopOptions::record`] the session is recorded as it goes (see
//! [`Recording`]): every message measured, every trajectory sent with its
//! plan's SU, the operator's actions and the robot's events.

use super::client::{Heard, LinkState, LinkStatus, RobotClient};
use super::recording::{Recording, RecordingStatus};
use crate::apps::rehearse::rehearse;
use crate::inputs::{percentile, MoveProgram, PlantKind, Scene};
use crate::link::{trajectory_from_plan, JointState, LinkConfig};
use crate::log::{trajectory_positions_at, LogLevel};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// How a teleoperated run goes.
#[derive(Clone, Debug)]
pub struct TeleopOptions {
    /// The robot's plant kind (its joints).
    pub plant: PlantKind,
    /// The largest deviation of a measured joint from the trajectory, m.
    pub tolerance_m: f64,
    /// The live speed limit of the SU, m/s.
    pub speed_max_mps: f64,
    /// Trajectory sample rate, Hz.
    pub rate_hz: f64,
    /// How long to wait for the robot, s.
    pub connect_timeout_s: f64,
    /// Record the session into this MCAP file.
    pub record: Option<PathBuf>,
    /// The robot's interface: the acroboter topics or a stock ros2_control
    /// controller (see [`super::ros2_control`]).
    pub interface: super::client::Interface,
}

impl Default for TeleopOptions {
    fn default() -> TeleopOptions {
        TeleopOptions {
            plant: PlantKind::Double,
            tolerance_m: 0.05,
            speed_max_mps: 0.25,
            rate_hz: 100.0,
            connect_timeout_s: 10.0,
            record: None,
            interface: super::client::Interface::Acroboter,
        }
    }
}

/// What a teleoperated run measured.
#[derive(Clone, Debug, Serialize)]
pub struct TeleopReport {
    /// The program's name.
    pub program: String,
    /// Moves sent.
    pub moves_sent: usize,
    /// The largest deviation of a measured joint from its trajectory, m.
    pub max_deviation_m: f64,
    /// The measured SU's distance from the last target at the end, m.
    pub final_error_m: f64,
    /// Ping round trips, p50 and p99, s.
    pub rtt_p50_s: f64,
    /// p99 of the round trips, s.
    pub rtt_p99_s: f64,
    /// Round trips measured.
    pub pings: usize,
    /// The robot's state at the end.
    pub robot_state: String,
    /// Why the run stopped early, if it did.
    pub aborted: Option<String>,
    /// The session's recording, if one was asked for.
    #[serde(skip)]
    pub recording: Option<RecordingStatus>,
    /// The robot's interface (`acroboter`, `ros2_control`).
    pub interface: String,
    /// With `ros2_control`: the stop trajectory the app sent at the end.
    pub stop: Option<StopFigures>,
}

/// The stop trajectory a ros2_control run ended with, as measured.
#[derive(Clone, Debug, Serialize)]
pub struct StopFigures {
    /// Its cause (`enable released`, `Ctrl+C`, `link lost`, an abort).
    pub why: String,
    /// From the cause to the stop trajectory's send, ms.
    pub latency_ms: f64,
    /// Its time from start (the braking time), s.
    pub braking_s: f64,
    /// The measured joints' speeds when it was made, m/s (plant order).
    pub speeds_mps: Vec<f64>,
    /// From the cause to every measured joint slower than 1 mm/s, ms (None:
    /// no joint states came to show it).
    pub time_to_rest_ms: Option<f64>,
}

/// Why a teleoperated run could not start.
#[derive(Debug, thiserror::Error)]
pub enum TeleopError {
    /// The rehearsal refused the program (plan or simulated outcome).
    #[error("the rehearsal refused the program: {0}; nothing was sent")]
    Rehearsal(String),
    /// A move is faster than the live speed limit.
    #[error("move {index} ({name}) reaches {speed_mps:.3} m/s; live moves are limited to {limit_mps} m/s (--speed-max-mps raises it, or give the move a longer duration); nothing was sent")]
    TooFast {
        /// The move's index, from 1.
        index: usize,
        /// Its name.
        name: String,
        /// Its SU peak speed, m/s.
        speed_mps: f64,
        /// The limit, m/s.
        limit_mps: f64,
    },
    /// No robot answered.
    #[error("no robot on the link (node `robot` in {namespace}) within {timeout_s} s")]
    NoRobot {
        /// The namespace.
        namespace: String,
        /// How long it waited, s.
        timeout_s: f64,
    },
    /// The robot is not where the program starts.
    #[error("the robot's SU is at ({:.3}, {:.3}, {:.3}) m, {distance_m:.3} m from the program's start: move it there first; nothing was sent", at_m[0], at_m[1], at_m[2])]
    NotAtStart {
        /// Where it is, m.
        at_m: [f64; 3],
        /// How far from the start, m.
        distance_m: f64,
    },
    /// The robot did not become enabled while enable was held.
    #[error("the robot stayed {state} while enable was held (a latched stop? reset it); nothing was sent")]
    NotEnabled {
        /// Its state.
        state: String,
    },
    /// The recording could not start.
    #[error("the recording: {0}; nothing was sent")]
    Record(String),
    /// The rehearsal failed to run.
    #[error(transparent)]
    Run(#[from] crate::apps::rehearse::RehearseError),
    /// The link failed.
    #[error(transparent)]
    Link(#[from] crate::link::LinkError),
    /// No joint states from a ros2_control robot.
    #[error("no joint states on {topic} within {timeout_s} s (is the joint_state_broadcaster running, and are its joints {joints}?)")]
    NoJointStates {
        /// The topic.
        topic: String,
        /// How long it waited, s.
        timeout_s: f64,
        /// The mapped joints it looked for.
        joints: String,
    },
}

/// The rehearsal's check of `program` for `opts`: the carried plans (the
/// first holds the start) if every move passes, else the reason.
pub fn check_for_teleop(
    scene: &Scene,
    program: &MoveProgram,
    opts: &TeleopOptions,
) -> Result<Vec<crate::plant::Active>, TeleopError> {
    let run = rehearse(scene.clone(), program, Some(opts.plant), 100.0)?;
    let report = run.report();
    if !(report.totals.feasible && report.totals.outcome_ok) {
        let why: Vec<String> = report
            .moves
            .iter()
            .filter(|m| !m.feasible || !m.outcome_ok)
            .map(|m| format!("move {} ({})", m.index + 1, m.name))
            .collect();
        return Err(TeleopError::Rehearsal(format!("{} failed", why.join(", "))));
    }
    let plans: Vec<crate::plant::Active> = run.session.plans().to_vec();
    for (i, a) in plans.iter().enumerate().skip(1) {
        let speed = su_peak_speed_mps(&a.plan);
        if speed > opts.speed_max_mps {
            let name = program
                .moves
                .get(i - 1)
                .map_or(String::new(), |m| m.name.clone());
            return Err(TeleopError::TooFast {
                index: i,
                name,
                speed_mps: speed,
                limit_mps: opts.speed_max_mps,
            });
        }
    }
    Ok(plans)
}

/// The SU's peak speed along `plan`'s path (sampled every 10 ms, both
/// ends), m/s.
pub fn su_peak_speed_mps(plan: &crate::planning::Plan) -> f64 {
    let steps = (plan.path.duration_s() / 0.01).ceil().max(1.0) as usize;
    let dt = plan.path.duration_s() / steps as f64;
    (0..=steps)
        .map(|k| {
            let d = plan.path.eval_upto(k as f64 * dt, 1);
            (d[0][1].powi(2) + d[1][1].powi(2) + d[2][1].powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

/// Send `plans` (from [`check_for_teleop`]) to the robot on `config`,
/// through a [`RobotClient`]: it holds enable, pings, sends and records;
/// this watches what it hears against the plans.
pub fn teleop(
    scene: &Scene,
    program: &MoveProgram,
    plans: &[crate::plant::Active],
    config: LinkConfig,
    opts: &TeleopOptions,
) -> Result<TeleopReport, TeleopError> {
    if let super::client::Interface::Ros2Control(map) = &opts.interface {
        return super::ros2_control::teleop(scene, program, plans, config, map, opts);
    }
    let namespace = config.namespace.clone();
    let client = RobotClient::connect(config)?;
    let heard = client.tap();
    let waited = Instant::now();
    // The robot on the link with its SU heard: the program must start there.
    let su_m = |st: &LinkStatus| st.measured.as_ref().and_then(|m| m.su_m);
    loop {
        let st = client.status();
        if st.state != LinkState::Disconnected && su_m(&st).is_some() {
            break;
        }
        if waited.elapsed().as_secs_f64() > opts.connect_timeout_s {
            return Err(TeleopError::NoRobot {
                namespace,
                timeout_s: opts.connect_timeout_s,
            });
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(50));
    if let Some(at) = su_m(&client.status()) {
        check_at_start(at, program)?;
    }
    let mut rec = open_recording(scene, opts)?;
    if let Some(r) = &mut rec {
        r.start_metadata(BTreeMap::from([
            ("program".to_string(), program.name.clone()),
            (
                "program_sha256".to_string(),
                crate::apps::rehearse::program_hash(program),
            ),
        ]));
        r.operator(
            LogLevel::Info,
            format!(
                "teleop of program `{}`: {} moves checked; enable held",
                program.name,
                plans.len().saturating_sub(1)
            ),
        );
    }
    client.set_enable(true);
    // Wait for the robot to say it is enabled (through the link's delay).
    let waited = Instant::now();
    loop {
        if let Some(s) = client.status().robot_state {
            if s == "enabled" {
                break;
            }
            if waited.elapsed().as_secs_f64() > 3.0 {
                client.set_enable(false);
                return Err(TeleopError::NotEnabled { state: s });
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    if let Some(r) = rec {
        client.record_into(r);
    }
    // Round trips from the run's start on.
    while heard.try_recv().is_ok() {}
    let started = Instant::now();
    let mut rtts = Vec::new();
    let (mut max_dev, mut aborted) = (0.0f64, None);
    let mut state = String::from("unknown");
    let mut sent = 0usize;
    let end_s = plans.last().map_or(0.0, |a| a.end_s()) + 0.5;
    // The trajectories, with when each is sent (the rehearsal's clock).
    let trajs: Vec<(f64, crate::link::JointTrajectory, &crate::planning::Path)> = plans
        .iter()
        .skip(1)
        .map(|a| {
            (
                a.t0_s,
                trajectory_from_plan(scene, &a.plan, opts.plant, opts.rate_hz),
                &a.plan.path,
            )
        })
        .collect();
    let mut current: Option<(f64, &crate::link::JointTrajectory)> = None;
    let names = crate::link::joint_names(opts.plant);
    while aborted.is_none() {
        let now_s = started.elapsed().as_secs_f64();
        if now_s > end_s {
            break;
        }
        if let Some((t0, traj, su_path)) = trajs.get(sent) {
            if now_s >= *t0 {
                match client.send(traj.clone(), Some((*su_path).clone())) {
                    Ok(()) => {
                        current = Some((now_s, traj));
                        sent += 1;
                    }
                    Err(e) => aborted = Some(format!("the trajectory was refused: {e}")),
                }
            }
        }
        let mut measured = Vec::new();
        for h in heard.try_iter() {
            match h {
                Heard::RoundTrip(rtt) if rtt.is_finite() && rtt >= 0.0 => rtts.push(rtt),
                Heard::RoundTrip(_) => {}
                Heard::JointState(js) => measured.push(js),
            }
        }
        let st = client.status();
        if let Some(s) = st.robot_state {
            state = s;
            if sent > 0 && !matches!(state.as_str(), "enabled" | "moving") {
                aborted = Some(format!("the robot is {state}"));
            }
        }
        if st.state == LinkState::Disconnected {
            aborted = Some("the robot left the link".into());
        }
        if let Some((sent_s, traj)) = current {
            let t = now_s - sent_s;
            for js in &measured {
                if let Some(dev) = deviation(js, traj, t, names) {
                    max_dev = max_dev.max(dev);
                    if dev > opts.tolerance_m {
                        aborted = Some(format!(
                            "a measured joint is {dev:.3} m from the trajectory (tolerance {} m)",
                            opts.tolerance_m
                        ));
                    }
                }
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    if let Some(why) = &aborted {
        client.stop();
        client.note(LogLevel::Error, format!("stop sent: {why}"));
    }
    client.set_enable(false);
    client.note(LogLevel::Info, "enable released".into());
    // The last poses (and what else came since) into the log, the newest
    // for the final error.
    std::thread::sleep(Duration::from_millis(30));
    let target = program.moves.last().map_or(program.start_m, |m| m.target_m);
    let final_error_m = su_m(&client.status()).map_or(f64::NAN, |su| distance_m(su, target));
    let pings = rtts.len();
    rtts.sort_by(f64::total_cmp);
    let recording = client.take_recording().map(|r| {
        let mut m = BTreeMap::new();
        m.insert("program".into(), program.name.clone());
        m.insert("moves_sent".into(), sent.to_string());
        m.insert("max_deviation_m".into(), format!("{max_dev:.6}"));
        m.insert("verdict".into(), verdict(&aborted));
        m.insert("robot_state_at_end".into(), state.clone());
        r.finish(m)
    });
    Ok(TeleopReport {
        program: program.name.clone(),
        moves_sent: sent,
        max_deviation_m: max_dev,
        final_error_m,
        rtt_p50_s: percentile(&rtts, 0.5).unwrap_or(f64::NAN),
        rtt_p99_s: percentile(&rtts, 0.99).unwrap_or(f64::NAN),
        pings,
        robot_state: state,
        aborted,
        recording,
        interface: "acroboter".into(),
        stop: None,
    })
}

/// The distance between two points, m.
pub(super) fn distance_m(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// Refused unless the SU at `at_m` is within 3 cm of `program`'s start (an
/// SU not known, NaN, is not there).
pub(super) fn check_at_start(at_m: [f64; 3], program: &MoveProgram) -> Result<(), TeleopError> {
    let d = distance_m(at_m, program.start_m);
    if d.is_nan() || d > 0.03 {
        return Err(TeleopError::NotAtStart {
            at_m,
            distance_m: d,
        });
    }
    Ok(())
}

/// The session's recording, if `opts` asks for one.
pub(super) fn open_recording(
    scene: &Scene,
    opts: &TeleopOptions,
) -> Result<Option<Recording>, TeleopError> {
    opts.record
        .as_ref()
        .map(|path| Recording::create(path, Some(scene)))
        .transpose()
        .map_err(|e| TeleopError::Record(e.to_string()))
}

/// A run's verdict for its log: `passed`, or why it stopped.
pub(super) fn verdict(aborted: &Option<String>) -> String {
    match aborted {
        None => "passed".into(),
        Some(why) => format!("stopped: {why}"),
    }
}

/// The largest distance of a measured joint (by name) from `traj` at `t_s`
/// after its start, m (positions linear between points; the lead the link
/// adds is inside the tolerance).
pub(super) fn deviation(
    js: &JointState,
    traj: &crate::link::JointTrajectory,
    t_s: f64,
    names: &[&str],
) -> Option<f64> {
    let want = trajectory_positions_at(traj, t_s)?;
    let mut worst = 0.0f64;
    for (j, name) in traj.joint_names.iter().enumerate() {
        if !names.contains(&name.as_str()) {
            continue;
        }
        if let Some(i) = js.name.iter().position(|n| n == name) {
            let got = *js.position.get(i)?;
            if got.is_finite() {
                worst = worst.max((got - want.get(j)?).abs());
            }
        }
    }
    Some(worst)
}
