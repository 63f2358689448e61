//! The viewer in a real window on a virtual X display (Xvfb), driven by xdotool:
//! a press on the target, a drag and a release execute a move; resizing to a
//! near-zero size and back is survived; the viewer's flags work without
//! `view`, with no runtime-folder noise. Needs `xvfb` and `xdotool` (`.ci/run` installs
//! them) and Mesa's lavapipe.

use std::time::Duration;

use crate::common;
use common::window::{f, one_window, viewer, wait_for};
use common::{read_png, Spawned};

/// The viewer's state once it has drawn 3D frames with `shown` (a dump key
/// in window pixels) on screen and 1.5 s more have passed: a settled window
/// to press on.
fn settled_state(dir: &std::path::Path, child: &mut Spawned, shown: &str) -> serde_json::Value {
    let first = wait_for(dir, child, 90, "3D frames drawn", |s| {
        f(s, "frames_3d") >= 3.0 && s[shown].is_array()
    });
    wait_for(dir, child, 30, "a settled state", |s| {
        f(s, "wall_s") >= f(&first, "wall_s") + 1.5
    })
}

#[test]
fn dragging_the_target_in_a_real_window_executes_a_move() {
    let (_one, display, dir) = one_window();
    let shot = dir.path().join("window.png");
    let mut child = viewer(
        &display,
        dir.path(),
        &["--exit-after", "60", "--screenshot", shot.to_str().unwrap()],
    );
    let first = wait_for(dir.path(), &mut child, 90, "3D frames drawn", |s| {
        f(s, "frames_3d") >= 3.0 && s["target_window_px"].is_array()
    });
    // A later dump, once the panels have settled.
    let s0 = wait_for(dir.path(), &mut child, 30, "a second state", |s| {
        f(s, "wall_s") >= f(&first, "wall_s") + 1.5
    });
    let px = &s0["target_window_px"];
    let (x, y) = (px[0].as_f64().unwrap(), px[1].as_f64().unwrap());
    let t0: Vec<f64> = (0..3)
        .map(|k| s0["target_m"][k].as_f64().unwrap())
        .collect();
    let at = |x: f64, y: f64| {
        [
            format!("{}", x.round() as i64),
            format!("{}", y.round() as i64),
        ]
    };
    let p = at(x, y);
    display.xdotool(&["mousemove", &p[0], &p[1]]);
    std::thread::sleep(Duration::from_millis(400));
    display.xdotool(&["mousedown", "1"]);
    std::thread::sleep(Duration::from_millis(300));
    for k in 1..=12 {
        let p = at(x + 10.0 * k as f64, y + 3.0 * k as f64);
        display.xdotool(&["mousemove", &p[0], &p[1]]);
        std::thread::sleep(Duration::from_millis(150));
    }
    std::thread::sleep(Duration::from_millis(300));
    display.xdotool(&["mouseup", "1"]);
    let s1 = wait_for(dir.path(), &mut child, 30, "a move executed", |s| {
        f(s, "moves_executed") >= 1.0
    });
    let t1: Vec<f64> = (0..3)
        .map(|k| s1["target_m"][k].as_f64().unwrap())
        .collect();
    let moved = ((t1[0] - t0[0]).powi(2) + (t1[1] - t0[1]).powi(2)).sqrt();
    assert!(
        moved > 0.05,
        "the target moved only {moved} m: {t0:?} → {t1:?}"
    );
    assert!(
        (t1[2] - t0[2]).abs() < 1e-9,
        "a plain drag changed the height"
    );
    assert!(
        f(&s1, "plans_made") >= 2.0,
        "the drag did not replan: {s1:#?}"
    );
    child.wait().ok();
    // The screenshot is the whole window, UI included, and not blank.
    assert!(shot.exists(), "no screenshot");
    let (w, h, buf) = read_png(&shot);
    assert_eq!((w, h), (1280, 800), "screenshot size");
    let px: Vec<[u8; 3]> = buf
        .chunks(buf.len() / (w * h) as usize)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let distinct: std::collections::HashSet<[u8; 3]> = px.iter().copied().collect();
    assert!(
        distinct.len() > 200,
        "the screenshot has only {} colours",
        distinct.len()
    );
    // The SU's blue (sRGB of the palette's linear 0.08, 0.25, 0.90, lit) is in it.
    let blue = px
        .iter()
        .filter(|p| p[2] > 150 && p[0] < 110 && p[1] < 160 && p[2] as i32 - p[0] as i32 > 90)
        .count();
    assert!(blue > 100, "no SU blue in the screenshot ({blue} pixels)");
}

