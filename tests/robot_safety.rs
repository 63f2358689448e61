//! The robot stays safe with any peer on its keys: `acroboter robot` in its
//! own process against an independent Python peer (eclipse-zenoh + rosbags'
//! CDR, tests/interop/hostile_peer.py) that publishes on the robot's own
//! command keys.
//!
//! What must hold: a stop sent 0.1 ms or 0 ms after a reset is never lost
//! (200 trials each); far first points, a 3 m jump in 1 ms, the winch +2 m in
//! 10 ms, a final velocity of 1 m/s and a replacing trajectory reversing
//! mid-move are each refused with the reason on `events`, or carried out
//! with every joint's speed and acceleration between consecutive
//! `joint_states` samples within its limit; a trajectory stamped with the
//! peer's now() moves the winch and one stamped in the past is refused; the
//! stamps are ROS time; `joint_states` comes at 100 Hz; after a stop and a
//! reset with enable streamed, nothing moves until a release and a press;
//! undecodable samples are counted per topic and reported as events.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use std::process::Command;
use std::sync::Mutex;

/// One robot and one peer at a time: the rates and latencies measured are
/// the robot's, not those of six others sharing the cores.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

mod common;
use common::robot::RobotProcess as Robot;

fn robot(extra: &[&str]) -> Robot {
    Robot::start(extra)
}

/// Run the peer's `mode` against `r` with `args`: its JSON report.
fn peer(r: &Robot, mode: &str, args: &[&str]) -> serde_json::Value {
    let out = Command::new("python3")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/interop/hostile_peer.py"
        ))
        .args([mode, "--connect", &r.endpoint])
        .args(args)
        .output()
        .expect("python3");
    assert!(
        out.status.success(),
        "{mode}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{mode}: {e}: {}", String::from_utf8_lossy(&out.stdout)));
    assert!(v.get("error").is_none(), "{mode}: {v}");
    v
}

/// The prototype's limits: the stage's axes, the winches (m/s, m/s²).
const STAGE: (f64, f64) = (1.0, 3.0);
const WINCH: (f64, f64) = (0.5, 3.0);

#[test]
fn a_stop_right_after_a_reset_is_never_lost() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&[]);
    for gap in ["0.1", "0"] {
        let v = peer(&r, "order", &["--trials", "200", "--gap-ms", gap]);
        eprintln!("gap {gap} ms: {v}");
        assert_eq!(v["pongs_missing"], 0, "{v}");
        assert_eq!(v["ends"], 200, "{v}");
        assert_eq!(v["lost"].as_array().unwrap().len(), 0, "stops lost: {v}");
        assert_eq!(v["final_state"], "stopped", "{v}");
        // Enable streamed with a move afterwards: refused, nothing moved.
        assert!(v["trajectory_refused"].as_bool().unwrap(), "{v}");
        assert_eq!(v["moved_m"].as_f64().unwrap(), 0.0, "{v}");
    }
}

/// The motion case `case`: refused with its reason, or carried out within
/// the limits on every pair of consecutive joint_states samples. Whether it
/// was refused.
fn motion(r: &Robot, case: &str, reason: &[&str]) -> serde_json::Value {
    let v = peer(r, "motion", &["--case", case]);
    eprintln!(
        "{case}: refused {} accepted {} seen {}",
        v["refused"], v["accepted"], v["seen"]
    );
    assert!(
        v["samples"].as_u64().unwrap() > 250,
        "{case}: joint_states at full rate: {v}"
    );
    for (joint, lim) in [
        ("cu_x", STAGE),
        ("cu_y", STAGE),
        ("mc", WINCH),
        ("link", WINCH),
    ] {
        let seen = &v["seen"][joint];
        let (speed, accel) = (
            seen["speed"].as_f64().unwrap(),
            seen["accel"].as_f64().unwrap(),
        );
        assert!(
            speed <= lim.0 * (1.0 + 1e-6),
            "{case}: {joint} at {speed} m/s: {v}"
        );
        assert!(
            accel <= lim.1 * (1.0 + 1e-6),
            "{case}: {joint} at {accel} m/s²: {v}"
        );
    }
    let refused: Vec<&str> = v["refused"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    for want in reason {
        assert!(
            refused.iter().any(|e| e.contains(want)),
            "{case}: no refusal with `{want}` in {refused:?}"
        );
    }
    v
}

#[test]
fn motions_beyond_the_limits_are_refused_with_the_reason_or_kept_within_them() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&[]);
    let far0 = motion(
        &r,
        "far0",
        &[
            "(jump): joint `cu_x`",
            "3.0000 m from the commanded position",
        ],
    );
    assert_eq!(far0["moved_m"]["cu_x"].as_f64().unwrap(), 0.0);
    let far05 = motion(
        &r,
        "far05",
        &[
            "(speed_limit): joint `cu_x`: speed 9.0000 m/s at 0.2500 s",
            "over its limit 1.0000 m/s",
        ],
    );
    assert_eq!(far05["moved_m"]["cu_x"].as_f64().unwrap(), 0.0);
    motion(&r, "jump3m", &["(speed_limit): joint `cu_x`"]);
    motion(&r, "winch2m", &["joint `mc`"]);
    motion(
        &r,
        "finalvel",
        &["(final_velocity): joint `cu_x`", "velocity 1 m/s"],
    );
    // Reversing mid-move: at once is refused, the one within the limits is
    // carried out (both joined from where the robot is).
    let rep = motion(&r, "replace", &["joint `cu_x`"]);
    assert_eq!(rep["accepted"].as_array().unwrap().len(), 2, "{rep}");
}

