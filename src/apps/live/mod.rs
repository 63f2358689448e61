//! Live work on the robot link: the simulated robot's real-time loop
//! ([`serve_robot`]) and the headless teleoperation of a program
//! ([`teleop`]), and the app's end of the link for an operator at a window
//! ([`RobotClient`]). The viewer's live mode and the tests use the same pieces.
//!
//! How the robot runs: one loop at the plant's step (1 kHz by default) on a
//! fixed schedule against the wall clock (each cycle's deadline is the
//! previous one plus the step; a cycle that falls a whole step behind skips
//! the missed ones). Each cycle it takes every command sample that arrived
//! (trajectory, enable, stop, reset, ping), merged across the topics in the
//! order they arrived ([`crate::link::Received::arrival`]), passes them
//! through the injected link faults (latency, jitter, loss: a delay queue and
//! a seeded random source; jitter may reorder, as a real link can), advances
//! the plant to now and hands the cycle's due commands to the
//! [`crate::link::SimRobot`] (whose safety rules decide; a stop among them is
//! applied first and a reset beside it refused). It publishes `joint_states`
//! and `su_pose` at 100 Hz and `diagnostics` at 10 Hz, each on its own fixed
//! schedule (deadline = previous deadline + period; missed slots skipped, not
//! sent in a burst), a `pong` for every `ping` (through the same faults, so
//! the round trip shows them), and `events` (`std_msgs/String`): each change
//! of state (with watchdog trips), each trajectory accepted, and each refusal
//! and undecodable sample — those at most one per kind (per topic) a second,
//! the ones held back counted in the next. Every stamp is ROS time (the
//! system clock at the robot's start plus its clock). The diagnostics add
//! the loop's figures: its work and period p99 over the last second, the
//! joint_states rate and period p99, overruns, and per command topic the
//! undecodable and dropped samples. Ctrl+C ends it cleanly: the last
//! diagnostics say `stopped by the operator` and the session closes.

mod client;
mod link_state;
mod recording;
pub mod ros2_control;
mod teleop;

pub use client::{
    derive_state, Heard, Interface, LinkState, LinkStatus, Measured, RobotClient,
    Ros2ControlStatus, SendRefused, EVENTS_KEPT, STALE_AFTER_S,
};
pub use recording::{commit_part, free_log_path, open_part, Recording, RecordingStatus};
pub use teleop::{
    check_for_teleop, su_peak_speed_mps, teleop, StopFigures, TeleopError, TeleopOptions,
    TeleopReport,
};

use crate::inputs::{percentile, Scene};
use crate::link::{
    Bool, Command, DiagnosticArray, Empty, Header, JointState, JointTrajectory, LinkConfig, Node,
    PoseStamped, RobotOptions, SimRobot, StringMsg, BOOL, DIAGNOSTIC_ARRAY, EMPTY, HEADER,
    JOINT_STATE, JOINT_TRAJECTORY, POSE_STAMPED, STRING,
};
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Faults the simulated robot injects on its link, each way.
#[derive(Clone, Copy, Debug, Default)]
pub struct Faults {
    /// Added delay, s.
    pub latency_s: f64,
    /// Uniform extra delay up to this, s.
    pub jitter_s: f64,
    /// Share of messages lost, 0 … 1.
    pub loss: f64,
    /// Seed of the jitter and the losses.
    pub seed: u64,
}

/// A small seeded generator (xorshift64*) for the injected faults.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        (x.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A message on its way, due at `due_s` on the robot's clock.
enum Msg {
    Command(Command),
    Ping(Header),
}

/// Messages delayed by the faults, in the order they are due.
struct Delay {
    faults: Faults,
    rng: Rng,
    queue: VecDeque<(f64, Msg)>,
}

impl Delay {
    fn new(faults: Faults) -> Delay {
        Delay {
            faults,
            rng: Rng(faults.seed.max(1)),
            queue: VecDeque::new(),
        }
    }

    /// Queue `m` (or lose it) at `now_s`.
    fn push(&mut self, now_s: f64, m: Msg) {
        if self.faults.loss > 0.0 && self.rng.next_f64() < self.faults.loss {
            return;
        }
        let due = now_s + self.faults.latency_s + self.faults.jitter_s * self.rng.next_f64();
        // Kept in due order (jitter may reorder, as a real link can).
        let at = self.queue.partition_point(|(d, _)| *d <= due);
        self.queue.insert(at, (due, m));
    }

    /// The messages due by `now_s`.
    fn due(&mut self, now_s: f64) -> Vec<Msg> {
        let n = self.queue.partition_point(|(d, _)| *d <= now_s);
        self.queue.drain(..n).map(|(_, m)| m).collect()
    }
}

