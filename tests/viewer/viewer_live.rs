//! The viewer's live mode in a real window (Xvfb, lavapipe) against a real
//! `acroboter robot` process over loopback TCP, driven by xdotool as an
//! operator would: the link panel finds the robot (round trip with the
//! robot's injected latency in it); a target dragged without enable sends
//! nothing and the robot stays put; with Space held the move is sent and the
//! measured SU arrives within tolerance of the target; releasing Space
//! disables the robot; Stop latches (Space then does nothing) until Reset;
//! killing the robot shows `disconnected` while the window keeps drawing, and
//! a restarted robot is found again with no action.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use crate::common;

use common::window::{f, viewer, wait_for, Display, ONE_AT_A_TIME};
use common::{acroboter, temp_dir, Spawned};
use serde_json::Value;
use std::time::Duration;

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// The robot process, killed when dropped.
struct Robot(Spawned);

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = self.0.child.kill();
        let _ = self.0.child.wait();
    }
}

fn robot(port: u16) -> Robot {
    Robot(
        acroboter(["robot", "--plant", "double", "--exit-after", "300"])
            .args(["--latency-ms", "20", "--listen"])
            .arg(format!("tcp/127.0.0.1:{port}"))
            .spawn(),
    )
}

fn link(s: &Value) -> &Value {
    &s["link"]
}

fn text<'a>(s: &'a Value, k: &str) -> &'a str {
    link(s)[k].as_str().unwrap_or("")
}

fn joint(s: &Value, name: &str) -> f64 {
    link(s)["joints"]
        .as_array()
        .and_then(|j| {
            j.iter()
                .find(|p| p[0].as_str() == Some(name))
                .and_then(|p| p[1].as_f64())
        })
        .unwrap_or(f64::NAN)
}

fn px(v: &Value) -> [String; 2] {
    [0, 1].map(|k| format!("{}", v[k].as_f64().unwrap().round() as i64))
}

/// Drag the target from where the dump shows it by (dx, dy) pixels.
fn drag_target(display: &Display, s: &Value, dx: f64, dy: f64) {
    let p = &s["target_window_px"];
    let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
    let at = |x: f64, y: f64| [x, y].map(|v| format!("{}", v.round() as i64));
    let p = at(x, y);
    display.xdotool(&["mousemove", &p[0], &p[1]]);
    std::thread::sleep(Duration::from_millis(400));
    display.xdotool(&["mousedown", "1"]);
    std::thread::sleep(Duration::from_millis(300));
    for k in 1..=10 {
        let w = k as f64 / 10.0;
        let p = at(x + dx * w, y + dy * w);
        display.xdotool(&["mousemove", &p[0], &p[1]]);
        std::thread::sleep(Duration::from_millis(120));
    }
    std::thread::sleep(Duration::from_millis(300));
    display.xdotool(&["mouseup", "1"]);
}

fn click(display: &Display, at: &Value) {
    let p = px(at);
    display.xdotool(&["mousemove", &p[0], &p[1]]);
    std::thread::sleep(Duration::from_millis(300));
    display.xdotool(&["click", "1"]);
}