#[test]
fn with_the_flag_a_final_velocity_is_braked_within_the_limits() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&["--allow-nonzero-final-velocity"]);
    let v = motion(&r, "finalvel", &[]);
    assert_eq!(v["refused"].as_array().unwrap().len(), 0, "{v}");
    assert_eq!(v["accepted"].as_array().unwrap().len(), 1, "{v}");
    // It went past the last point (0.3 m) while braking.
    let moved = v["moved_m"]["cu_x"].as_f64().unwrap();
    assert!(moved > 0.3 && moved < 0.6, "{v}");
}

#[test]
fn stamps_are_ros_time_and_a_trajectory_stamped_now_moves_the_winch() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&[]);
    let v = peer(&r, "stamped", &[]);
    eprintln!("{v}");
    // joint_states stamped on the peer's clock (receipt minus stamp).
    assert!(v["stamp_skew_ms"].as_f64().unwrap() < 50.0, "{v}");
    let (m0, m1) = (
        v["mc_start"].as_f64().unwrap(),
        v["mc_after_now"].as_f64().unwrap(),
    );
    assert!(
        ((m1 - m0) - 0.05).abs() < 1e-6,
        "the winch moved {} m: {v}",
        m1 - m0
    );
    assert_eq!(v["mc_after_past"], v["mc_after_now"], "{v}");
    assert_eq!(v["refused_past"].as_array().unwrap().len(), 1, "{v}");
}

#[test]
fn joint_states_come_at_100_hz() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&[]);
    let v = peer(&r, "rate", &["--seconds", "3"]);
    eprintln!("{v}");
    let hz = v["hz"].as_f64().unwrap();
    assert!(hz >= 99.0, "{hz} Hz: {v}");
    let stamp_hz = v["stamp_hz"].as_f64().unwrap();
    assert!(
        (stamp_hz - 100.0).abs() < 1.0,
        "{stamp_hz} Hz by the stamps: {v}"
    );
    let d = &v["diagnostics"];
    for k in [
        "cycle_work_ms_p99",
        "cycle_period_ms_p99",
        "joint_states_period_ms_p99",
    ] {
        assert!(
            d[k].as_str().unwrap().parse::<f64>().unwrap() > 0.0,
            "{k}: {d}"
        );
    }
}

#[test]
#[ignore = "10 s"]
fn joint_states_come_at_100_hz_over_10_s() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&[]);
    let v = peer(&r, "rate", &["--seconds", "10"]);
    eprintln!("{v}");
    assert!(v["hz"].as_f64().unwrap() >= 99.0, "{v}");
}

#[test]
fn after_a_stop_and_a_reset_with_enable_streamed_nothing_moves_until_a_release_and_a_press() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&[]);
    let v = peer(&r, "release", &[]);
    eprintln!("{v}");
    assert!(v["reset_refused_while_held"].as_bool().unwrap(), "{v}");
    assert_eq!(v["moved_while_streamed_m"].as_f64().unwrap(), 0.0, "{v}");
    let streamed: Vec<&str> = v["events_while_streamed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    assert!(
        streamed
            .iter()
            .any(|e| e.starts_with("enable refused: after a reset")),
        "{streamed:?}"
    );
    assert!(
        streamed.iter().any(|e| e.contains("(not_enabled)")),
        "{streamed:?}"
    );
    assert!(
        !streamed.iter().any(|e| e.contains("→ enabled")),
        "{streamed:?}"
    );
    assert!(
        (v["moved_after_press_m"].as_f64().unwrap() - 0.1).abs() < 1e-6,
        "{v}"
    );
}

#[test]
fn undecodable_samples_are_counted_per_topic_and_reported() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = robot(&[]);
    let v = peer(&r, "malformed", &[]);
    eprintln!("{v}");
    let d = &v["diagnostics"];
    for (topic, n) in [
        ("joint_trajectory", 20),
        ("enable", 20),
        ("reset", 20),
        ("ping", 20),
        ("stop", 25),
    ] {
        assert_eq!(
            d[format!("undecodable_{topic}")],
            n.to_string(),
            "{topic}: {v}"
        );
    }
    let ev: Vec<&str> = v["undecodable_events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    for topic in ["joint_trajectory", "enable", "reset", "ping", "stop"] {
        let n = ev
            .iter()
            .filter(|e| e.contains(&format!("`{topic}`")))
            .count();
        // At least one each, at most one a second (plus the held-back count).
        assert!((1..=4).contains(&n), "{topic}: {n} events in {ev:?}");
    }
    assert_eq!(v["state"], "idle", "undecodable stops stop nothing: {v}");
}
