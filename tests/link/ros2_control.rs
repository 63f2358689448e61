//! `teleop --interface ros2_control` against a stand-in Jazzy
//! joint_trajectory_controller written on code the project did not write
//! (tests/interop/jtc_standin.py, on zenoh-ros2-sdk from PyPI, through
//! `acroboter router` as rmw_zenoh nodes meet): the stand-in refuses what
//! Jazzy refuses (an empty trajectory, a non-zero final velocity), accepts the
//! app's trajectory with the mapped joint names, and the stop trajectory the
//! app sends when the operator lets go (Ctrl+C mid-move) reaches it within
//! 100 ms and brings the stage to rest within 0.5 s, decelerating within the
//! joints' limits, as the stand-in's own 100 Hz joint states show; joint
//! states lost mid-move give the stop within 100 ms of the last one; and the
//! real viewer window (Xvfb) drives the stand-in with Space held, stops it
//! on the key's release, and on Ctrl+C sends one more stop and exits 130.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use crate::common;

use acroboter::link::{
    Duration as RosDuration, JointTrajectory, JointTrajectoryPoint, LinkConfig, Node,
    JOINT_TRAJECTORY,
};
use common::{acroboter, read_json, repo_path, temp_dir, Spawned};
use serde_json::Value;
use std::io::BufRead;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const JOINTS: [&str; 3] = ["stage_x_joint", "stage_y_joint", "winch_joint"];
/// The mapping's acceleration limit of every joint, m/s².
const ACCEL_MAX_MPS2: f64 = 3.0;

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn unix_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// A process killed when dropped.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

struct Router(Spawned);

impl Drop for Router {
    fn drop(&mut self) {
        let _ = self.0.child.kill();
        let _ = self.0.child.wait();
    }
}

/// The stand-in controller and its events (stdout JSON lines).
struct StandIn {
    _child: Killed,
    events: mpsc::Receiver<Value>,
    seen: Vec<Value>,
}

impl StandIn {
    fn start(port: u16, samples: &std::path::Path, start: [f64; 3], extra: &[&str]) -> StandIn {
        let mut child = Command::new("python3")
            .arg(repo_path("tests/interop/jtc_standin.py"))
            .args(["--router-port", &port.to_string()])
            .args(["--joints", &JOINTS.join(",")])
            .arg("--start")
            .arg(start.map(|x| x.to_string()).join(","))
            .args(["--seconds", "90", "--samples"])
            .arg(samples)
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("python3 runs the stand-in (pip install zenoh-ros2-sdk==0.1.8)");
        let out = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                match serde_json::from_str::<Value>(&line) {
                    Ok(v) => {
                        let _ = tx.send(v);
                    }
                    Err(_) => eprintln!("stand-in: {line}"),
                }
            }
        });
        StandIn {
            _child: Killed(child),
            events: rx,
            seen: Vec::new(),
        }
    }

    /// The next event (after those seen) that satisfies `ok`, within `secs`.
    fn wait(&mut self, secs: f64, what: &str, ok: impl Fn(&Value) -> bool) -> Value {
        let deadline = Instant::now() + Duration::from_secs_f64(secs);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.events.recv_timeout(left) {
                Ok(v) => {
                    self.seen.push(v.clone());
                    if ok(&v) {
                        return v;
                    }
                }
                Err(_) => panic!(
                    "no stand-in event `{what}` within {secs} s; seen {:#?}",
                    self.seen
                ),
            }
        }
    }
}

/// The stand-in's published states: (t, positions, velocities).
fn samples(path: &std::path::Path) -> Vec<(f64, Vec<f64>, Vec<f64>)> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str::<(f64, Vec<f64>, Vec<f64>)>(l).ok())
        .collect()
}