#[test]
fn the_window_survives_resizing_to_almost_nothing_and_back() {
    let (_one, display, dir) = one_window();
    let mut child = viewer(&display, dir.path(), &["--exit-after", "40"]);
    wait_for(dir.path(), &mut child, 90, "3D frames drawn", |s| {
        f(s, "frames_3d") >= 3.0
    });
    let id = display.xdotool(&["search", "--sync", "--name", "acroboter"]);
    let id = id.lines().last().unwrap().to_string();
    display.xdotool(&["windowsize", &id, "800", "600"]);
    let s = wait_for(dir.path(), &mut child, 20, "the window at 800×600", |s| {
        s["window_size_px"][0].as_f64() == Some(800.0)
            && s["window_size_px"][1].as_f64() == Some(600.0)
    });
    let frames = f(&s, "frames_3d");
    display.xdotool(&["windowsize", &id, "1", "1"]);
    std::thread::sleep(Duration::from_secs(2));
    display.xdotool(&["windowsize", &id, "1024", "700"]);
    wait_for(
        dir.path(),
        &mut child,
        20,
        "frames drawn after the resizes",
        |s| s["window_size_px"][0].as_f64() == Some(1024.0) && f(s, "frames_3d") > frames + 3.0,
    );
    child.wait().ok();
}

#[test]
fn the_viewers_flags_work_without_view_and_no_runtime_folder_is_complained_of() {
    let (_one, display, dir) = one_window();
    let shot = dir.path().join("s.png");
    // No XDG_RUNTIME_DIR: the app makes a private one under TMPDIR.
    let run = common::acroboter(["--exit-after", "3", "--screenshot"])
        .arg(&shot)
        .env("DISPLAY", &display.name)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env("TMPDIR", dir.path())
        .run()
        .ok();
    let (w, h, _) = read_png(&shot);
    assert!(w > 200 && h > 150, "{w}×{h}");
    assert!(
        !run.stderr.contains("XDG_RUNTIME_DIR"),
        "runtime-folder noise: {}",
        run.stderr
    );
    let private = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .find(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("acroboter-runtime-")
        })
        .expect("the private runtime folder");
    use std::os::unix::fs::PermissionsExt;
    let mode = private.metadata().unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o700);
    // Help and version still go to the top level.
    let help = common::acroboter(["--help"]).run().ok();
    assert!(help.stdout.contains("Commands:"), "{}", help.stdout);
}

#[test]
fn a_flick_on_the_target_grabs_it_at_any_frame_rate() {
    let (_one, display, dir) = one_window();
    let mut child = viewer(&display, dir.path(), &["--exit-after", "60"]);
    let s0 = settled_state(dir.path(), &mut child, "target_window_px");
    let px = &s0["target_window_px"];
    let (x, y) = (px[0].as_f64().unwrap(), px[1].as_f64().unwrap());
    let t0: Vec<f64> = (0..3)
        .map(|k| s0["target_m"][k].as_f64().unwrap())
        .collect();
    let (x0, y0) = (x.round() as i64, y.round() as i64);
    display.xdotool(&["mousemove", &x0.to_string(), &y0.to_string()]);
    std::thread::sleep(Duration::from_millis(300));
    // Press, move 90 px and release with no pause: the whole flick lands
    // between two frames (the viewer draws ~10–30 frames/s here).
    display.xdotool(&[
        "mousedown",
        "1",
        "mousemove",
        &(x0 + 45).to_string(),
        &(y0 + 10).to_string(),
        "mousemove",
        &(x0 + 90).to_string(),
        &(y0 + 20).to_string(),
        "mouseup",
        "1",
    ]);
    let s1 = wait_for(
        dir.path(),
        &mut child,
        30,
        "the flick's move executed",
        |s| f(s, "moves_executed") >= 1.0,
    );
    let t1: Vec<f64> = (0..3)
        .map(|k| s1["target_m"][k].as_f64().unwrap())
        .collect();
    let moved = ((t1[0] - t0[0]).powi(2) + (t1[1] - t0[1]).powi(2)).sqrt();
    assert!(moved > 0.05, "the flick moved the target {moved} m");
    assert_eq!(s1["drag"], "None", "{s1:#?}");
    let _ = child.child.kill();
    let _ = child.child.wait();
}

