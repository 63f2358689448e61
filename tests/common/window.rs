//! A virtual X display (Xvfb) driven by xdotool, and the viewer on it
//! dumping its state: the window tests' one copy of these.

use super::{acroboter, Spawned};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// An Xvfb server on a free display, killed on drop.
pub struct Display {
    server: Child,
    /// The display's name (`:123`).
    pub name: String,
}

impl Display {
    // Every path reaps the server: `try_wait` when it exits, `Drop` otherwise.
    #[allow(clippy::zombie_processes)]
    /// A server on a free display number.
    pub fn start() -> Display {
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

    /// Run xdotool on it; its trimmed stdout.
    pub fn xdotool(&self, args: &[&str]) -> String {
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
pub fn viewer(display: &Display, dir: &Path, extra: &[&str]) -> Spawned {
    acroboter(["view", "--plant", "double", "--plan-model", "double"])
        .arg("--dump-state")
        .arg(dir.join("state.json"))
        .args(extra)
        .env("DISPLAY", &display.name)
        .runtime_dir_in(dir)
        .env_remove("WAYLAND_DISPLAY")
        .spawn()
}

/// The newest state dump in `dir`, if one is readable.
pub fn read_state(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("state.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Wait (at most `secs`) for the dumped state to satisfy `ok`.
pub fn wait_for(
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
pub static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// What a window test starts with: its turn ([`ONE_AT_A_TIME`]), a display
/// and a folder, dropped in the reverse order.
pub fn one_window() -> (
    std::sync::MutexGuard<'static, ()>,
    Display,
    tempfile::TempDir,
) {
    let one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    (one, Display::start(), super::temp_dir())
}

/// A number of the dump (NaN when missing).
pub fn f(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}