/// From `from_s` (Unix time) on the stand-in's states: the time to rest
/// (every joint under 1 mm/s), checked under 0.5 s; the largest
/// acceleration on the way (100 Hz differences), checked within the
/// mapping's limit; the rest at the point of `stop` (the stand-in's
/// `accepted` event of the stop trajectory).
fn braking(samples_path: &std::path::Path, from_s: f64, stop: &Value) -> (f64, f64) {
    std::thread::sleep(Duration::from_millis(700));
    let s = samples(samples_path);
    let rest = s
        .iter()
        .find(|(t, _, v)| *t > from_s && v.iter().all(|x| x.abs() < 1e-3))
        .unwrap_or_else(|| panic!("never at rest after {from_s}"));
    let time_to_rest_s = rest.0 - from_s;
    assert!(
        time_to_rest_s < 0.5,
        "at rest {time_to_rest_s} s after the cause"
    );
    let window: Vec<_> = s
        .iter()
        .filter(|(t, _, _)| *t > from_s - 0.05 && *t <= rest.0 + 0.05)
        .collect();
    let mut accel_max = 0.0f64;
    for w in window.windows(2) {
        let dt = w[1].0 - w[0].0;
        for k in 0..3 {
            accel_max = accel_max.max((w[1].2[k] - w[0].2[k]).abs() / dt);
        }
    }
    assert!(
        accel_max <= ACCEL_MAX_MPS2 * 1.05,
        "braking at {accel_max} m/s² against {ACCEL_MAX_MPS2}; the stop {stop:#?}; from the cause: {:#?}",
        window
            .iter()
            .map(|(t, _, v)| (t - from_s, v.clone()))
            .collect::<Vec<_>>()
    );
    let final_p = stop["final_positions"].as_array().unwrap();
    for k in 0..3 {
        let at = rest.1[k];
        assert!(
            (at - final_p[k].as_f64().unwrap()).abs() < 1e-6,
            "joint {} rests at {at}, not at the stop's point {final_p:?}",
            JOINTS[k]
        );
    }
    (time_to_rest_s, accel_max)
}

/// The test's program: one move across the room at up to 0.4 m/s, from
/// the SU 0.9 m under the winch point at (1.2, 1.2).
fn program(dir: &std::path::Path) -> std::path::PathBuf {
    let program = dir.join("stage.ron");
    std::fs::write(
        &program,
        "MoveProgram(name: \"stage\", start_m: (1.2, 1.2, -0.9), model: single, \
         moves: [(name: \"across\", target_m: (2.4, 1.6, -1.0), duration: Seconds(10.0))], \
         settle_s: 0.5)",
    )
    .unwrap();
    program
}

/// `teleop --interface ros2_control` of [`program`] through `endpoint`.
fn teleop(dir: &std::path::Path, endpoint: &str) -> Spawned {
    acroboter(["teleop"])
        .arg(program(dir))
        .args(["--plant", "single", "--yes", "--speed-max-mps", "0.4"])
        .args(["--interface", "ros2_control", "--ros2-control-map"])
        .arg(repo_path("assets/ros2_control/cartesian_stage.ron"))
        .args(["--connect", endpoint, "--out"])
        .arg(dir.join("out"))
        .spawn()
}

fn point(t_s: f64, p: [f64; 3], v: [f64; 3]) -> JointTrajectoryPoint {
    JointTrajectoryPoint {
        positions: p.to_vec(),
        velocities: v.to_vec(),
        accelerations: Vec::new(),
        effort: Vec::new(),
        time_from_start: RosDuration::from_s(t_s),
    }
}