#[test]
fn the_height_handle_and_a_quick_ctrl_pull_grab_what_was_under_the_press() {
    let (_one, display, dir) = one_window();
    let mut child = viewer(&display, dir.path(), &["--exit-after", "80"]);
    let s0 = settled_state(dir.path(), &mut child, "height_handle_window_px");
    // The height handle: press on its knob and flick straight up, release at once.
    let px = &s0["height_handle_window_px"];
    let (x0, y0) = (
        px[0].as_f64().unwrap().round() as i64,
        px[1].as_f64().unwrap().round() as i64,
    );
    let z0 = s0["target_m"][2].as_f64().unwrap();
    let xy0 = [
        s0["target_m"][0].as_f64().unwrap(),
        s0["target_m"][1].as_f64().unwrap(),
    ];
    display.xdotool(&["mousemove", &x0.to_string(), &y0.to_string()]);
    std::thread::sleep(Duration::from_millis(300));
    display.xdotool(&[
        "mousedown",
        "1",
        "mousemove",
        &x0.to_string(),
        &(y0 - 30).to_string(),
        "mousemove",
        &x0.to_string(),
        &(y0 - 60).to_string(),
        "mouseup",
        "1",
    ]);
    let s1 = wait_for(
        dir.path(),
        &mut child,
        30,
        "the height move executed",
        |s| f(s, "moves_executed") >= 1.0,
    );
    let z1 = s1["target_m"][2].as_f64().unwrap();
    assert!(
        z1 > z0 + 0.05,
        "the handle's flick moved the target from z {z0} to {z1}"
    );
    for k in 0..2 {
        let v = s1["target_m"][k].as_f64().unwrap();
        assert!(
            (v - xy0[k]).abs() < 1e-9,
            "the height handle moved the target sideways"
        );
    }
    // Ctrl on the SU: press and move in one go, hold, release: a pull from the press.
    let s2 = wait_for(dir.path(), &mut child, 40, "the move over", |s| {
        s["moving"] == false && f(s, "wall_s") >= f(&s1, "wall_s") + 1.0
    });
    let su = &s2["su_window_px"];
    let (sx, sy) = (
        su[0].as_f64().unwrap().round() as i64,
        su[1].as_f64().unwrap().round() as i64,
    );
    // Keys go to the focused window; there is no window manager to focus it.
    let id = display.xdotool(&["search", "--sync", "--name", "acroboter"]);
    let id = id.lines().next().unwrap_or_default().to_string();
    display.xdotool(&["windowfocus", "--sync", &id]);
    display.xdotool(&["mousemove", &sx.to_string(), &sy.to_string()]);
    std::thread::sleep(Duration::from_millis(300));
    display.xdotool(&[
        "keydown",
        "ctrl",
        "mousedown",
        "1",
        "mousemove",
        &(sx + 60).to_string(),
        &sy.to_string(),
    ]);
    let held = wait_for(dir.path(), &mut child, 30, "the pull recorded", |s| {
        f(s, "pulls") >= 1.0
    });
    assert!(
        held["drag"].as_str().unwrap_or("").starts_with("Pull"),
        "the press on the SU with Ctrl did not grab it: {}",
        held["drag"]
    );
    display.xdotool(&["mouseup", "1", "keyup", "ctrl"]);
    let s3 = wait_for(dir.path(), &mut child, 30, "the pull released", |s| {
        s["drag"] == "None"
    });
    assert_eq!(f(&s3, "moves_executed"), 1.0, "the pull executed a move");
    let _ = child.child.kill();
    let _ = child.child.wait();
}

#[test]
fn the_drag_benchmark_drags_and_reports_the_frame_and_the_apps_share() {
    let (_one, display, dir) = one_window();
    let out = dir.path().join("bench.json");
    let mut child = viewer(
        &display,
        dir.path(),
        &[
            "--bench-drag",
            "40",
            "--bench-out",
            out.to_str().unwrap(),
            "--exit-after",
            "120",
        ],
    );
    let status = child.child.wait().unwrap();
    assert!(status.success(), "the benchmark run failed: {status}");
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(b["frames"].as_u64().unwrap() >= 30, "{b:#}");
    assert!(
        b["previews"].as_u64().unwrap() >= 1,
        "no preview was planned: {b:#}"
    );
    for k in [
        "frame_ms_median",
        "frame_ms_p99",
        "app_ms_median",
        "app_ms_p99",
        "app_cpu_ms_median",
        "app_cpu_ms_p99",
        "preview_ms_median",
    ] {
        let v = b[k].as_f64().unwrap_or(f64::NAN);
        assert!(v.is_finite() && v > 0.0, "{k} = {v}: {b:#}");
    }
    // The app's share is part of the frame; its CPU time is at most its wall time.
    assert!(
        f(&b, "app_ms_median") <= f(&b, "frame_ms_median") * 1.5,
        "{b:#}"
    );
    assert!(
        f(&b, "app_cpu_ms_median") <= f(&b, "app_ms_median") * 1.05 + 0.1,
        "{b:#}"
    );
}