/// Events of one kind at most once a second, those held back counted.
#[derive(Default)]
struct RateLimit {
    /// Per key: when it was last sent, s; how many were held back since; the last held back.
    keys: HashMap<String, (f64, u64, String)>,
}

impl RateLimit {
    const EVERY_S: f64 = 1.0;

    /// `text` under `key` at `now_s`: the event to send now, if any.
    fn offer(&mut self, key: &str, text: String, now_s: f64) -> Option<String> {
        match self.keys.get_mut(key) {
            Some((last, held, last_text)) if now_s - *last < Self::EVERY_S => {
                *held += 1;
                *last_text = text;
                None
            }
            Some(e) => {
                let out = if e.1 > 0 {
                    format!("{text} (and {} more like it held back)", e.1)
                } else {
                    text
                };
                *e = (now_s, 0, String::new());
                Some(out)
            }
            None => {
                self.keys.insert(key.to_string(), (now_s, 0, String::new()));
                Some(text)
            }
        }
    }

    /// The held-back events whose second is over, as one event per key.
    fn flush(&mut self, now_s: f64) -> Vec<String> {
        let mut out = Vec::new();
        for (last, held, last_text) in self.keys.values_mut() {
            if *held > 0 && now_s - *last >= Self::EVERY_S {
                out.push(format!("{last_text} ({held} like it in the last second)"));
                *last = now_s;
                *held = 0;
            }
        }
        out
    }
}

/// [`percentile`] `q` (0 … 1) of `v`, 0 when empty.
fn percentile_of(v: &VecDeque<f64>, q: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().collect();
    s.sort_by(f64::total_cmp);
    percentile(&s, q).unwrap_or(0.0)
}

