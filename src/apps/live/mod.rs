//! Live work on the robot link: the simulated robot's real-time loop
//! ([`serve_robot`]) and the headless teleoperation of a program
//! ([`teleop`]), and the app's end of the link for an operator at a window
//! ([`RobotClient`]). The viewer's live mode and the tests use the same pieces.
//!
//! How the robot runs: one loop at the plant's step (1 kHz by default)
//! against the wall clock. Each cycle it takes what arrived (a trajectory,
//! enable, stop, reset, ping), passes it through the injected link faults
//! (latency, jitter, loss: a delay queue and a seeded random source), hands it
//! to the [`crate::link::SimRobot`] (whose safety rules decide), advances the
//! plant to now, and publishes `joint_states` and `su_pose` at 100 Hz,
//! `diagnostics` at 10 Hz, a `pong` for every `ping` (through the same
//! faults, so the round trip shows them), and `events` (`std_msgs/String`):
//! each change of state (with watchdog trips), each trajectory accepted or
//! refused (with the reason) and each reset refused. Ctrl+C ends it cleanly: the last
//! diagnostics say `stopped by the operator` and the session closes.

mod client;
mod link_state;
mod recording;
pub mod ros2_control;
mod teleop;

pub use client::*;
pub use recording::*;
pub use teleop::*;

use crate::inputs::Scene;
use crate::link::{
    Bool, DiagnosticArray, Empty, Header, JointState, JointTrajectory, LinkConfig, Node,
    PoseStamped, RobotOptions, SimRobot, StringMsg, BOOL, DIAGNOSTIC_ARRAY, EMPTY, HEADER,
    JOINT_STATE, JOINT_TRAJECTORY, POSE_STAMPED, STRING,
};
use std::collections::VecDeque;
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
    Trajectory(JointTrajectory),
    Enable(bool),
    Stop,
    Reset,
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
    let mut last_state = robot.state();
    let mut last_trips = robot.safety().watchdog_trips();
    let quit = Arc::new(AtomicBool::new(false));
    let q = quit.clone();
    // A second handler (a test starting two robots in one process) is not an error.
    let _ = ctrlc::set_handler(move || q.store(true, Ordering::SeqCst));
    let step_s = robot.step_s();
    let started = Instant::now();
    let mut inbound = Delay::new(faults);
    let mut outbound_pongs = Delay::new(Faults {
        seed: faults.seed.wrapping_add(1),
        ..faults
    });
    let (mut next_state_s, mut next_diag_s) = (0.0, 0.0);
    // The real-time margin: each cycle's work against the step.
    let mut margin = Margin::default();
    let secure = match (&node.config().tls, node.config().operators.as_slice()) {
        (None, _) => String::new(),
        (Some(_), []) => {
            "; TLS with mutual authentication, any certificate from the CA may command".into()
        }
        (Some(_), ops) => format!(
            "; TLS with mutual authentication, commanded only by {}",
            ops.join(", ")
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
        for r in trajectories.take() {
            inbound.push(now_s, Msg::Trajectory(r.msg));
        }
        for r in enable.take() {
            inbound.push(now_s, Msg::Enable(r.msg.data));
        }
        for _ in stop.take() {
            inbound.push(now_s, Msg::Stop);
        }
        for _ in reset.take() {
            inbound.push(now_s, Msg::Reset);
        }
        for r in ping.take() {
            inbound.push(now_s, Msg::Ping(r.msg));
        }
        robot.advance_to(now_s);
        for m in inbound.due(now_s) {
            match m {
                Msg::Trajectory(t) => match robot.on_trajectory(&t, now_s) {
                    Ok(()) => event(format!(
                        "trajectory accepted: {} joint(s), {} point(s), {:.3} s",
                        t.joint_names.len(),
                        t.points.len(),
                        t.points.last().map_or(0.0, |p| p.time_from_start.as_s())
                    )),
                    Err(e) => {
                        eprintln!("robot: {e}");
                        event(format!("trajectory refused: {e}"));
                    }
                },
                Msg::Enable(on) => robot.on_enable(on, now_s),
                Msg::Stop => robot.on_stop(now_s),
                Msg::Reset => {
                    if let Err(e) = robot.on_reset(now_s) {
                        eprintln!("robot: reset refused: {e}");
                        event(format!("reset refused: {e}"));
                    }
                }
                Msg::Ping(h) => outbound_pongs.push(now_s, Msg::Ping(h)),
            }
        }
        // Every change of state, and each watchdog trip, as an event.
        let (state, trips) = (robot.state(), robot.safety().watchdog_trips());
        if state != last_state || trips != last_trips {
            let why = if trips != last_trips {
                format!(" (watchdog trip {trips})")
            } else {
                String::new()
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
            publish_state(&robot, now_s, &joint_states, &su_pose);
            next_state_s = now_s + 0.01;
        }
        if now_s >= next_diag_s {
            let mut d: DiagnosticArray = robot.diagnostics(now_s);
            margin.report(&mut d, step_s);
            let _ = diagnostics.put(&d);
            next_diag_s = now_s + 0.1;
        }
        margin.see(cycle.elapsed().as_secs_f64(), step_s);
        let wake = started + Duration::from_secs_f64(now_s + step_s);
        if let Some(wait) = wake.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    robot.on_fault("stopped by the operator", started.elapsed().as_secs_f64());
    let _ = diagnostics.put(&robot.diagnostics(started.elapsed().as_secs_f64()));
    eprintln!("robot: stopped");
    Ok(())
}

/// The robot loop's work per cycle over the last second (its p99 against
/// the step) and the cycles whose work overran the step, since the start.
#[derive(Default)]
struct Margin {
    recent_s: VecDeque<f64>,
    overruns: u64,
}

impl Margin {
    fn see(&mut self, work_s: f64, step_s: f64) {
        if work_s > step_s {
            self.overruns += 1;
        }
        self.recent_s.push_back(work_s);
        if self.recent_s.len() as f64 > 1.0 / step_s {
            self.recent_s.pop_front();
        }
    }

    fn report(&self, d: &mut DiagnosticArray, step_s: f64) {
        let mut v: Vec<f64> = self.recent_s.iter().copied().collect();
        v.sort_by(f64::total_cmp);
        let p99 = v
            .get(((v.len().max(1) - 1) as f64 * 0.99).round() as usize)
            .copied()
            .unwrap_or(0.0);
        if let Some(s) = d.status.first_mut() {
            for (key, value) in [
                ("cycle_work_ms_p99", format!("{:.3}", p99 * 1e3)),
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

fn publish_state(
    robot: &SimRobot,
    now_s: f64,
    joint_states: &crate::link::Publisher,
    su_pose: &crate::link::Publisher,
) {
    let js: JointState = robot.joint_state(now_s);
    let pose: PoseStamped = robot.su_pose(now_s);
    let _ = joint_states.put(&js);
    let _ = su_pose.put(&pose);
}
