//! Shared helpers for the integration tests, the one place for each of them:
//! running the `acroboter` binary ([`acroboter`] gives a [`Bin`] to add
//! arguments and environment to; [`Bin::run`] gives an [`Output`] whose
//! [`Output::ok`] and [`Output::fails_with`] check the exit code and show
//! stderr and stdout when it is wrong), reading what it writes ([`Csv`],
//! [`read_json`], [`read_png`]), the shipped inputs (the paper's rectangle
//! move and its plans, the demo program), plans from waypoint lists, session
//! configurations, temporary and private runtime folders, and 3-vector maths.
//!
//! Each test crate includes this file with `mod common;` and uses only a part
//! of it, hence `dead_code` is allowed here. Helpers fail with `expect`
//! messages that say what failed, not bare unwraps.
#![allow(dead_code)]

pub mod guard;
pub mod robot;
pub mod window;

use acroboter::inputs::{MovePath, MoveProgram, Scene};
use acroboter::planning::{plan, Model, Plan, PlanOptions, Segment};
use acroboter::plant::{PlantKind, Session, SessionConfig};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};

// ---------------------------------------------------------------- the binary

/// The `acroboter` binary with `args`, not yet run: add more with
/// [`Bin::arg`], [`Bin::args`], [`Bin::env`], then [`Bin::run`] or
/// [`Bin::spawn`]. It runs in the package root, so `assets/…` paths work.
pub fn acroboter<I, S>(args: I) -> Bin
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_acroboter"));
    cmd.args(args);
    Bin { cmd }
}

/// A run of the binary being put together (see [`acroboter`]).
pub struct Bin {
    cmd: Command,
}

impl Bin {
    /// One more argument.
    pub fn arg(mut self, arg: impl AsRef<OsStr>) -> Bin {
        self.cmd.arg(arg);
        self
    }

    /// `--out csv --summary json`: where `plan` and `simulate` write their
    /// samples and their summary.
    pub fn outputs(self, csv: &Path, json: &Path) -> Bin {
        self.arg("--out").arg(csv).arg("--summary").arg(json)
    }

    /// More arguments.
    pub fn args<I, S>(mut self, args: I) -> Bin
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        self.cmd.args(args);
        self
    }

    /// An environment variable for the child.
    pub fn env(mut self, key: &str, value: impl AsRef<OsStr>) -> Bin {
        self.cmd.env(key, value);
        self
    }

    /// An environment variable the child must not see.
    pub fn env_remove(mut self, key: &str) -> Bin {
        self.cmd.env_remove(key);
        self
    }

    /// A private `XDG_RUNTIME_DIR` for the child: `parent/xdg`, made by
    /// [`private_dir`], as Mesa and winit want one.
    pub fn runtime_dir_in(self, parent: &Path) -> Bin {
        let dir = private_dir(parent, "xdg");
        self.env("XDG_RUNTIME_DIR", dir)
    }

    /// The command line, for failure messages.
    fn describe(&self) -> String {
        let args: Vec<String> = self
            .cmd
            .get_args()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        format!("acroboter {}", args.join(" "))
    }

    /// Runs it to the end, capturing stdout and stderr.
    pub fn run(mut self) -> Output {
        let what = self.describe();
        let out = self
            .cmd
            .output()
            .unwrap_or_else(|e| panic!("{what}: could not start: {e}"));
        Output::new(what, out.status, out.stdout, out.stderr)
    }

    /// Starts it and returns at once: stdout discarded, stderr piped (shown by
    /// [`Spawned::wait`]'s checks).
    pub fn spawn(mut self) -> Spawned {
        let what = self.describe();
        let child = self
            .cmd
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{what}: could not start: {e}"));
        Spawned { child, what }
    }
}

/// A running binary (see [`Bin::spawn`]).
pub struct Spawned {
    /// The process, for `try_wait`, `kill` and its piped stderr.
    pub child: Child,
    what: String,
}

impl Spawned {
    /// Waits for the process to end.
    pub fn wait(self) -> Output {
        let what = self.what;
        let out = self
            .child
            .wait_with_output()
            .unwrap_or_else(|e| panic!("{what}: could not wait for it: {e}"));
        Output::new(what, out.status, out.stdout, out.stderr)
    }
}

/// What a finished run of the binary printed, and how it ended.
pub struct Output {
    /// How the process ended.
    pub status: ExitStatus,
    /// Its standard output (it must be UTF-8).
    pub stdout: String,
    /// Its standard error, lossily decoded.
    pub stderr: String,
    what: String,
}

