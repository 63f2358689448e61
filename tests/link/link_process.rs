//! The robot link end to end: `acroboter robot` in its own process, and this
//! test (or `acroboter teleop`, or the independent Python peer) on the other
//! end, over loopback TCP with multicast scouting off.
//!
//! What must hold: a move sent with enable held is carried out; without
//! enable nothing moves; cutting enable mid-move stops the robot within the
//! watchdog plus its deceleration; stop is latched until reset; killing the
//! robot shows it gone and a restart is found again; injected latency shows
//! in the round trip; a peer we did not write moves the winch only while it
//! holds enable.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use crate::common;

use acroboter::inputs::{Model, MovePath, PlantKind, Scene};
use acroboter::link::{
    trajectory_from_plan, Bool, DiagnosticArray, Empty, JointState, JointTrajectory, LinkConfig,
    Node, Publisher, Subscription, BOOL, DIAGNOSTIC_ARRAY, EMPTY, JOINT_STATE, JOINT_TRAJECTORY,
};
use acroboter::planning::{self, PlanOptions};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::common::robot::{free_port, RobotProcess};

/// The robot on `port`, on the double plant.
fn robot(port: u16, extra: &[&str]) -> RobotProcess {
    RobotProcess::start_on(port, &[&["--plant", "double"], extra].concat())
}

/// This test's side of the link.
struct Peer {
    node: Node,
    enable: Publisher,
    trajectory: Publisher,
    stop: Publisher,
    reset: Publisher,
    joints: Subscription<JointState>,
    diagnostics: Subscription<DiagnosticArray>,
}

fn peer(port: u16) -> Peer {
    let node = Node::open(LinkConfig {
        listen: Vec::new(),
        connect: vec![format!("tcp/127.0.0.1:{port}")],
        domain: 0,
        namespace: "/acroboter".into(),
        node: "test_peer".into(),
        ..LinkConfig::default()
    })
    .expect("the peer opens");
    Peer {
        enable: node.publisher("enable", BOOL).unwrap(),
        trajectory: node
            .publisher("joint_trajectory", JOINT_TRAJECTORY)
            .unwrap(),
        stop: node.publisher("stop", EMPTY).unwrap(),
        reset: node.publisher("reset", EMPTY).unwrap(),
        joints: node.subscribe("joint_states", JOINT_STATE, 4096).unwrap(),
        diagnostics: node.subscribe("diagnostics", DIAGNOSTIC_ARRAY, 64).unwrap(),
        node,
    }
}

impl Peer {
    /// Wait until the robot's joint states arrive.
    fn wait_for_robot(&self) -> JointState {
        crate::common::robot::first_joint_state(&self.joints)
    }

