//! The viewer in a real window on a virtual X display (Xvfb), driven by xdotool:
//! a press on the target, a drag and a release execute a move; resizing to a
//! near-zero size and back is survived. Needs `xvfb` and `xdotool` (`.ci/run` installs
//! them) and Mesa's lavapipe.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{acroboter, read_png, temp_dir, Spawned};

/// An Xvfb server on a free display, killed on drop.
struct Display {
    server: Child,
    name: String,
}

impl Display {
    // Every path reaps the server: `try_wait` when it exits, `Drop` otherwise.
    #[allow(clippy::zombie_processes)]
    fn start() -> Display {
        static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        for _ in 0..50 {
            let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            let num = 100 + (std::process::id() as usize * 13 + n) % 800;
            if Path::new(&format!("/tmp/.X11-unix/X{num}")).exists()
                || Path::new(&format!("/tmp/.X{num}-lock")).exists()
            {
                continue;
            }
            let mut server = Command::new("Xvfb")
                .args([
                    &format!(":{num}"),
                    "-screen",
                    "0",
                    "1280x800x24",
                    "-nolisten",
                    "tcp",
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("Xvfb is not installed: apt-get install -y xvfb xdotool");
            let name = format!(":{num}");
            let deadline = Instant::now() + Duration::from_secs(10);
            while Instant::now() < deadline {
                if let Ok(Some(_)) = server.try_wait() {
                    break; // taken after all: try the next number
                }
                if Path::new(&format!("/tmp/.X11-unix/X{num}")).exists() {
                    return Display { server, name };
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            if Instant::now() >= deadline {
                panic!("Xvfb {name} did not start within 10 s");
            }
        }
        panic!("no free X display number");
    }

    fn xdotool(&self, args: &[&str]) -> String {
        let out = Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &self.name)
            .output()
            .expect("xdotool is not installed: apt-get install -y xdotool");
        assert!(
            out.status.success(),
            "xdotool {args:?} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    }
}

impl Drop for Display {
    fn drop(&mut self) {
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
}

/// The viewer on `display`, dumping its state to `dir/state.json`, with `extra` options.
fn viewer(display: &Display, dir: &Path, extra: &[&str]) -> Spawned {
    acroboter(["view", "--plant", "double", "--plan-model", "double"])
        .arg("--dump-state")
        .arg(dir.join("state.json"))
        .args(extra)
        .env("DISPLAY", &display.name)
        .runtime_dir_in(dir)
        .env_remove("WAYLAND_DISPLAY")
        .spawn()
}

fn read_state(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("state.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Wait (at most `secs`) for the dumped state to satisfy `ok`.
fn wait_for(
    dir: &Path,
    viewer: &mut Spawned,
    secs: u64,
    what: &str,
    ok: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let child = &mut viewer.child;
    let deadline = Instant::now() + Duration::from_secs(secs);
    let mut last = None;
    while Instant::now() < deadline {
        if let Ok(Some(status)) = child.try_wait() {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                use std::io::Read;
                let _ = e.read_to_string(&mut err);
            }
            panic!("the viewer exited ({status}) while waiting for {what}: {err}");
        }
        if let Some(s) = read_state(dir) {
            if ok(&s) {
                return s;
            }
            last = Some(s);
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let _ = child.kill();
    panic!("no state with {what} within {secs} s; last: {last:#?}");
}

/// One viewer at a time: two software-rendered windows on two cores starve each other.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn f(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

#[test]
fn dragging_the_target_in_a_real_window_executes_a_move() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let display = Display::start();
    let dir = temp_dir();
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
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let display = Display::start();
    let dir = temp_dir();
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