impl Output {
    fn new(what: String, status: ExitStatus, stdout: Vec<u8>, stderr: Vec<u8>) -> Output {
        let stderr = String::from_utf8_lossy(&stderr).into_owned();
        let stdout = String::from_utf8(stdout).unwrap_or_else(|e| {
            panic!(
                "{what}: stdout is not UTF-8: {}\nstderr:\n{stderr}",
                String::from_utf8_lossy(e.as_bytes())
            )
        });
        Output {
            status,
            stdout,
            stderr,
            what,
        }
    }

    /// The exit code; `None` when a signal ended it.
    pub fn code(&self) -> Option<i32> {
        self.status.code()
    }

    /// Checks that it exited with 0, and returns it for its output.
    pub fn ok(self) -> Output {
        self.fails_with(0)
    }

    /// Checks that it exited with `code` (the failure shows stderr and
    /// stdout), and returns it for its output.
    pub fn fails_with(self, code: i32) -> Output {
        assert_eq!(
            self.code(),
            Some(code),
            "{}: {}, expected exit code {code}\n--- stderr:\n{}\n--- stdout:\n{}",
            self.what,
            self.status,
            self.stderr,
            self.stdout
        );
        self
    }
}

// ------------------------------------------------------------- its files

/// A CSV file as the binary writes it: a header line, then rows, split on
/// commas (no quoting).
pub struct Csv {
    /// The column names.
    pub header: Vec<String>,
    /// The rows, as the text of each cell.
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    /// Splits `text` into header and rows.
    pub fn parse(text: &str) -> Csv {
        let mut lines = text.lines();
        let header = lines
            .next()
            .expect("a CSV has a header line")
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        Csv { header, rows }
    }

    /// Reads and splits the file at `path`.
    pub fn read(path: &Path) -> Csv {
        Csv::parse(&read_text(path))
    }

    /// The index of column `name`.
    pub fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    /// Every cell as a number: each must parse as an `f64`.
    pub fn numbers(&self) -> Vec<Vec<f64>> {
        self.rows
            .iter()
            .enumerate()
            .map(|(i, row)| {
                row.iter()
                    .enumerate()
                    .map(|(c, v)| {
                        v.parse::<f64>().unwrap_or_else(|e| {
                            panic!("row {i}, column {c}: `{v}` is not a number: {e}")
                        })
                    })
                    .collect()
            })
            .collect()
    }
}

/// The text of the file at `path`.
pub fn read_text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()))
}

/// The JSON file at `path`.
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&read_text(path))
        .unwrap_or_else(|e| panic!("{} is not JSON: {e}", path.display()))
}

/// The PNG file at `path`: width, height and the pixel bytes (RGBA for the
/// binary's frames; RGB or RGBA for a screenshot), rows without padding.
pub fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("open {}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{} is not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{}: no frame: {e}", path.display()));
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

// ----------------------------------------------------------- folders

/// A temporary folder, removed when dropped.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

/// `rel` in the package root (where `Cargo.toml` is).
pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A folder `name` under `parent` that only its owner may enter (mode 700): a
/// private `XDG_RUNTIME_DIR` for Mesa and winit in a test's child processes.
pub fn private_dir(parent: &Path, name: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let d = parent.join(name);
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("create {}: {e}", d.display()));
    std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o700))
        .unwrap_or_else(|e| panic!("chmod 700 {}: {e}", d.display()));
    d
}

// ------------------------------------------------------ shipped inputs

/// The paper's rectangle move, relative to the package root (where the
/// binary runs in the tests).
pub const RECTANGLE_PATH: &str = "assets/moves/paper_rectangle.ron";

/// The text of the paper's rectangle move.
pub const RECTANGLE: &str = include_str!("../../assets/moves/paper_rectangle.ron");

/// The paper's rectangle (Figure 3): a slanted 0.3 m × 0.4 m rectangle from
/// (0, 0, −0.82) m, four 2 s rest-to-rest sides.
pub fn rectangle() -> MovePath {
    MovePath::from_ron_str(RECTANGLE, "paper_rectangle.ron").expect("the shipped rectangle parses")
}

/// The paper's rectangle planned with `opts`.
pub fn rectangle_plan_with(opts: &PlanOptions) -> Plan {
    plan(&Scene::prototype(), &rectangle(), opts).expect("the rectangle plans")
}