#[test]
fn teleop_drives_a_stock_controller_by_the_mapping_and_its_stop_brings_the_stage_to_rest() {
    let dir = temp_dir();
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let _router =
        Router(acroboter(["router", "--listen", &endpoint, "--exit-after", "120"]).spawn());
    // The program's start, as the stage's joints: the SU hangs 0.9 m under
    // the winch point at (1.2, 1.2).
    let start = [1.2, 1.2, 0.9];
    let samples_path = dir.path().join("samples.jsonl");
    let mut standin = StandIn::start(port, &samples_path, start, &[]);
    standin.wait(60.0, "ready", |e| e["event"] == "ready");

    // What Jazzy refuses, straight from a node of the test: the stand-in
    // says why and keeps holding.
    let node = Node::open(LinkConfig {
        connect: vec![endpoint.clone()],
        namespace: "/".into(),
        node: "refused_sender".into(),
        ..LinkConfig::default()
    })
    .unwrap();
    let publisher = node
        .publisher(
            "joint_trajectory_controller/joint_trajectory",
            JOINT_TRAJECTORY,
        )
        .unwrap();
    let names: Vec<String> = JOINTS.map(String::from).to_vec();
    let bad = [
        (
            JointTrajectory {
                joint_names: names.clone(),
                ..JointTrajectory::default()
            },
            "Empty trajectory received.",
        ),
        (
            JointTrajectory {
                joint_names: names.clone(),
                points: vec![point(1.0, [1.3, 1.2, 0.9], [0.1, 0.0, 0.0])],
                ..JointTrajectory::default()
            },
            "is not zero",
        ),
    ];
    for (t, why) in &bad {
        // Sent until it arrives (the subscription may still be matching).
        let deadline = Instant::now() + Duration::from_secs(20);
        let got = loop {
            publisher.put(t).unwrap();
            let r = standin.events.recv_timeout(Duration::from_millis(300));
            if let Ok(v) = r {
                standin.seen.push(v.clone());
                if v["event"] == "rejected" {
                    break v;
                }
            }
            assert!(Instant::now() < deadline, "no refusal: {:#?}", standin.seen);
        };
        let reason = got["reason"].as_str().unwrap_or("");
        assert!(reason.contains(why), "{reason} (wanted {why})");
    }
    drop(publisher);
    drop(node);

    let out = dir.path().join("out");
    let mut teleop = teleop(dir.path(), &endpoint);
    let enabled = standin.wait(30.0, "the operator's enable", |e| {
        e["event"] == "enable" && e["data"] == true
    });
    let accepted = standin.wait(30.0, "the move accepted", |e| e["event"] == "accepted");
    assert_eq!(
        accepted["joints"],
        serde_json::json!(JOINTS),
        "the trajectory's joints are not the mapped ones: {accepted:#?}"
    );
    assert!(
        accepted["points"].as_u64().unwrap_or(0) > 100,
        "{accepted:#?}"
    );
    assert!(enabled["t"].as_f64() <= accepted["t"].as_f64());

    // Mid-move, at speed: the operator lets go (Ctrl+C).
    let deadline = Instant::now() + Duration::from_secs(15);
    let speed = loop {
        let s = samples(&samples_path);
        let v = s
            .last()
            .map_or(0.0, |(_, _, v)| v.iter().map(|x| x * x).sum::<f64>().sqrt());
        if v > 0.2 {
            break v;
        }
        assert!(Instant::now() < deadline, "the stage never reached 0.2 m/s");
        if let Ok(Some(status)) = teleop.child.try_wait() {
            panic!("teleop ended ({status}) before the stage moved");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let interrupted_s = unix_s();
    let pid = teleop.child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let stop = standin.wait(5.0, "the stop trajectory", |e| e["event"] == "accepted");
    // Enable's `false` goes out just before the stop trajectory.
    let is_release = |e: &Value| e["event"] == "enable" && e["data"] == false;
    let released = match standin.seen.iter().find(|e| is_release(e)) {
        Some(e) => e.clone(),
        None => standin.wait(5.0, "enable released", is_release),
    };
    let done = teleop.wait();
    assert_eq!(done.code(), Some(4), "teleop's exit on Ctrl+C");
    let report = read_json(&out.join("teleop.json"));

    // The stop trajectory: one point, zero velocity, within 100 ms.
    assert_eq!(stop["points"], 1, "{stop:#?}");
    assert_eq!(stop["joints"], serde_json::json!(JOINTS));
    assert_eq!(stop["final_velocities"], serde_json::json!([0.0, 0.0, 0.0]));
    let latency_s = stop["t"].as_f64().unwrap() - interrupted_s;
    assert!(
        latency_s < 0.1,
        "the stop arrived {latency_s} s after Ctrl+C"
    );
    assert!(released["t"].as_f64().unwrap() - interrupted_s < 0.1);
    let r = &report["stop"];
    assert_eq!(r["why"], "Ctrl+C", "{report:#?}");
    assert!(r["latency_ms"].as_f64().unwrap() < 100.0, "{report:#?}");
    assert!(
        r["time_to_rest_ms"].as_f64().is_some_and(|t| t < 500.0),
        "{report:#?}"
    );

    // At rest within 0.5 s on the stand-in's own states, braking within the
    // limits, where the stop trajectory put it.
    let (time_to_rest_s, accel_max) = braking(&samples_path, interrupted_s, &stop);
    println!(
        "ros2_control stop: from {speed:.3} m/s, the stop trajectory {:.1} ms after Ctrl+C \
         (the app's own figure {:.2} ms), at rest {:.0} ms after (the app saw {:.0} ms), \
         braking {:.3} s at up to {accel_max:.2} m/s²",
        latency_s * 1e3,
        r["latency_ms"].as_f64().unwrap(),
        time_to_rest_s * 1e3,
        r["time_to_rest_ms"].as_f64().unwrap(),
        r["braking_s"].as_f64().unwrap(),
    );
}

#[test]
fn joint_states_lost_mid_move_give_a_stop_trajectory_within_100_ms() {
    let dir = temp_dir();
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let _router =
        Router(acroboter(["router", "--listen", &endpoint, "--exit-after", "120"]).spawn());
    let samples_path = dir.path().join("samples.jsonl");
    // The stand-in's joint states stop at 0.2 m/s; the controller runs on.
    let mut standin = StandIn::start(
        port,
        &samples_path,
        [1.2, 1.2, 0.9],
        &["--mute-at-speed", "0.2"],
    );
    standin.wait(60.0, "ready", |e| e["event"] == "ready");
    let teleop = teleop(dir.path(), &endpoint);
    let moved = standin.wait(40.0, "the move accepted", |e| e["event"] == "accepted");
    assert_eq!(moved["joints"], serde_json::json!(JOINTS));
    let muted = standin.wait(20.0, "the joint states muted", |e| e["event"] == "muted");
    let muted_s = muted["t"].as_f64().unwrap();
    let stop = standin.wait(5.0, "the stop trajectory", |e| e["event"] == "accepted");
    let latency_s = stop["t"].as_f64().unwrap() - muted_s;
    assert!(
        latency_s < 0.1,
        "the stop arrived {latency_s} s after the last joint state"
    );
    assert_eq!(stop["points"], 1, "{stop:#?}");
    assert_eq!(stop["final_velocities"], serde_json::json!([0.0, 0.0, 0.0]));
    let done = teleop.wait();
    assert_eq!(done.code(), Some(4), "teleop's exit on a lost link");
    let report = read_json(&dir.path().join("out").join("teleop.json"));
    assert_eq!(report["stop"]["why"], "link lost", "{report:#?}");
    assert!(report["aborted"]
        .as_str()
        .unwrap_or("")
        .contains("link is lost"));
    let (time_to_rest_s, accel_max) = braking(&samples_path, muted_s, &stop);
    println!(
        "ros2_control link lost: the stop trajectory {:.1} ms after the last joint state, \
         at rest {:.0} ms after it, braking {:.3} s at up to {accel_max:.2} m/s²",
        latency_s * 1e3,
        time_to_rest_s * 1e3,
        report["stop"]["braking_s"].as_f64().unwrap_or(f64::NAN),
    );
}

/// The dump's link part.
fn link(s: &Value) -> &Value {
    &s["link"]
}

fn text<'a>(s: &'a Value, k: &str) -> &'a str {
    link(s)[k].as_str().unwrap_or("")
}