fn distance(a: &Value, b: &Value) -> f64 {
    (0..3)
        .map(|k| (a[k].as_f64().unwrap_or(f64::NAN) - b[k].as_f64().unwrap_or(f64::NAN)).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn the_viewer_drives_a_robot_with_enable_held_stop_latched_and_the_link_lost_and_found() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let r = robot(port);
    let display = Display::start();
    let dir = temp_dir();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let rec_dir = dir.path().join("recordings");
    let mut v = viewer(
        &display,
        dir.path(),
        &[
            "--robot",
            &endpoint,
            "--exit-after",
            "240",
            "--record-dir",
            rec_dir.to_str().unwrap(),
        ],
    );
    let d = dir.path();
    // Found, measured, the ghost moved to the robot, the round trip with the
    // robot's 20 ms each way in it.
    let s0 = wait_for(d, &mut v, 120, "the robot connected and measured", |s| {
        text(s, "state") == "connected"
            && link(s)["su_measured_m"].is_array()
            && f(s, "frames_3d") >= 3.0
            && link(s)["rtt_p50_ms"].as_f64().is_some()
            && s["target_window_px"].is_array()
            && link(s)["stop_button_px"].is_array()
    });
    let rtt = link(&s0)["rtt_p50_ms"].as_f64().unwrap();
    assert!(
        (40.0..1000.0).contains(&rtt),
        "the round trip {rtt} ms does not show the robot's 2 × 20 ms"
    );
    let s0 = wait_for(d, &mut v, 30, "the ghost at the robot", |s| {
        distance(&s["su_m"], &link(s)["su_measured_m"]) < 0.012
    });
    let mc0 = joint(&s0, "mc");
    assert!(mc0.is_finite(), "no mc joint: {s0:#?}");

    // A drag without enable: nothing is sent, the robot stays put.
    drag_target(&display, &s0, 90.0, 30.0);
    let s1 = wait_for(d, &mut v, 20, "the refusal", |s| {
        text(s, "message").contains("not sent")
    });
    assert_eq!(link(&s1)["moves_sent"].as_u64(), Some(0), "{s1:#?}");
    assert!(
        text(&s1, "message").contains("enable"),
        "the refusal does not say why: {s1:#?}"
    );
    std::thread::sleep(Duration::from_millis(1500));
    let s1 = wait_for(d, &mut v, 5, "a later state", |s| {
        f(s, "wall_s") > f(&s1, "wall_s") + 1.0
    });
    assert!(
        distance(&link(&s1)["su_measured_m"], &link(&s0)["su_measured_m"]) < 0.005,
        "the robot moved without enable: {s1:#?}"
    );

    // Space held: enabled; the drag now sends the move and the robot does it.
    // (Keys go to the focused window; there is no window manager to focus it.)
    let id = display.xdotool(&["search", "--sync", "--name", "acroboter"]);
    let id = id.lines().next().unwrap_or_default().to_string();
    display.xdotool(&["windowfocus", "--sync", &id]);
    let p = px(&s1["target_window_px"]);
    display.xdotool(&["mousemove", &p[0], &p[1]]);
    display.xdotool(&["keydown", "space"]);
    let s2 = wait_for(d, &mut v, 20, "enable held and the robot enabled", |s| {
        link(s)["enable_held"] == true && text(s, "state") == "enabled"
    });
    drag_target(&display, &s2, 80.0, -40.0);
    let s3 = wait_for(d, &mut v, 20, "the move sent", |s| {
        link(s)["moves_sent"].as_u64() == Some(1)
    });
    assert!(text(&s3, "message").contains("sent live move 1"), "{s3:#?}");
    let target = s3["target_m"].clone();
    let s4 = wait_for(d, &mut v, 60, "the measured SU at the target", |s| {
        distance(&link(s)["su_measured_m"], &target) < 0.03 && text(s, "robot_state") == "enabled"
    });
    assert!(
        distance(&link(&s4)["su_measured_m"], &link(&s0)["su_measured_m"]) > 0.05,
        "the robot did not go anywhere: {s4:#?}"
    );
    assert!(
        (joint(&s4, "mc") - mc0).abs() > 1e-4 || distance(&s4["target_m"], &s0["target_m"]) > 0.05,
        "no joint moved"
    );
    // Released: the robot is no longer enabled.
    display.xdotool(&["keyup", "space"]);
    let s4b = wait_for(d, &mut v, 20, "enable released and the robot idle", |s| {
        link(s)["enable_held"] == false
            && text(s, "robot_state") == "idle"
            && text(s, "state") == "connected"
    });
    // Recording was on from the start (live mode); the toggle closes the file.
    let rec = &s4b["recording"];
    assert_eq!(rec["on"], true, "{rec:#?}");
    assert_eq!(rec["active"], true, "{rec:#?}");
    click(&display, &s4b["record_button_px"]);
    let s4c = wait_for(d, &mut v, 20, "the recording closed", |s| {
        s["recording"]["active"] == false && s["recording"]["on"] == false
    });
    let recorded = std::path::PathBuf::from(s4c["recording"]["path"].as_str().unwrap());
    assert_eq!(recorded.parent(), Some(rec_dir.as_path()));
    let name = recorded.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.starts_with("live-")
            && name.ends_with("Z.mcap")
            && name.len() == "live-20261219-014821Z.mcap".len(),
        "not named by date and time: {name}"
    );
    check_recorded(&recorded, &s0, &target);

    // Stop latches: Space does not enable; Reset clears it.
    click(&display, &link(&s4)["stop_button_px"]);
    let s5 = wait_for(d, &mut v, 20, "stop latched here and on the robot", |s| {
        link(s)["stop_latched"] == true
            && text(s, "state") == "stopped"
            && text(s, "robot_state") == "stopped"
    });
    let p = px(&s5["target_window_px"]);
    display.xdotool(&["mousemove", &p[0], &p[1]]);
    display.xdotool(&["keydown", "space"]);
    std::thread::sleep(Duration::from_millis(1500));
    let s6 = wait_for(d, &mut v, 5, "a state with Space held while latched", |s| {
        f(s, "wall_s") > f(&s5, "wall_s") + 1.4
    });
    assert_eq!(
        link(&s6)["enable_held"],
        false,
        "enable while latched: {s6:#?}"
    );
    assert_eq!(text(&s6, "robot_state"), "stopped");
    display.xdotool(&["keyup", "space"]);
    let reset = link(&s6)["reset_button_px"].clone();
    click(&display, &reset);
    wait_for(d, &mut v, 20, "reset: connected and idle", |s| {
        link(s)["stop_latched"] == false
            && text(s, "state") == "connected"
            && text(s, "robot_state") == "idle"
    });

    // The robot killed: disconnected, the window still drawing; restarted:
    // found again.
    drop(r);
    let s7 = wait_for(d, &mut v, 20, "disconnected", |s| {
        text(s, "state") == "disconnected"
    });
    let s8 = wait_for(d, &mut v, 10, "frames after the loss", |s| {
        f(s, "frames_3d") > f(&s7, "frames_3d") + 5.0
    });
    assert!(f(&s8, "fps") > 0.0);
    let _again = robot(port);
    wait_for(d, &mut v, 40, "the restarted robot found", |s| {
        text(s, "state") == "connected" && link(s)["su_measured_m"].is_array()
    });
    let _ = v.child.kill();
    let _ = v.child.wait();

    // The recording replayed: the robot where the log measured it.
    replay_recorded(&display, &recorded, dir.path());
}