/// Run the simulated robot on the link until Ctrl+C or `exit_after_s`.
pub fn serve_robot(
    scene: Scene,
    opts: RobotOptions,
    config: LinkConfig,
    faults: Faults,
    exit_after_s: Option<f64>,
) -> anyhow::Result<()> {
    let mut robot = SimRobot::new(scene, opts).map_err(|e| anyhow::anyhow!("robot: {e}"))?;
    let node = Node::open(config)?;
    let trajectories =
        node.subscribe::<JointTrajectory>("joint_trajectory", JOINT_TRAJECTORY, 16)?;
    let enable = node.subscribe::<Bool>("enable", BOOL, 256)?;
    let stop = node.subscribe::<Empty>("stop", EMPTY, 16)?;
    let reset = node.subscribe::<Empty>("reset", EMPTY, 16)?;
    let ping = node.subscribe::<Header>("ping", HEADER, 64)?;
    let joint_states = node.publisher("joint_states", JOINT_STATE)?;
    let su_pose = node.publisher("su_pose", POSE_STAMPED)?;
    let diagnostics = node.publisher("diagnostics", DIAGNOSTIC_ARRAY)?;
    let pong = node.publisher("pong", HEADER)?;
    let events = node.publisher("events", STRING)?;
    let event = |text: String| {
        let _ = events.put(&StringMsg { data: text });
    };
    let mut limit = RateLimit::default();
    let mut last_state = robot.state();
    let mut last_trips = robot.safety().watchdog_trips();
    let quit = Arc::new(AtomicBool::new(false));
    let q = quit.clone();
    // A second handler (a test starting two robots in one process) is not an error.
    let _ = ctrlc::set_handler(move || q.store(true, Ordering::SeqCst));
    let step_s = robot.step_s();
    let started = Instant::now();
    // ROS time of the robot clock's zero.
    robot.set_ros_origin_ns(crate::link::unix_now_ns());
    let mut inbound = Delay::new(faults);
    let mut outbound_pongs = Delay::new(Faults {
        seed: faults.seed.wrapping_add(1),
        ..faults
    });
    const STATE_PERIOD_S: f64 = 0.01;
    const DIAG_PERIOD_S: f64 = 0.1;
    let (mut next_state_s, mut next_diag_s, mut next_cycle_s) = (0.0, 0.0, 0.0);
    // The real-time margin: each cycle's work against the step.
    let mut margin = Margin::default();
    // joint_states' publish instants over the last second, s.
    let mut state_sent: VecDeque<f64> = VecDeque::new();
    let mut state_skipped = 0u64;
    let mut bad_seen = [0u64; 5];
    // Samples taken in a cycle but numbered after its cutoff.
    let mut later: Vec<(u64, Msg)> = Vec::new();
    // A secure robot has at least one operator (its arguments say so).
    let secure = match &node.config().tls {
        None => String::new(),
        Some(_) => format!(
            "; mutual TLS over QUIC, commanded only by {}",
            node.config().operators.join(", ")
        ),
    };
    eprintln!(
        "robot: scene `{}`, node `robot` in {} (domain {}), listening on {}{}{secure}; Ctrl+C stops",
        robot.scene().name,
        node.config().namespace,
        node.config().domain,
        node.config().listen.join(", "),
        if node.config().connect.is_empty() {
            String::new()
        } else {
            format!(", connecting to {}", node.config().connect.join(", "))
        }
    );
    while !quit.load(Ordering::SeqCst) {
        let now_s = started.elapsed().as_secs_f64();
        let cycle = Instant::now();
        if exit_after_s.is_some_and(|e| now_s >= e) {
            break;
        }
        // Every command sample, merged across the topics in arrival order:
        // those numbered before `cutoff` are all in their queues; the later
        // ones taken with them wait for the next cycle.
        let cutoff = crate::link::arrivals();
        let mut arrived: Vec<(u64, Msg)> = std::mem::take(&mut later);
        arrived.extend(
            trajectories
                .take()
                .into_iter()
                .map(|r| (r.arrival, Msg::Command(Command::Trajectory(r.msg)))),
        );
        arrived.extend(
            enable
                .take()
                .into_iter()
                .map(|r| (r.arrival, Msg::Command(Command::Enable(r.msg.data)))),
        );
        arrived.extend(
            stop.take()
                .into_iter()
                .map(|r| (r.arrival, Msg::Command(Command::Stop))),
        );
        arrived.extend(
            reset
                .take()
                .into_iter()
                .map(|r| (r.arrival, Msg::Command(Command::Reset))),
        );
        arrived.extend(
            ping.take()
                .into_iter()
                .map(|r| (r.arrival, Msg::Ping(r.msg))),
        );
        arrived.sort_by_key(|(n, _)| *n);
        let keep = arrived.partition_point(|(n, _)| *n < cutoff);
        later = arrived.split_off(keep);
        for (_, m) in arrived {
            inbound.push(now_s, m);
        }
        // Undecodable samples, per topic, as events (rate-limited).
        let bad_now = [
            trajectories.bad_samples(),
            enable.bad_samples(),
            stop.bad_samples(),
            reset.bad_samples(),
            ping.bad_samples(),
        ];
        for (k, topic) in COMMAND_TOPIC_NAMES.iter().enumerate() {
            if bad_now[k] > bad_seen[k] {
                let text = format!(
                    "undecodable sample on `{topic}`: {} in all ({} new), dropped",
                    bad_now[k],
                    bad_now[k] - bad_seen[k]
                );
                if let Some(t) = limit.offer(&format!("undecodable_{topic}"), text, now_s) {
                    eprintln!("robot: {t}");
                    event(t);
                }
                bad_seen[k] = bad_now[k];
            }
        }
        robot.advance_to(now_s);
        let mut cmds = Vec::new();
        for m in inbound.due(now_s) {
            match m {
                Msg::Command(c) => cmds.push(c),
                Msg::Ping(h) => outbound_pongs.push(now_s, Msg::Ping(h)),
            }
        }
        if !cmds.is_empty() {
            for r in robot.on_commands(cmds, now_s) {
                if r.key == "accepted" {
                    event(r.text);
                } else if let Some(t) = limit.offer(&r.key, r.text, now_s) {
                    eprintln!("robot: {t}");
                    event(t);
                }
            }
        }
        for t in limit.flush(now_s) {
            event(t);
        }
        // Every change of state, and each watchdog trip, as an event.
        let (state, trips) = (robot.state(), robot.safety().watchdog_trips());
        if state != last_state || trips != last_trips {
            let why = match robot.fault() {
                _ if trips != last_trips => format!(" (watchdog trip {trips})"),
                Some(f) if state == crate::link::RobotState::Fault => {
                    eprintln!("robot: fault: {f}");
                    format!(": {f}")
                }
                _ => String::new(),
            };
            event(format!(
                "state {} → {}{why}",
                last_state.name(),
                state.name()
            ));
            (last_state, last_trips) = (state, trips);
        }
        for m in outbound_pongs.due(now_s) {
            if let Msg::Ping(h) = m {
                let _ = pong.put(&h);
            }
        }
        if now_s >= next_state_s {
            publish_state(&robot, &joint_states, &su_pose);
            state_sent.push_back(now_s);
            while state_sent.front().is_some_and(|t| now_s - t > 1.0) {
                state_sent.pop_front();
            }
            next_state_s += STATE_PERIOD_S;
            if next_state_s <= now_s {
                let missed = ((now_s - next_state_s) / STATE_PERIOD_S).floor() + 1.0;
                state_skipped += missed as u64;
                next_state_s += missed * STATE_PERIOD_S;
            }
        }
        if now_s >= next_diag_s {
            let mut d: DiagnosticArray = robot.diagnostics(now_s);
            margin.report(&mut d, step_s);
            let periods: VecDeque<f64> = state_sent
                .iter()
                .zip(state_sent.iter().skip(1))
                .map(|(a, b)| b - a)
                .collect();
            let subs = [
                (trajectories.dropped(), bad_now[0]),
                (enable.dropped(), bad_now[1]),
                (stop.dropped(), bad_now[2]),
                (reset.dropped(), bad_now[3]),
                (ping.dropped(), bad_now[4]),
            ];
            if let Some(st) = d.status.first_mut() {
                let mut kv = |key: String, value: String| {
                    st.values.push(crate::link::KeyValue { key, value })
                };
                kv("joint_states_hz".into(), state_sent.len().to_string());
                kv(
                    "joint_states_period_ms_p99".into(),
                    format!("{:.3}", percentile_of(&periods, 0.99) * 1e3),
                );
                kv("joint_states_skipped".into(), state_skipped.to_string());
                for (topic, (dropped, bad)) in COMMAND_TOPIC_NAMES.iter().zip(subs) {
                    kv(format!("undecodable_{topic}"), bad.to_string());
                    kv(format!("dropped_{topic}"), dropped.to_string());
                }
            }
            let _ = diagnostics.put(&d);
            next_diag_s += DIAG_PERIOD_S;
            if next_diag_s <= now_s {
                next_diag_s +=
                    ((now_s - next_diag_s) / DIAG_PERIOD_S).floor() * DIAG_PERIOD_S + DIAG_PERIOD_S;
            }
        }
        margin.see(cycle.elapsed().as_secs_f64(), now_s, step_s);
        next_cycle_s += step_s;
        let late_s = started.elapsed().as_secs_f64() - next_cycle_s;
        if late_s > step_s {
            // A whole step behind: skip the missed cycles (the plant catches up).
            next_cycle_s += (late_s / step_s).floor() * step_s;
        }
        let wake = started + Duration::from_secs_f64(next_cycle_s);
        if let Some(wait) = wake.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    robot.on_fault("stopped by the operator", started.elapsed().as_secs_f64());
    let _ = diagnostics.put(&robot.diagnostics(started.elapsed().as_secs_f64()));
    eprintln!("robot: stopped");
    Ok(())
}

/// The command topics in the order the loop reads their counters.
const COMMAND_TOPIC_NAMES: [&str; 5] = ["joint_trajectory", "enable", "stop", "reset", "ping"];

/// The robot loop's work per cycle over the last second (its p99 against
/// the step) and the cycles whose work overran the step, since the start.
#[derive(Default)]
struct Margin {
    recent_s: VecDeque<f64>,
    periods_s: VecDeque<f64>,
    last_start_s: Option<f64>,
    overruns: u64,
}

impl Margin {
    /// A cycle that began at `start_s` and worked `work_s`.
    fn see(&mut self, work_s: f64, start_s: f64, step_s: f64) {
        if work_s > step_s {
            self.overruns += 1;
        }
        let keep = (1.0 / step_s) as usize;
        self.recent_s.push_back(work_s);
        if self.recent_s.len() > keep {
            self.recent_s.pop_front();
        }
        if let Some(last) = self.last_start_s {
            self.periods_s.push_back(start_s - last);
            if self.periods_s.len() > keep {
                self.periods_s.pop_front();
            }
        }
        self.last_start_s = Some(start_s);
    }

    fn report(&self, d: &mut DiagnosticArray, step_s: f64) {
        let p99 = percentile_of(&self.recent_s, 0.99);
        if let Some(s) = d.status.first_mut() {
            for (key, value) in [
                ("cycle_work_ms_p99", format!("{:.3}", p99 * 1e3)),
                (
                    "cycle_period_ms_p99",
                    format!("{:.3}", percentile_of(&self.periods_s, 0.99) * 1e3),
                ),
                ("step_ms", format!("{:.3}", step_s * 1e3)),
                ("overruns", self.overruns.to_string()),
            ] {
                s.values.push(crate::link::KeyValue {
                    key: key.into(),
                    value,
                });
            }
        }
    }
}

/// The robot's joints and the SU's pose, stamped with the instant of its
/// latest step (ROS time).
fn publish_state(
    robot: &SimRobot,
    joint_states: &crate::link::Publisher,
    su_pose: &crate::link::Publisher,
) {
    let js: JointState = robot.joint_state(robot.time_s());
    let pose: PoseStamped = robot.su_pose(robot.time_s());
    let _ = joint_states.put(&js);
    let _ = su_pose.put(&pose);
}
