//! A live session over QUIC with mutual authentication, kept up: `acroboter
//! robot` on `quic/127.0.0.1:PORT` (only `operator` may command it) and
//! `acroboter teleop` run again and again against it, each run sending a
//! program that moves the SU out and back with enable held, while an
//! observer (another certificate from the CA) reads the robot's joint states.
//!
//! What must hold, for the whole session: every teleop run carries out both
//! moves and stops for no reason (no link loss, no watchdog); the observer
//! misses no joint state (the attachments' sequence numbers have no gap); the
//! robot's liveliness token never goes away; the robot counts no watchdog
//! trip and no rejected trajectory. Two minutes here; thirty behind
//! `--ignored` (`cargo test --release --test link_quic_soak -- --ignored
//! --nocapture`), which prints the same summary line.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod secure_pki;

use acroboter::link::{
    DiagnosticArray, JointState, LinkConfig, Node, DIAGNOSTIC_ARRAY, JOINT_STATE,
};
use secure_pki::{free_port, Pki};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The robot process; killed when dropped.
struct Robot(Child);

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

const PROGRAM: &str = r#"MoveProgram(
    name: "back_and_forth",
    start_m: (0.6, 0.6, -0.9),
    model: double,
    moves: [
        (name: "out", target_m: (0.9, 0.7, -0.95), duration: Seconds(4.0), dwell_s: 0.3),
        (name: "back", target_m: (0.6, 0.6, -0.9), duration: Seconds(4.0)),
    ],
    settle_s: 0.5,
)"#;

/// What the soak measured.
#[derive(Debug, Default)]
struct Soak {
    seconds: f64,
    runs: u64,
    moves: u64,
    failed_runs: Vec<String>,
    joint_states: u64,
    gaps: u64,
    token_changes: u64,
    watchdog_trips: String,
    rejected: String,
    pings: u64,
    rtt_p99_max_s: f64,
}

impl Soak {
    fn drops(&self) -> u64 {
        self.failed_runs.len() as u64
            + self.gaps
            + self.token_changes.saturating_sub(1)
            + u64::from(self.watchdog_trips != "0")
    }
}

fn diag(d: &DiagnosticArray, key: &str) -> String {
    d.status[0]
        .values
        .iter()
        .find(|kv| kv.key == key)
        .map(|kv| kv.value.clone())
        .unwrap_or_else(|| panic!("no {key} in the diagnostics"))
}

