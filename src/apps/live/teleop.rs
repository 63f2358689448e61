//! Headless teleoperation: a program rehearsed, then sent to a robot on the
//! link move by move while enable is held, with the measured state watched
//! against the plan.
//!
//! How it works: [`teleop`] rehearses the program on the robot's plant kind
//! (the plan and the simulated outcome must pass: nothing is sent otherwise),
//! refuses moves faster than the live speed limit (the SU's peak speed, 0.25
//! m/s by default, as teach pendants reduce speed), opens a node, waits for
//! the robot's liveliness token, holds enable at 50 Hz on its own thread and
//! pings at 10 Hz. Each carried plan of the rehearsal becomes a
//! `joint_trajectory` ([`crate::link::trajectory_from_plan`]) sent at the
//! plan's start on the rehearsal's clock. While it runs, every `joint_states`
//! is compared with the trajectory at the same time since it was sent; a
//! deviation over the tolerance, or the robot leaving `enabled`/`moving`,
//! sends `stop` and ends the run (exit 4). At the end enable is released
//! (one `false`, then none) and the measured figures are returned. With
//! [`TeleopOptions::record`] the session is recorded as it goes (see
//! [`Recording`]): every message measured, every trajectory sent with its
//! plan's SU, the operator's actions and the robot's events.

use super::recording::{Recording, RecordingStatus};
use crate::apps::rehearse::rehearse;
use crate::inputs::{percentile, MoveProgram, PlantKind, Scene};
use crate::link::{
    trajectory_from_plan, Bool, DiagnosticArray, Empty, Header, JointState, LinkConfig, Node,
    PoseStamped, StringMsg, Time, BOOL, DIAGNOSTIC_ARRAY, EMPTY, HEADER, JOINT_STATE,
    JOINT_TRAJECTORY, POSE_STAMPED, STRING,
};
use crate::log::{trajectory_positions_at, LogLevel};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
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