/// The live recording: whole, the move sent once, the measured SU going
/// from where it rested (`s0`) to the target, the plan's SU at the target.
fn check_recorded(path: &std::path::Path, s0: &Value, target: &Value) {
    use acroboter::link::PoseStamped;
    use acroboter::log::Log;
    let log = Log::open(path).unwrap();
    assert!(log.broken().is_none(), "{:?}", log.broken());
    assert_eq!(
        log.channel("/sent/joint_trajectory").map(|c| c.count),
        Some(1)
    );
    assert!(log.channel("/scene").is_some_and(|c| c.count == 1));
    let last = |topic: &str| {
        let v = log.read::<PoseStamped>(topic).unwrap();
        let p = v.last().unwrap().1.pose.position;
        serde_json::json!([p.x, p.y, p.z])
    };
    assert!(distance(&last("/planned/su_pose"), target) < 1e-6);
    assert!(distance(&last("/measured/su_pose"), target) < 0.03);
    let first = log.read::<PoseStamped>("/measured/su_pose").unwrap()[0]
        .1
        .pose
        .position;
    assert!(
        distance(
            &serde_json::json!([first.x, first.y, first.z]),
            &link(s0)["su_measured_m"]
        ) < 0.01,
        "the recording does not start where the robot rested"
    );
    let events = common::log_events(&log);
    for want in [
        "operator: enable held",
        "operator: trajectory 1 sent",
        "robot: trajectory accepted",
        "operator: enable released",
    ] {
        assert!(
            events.iter().any(|e| e.starts_with(want)),
            "no `{want}` in {events:#?}"
        );
    }
}

/// `view --log` of the live recording: the replay reads the measured SU and
/// shows, at its cursor, the pose the log has at that time.
fn replay_recorded(display: &Display, path: &std::path::Path, dir: &std::path::Path) {
    use acroboter::link::PoseStamped;
    use acroboter::log::Log;
    let measured = Log::open(path)
        .unwrap()
        .read::<PoseStamped>("/measured/su_pose")
        .unwrap();
    let t0 = measured[0].0;
    let d = dir.join("replay");
    std::fs::create_dir_all(&d).unwrap();
    let mut v = viewer(
        display,
        &d,
        &["--log", path.to_str().unwrap(), "--exit-after", "60"],
    );
    let mut last_t = -1.0;
    for _ in 0..2 {
        let s = wait_for(&d, &mut v, 40, "a later replayed sample", |s| {
            s["log"]["sample_t_s"]
                .as_f64()
                .is_some_and(|t| t > last_t + 0.5)
        });
        let log = &s["log"];
        assert_eq!(log["actual_topic"], "/measured/su_pose", "{log:#?}");
        assert!(log["broken"].is_null(), "{log:#?}");
        let t = log["sample_t_s"].as_f64().unwrap();
        let (_, p) = measured
            .iter()
            .min_by_key(|(ns, _)| ((*ns - t0) as f64 * 1e-9 - t).abs().mul_add(1e9, 0.0) as u64)
            .unwrap();
        let want = serde_json::json!([p.pose.position.x, p.pose.position.y, p.pose.position.z]);
        assert!(
            distance(&log["su_m"], &want) < 1e-9,
            "at {t} s the replay shows {} and the log has {want}",
            log["su_m"]
        );
        last_t = t;
    }
    let _ = v.child.kill();
    let _ = v.child.wait();
}