fn soak(seconds: f64) -> Soak {
    let pki = Pki::new();
    let port = free_port();
    let endpoint = format!("quic/127.0.0.1:{port}");
    std::fs::write(pki.path("program.ron"), PROGRAM).unwrap();
    let log = std::fs::File::create(pki.path("robot.log")).unwrap();
    let _robot = Robot(
        Command::new(env!("CARGO_BIN_EXE_acroboter"))
            .args(["robot", "--plant", "double", "--operator", "operator"])
            .arg("--exit-after")
            .arg(format!("{}", seconds + 300.0))
            .arg("--listen")
            .arg(&endpoint)
            .args(pki.flags("robot"))
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .expect("the robot starts"),
    );
    let observer = Node::open(LinkConfig {
        connect: vec![endpoint.clone()],
        node: "soak_observer".into(),
        tls: Some(pki.files("observer")),
        ..LinkConfig::default()
    })
    .unwrap();
    let joints = observer
        .subscribe::<JointState>("joint_states", JOINT_STATE, 1 << 16)
        .unwrap();
    let diagnostics = observer
        .subscribe::<DiagnosticArray>("diagnostics", DIAGNOSTIC_ARRAY, 64)
        .unwrap();
    let watch = observer.watch("robot").unwrap();
    let t = Instant::now();
    while !watch.alive() || joints.take().is_empty() {
        assert!(t.elapsed() < Duration::from_secs(20), "the robot is not up");
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut s = Soak::default();
    let mut last_seq: Option<i64> = None;
    let mut count = |s: &mut Soak| {
        for r in joints.take() {
            s.joint_states += 1;
            let Some(a) = r.attachment else {
                s.gaps += 1;
                continue;
            };
            if let Some(prev) = last_seq {
                s.gaps += (a.sequence_number - prev - 1).max(0) as u64;
            }
            last_seq = Some(a.sequence_number);
        }
    };
    let started = Instant::now();
    while started.elapsed().as_secs_f64() < seconds {
        let out = pki.path(&format!("run{}", s.runs));
        let run = Command::new(env!("CARGO_BIN_EXE_acroboter"))
            .args(["teleop", "--plant", "double", "--yes", "--robot"])
            .arg(&endpoint)
            .args(pki.flags("operator"))
            .arg("--out")
            .arg(&out)
            .arg(pki.path("program.ron"))
            .stdin(Stdio::null())
            .output()
            .unwrap();
        s.runs += 1;
        let report: serde_json::Value = std::fs::read_to_string(out.join("teleop.json"))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or_default();
        let sent = report["moves_sent"].as_u64().unwrap_or(0);
        s.moves += sent;
        s.pings += report["pings"].as_u64().unwrap_or(0);
        s.rtt_p99_max_s = s
            .rtt_p99_max_s
            .max(report["rtt_p99_s"].as_f64().unwrap_or(0.0));
        if !run.status.success() || sent != 2 || !report["aborted"].is_null() {
            s.failed_runs.push(format!(
                "run {}: {}, {sent} moves sent, aborted {}: {}",
                s.runs,
                run.status,
                report["aborted"],
                String::from_utf8_lossy(&run.stderr).trim()
            ));
        }
        count(&mut s);
    }
    s.seconds = started.elapsed().as_secs_f64();
    std::thread::sleep(Duration::from_millis(300));
    count(&mut s);
    s.token_changes = watch.changes();
    let _ = diagnostics.take();
    let t = Instant::now();
    let d = loop {
        if let Some(d) = diagnostics.latest() {
            break d.msg;
        }
        assert!(t.elapsed() < Duration::from_secs(5), "no diagnostics");
        std::thread::sleep(Duration::from_millis(20));
    };
    s.watchdog_trips = diag(&d, "watchdog_trips");
    s.rejected = diag(&d, "rejected_trajectories");
    println!(
        "quic soak: {:.0} s, {} teleop runs, {} moves, {} pings (round trip p99 at most {:.2} ms), {} joint states read by an observer: {} drops ({} failed runs, {} sequence gaps, robot token changes {}, watchdog trips {}, rejected trajectories {})",
        s.seconds,
        s.runs,
        s.moves,
        s.pings,
        s.rtt_p99_max_s * 1e3,
        s.joint_states,
        s.drops(),
        s.failed_runs.len(),
        s.gaps,
        s.token_changes,
        s.watchdog_trips,
        s.rejected
    );
    s
}

fn check(s: &Soak) {
    assert!(s.failed_runs.is_empty(), "{:#?}", s.failed_runs);
    assert!(s.runs >= 2 && s.moves == 2 * s.runs, "{s:?}");
    assert_eq!(s.gaps, 0, "{s:?}");
    assert_eq!(s.token_changes, 1, "{s:?}");
    assert_eq!(s.watchdog_trips, "0", "{s:?}");
    assert_eq!(s.rejected, "0", "{s:?}");
    // 100 Hz joint states, give or take the start and the end.
    assert!(
        s.joint_states as f64 > 90.0 * s.seconds,
        "{} joint states in {:.0} s",
        s.joint_states,
        s.seconds
    );
    assert_eq!(s.drops(), 0, "{s:?}");
}

#[test]
fn two_minutes_of_teleop_over_quic_with_mutual_authentication_drop_nothing() {
    check(&soak(120.0));
}

#[test]
#[ignore = "30 minutes: run with --ignored"]
fn thirty_minutes_of_teleop_over_quic_with_mutual_authentication_drop_nothing() {
    check(&soak(1800.0));
}