/// Send `plans` (from [`check_for_teleop`]) to the robot on `config`.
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
    let node = Node::open(config)?;
    let watch = node.watch("robot")?;
    let joint_states = node.subscribe::<JointState>("joint_states", JOINT_STATE, 512)?;
    let su_pose = node.subscribe::<PoseStamped>("su_pose", POSE_STAMPED, 512)?;
    let diagnostics = node.subscribe::<DiagnosticArray>("diagnostics", DIAGNOSTIC_ARRAY, 64)?;
    let events = node.subscribe::<StringMsg>("events", STRING, 64)?;
    let pong = node.subscribe::<Header>("pong", HEADER, 256)?;
    let trajectory = node.publisher("joint_trajectory", JOINT_TRAJECTORY)?;
    let stop = node.publisher("stop", EMPTY)?;
    let ping = node.publisher("ping", HEADER)?;
    let waited = Instant::now();
    while !watch.alive() || su_pose.latest().is_none() {
        if waited.elapsed().as_secs_f64() > opts.connect_timeout_s {
            return Err(TeleopError::NoRobot {
                namespace: node.config().namespace.clone(),
                timeout_s: opts.connect_timeout_s,
            });
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // Where the robot is: the program must start there.
    std::thread::sleep(Duration::from_millis(50));
    if let Some(p) = su_pose.latest() {
        let at = [
            p.msg.pose.position.x,
            p.msg.pose.position.y,
            p.msg.pose.position.z,
        ];
        let d = ((at[0] - program.start_m[0]).powi(2)
            + (at[1] - program.start_m[1]).powi(2)
            + (at[2] - program.start_m[2]).powi(2))
        .sqrt();
        if d > 0.03 {
            return Err(TeleopError::NotAtStart {
                at_m: at,
                distance_m: d,
            });
        }
    }
    let mut rec = match &opts.record {
        Some(path) => Some(
            Recording::create(path, Some(scene)).map_err(|e| TeleopError::Record(e.to_string()))?,
        ),
        None => None,
    };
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
    // Enable held on its own thread, 50 Hz; one `false` on release.
    let hold = Arc::new(AtomicBool::new(true));
    let enable = node.publisher("enable", BOOL)?;
    let h = hold.clone();
    let enabler = std::thread::spawn(move || {
        while h.load(Ordering::SeqCst) {
            let _ = enable.put(&Bool { data: true });
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = enable.put(&Bool { data: false });
    });
    // Wait for the robot to say it is enabled (through the link's delay).
    let waited = Instant::now();
    loop {
        if let Some(s) = diagnostics
            .latest()
            .and_then(|d| d.msg.value("state").map(str::to_string))
        {
            if s == "enabled" {
                break;
            }
            if waited.elapsed().as_secs_f64() > 3.0 {
                hold.store(false, Ordering::SeqCst);
                let _ = enabler.join();
                return Err(TeleopError::NotEnabled { state: s });
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let started = Instant::now();
    let mut rtts = Vec::new();
    let mut next_ping_s = 0.0;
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
    let mut last_pose = None;
    let names = crate::link::joint_names(opts.plant);
    while aborted.is_none() {
        let now_s = started.elapsed().as_secs_f64();
        if now_s > end_s {
            break;
        }
        if let Some((t0, traj, su_path)) = trajs.get(sent) {
            if now_s >= *t0 {
                trajectory.put(traj)?;
                current = Some((now_s, traj));
                sent += 1;
                if let Some(r) = &mut rec {
                    r.sent(traj, Some(su_path));
                }
            }
        }
        if now_s >= next_ping_s {
            let _ = ping.put(&Header {
                stamp: Time::from_s(crate::link::unix_now_ns() as f64 * 1e-9),
                frame_id: String::new(),
            });
            next_ping_s = now_s + 0.1;
        }
        for r in pong.take() {
            let rtt = r.received_ns as f64 * 1e-9 - r.msg.stamp.as_s();
            if rtt.is_finite() && rtt >= 0.0 {
                rtts.push(rtt);
            }
        }
        let diags = diagnostics.take();
        let measured = joint_states.take();
        let poses = su_pose.take();
        let said = events.take();
        if let Some(r) = &mut rec {
            diags.iter().for_each(|d| r.diagnostics(&d.msg));
            measured.iter().for_each(|m| r.joint_states(&m.msg));
            poses.iter().for_each(|m| r.su_pose(&m.msg));
            said.iter().for_each(|m| r.robot_event(&m.msg.data));
        }
        if let Some(p) = poses.into_iter().last() {
            last_pose = Some(p);
        }
        if let Some(d) = diags.last() {
            if let Some(s) = d.msg.value("state").map(str::to_string) {
                state = s;
            }
            if sent > 0 && !matches!(state.as_str(), "enabled" | "moving") {
                aborted = Some(format!("the robot is {state}"));
            }
        }
        if !watch.alive() {
            aborted = Some("the robot left the link".into());
        }
        if let Some((sent_s, traj)) = current {
            let t = now_s - sent_s;
            for js in &measured {
                if let Some(dev) = deviation(&js.msg, traj, t, names) {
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
        let _ = stop.put(&Empty::default());
        if let Some(r) = &mut rec {
            r.operator(LogLevel::Error, format!("stop sent: {why}"));
        }
    }
    hold.store(false, Ordering::SeqCst);
    let _ = enabler.join();
    if let Some(r) = &mut rec {
        r.operator(LogLevel::Info, "enable released".into());
    }
    let target = program.moves.last().map_or(program.start_m, |m| m.target_m);
    // The last poses (and what else came since) into the log, the newest
    // for the final error.
    std::thread::sleep(Duration::from_millis(30));
    let poses = su_pose.take();
    if let Some(r) = &mut rec {
        joint_states
            .take()
            .iter()
            .for_each(|m| r.joint_states(&m.msg));
        poses.iter().for_each(|m| r.su_pose(&m.msg));
        events
            .take()
            .iter()
            .for_each(|m| r.robot_event(&m.msg.data));
    }
    let last_pose = poses.into_iter().last().or(last_pose);
    let final_error_m = last_pose.map_or(f64::NAN, |p| {
        let q = p.msg.pose.position;
        ((q.x - target[0]).powi(2) + (q.y - target[1]).powi(2) + (q.z - target[2]).powi(2)).sqrt()
    });
    let pings = rtts.len();
    rtts.sort_by(f64::total_cmp);
    let recording = rec.map(|r| {
        let mut m = BTreeMap::new();
        m.insert("program".into(), program.name.clone());
        m.insert("moves_sent".into(), sent.to_string());
        m.insert("max_deviation_m".into(), format!("{max_dev:.6}"));
        m.insert(
            "verdict".into(),
            match &aborted {
                None => "passed".into(),
                Some(why) => format!("stopped: {why}"),
            },
        );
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