/// The paper's rectangle, 2 s sides, at `rate_hz`, smoothness `k`.
pub fn rectangle_plan(model: Model, k: usize, rate_hz: f64) -> Plan {
    let mut opts = PlanOptions::new(model);
    opts.smoothness = Some(k);
    opts.rate_hz = Some(rate_hz);
    rectangle_plan_with(&opts)
}

/// The paper's rectangle, smoothness `k`, at the planner's default rate.
pub fn rectangle_plan_default_rate(model: Model, k: usize) -> Plan {
    let mut opts = PlanOptions::new(model);
    opts.smoothness = Some(k);
    rectangle_plan_with(&opts)
}

/// `args` run to success with `--out stem.csv --summary stem.json` in a fresh
/// folder: the folder (kept while it lives), the CSV's path and the summary's.
pub fn run_with_outputs(args: &[&str], stem: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = temp_dir();
    let csv = dir.path().join(format!("{stem}.csv"));
    let json = dir.path().join(format!("{stem}.json"));
    acroboter(args).outputs(&csv, &json).run().ok();
    (dir, csv, json)
}

/// The demo program, relative to the package root.
pub const DEMO_PATH: &str = "assets/programs/demo.ron";

/// The text of the demo program.
pub const DEMO: &str = include_str!("../../assets/programs/demo.ron");

/// The demo program.
pub fn demo() -> MoveProgram {
    MoveProgram::from_ron_str(DEMO, "demo.ron").expect("the shipped demo parses")
}

/// A short program: one fine move, one far too fast ("dash": its plan breaks
/// limits).
pub const SHORT_PROGRAM: &str = r#"MoveProgram(
    name: "short",
    start_m: (1.2, 1.2, -1.0),
    moves: [
        (name: "step", target_m: (1.35, 1.2, -1.0), duration: Seconds(2.0)),
        (name: "dash", target_m: (1.85, 1.3, -1.0), duration: Seconds(0.35), dwell_s: 0.2),
    ],
    settle_s: 0.3,
)
"#;

/// `a` and `b` have the same history, sample for sample (to the last bit of
/// each number, as `Debug` prints it).
pub fn assert_same_history(a: &Session, b: &Session) {
    assert_eq!(a.history().len(), b.history().len());
    for (x, y) in a.history().iter().zip(b.history()) {
        assert_eq!(
            format!("{x:?}"),
            format!("{y:?}"),
            "replay differs at t = {} s",
            x.t_s
        );
    }
}

/// The `steps + 1` instants the checker samples `seg` at, s: `steps` equal
/// parts of it, and its end exactly.
pub fn check_instants(seg: &Segment, steps: usize) -> impl Iterator<Item = f64> + '_ {
    (0..=steps).map(move |i| {
        if i == steps {
            seg.t0_s + seg.duration_s
        } else {
            seg.t0_s + seg.duration_s * (i as f64 / steps as f64)
        }
    })
}

/// `waypoints` (`x,y,z;x,y,z;…`, metres) planned in `scene` with `opts`.
pub fn waypoint_plan(scene: &Scene, waypoints: &str, opts: &PlanOptions) -> Plan {
    let path = MovePath::from_waypoint_list(waypoints)
        .unwrap_or_else(|e| panic!("waypoints {waypoints}: {e}"));
    plan(scene, &path, opts).unwrap_or_else(|e| panic!("waypoints {waypoints} plan: {e}"))
}

/// A session's configuration: `model` plans on `plant`, the fans on if
/// `stabilise`, the model's own smoothness, plans sampled at `rate_hz`.
pub fn session_config(
    model: Model,
    plant: PlantKind,
    stabilise: bool,
    rate_hz: f64,
) -> SessionConfig {
    SessionConfig {
        model,
        plant,
        stabilise,
        smoothness: None,
        rate_hz: Some(rate_hz),
        budget: Default::default(),
    }
}

// ------------------------------------------------------- vector maths

/// The length of `v`.
pub fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `a − b`.
pub fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a × b`.
pub fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

// ---------------------------------------------------------------- seeded draws

/// Uniform draws in `[0, 1)` from a 64-bit LCG seeded with `seed` (the top 53
/// bits of each state): the same sequence on every run and machine, so a
/// randomised test is a seeded cut that can be rerun.
pub fn seeded_unit(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A log's `/events` as "name: message" lines, in the order logged.
pub fn log_events(log: &acroboter::log::Log) -> Vec<String> {
    log.read::<acroboter::log::LogEntry>("/events")
        .expect("the log has /events")
        .into_iter()
        .map(|(_, e)| format!("{}: {}", e.name, e.msg))
        .collect()
}