/// The dumps over `secs`, each checked by `ok` (the window's view of the
/// link while nothing should change).
fn hold_for(
    d: &std::path::Path,
    v: &mut Spawned,
    secs: f64,
    what: &str,
    ok: impl Fn(&Value) -> bool,
) -> Value {
    let end = std::time::Instant::now() + Duration::from_secs_f64(secs);
    let mut last = wait_for(d, v, 5, "a state", |_| true);
    while std::time::Instant::now() < end {
        let s = wait_for(d, v, 5, "a later state", |s| {
            f(s, "wall_s") > f(&last, "wall_s")
        });
        assert!(ok(&s), "{what}: {s:#?}");
        last = s;
    }
    last
}

#[test]
fn reset_with_enable_still_held_gives_no_motion_until_a_release_and_a_fresh_press() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let port = free_port();
    let _r = robot(port);
    let display = Display::start();
    let dir = temp_dir();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let mut v = viewer(
        &display,
        dir.path(),
        &["--robot", &endpoint, "--exit-after", "180", "--no-record"],
    );
    let d = dir.path();
    wait_for(d, &mut v, 120, "the robot connected and measured", |s| {
        text(s, "state") == "connected"
            && link(s)["su_measured_m"].is_array()
            && f(s, "frames_3d") >= 3.0
            && s["target_window_px"].is_array()
            && link(s)["stop_button_px"].is_array()
    });
    let s0 = wait_for(d, &mut v, 30, "the ghost at the robot", |s| {
        distance(&s["su_m"], &link(s)["su_measured_m"]) < 0.012
    });
    let id = display.xdotool(&["search", "--sync", "--name", "acroboter"]);
    let id = id.lines().next().unwrap_or_default().to_string();
    display.xdotool(&["windowfocus", "--sync", &id]);
    let p = px(&s0["target_window_px"]);
    display.xdotool(&["mousemove", &p[0], &p[1]]);

    // Space held: enabled. STOP with Space still down: latched, stopped.
    display.xdotool(&["keydown", "space"]);
    wait_for(d, &mut v, 20, "enabled with Space held", |s| {
        link(s)["enable_held"] == true && text(s, "robot_state") == "enabled"
    });
    click(&display, &link(&s0)["stop_button_px"]);
    let s1 = wait_for(d, &mut v, 20, "stop latched here and on the robot", |s| {
        link(s)["stop_latched"] == true && text(s, "robot_state") == "stopped"
    });
    // Reset with Space still down: refused, nothing enabled, no motion (a
    // move dragged meanwhile is not sent).
    click(&display, &link(&s1)["reset_button_px"]);
    let s2 = wait_for(d, &mut v, 20, "the reset refused", |s| {
        text(s, "message").contains("reset refused")
    });
    drag_target(&display, &s2, 70.0, 30.0);
    let not_enabled = |s: &Value| {
        link(s)["enable_held"] == false
            && text(s, "state") != "enabled"
            && text(s, "robot_state") != "enabled"
            && text(s, "robot_state") != "moving"
            && link(s)["moves_sent"].as_u64() == Some(0)
            && distance(&link(s)["su_measured_m"], &link(&s0)["su_measured_m"]) < 0.005
    };
    let s3 = hold_for(
        d,
        &mut v,
        2.5,
        "enable or motion with Space held across Reset",
        not_enabled,
    );
    assert!(
        link(&s3)["error"]
            .as_str()
            .is_some_and(|e| e.contains("stop is latched")),
        "the refused move does not say the stop is latched: {s3:#?}"
    );

    // Released, then Reset: the robot idle, the latched-stop messages gone;
    // still nothing enabled until Space is pressed again.
    display.xdotool(&["keyup", "space"]);
    std::thread::sleep(Duration::from_millis(400));
    click(&display, &link(&s3)["reset_button_px"]);
    let s4 = wait_for(
        d,
        &mut v,
        20,
        "reset: connected, idle, messages cleared",
        |s| {
            link(s)["stop_latched"] == false
                && text(s, "state") == "connected"
                && text(s, "robot_state") == "idle"
                && link(s)["error"].is_null()
                && !text(s, "message").contains("latched")
        },
    );
    assert!(not_enabled(&s4), "{s4:#?}");
    hold_for(
        d,
        &mut v,
        1.5,
        "enable after Reset without a press",
        not_enabled,
    );
    // A fresh press enables.
    let p = px(&s4["target_window_px"]);
    display.xdotool(&["mousemove", &p[0], &p[1]]);
    display.xdotool(&["keydown", "space"]);
    wait_for(d, &mut v, 20, "enabled by the fresh press", |s| {
        link(s)["enable_held"] == true
            && text(s, "state") == "enabled"
            && text(s, "robot_state") == "enabled"
    });
    display.xdotool(&["keyup", "space"]);
    let _ = v.child.kill();
    let _ = v.child.wait();
}