    /// The robot's state from its newest diagnostics (waiting for one).
    fn state(&self) -> String {
        let t = Instant::now();
        loop {
            if let Some(d) = self.diagnostics.latest() {
                if let Some(kv) = d.msg.status[0].values.iter().find(|kv| kv.key == "state") {
                    return kv.value.clone();
                }
            }
            assert!(t.elapsed() < Duration::from_secs(5), "no diagnostics");
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Hold enable for `s` seconds at 50 Hz, returning the joint states seen.
    fn hold(&self, s: f64) -> Vec<JointState> {
        let t = Instant::now();
        let mut seen = Vec::new();
        while t.elapsed().as_secs_f64() < s {
            self.enable.put(&Bool { data: true }).unwrap();
            seen.extend(self.joints.take().into_iter().map(|r| r.msg));
            std::thread::sleep(Duration::from_millis(20));
        }
        seen
    }

    /// Joint states for `s` seconds, without enable.
    fn watch(&self, s: f64) -> Vec<JointState> {
        let t = Instant::now();
        let mut seen = Vec::new();
        while t.elapsed().as_secs_f64() < s {
            seen.extend(self.joints.take().into_iter().map(|r| r.msg));
            std::thread::sleep(Duration::from_millis(10));
        }
        seen
    }
}

/// A 3 s move of the SU from where the robot starts, as a trajectory.
fn a_move() -> JointTrajectory {
    let scene = Scene::prototype();
    let mut m = MovePath::from_waypoint_list("0.6,0.6,-0.9;0.9,0.7,-0.95").unwrap();
    m.waypoints[0].duration = acroboter::inputs::Duration::Seconds(3.0);
    let plan = planning::plan(&scene, &m, &PlanOptions::new(Model::Double)).unwrap();
    trajectory_from_plan(&scene, &plan, PlantKind::Double, 100.0)
}

/// A robot and a peer that held enable 0.2 s, sent [`a_move`] and held
/// enable `held_s` more into it.
fn moving(held_s: f64) -> (RobotProcess, Peer) {
    let port = free_port();
    let r = robot(port, &[]);
    let p = peer(port);
    let _ = p.wait_for_robot();
    p.hold(0.2);
    p.trajectory.put(&a_move()).unwrap();
    p.hold(held_s);
    (r, p)
}

fn value(js: &JointState, name: &str) -> (f64, f64) {
    let i = js.name.iter().position(|n| n == name).expect(name);
    (js.position[i], js.velocity[i])
}

#[test]
fn a_move_with_enable_held_is_carried_out_and_without_enable_nothing_moves() {
    let port = free_port();
    let _robot = robot(port, &[]);
    let p = peer(port);
    let start = p.wait_for_robot();
    // Without enable: refused, nothing moves.
    p.trajectory.put(&a_move()).unwrap();
    let idle = p.watch(1.0);
    for js in &idle {
        assert!((value(js, "cu_x").0 - value(&start, "cu_x").0).abs() < 1e-6);
    }
    assert_eq!(p.state(), "idle");
    // With enable held: carried out, to the target's CU.
    let traj = a_move();
    let goal = traj.points.last().unwrap().positions.clone();
    p.hold(0.2);
    p.trajectory.put(&traj).unwrap();
    let seen = p.hold(3.6);
    let last = seen.last().expect("joint states while moving");
    for (j, name) in traj.joint_names.iter().enumerate() {
        let (q, _) = value(last, name);
        assert!(
            (q - goal[j]).abs() < 1e-3,
            "{name}: {q} against {}",
            goal[j]
        );
    }
    assert!(matches!(p.state().as_str(), "enabled" | "moving"));
    // The robot reports its real-time margin: each cycle's work against its step.
    let d = loop {
        if let Some(r) = p.diagnostics.latest() {
            break r.msg;
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let get = |k: &str| -> f64 {
        d.status[0]
            .values
            .iter()
            .find(|kv| kv.key == k)
            .and_then(|kv| kv.value.parse().ok())
            .unwrap_or_else(|| panic!("no {k} in {d:?}"))
    };
    assert!(get("cycle_work_ms_p99").is_finite() && get("step_ms") == 1.0);
    assert!(get("overruns") >= 0.0);
}

#[test]
fn cutting_enable_mid_move_stops_within_the_watchdog_and_the_deceleration() {
    let (_robot, p) = moving(1.2); // mid-move: the CU is at speed
    let cut = Instant::now();
    let after = p.watch(1.5);
    let moving: Vec<f64> = after
        .iter()
        .map(|js| value(js, "cu_x").1.hypot(value(js, "cu_y").1))
        .collect();
    assert!(
        moving.first().is_some_and(|v| *v > 0.01),
        "not moving at the cut: {moving:?}"
    );
    // At rest within 200 ms watchdog + |v|/a (≤ 0.1 s here) + the link's lag.
    let rest = after
        .iter()
        .position(|js| value(js, "cu_x").1.hypot(value(js, "cu_y").1) < 1e-6)
        .expect("the CU came to rest");
    let at_rest_s = rest as f64 * 0.01;
    assert!(
        at_rest_s < 0.45,
        "at rest {at_rest_s} s after the cut ({:?})",
        cut.elapsed()
    );
    assert!(after[rest..]
        .iter()
        .all(|js| value(js, "cu_x").1.abs() < 1e-6));
    assert_eq!(p.state(), "tripped");
}

#[test]
fn stop_is_latched_until_reset() {
    let (_robot, p) = moving(0.5);
    p.stop.put(&Empty::default()).unwrap();
    p.hold(0.6);
    assert_eq!(p.state(), "stopped");
    // Still held, a new move: refused, the robot stays stopped.
    p.trajectory.put(&a_move()).unwrap();
    let held = p.hold(0.8);
    let v = held
        .last()
        .map(|js| value(js, "cu_x").1.abs())
        .unwrap_or(1.0);
    assert!(v < 1e-6, "moving while stopped: {v}");
    assert_eq!(p.state(), "stopped");
    // A reset while enable is held is refused; released, it clears.
    p.reset.put(&Empty::default()).unwrap();
    p.hold(0.3);
    assert_eq!(p.state(), "stopped");
    p.enable.put(&Bool { data: false }).unwrap();
    p.watch(0.3);
    p.reset.put(&Empty::default()).unwrap();
    p.watch(0.4);
    assert_eq!(p.state(), "idle");
    p.hold(0.4);
    assert_eq!(p.state(), "enabled");
}

#[test]
fn a_killed_robot_is_seen_gone_and_a_restarted_one_is_found_again() {
    let port = free_port();
    let r = robot(port, &[]);
    let p = peer(port);
    let watch = p.node.watch("robot").unwrap();
    let t = Instant::now();
    while !watch.alive() {
        assert!(
            t.elapsed() < Duration::from_secs(15),
            "the robot never appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(r);
    let t = Instant::now();
    while watch.alive() {
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "the killed robot still shows"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let _again = robot(port, &[]);
    let t = Instant::now();
    while !watch.alive() {
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "the restarted robot was not found"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = p.wait_for_robot();
}

#[test]
fn teleop_carries_out_a_program_and_injected_latency_shows_in_the_round_trip() {
    let dir = common::temp_dir();
    let program = dir.path().join("slow.ron");
    std::fs::write(
        &program,
        r#"MoveProgram(
    name: "slow",
    start_m: (0.6, 0.6, -0.9),
    model: double,
    moves: [
        (name: "out", target_m: (0.9, 0.7, -0.95), duration: Seconds(5.0), dwell_s: 0.3),
        (name: "back", target_m: (0.7, 0.6, -0.9), duration: Seconds(5.0)),
    ],
    settle_s: 0.5,
)"#,
    )
    .unwrap();
    for latency_ms in [0.0, 25.0] {
        let port = free_port();
        let _robot = robot(port, &["--latency-ms", &latency_ms.to_string()]);
        let out = dir.path().join(format!("out{latency_ms}"));
        let run = common::acroboter(["teleop", "--plant", "double", "--yes", "--robot"])
            .arg(format!("tcp/127.0.0.1:{port}"))
            .arg("--out")
            .arg(&out)
            .arg(&program)
            .run()
            .ok();
        let report = common::read_json(&out.join("teleop.json"));
        assert_eq!(report["moves_sent"], 2, "{}", run.stdout);
        assert!(report["aborted"].is_null(), "{report}");
        assert!(report["final_error_m"].as_f64().unwrap() < 0.01, "{report}");
        assert!(
            report["max_deviation_m"].as_f64().unwrap() < 0.05,
            "{report}"
        );
        check_teleop_recording(&out.join("teleop.mcap"), [0.7, 0.6, -0.9]);
        let p50 = report["rtt_p50_s"].as_f64().unwrap();
        if latency_ms == 0.0 {
            assert!(p50 < 0.02, "round trip {p50} s on loopback");
        } else {
            // Delayed each way: at least twice the latency.
            assert!(
                p50 >= 2.0 * latency_ms * 1e-3,
                "round trip {p50} s with {latency_ms} ms each way"
            );
        }
    }
}

#[test]
fn teleop_refuses_a_program_the_rehearsal_fails_or_too_fast_for_live_moves() {
    let port = free_port();
    // Too fast: the demo's automatic moves are faster than 0.25 m/s. Nothing
    // is sent and the robot is never needed (no robot is started here).
    let e = common::acroboter(["teleop", "assets/programs/demo.ron", "--yes", "--robot"])
        .arg(format!("tcp/127.0.0.1:{port}"))
        .run()
        .fails_with(1)
        .stderr;
    assert!(
        e.contains("live moves are limited to 0.25 m/s") && e.contains("nothing was sent"),
        "{e}"
    );
}

#[test]
fn an_independent_peer_moves_the_winch_only_while_it_holds_enable() {
    let port = free_port();
    let _robot = robot(port, &[]);
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let run = |enable: bool| -> serde_json::Value {
        let mut args = vec![
            concat!(env!("CARGO_MANIFEST_DIR"), "/tests/interop/ros2_peer.py").to_string(),
            "command".into(),
            "--connect".into(),
            endpoint.clone(),
            "--mc".into(),
            "0.5".into(),
        ];
        if enable {
            args.push("--enable".into());
        }
        let out = Command::new("python3")
            .args(&args)
            .output()
            .expect("python3");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let without = run(false);
    let (s, e) = (
        without["start"].as_f64().unwrap(),
        without["end"].as_f64().unwrap(),
    );
    assert!(
        (e - s).abs() < 1e-6,
        "the winch moved without enable: {without}"
    );
    // Hold enable: the winch goes to 0.5 m (from where it hangs).
    let with = run(true);
    let end = with["end"].as_f64().unwrap();
    assert!((end - 0.5).abs() < 0.01, "{with}");
}

/// `teleop --out`'s recording of a two-move program ending at `end_m`: every
/// live channel, the two trajectories sent, the plan's SU ending at the
/// target and the measured SU there; an independent reader (`mcap` +
/// `mcap-ros2-support`) decodes every message to the same counts and times.
fn check_teleop_recording(path: &std::path::Path, end_m: [f64; 3]) {
    use acroboter::link::PoseStamped;
    use acroboter::log::{Log, TOPICS};
    let log = Log::open(path).unwrap();
    assert!(log.broken().is_none(), "{:?}", log.broken());
    for t in TOPICS.iter().filter(|t| t.in_logs.live()) {
        let c = log.channel(t.name);
        assert!(c.is_some_and(|c| c.count > 0), "no {}", t.name);
    }
    assert_eq!(log.channel("/sent/joint_trajectory").unwrap().count, 2);
    let pose = |topic: &str| {
        let v = log.read::<PoseStamped>(topic).unwrap();
        let p = v.last().unwrap().1.pose.position;
        [p.x, p.y, p.z]
    };
    let gap = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
    assert!(
        gap(pose("/planned/su_pose"), end_m) < 1e-6,
        "the plan's SU does not end at the target"
    );
    assert!(
        gap(pose("/measured/su_pose"), end_m) < 0.01,
        "the measured SU is not at the target"
    );
    let meta = log.metadata_named("acroboter_live").unwrap();
    assert_eq!(meta["verdict"], "passed");
    assert_eq!(meta["program"], "slow");
    let json = path.with_extension("json");
    let out = Command::new("python3")
        .arg(common::repo_path("tests/interop/read_mcap.py"))
        .arg(path)
        .arg(&json)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "read_mcap.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs = common::read_json(&json);
    for c in log.channels() {
        let t = &theirs["topics"][&c.topic];
        assert_eq!(t["count"].as_u64(), Some(c.count as u64), "{}", c.topic);
        assert_eq!(t["first_ns"].as_u64(), Some(c.first_ns), "{}", c.topic);
        assert_eq!(t["monotonic"], true, "{}", c.topic);
    }
    let theirs_sent = &theirs["topics"]["/sent/joint_trajectory"]["values"];
    assert_eq!(theirs_sent[0]["joint_names"][2], "mc", "{theirs_sent}");
}

/// A live session's recording: whole, every channel monotonic, what was sent
/// equal to `sent`, the plan after it ending at `goal` for `mc`, the measured
/// state reaching it, the operator's and the robot's events in order.
fn check_live_recording(path: &std::path::Path, sent: &JointTrajectory, goal: f64) {
    use acroboter::link::PoseStamped;
    use acroboter::log::{Log, TOPICS};
    let log = Log::open(path).unwrap();
    assert!(log.broken().is_none(), "{:?}", log.broken());
    // No scene was given, nor the plan's SU (those are the viewer's and
    // teleop's, tested with them).
    let without = ["/scene", "/planned/su_pose"];
    for t in TOPICS
        .iter()
        .filter(|t| t.in_logs.live() && !without.contains(&t.name))
    {
        let c = log.channel(t.name).unwrap_or_else(|| {
            let names: Vec<&str> = log.channels().iter().map(|c| c.topic.as_str()).collect();
            panic!("no {} in {names:?}", t.name)
        });
        assert_eq!(c.type_name, t.type_name);
        assert!(c.count > 0, "{}", t.name);
        let raw = log.raw(t.name).unwrap();
        assert!(
            raw.windows(2).all(|w| w[0].0 <= w[1].0),
            "{} runs back in time",
            t.name
        );
    }
    let sent_log = log
        .read::<JointTrajectory>("/sent/joint_trajectory")
        .unwrap();
    assert_eq!(sent_log.len(), 1);
    assert_eq!(&sent_log[0].1, sent, "what was logged is not what was sent");
    let t_sent = sent_log[0].0;
    let planned = log.read::<JointState>("/planned/joint_states").unwrap();
    assert!(
        planned.iter().all(|(t, _)| *t >= t_sent),
        "a plan before anything was sent"
    );
    let k = |js: &JointState| js.name.iter().position(|n| n == "mc").unwrap();
    let (_, last_plan) = planned.last().unwrap();
    assert!((last_plan.position[k(last_plan)] - goal).abs() < 1e-9);
    let measured = log.read::<JointState>("/measured/joint_states").unwrap();
    assert!(measured.len() > 100, "{} measured", measured.len());
    let (_, last) = measured.last().unwrap();
    assert!((last.position[k(last)] - goal).abs() < 2e-3, "{last:?}");
    // Measured at 100 Hz: no gap over 0.2 s in the log.
    let gap = measured
        .windows(2)
        .map(|w| (w[1].0 - w[0].0) as f64 * 1e-9)
        .fold(0.0, f64::max);
    assert!(gap < 0.2, "a gap of {gap} s in /measured/joint_states");
    assert!(!log
        .read::<PoseStamped>("/measured/su_pose")
        .unwrap()
        .is_empty());
    assert!(!log
        .read::<DiagnosticArray>("/diagnostics")
        .unwrap()
        .is_empty());
    let events = common::log_events(&log);
    let mut at = 0;
    for want in [
        "operator: enable held",
        "operator: trajectory 1 sent",
        "robot: trajectory accepted",
        "operator: enable released",
    ] {
        let i = events[at..]
            .iter()
            .position(|e| e.starts_with(want))
            .unwrap_or_else(|| panic!("no `{want}` after event {at} in {events:#?}"));
        at += i + 1;
    }
    let meta = log.metadata_named("acroboter_live").unwrap();
    assert_eq!(meta["trajectories_sent"], "1");
    assert_eq!(meta["kind"], "live");
}

/// Wait (at most `secs`) until the client's status satisfies `ok`.
fn until(
    client: &acroboter::apps::live::RobotClient,
    secs: f64,
    what: &str,
    ok: impl Fn(&acroboter::apps::live::LinkStatus) -> bool,
) -> acroboter::apps::live::LinkStatus {
    let t = Instant::now();
    loop {
        let s = client.status();
        if ok(&s) {
            return s;
        }
        assert!(
            t.elapsed().as_secs_f64() < secs,
            "{what} not within {secs} s: {s:#?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn the_operators_client_holds_enable_sends_stops_latched_resets_and_survives_the_robot() {
    use acroboter::apps::live::{LinkState, RobotClient, SendRefused};
    let port = free_port();
    let r = robot(port, &[]);
    let client = RobotClient::start(LinkConfig {
        listen: Vec::new(),
        connect: vec![format!("tcp/127.0.0.1:{port}")],
        domain: 0,
        namespace: "/acroboter".into(),
        node: "test_operator".into(),
        ..LinkConfig::default()
    });
    let s0 = until(&client, 15.0, "connected with joint states", |s| {
        s.state == LinkState::Connected && s.measured.is_some() && s.rtt_p50_s.is_some()
    });
    let mc0 = s0.measured.as_ref().unwrap().joint("mc").unwrap();
    // The session recorded from here until enable is released.
    let dir = tempfile::tempdir().unwrap();
    let rec_path = dir.path().join("rec").join("live.mcap");
    client.record(Some((rec_path.clone(), None)));
    until(&client, 3.0, "recording", |s| {
        s.recording
            .as_ref()
            .is_some_and(|r| r.active && r.messages > 10)
    });
    assert!(
        !rec_path.exists(),
        "the recording is in place before it is whole"
    );
    // Not enabled: the client refuses to send.
    assert_eq!(client.send(a_move(), None), Err(SendRefused::NotEnabled));
    // Held: the robot is enabled, the move is sent and carried out.
    client.set_enable(true);
    until(&client, 3.0, "enabled", |s| s.state == LinkState::Enabled);
    let traj = a_move();
    let k = traj.joint_names.iter().position(|n| n == "mc").unwrap();
    let goal = traj.points.last().unwrap().positions[k];
    client.send(traj, None).unwrap();
    let s1 = until(&client, 8.0, "the winch at the move's end", |s| {
        s.measured
            .as_ref()
            .and_then(|m| m.joint("mc"))
            .is_some_and(|mc| (mc - goal).abs() < 1e-3)
            && s.robot_state.as_deref() == Some("enabled")
    });
    assert!(
        (goal - mc0).abs() > 1e-3,
        "the move does not move the winch"
    );
    assert_eq!(s1.trajectories_sent, 1);
    // The robot told what happened, on `events`.
    for want in [
        "state idle → enabled",
        "trajectory accepted",
        "state enabled → moving",
        "state moving → enabled",
    ] {
        assert!(
            s1.events.iter().any(|e| e.contains(want)),
            "no event `{want}` in {:?}",
            s1.events
        );
    }
    // Released: one false, the robot idle.
    client.set_enable(false);
    until(&client, 3.0, "idle after release", |s| {
        s.state == LinkState::Connected && s.robot_state.as_deref() == Some("idle")
    });
    client.record(None);
    let done = until(&client, 5.0, "the recording closed", |s| {
        s.recording.as_ref().is_some_and(|r| !r.active)
    });
    let done = done.recording.unwrap();
    assert_eq!(done.error, None);
    assert_eq!(done.path, rec_path);
    check_live_recording(&rec_path, &a_move(), goal);
    // Stop latches: enable and sends are refused until reset; reset needs
    // enable released.
    client.stop();
    until(&client, 3.0, "stopped", |s| {
        s.state == LinkState::Stopped && s.robot_state.as_deref() == Some("stopped")
    });
    client.set_enable(true);
    assert!(!client.enable_held(), "enable while latched");
    assert_eq!(client.send(a_move(), None), Err(SendRefused::Latched));
    // Reset is sent only with the operator's enable released.
    assert_eq!(client.reset(), Err(SendRefused::EnableHeld));
    client.set_enable(false);
    client.reset().unwrap();
    until(&client, 3.0, "reset", |s| {
        s.state == LinkState::Connected && s.robot_state.as_deref() == Some("idle")
    });
    client.set_enable(true);
    assert_eq!(client.reset(), Err(SendRefused::EnableHeld));
    client.set_enable(false);
    // The robot killed: disconnected, sends refused; restarted: found again.
    drop(r);
    until(&client, 10.0, "disconnected", |s| {
        s.state == LinkState::Disconnected
    });
    client.set_enable(true);
    assert_eq!(
        client.send(a_move(), None),
        Err(SendRefused::NotConnected("disconnected"))
    );
    client.set_enable(false);
    let _again = robot(port, &[]);
    until(&client, 20.0, "found again", |s| {
        s.state == LinkState::Connected && s.state_age_s < 0.5
    });
}