#[test]
fn the_viewer_drives_a_stock_controller_with_enable_held_and_stops_it_on_release() {
    use common::window::{f, wait_for, Display, ONE_AT_A_TIME};
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir();
    let d = dir.path();
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let _router =
        Router(acroboter(["router", "--listen", &endpoint, "--exit-after", "200"]).spawn());
    let samples_path = d.join("samples.jsonl");
    let mut standin = StandIn::start(port, &samples_path, [1.2, 1.2, 0.9], &[]);
    standin.wait(60.0, "ready", |e| e["event"] == "ready");
    let display = Display::start();
    let mut v = acroboter(["view", "--plant", "single", "--plan-model", "single"])
        .arg("--dump-state")
        .arg(d.join("state.json"))
        .args(["--interface", "ros2_control", "--ros2-control-map"])
        .arg(repo_path("assets/ros2_control/cartesian_stage.ron"))
        .args(["--connect", &endpoint, "--exit-after", "180", "--no-record"])
        .env("DISPLAY", &display.name)
        .runtime_dir_in(d)
        .env_remove("WAYLAND_DISPLAY")
        .spawn();
    // Found through its joint states, the SU under the winch point, the
    // ghost moved there; no stop sent yet.
    let s0 = wait_for(d, &mut v, 120, "the stage connected and measured", |s| {
        text(s, "state") == "connected"
            && link(s)["su_measured_m"].is_array()
            && f(s, "frames_3d") >= 3.0
            && s["target_window_px"].is_array()
    });
    let su = link(&s0)["su_measured_m"].clone();
    for (k, want) in [1.2, 1.2, -0.9].iter().enumerate() {
        assert!((su[k].as_f64().unwrap() - want).abs() < 1e-6, "{su}");
    }
    assert_eq!(link(&s0)["ros2_control_stops"], 0, "{s0:#?}");
    let s0 = wait_for(d, &mut v, 30, "the ghost at the stage", |s| {
        let (a, b) = (&s["su_m"], &link(s)["su_measured_m"]);
        (0..3)
            .map(|k| {
                (a[k].as_f64().unwrap_or(f64::NAN) - b[k].as_f64().unwrap_or(f64::NAN)).powi(2)
            })
            .sum::<f64>()
            .sqrt()
            < 0.012
    });

    // Space held: the enable reaches the robot's side; a dragged target is
    // sent with the controller's joint names.
    let id = display.xdotool(&["search", "--sync", "--name", "acroboter"]);
    let id = id.lines().next().unwrap_or_default().to_string();
    display.xdotool(&["windowfocus", "--sync", &id]);
    let p = &s0["target_window_px"];
    let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
    let at = |x: f64, y: f64| [x, y].map(|v| format!("{}", v.round() as i64));
    let q = at(x, y);
    display.xdotool(&["mousemove", &q[0], &q[1]]);
    display.xdotool(&["keydown", "space"]);
    wait_for(d, &mut v, 20, "enable held", |s| {
        link(s)["enable_held"] == true && text(s, "state") == "enabled"
    });
    standin.wait(10.0, "the operator's enable", |e| {
        e["event"] == "enable" && e["data"] == true
    });
    std::thread::sleep(Duration::from_millis(400));
    display.xdotool(&["mousedown", "1"]);
    std::thread::sleep(Duration::from_millis(300));
    for k in 1..=10 {
        let q = at(x + 20.0 * k as f64, y);
        display.xdotool(&["mousemove", &q[0], &q[1]]);
        std::thread::sleep(Duration::from_millis(120));
    }
    std::thread::sleep(Duration::from_millis(300));
    display.xdotool(&["mouseup", "1"]);
    let sent = wait_for(d, &mut v, 30, "the move sent", |s| {
        link(s)["moves_sent"].as_u64() == Some(1)
    });
    let moved = standin.wait(10.0, "the move accepted", |e| e["event"] == "accepted");
    assert_eq!(moved["joints"], serde_json::json!(JOINTS), "{moved:#?}");
    assert!(
        moved["points"].as_u64().unwrap_or(0) > 10,
        "{moved:#?} {sent:#?}"
    );

    // Released mid-move (half way through the move's time): enable's
    // `false` and the stop trajectory.
    let mid_s = moved["t"].as_f64().unwrap() + 0.5 * moved["duration_s"].as_f64().unwrap();
    std::thread::sleep(Duration::from_secs_f64((mid_s - unix_s()).max(0.0)));
    let released_s = unix_s();
    display.xdotool(&["keyup", "space"]);
    let stop = standin.wait(5.0, "the stop trajectory", |e| e["event"] == "accepted");
    assert_eq!(stop["points"], 1, "{stop:#?}");
    assert_eq!(stop["final_velocities"], serde_json::json!([0.0, 0.0, 0.0]));
    let window_s = stop["t"].as_f64().unwrap() - released_s;
    let s1 = wait_for(d, &mut v, 10, "the stop in the dump", |s| {
        link(s)["ros2_control_stops"].as_u64() >= Some(1)
    });
    let (why, after_ms) = (
        link(&s1)["ros2_control_last_stop"][0]
            .as_str()
            .unwrap_or("")
            .to_string(),
        link(&s1)["ros2_control_last_stop"][1]
            .as_f64()
            .unwrap_or(f64::NAN),
    );
    assert_eq!(why, "enable released", "{s1:#?}");
    assert!(after_ms < 100.0, "sent {after_ms} ms after the release");
    // The key's release reaches the app at the window's next frame (a
    // software renderer here), so the whole way is allowed one slow frame.
    assert!(
        window_s < 0.4,
        "the stop arrived {window_s} s after the key's release"
    );
    let (time_to_rest_s, accel_max) = braking(&samples_path, released_s, &stop);
    let speed_at_release = samples(&samples_path)
        .iter()
        .rfind(|(t, _, _)| *t <= released_s)
        .map_or(0.0, |(_, _, v)| v.iter().map(|x| x * x).sum::<f64>().sqrt());
    assert!(
        speed_at_release > 0.01,
        "the stage was not moving at the release ({speed_at_release} m/s): {moved:#?}"
    );
    println!(
        "ros2_control viewer: from {speed_at_release:.3} m/s, release to the stop at the \
         controller {:.1} ms (the app sent it {after_ms:.2} ms after it saw the release), at \
         rest {:.0} ms after the release, braking at up to {accel_max:.2} m/s²",
        window_s * 1e3,
        time_to_rest_s * 1e3
    );
    // Ctrl+C in the viewer's terminal: one more stop trajectory, then exit 130.
    let interrupted_s = unix_s();
    let pid = v.child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let last = standin.wait(5.0, "the stop trajectory on Ctrl+C", |e| {
        e["event"] == "accepted"
    });
    assert_eq!(last["points"], 1, "{last:#?}");
    assert!(
        last["t"].as_f64().unwrap() - interrupted_s < 0.1,
        "{last:#?}"
    );
    let deadline = Instant::now() + Duration::from_secs(10);
    let status = loop {
        if let Some(status) = v.child.try_wait().unwrap() {
            break status;
        }
        assert!(
            Instant::now() < deadline,
            "the viewer did not end on Ctrl+C"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(status.code(), Some(130), "the viewer's exit on Ctrl+C");
}
