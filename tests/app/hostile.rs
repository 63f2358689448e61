//! Hostile input on every command: each case must end, within its time, in
//! one line on stderr (`error: …` naming the field or flag, the value and the
//! rule) with exit status 1, never a panic, an abort, a hang or a silent
//! exit 0; and a failing run must leave the files that were there as they
//! were, with no temporary behind.
//!
//! The table covers the classes of hostile input: values outside their range from
//! `--set` on every command, flags out of range or not numbers at all,
//! waypoints and targets outside the room, program files with hostile
//! values, input files that are no files or endless ones, outputs that cannot
//! be written. Cases run several at a time; each under a wall-clock limit and
//! (but the renderer's) a 4 GiB address-space limit, so an unbounded
//! allocation fails the case instead of the machine.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const DEMO: &str = "assets/programs/demo.ron";
const RECT: &str = "assets/moves/paper_rectangle.ron";
const WP: &str = "0.6,0.6,-0.9;1.2,0.9,-1.0";

/// One hostile run: its arguments (`{dir}` is the case's folder), files to
/// put there first, and what stderr must name.
struct Case {
    name: String,
    args: Vec<String>,
    files: Vec<(&'static str, Vec<u8>)>,
    wants: Vec<String>,
    /// Run without the address-space limit (the renderer maps a GPU driver).
    gpu: bool,
}

fn case(name: impl Into<String>, args: &[&str], wants: &[&str]) -> Case {
    Case {
        name: name.into(),
        args: args.iter().map(|s| s.to_string()).collect(),
        files: Vec::new(),
        wants: wants.iter().map(|s| s.to_string()).collect(),
        gpu: false,
    }
}

impl Case {
    fn file(mut self, name: &'static str, text: String) -> Case {
        self.files.push((name, text.into_bytes()));
        self
    }
    fn bytes(mut self, name: &'static str, bytes: Vec<u8>) -> Case {
        self.files.push((name, bytes));
        self
    }
    fn gpu(mut self) -> Case {
        self.gpu = true;
        self
    }
}

/// The commands that take a scene, each with what it needs besides.
fn scene_commands() -> Vec<Vec<&'static str>> {
    vec![
        vec!["plan", "--waypoints", WP],
        vec!["simulate", "--plant", "single", "--waypoints", WP],
        vec!["rehearse", DEMO, "--plant", "single", "--out", "{dir}/out"],
        vec!["render", "--waypoints", WP, "--out", "{dir}/frames"],
        vec!["view", "--exit-after", "0.1"],
        vec!["scene"],
    ]
}

/// Scene values outside their ranges, and what the message must name.
const BAD_SETS: &[(&str, &str)] = &[
    ("su.mass_kg=1e308", "su.mass_kg"),
    ("su.mass_kg=-1", "su.mass_kg"),
    ("planner.rate_hz=1e308", "planner.rate_hz"),
    (
        "planner.auto_duration_max_s=1e308",
        "planner.auto_duration_max_s",
    ),
    (
        "crawler.bar_accel_max_radps2=1e-300",
        "crawler.bar_accel_max_radps2",
    ),
    (
        "crawler.bar_speed_max_radps=1e-9",
        "crawler.bar_speed_max_radps",
    ),
    ("sim.step_s=1e-9", "sim.step_s"),
    (
        "sim.rapier_solver_iterations=1000000",
        "sim.rapier_solver_iterations",
    ),
    ("grid.count_x=10000", "grid.count_x"),
    ("gravity_mps2=0", "gravity_mps2"),
    ("fans.thrust_max_n=1e9", "fans.thrust_max_n"),
    ("room.size_x_m=1e6", "room.size_x_m"),
    ("limits.cu_speed_max_mps=0", "limits.cu_speed_max_mps"),
    ("sim.kp_n_per_m=1e12", "sim.kp_n_per_m"),
    ("su.mass_kg=inf", "su.mass_kg"),
    ("su.mass_kg=NaN", "su.mass_kg"),
];

/// The demo program with one replacement (which must apply).
fn demo_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(common::repo_path(DEMO)).expect("demo program");
    assert!(text.contains(from), "the demo has no `{from}`");
    text.replacen(from, to, 1)
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    // Every command, every out-of-range scene value.
    for cmd in scene_commands() {
        for (set, field) in BAD_SETS {
            let mut args = cmd.clone();
            args.extend(["--set", set]);
            v.push(case(format!("{} --set {set}", cmd[0]), &args, &[field]));
        }
    }
    // Flags out of range, or not numbers.
    for (args, wants) in [
        (
            vec!["plan", "--waypoints", WP, "--rate", "1e9"],
            vec!["--rate", "1e9"],
        ),
        (
            vec!["plan", "--waypoints", WP, "--rate", "0"],
            vec!["--rate"],
        ),
        (
            vec!["plan", "--waypoints", WP, "--rate", "NaN"],
            vec!["--rate"],
        ),
        (
            vec!["plan", "--waypoints", WP, "--rate", "-5"],
            vec!["--rate"],
        ),
        (
            vec!["plan", "--waypoints", WP, "--segment-duration", "1e-9"],
            vec!["--segment-duration"],
        ),
        (
            vec!["plan", "--waypoints", WP, "--segment-duration", "1e5"],
            vec!["--segment-duration"],
        ),
        (
            vec!["plan", "--waypoints", WP, "--segment-duration", "inf"],
            vec!["--segment-duration"],
        ),
        (
            vec!["plan", "--waypoints", WP, "--smoothness", "99"],
            vec!["--smoothness"],
        ),
        (
            vec!["simulate", "--waypoints", WP, "--step", "1e-9"],
            vec!["--step"],
        ),
        (
            vec!["simulate", "--waypoints", WP, "--duration", "1e9"],
            vec!["--duration"],
        ),
        (
            vec!["simulate", "--waypoints", WP, "--rate", "1e300"],
            vec!["--rate"],
        ),
        (
            vec!["simulate", "--waypoints", WP, "--plant-su-mass", "1e308"],
            vec!["--plant-su-mass"],
        ),
        (
            vec!["simulate", "--waypoints", WP, "--cable-bias", "1e3"],
            vec!["--cable-bias"],
        ),
        (
            vec![
                "simulate",
                "--waypoints",
                WP,
                "--disturb",
                "t=0.5,dur=0.1,fx=1e308",
            ],
            vec!["fx", "1e308"],
        ),
        (
            vec![
                "simulate",
                "--waypoints",
                WP,
                "--disturb",
                "t=NaN,dur=0.1,fx=1",
            ],
            vec!["t"],
        ),
        (
            vec![
                "simulate",
                "--waypoints",
                WP,
                "--disturb",
                "t=0.5,dur=1e9,fx=1",
            ],
            vec!["dur"],
        ),
        (
            vec![
                "simulate",
                "--waypoints",
                WP,
                "--fail-fan",
                "99999999999999999999",
            ],
            vec!["--fail-fan"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--frames",
                "0",
            ],
            vec!["--frames", "0"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--frames",
                "1e12",
            ],
            vec!["--frames"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--duration",
                "1e9",
            ],
            vec!["--duration"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--duration",
                "50000",
            ],
            vec!["frames", "budget"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--fps",
                "0",
            ],
            vec!["--fps"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--size",
                "100000x100000",
            ],
            vec!["--size"],
        ),
        (
            vec!["rehearse", DEMO, "--out", "{dir}/o", "--fps", "1e9"],
            vec!["--fps"],
        ),
        (
            vec!["rehearse", DEMO, "--out", "{dir}/o", "--rate", "1e9"],
            vec!["--rate"],
        ),
        (
            vec!["rehearse", DEMO, "--out", "{dir}/o", "--max-error", "NaN"],
            vec!["--max-error"],
        ),
        (vec!["view", "--exit-after", "-1"], vec!["--exit-after"]),
        (vec!["view", "--exit-after", "1e300"], vec!["--exit-after"]),
        (vec!["view", "--size", "0x0"], vec!["--size"]),
    ] {
        v.push(case(args.join(" "), &args, &wants));
    }
    // The robot link's flags.
    for (args, wants) in [
        (
            vec!["robot", "--listen", "tcp/127.0.0.1:1", "--watchdog-ms", "0"],
            vec!["--watchdog-ms"],
        ),
        (
            vec!["robot", "--listen", "tcp/127.0.0.1:1", "--loss", "2"],
            vec!["--loss"],
        ),
        (
            vec![
                "robot",
                "--listen",
                "tcp/127.0.0.1:1",
                "--latency-ms",
                "NaN",
            ],
            vec!["--latency-ms"],
        ),
        (
            vec!["robot", "--listen", "udp/127.0.0.1:1"],
            vec!["--listen", "tcp/HOST:PORT"],
        ),
        (
            vec!["robot", "--listen", "tcp/127.0.0.1:99999"],
            vec!["--listen"],
        ),
        (
            vec!["robot", "--listen", "quic/127.0.0.1:1"],
            vec!["--listen", "quic/127.0.0.1:1", "needs --tls-ca"],
        ),
        (
            vec!["robot", "--listen", "tcp/127.0.0.1:1", "--start", "40,0,-1"],
            vec!["--start", "outside the room"],
        ),
        (
            vec![
                "robot",
                "--listen",
                "tcp/127.0.0.1:1",
                "--set",
                "su.mass_kg=1e308",
            ],
            vec!["su.mass_kg"],
        ),
        (
            vec!["teleop", DEMO, "--yes", "--robot", "quic/127.0.0.1:1"],
            vec!["--connect", "quic/127.0.0.1:1", "needs --tls-ca"],
        ),
        (
            vec!["teleop", DEMO, "--yes", "--robot", "tcp/x"],
            vec!["--connect", "tcp/HOST:PORT"],
        ),
        (
            vec![
                "teleop",
                DEMO,
                "--yes",
                "--robot",
                "tcp/127.0.0.1:1",
                "--tolerance",
                "-1",
            ],
            vec!["--tolerance"],
        ),
        (
            vec![
                "teleop",
                "{dir}/nope.ron",
                "--yes",
                "--robot",
                "tcp/127.0.0.1:1",
            ],
            vec!["nope.ron"],
        ),
        (
            vec![
                "teleop",
                DEMO,
                "--yes",
                "--robot",
                "tcp/127.0.0.1:1",
                "--mcap",
                "{dir}/no/such/dir/t.mcap",
            ],
            vec!["t.mcap"],
        ),
        (vec!["view", "--record", "--no-record"], vec!["--no-record"]),
        (
            vec!["view", "--camera", "diagonal"],
            vec!["--camera", "iso, top, front, side"],
        ),
        (
            vec!["view", "--program", "{dir}/no_such.ron"],
            vec!["no_such.ron", "cannot read"],
        ),
        (
            vec![
                "view",
                "--program",
                "assets/programs/demo.ron",
                "--path",
                "assets/moves/paper_rectangle.ron",
            ],
            vec!["--program", "--path"],
        ),
        (vec!["render", "--ortho", "--ortho"], vec!["--ortho"]),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--hide",
                "labels,clouds",
            ],
            vec!["--hide", "`clouds`", "labels, legend, title, axes, shadows"],
        ),
        (
            vec![
                "rehearse",
                DEMO,
                "--frames",
                "--hide",
                "everything",
                "--out",
                "{dir}/r",
            ],
            vec!["--hide", "`everything`"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--camera",
                "eye=1,2,3;fov=40",
            ],
            vec!["--camera", "both eye= and target="],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--camera",
                "eye=1,2,3;target=1,2,3",
            ],
            vec!["--camera", "apart from the target"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--camera",
                "eye=1,2,3;target=0,0,0;fov=500",
            ],
            vec!["--camera", "`fov` = `500`", "1 to 170"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--camera",
                "eye=1,2,nan;target=0,0,0",
            ],
            vec!["--camera", "three finite numbers"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--camera",
                "diagonal",
            ],
            vec!["--camera", "iso, top, front, side"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/f",
                "--camera",
                "eye=4,0,0;target=0,0,-1",
                "--ortho",
            ],
            vec!["--ortho", "fixed shot"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/s.png",
                "--still",
                "-1",
            ],
            vec!["--still"],
        ),
        (
            vec![
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/s.png",
                "--still",
                "1",
                "--frames",
                "3",
            ],
            vec!["--still", "--frames"],
        ),
        // The viewer's live mode: checked before a window opens.
        (
            vec!["view", "--robot", "tcp/x"],
            vec!["--connect", "tcp/HOST:PORT"],
        ),
        (
            vec!["view", "--robot", "udp/127.0.0.1:7447"],
            vec!["--connect", "udp/127.0.0.1:7447"],
        ),
        (
            vec!["view", "--robot", "tcp/127.0.0.1:1", "--speed-max-mps", "0"],
            vec!["--speed-max-mps"],
        ),
        (
            vec![
                "view",
                "--robot",
                "tcp/127.0.0.1:1",
                "--speed-max-mps",
                "NaN",
            ],
            vec!["--speed-max-mps"],
        ),
        (
            vec!["view", "--robot", "tcp/127.0.0.1:1", "--namespace", "x"],
            vec!["--namespace"],
        ),
    ] {
        v.push(case(args.join(" "), &args, &wants));
    }
    // The robot link's secure mode: all three TLS files or none, each a
    // readable PEM file of its kind, tls endpoints only with them and only tls
    // endpoints with them, operators only over TLS.
    const PEM_CERT: &str = "-----BEGIN CERTIFICATE-----\nMA==\n-----END CERTIFICATE-----\n";
    let tls = |ca: &str, cert: &str, key: &str| -> Vec<String> {
        vec![
            "--tls-ca".into(),
            format!("{{dir}}/{ca}"),
            "--tls-cert".into(),
            format!("{{dir}}/{cert}"),
            "--tls-key".into(),
            format!("{{dir}}/{key}"),
        ]
    };
    for (mut args, extra, files, wants) in [
        (
            vec![
                "robot",
                "--listen",
                "tls/127.0.0.1:1",
                "--tls-ca",
                "{dir}/ca.pem",
                "--tls-cert",
                "{dir}/c.pem",
            ],
            vec![],
            vec![],
            vec!["--tls-key", "all three"],
        ),
        (
            vec![
                "teleop",
                DEMO,
                "--yes",
                "--robot",
                "tls/127.0.0.1:1",
                "--tls-key",
                "{dir}/k.pem",
            ],
            vec![],
            vec![],
            vec!["--tls-ca, --tls-cert", "all three"],
        ),
        (
            vec!["robot", "--listen", "tls/127.0.0.1:1"],
            tls("nope.pem", "c.pem", "k.pem"),
            vec![("c.pem", PEM_CERT), ("k.pem", PEM_CERT)],
            vec!["--tls-ca", "nope.pem", "cannot be read"],
        ),
        (
            vec!["robot", "--listen", "tls/127.0.0.1:1"],
            tls("ca.pem", "c.pem", "k.pem"),
            vec![
                ("ca.pem", "not a certificate"),
                ("c.pem", PEM_CERT),
                ("k.pem", PEM_CERT),
            ],
            vec!["--tls-ca", "ca.pem", "PEM"],
        ),
        (
            vec!["robot", "--listen", "tls/127.0.0.1:1"],
            tls("ca.pem", "c.pem", "k.pem"),
            vec![
                ("ca.pem", PEM_CERT),
                ("c.pem", PEM_CERT),
                ("k.pem", PEM_CERT),
            ],
            vec!["--tls-key", "k.pem", "private key"],
        ),
        (
            vec!["robot", "--listen", "tls/127.0.0.1:1"],
            vec![],
            vec![],
            vec!["--listen", "tls/127.0.0.1:1", "needs --tls-ca"],
        ),
        (
            vec!["teleop", DEMO, "--yes", "--robot", "tls/127.0.0.1:1"],
            vec![],
            vec![],
            vec!["--connect", "tls/127.0.0.1:1", "needs --tls-ca"],
        ),
        (
            vec!["robot", "--listen", "tcp/127.0.0.1:1"],
            tls("ca.pem", "c.pem", "k.pem"),
            vec![],
            vec!["--listen", "tcp/127.0.0.1:1", "must be quic/HOST:PORT"],
        ),
        (
            vec!["teleop", DEMO, "--yes", "--robot", "tcp/127.0.0.1:1"],
            tls("ca.pem", "c.pem", "k.pem"),
            vec![],
            vec!["--connect", "tcp/127.0.0.1:1", "must be quic/HOST:PORT"],
        ),
        (
            vec![
                "robot",
                "--listen",
                "tcp/127.0.0.1:1",
                "--operator",
                "operator",
            ],
            vec![],
            vec![],
            vec!["--operator", "needs --tls-ca"],
        ),
    ] {
        let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
        args.extend(extra);
        let mut c = case(args.join(" "), &args, &wants);
        for (name, text) in files {
            c = c.file(name, text.to_string());
        }
        v.push(c);
    }
    // Recordings go into a folder; a file there is refused before a window opens.
    v.push(
        case(
            "view --record-dir FILE",
            &["view", "--record-dir", "{dir}/a_file", "--record"],
            &["--record-dir", "a_file", "not a folder"],
        )
        .file("a_file", "x\n".into()),
    );
    // Waypoints outside the room, named by their index.
    for (points, wants) in [
        (
            "0.6,0.6,-0.9;40,0.9,-1.0",
            vec!["point 2", "outside the room"],
        ),
        ("0.6,0.6,-0.9;1.2,0.9,-1.0;1e308,0,-1", vec!["point 3"]),
        ("0.6,0.6,-0.9;1.2,0.9,-50", vec!["point 2", "z"]),
        ("-5,0.6,-0.9;1.2,0.9,-1.0", vec!["point 1"]),
        ("0.6,0.6,-0.9;NaN,0.9,-1.0", vec!["point 2"]),
    ] {
        for cmd in ["plan", "simulate", "render"] {
            let mut args = vec![cmd, "--waypoints", points];
            if cmd == "render" {
                args.extend(["--out", "{dir}/f"]);
            }
            v.push(case(format!("{cmd} --waypoints {points}"), &args, &wants));
        }
    }
    // Program files with hostile values, each named with its field.
    for (from, to, wants) in [
        (
            "duration: Seconds(2.5)",
            "duration: Seconds(1e5)",
            vec!["moves[0].duration"],
        ),
        (
            "duration: Seconds(2.5)",
            "duration: Seconds(-1)",
            vec!["moves[0].duration"],
        ),
        ("dwell_s: 0.5)", "dwell_s: 1e300)", vec!["moves[0].dwell_s"]),
        (
            "target_m: (1.2, 0.9, -1.0)",
            "target_m: (40.0, 0.9, -1.0)",
            vec!["moves[0].target_m[0]", "outside the room"],
        ),
        (
            "target_m: (1.2, 0.9, -1.0)",
            "target_m: (1e308, 0.9, -1.0)",
            vec!["moves[0].target_m[0]"],
        ),
        (
            "start_m: (0.6, 0.6, -0.9)",
            "start_m: (0.6, 0.6, -90.0)",
            vec!["start_m[2]"],
        ),
        (
            "settle_s: 1.0,",
            "settle_s: 1.0, end_s: Some(0.0),",
            vec!["end_s"],
        ),
        (
            "Gust(at_s: 7.0",
            "Gust(at_s: 1e12",
            vec!["disturbances[0].at_s"],
        ),
        (
            "duration_s: 0.3",
            "duration_s: 1e9",
            vec!["disturbances[0].duration_s"],
        ),
        (
            "force_n: (5.0, -2.0, 0.0)",
            "force_n: (1e308, -2.0, 0.0)",
            vec!["disturbances[0].force_n[0]"],
        ),
        (
            "force_n: (5.0, -2.0, 0.0)",
            "force_n: (NaN, -2.0, 0.0)",
            vec!["disturbances[0].force_n[0]"],
        ),
        ("settle_s: 1.0,", "settle_s: -1.0,", vec!["settle_s"]),
    ] {
        v.push(
            case(
                format!("rehearse with {to}"),
                &[
                    "rehearse",
                    "{dir}/p.ron",
                    "--plant",
                    "single",
                    "--out",
                    "{dir}/out",
                ],
                &wants,
            )
            .file("p.ron", demo_with(from, to)),
        );
    }
    // A program of 100 000 moves is refused at once, by its count.
    let many: String = (0..100_000)
        .map(|_| "(target_m: (1.2, 0.9, -1.0)),")
        .collect();
    v.push(
        case(
            "rehearse 100000 moves",
            &[
                "rehearse",
                "{dir}/p.ron",
                "--plant",
                "single",
                "--out",
                "{dir}/out",
            ],
            &["moves", "100000"],
        )
        .file(
            "p.ron",
            format!("MoveProgram(name: \"many\", start_m: (0.6, 0.6, -0.9), moves: [{many}])"),
        ),
    );
    // Input files that are no files, or endless ones.
    for (flag, cmd) in [("--scene", "plan"), ("--path", "plan")] {
        for (path, wants) in [
            ("/dev/zero", vec!["16 MiB"]),
            ("{dir}", vec!["folder"]),
            ("{dir}/nope.ron", vec!["nope.ron"]),
        ] {
            let mut args = vec![cmd, flag, path];
            if flag == "--scene" {
                args.extend(["--waypoints", WP]);
            }
            v.push(case(args.join(" "), &args, &wants));
        }
    }
    v.push(case(
        "rehearse /dev/zero",
        &["rehearse", "/dev/zero", "--out", "{dir}/o"],
        &["16 MiB"],
    ));
    // Outputs that cannot be written.
    for (args, wants) in [
        (
            vec!["plan", "--path", RECT, "--out", "{dir}"],
            vec!["folder"],
        ),
        (
            vec!["plan", "--path", RECT, "--summary", "/proc/nope/s.json"],
            vec!["/proc/nope"],
        ),
        (
            vec![
                "simulate",
                "--path",
                RECT,
                "--plant",
                "single",
                "--out",
                "/proc/nope/s.csv",
            ],
            vec!["/proc/nope"],
        ),
        (
            vec![
                "view",
                "--exit-after",
                "0.1",
                "--screenshot",
                "/proc/nope/s.png",
            ],
            vec!["--screenshot"],
        ),
        (
            vec![
                "view",
                "--exit-after",
                "0.1",
                "--dump-state",
                "/proc/nope/s.json",
            ],
            vec!["--dump-state"],
        ),
        (
            vec!["rehearse", DEMO, "--plant", "single", "--out", "/proc/nope"],
            vec!["/proc/nope"],
        ),
        // One rule for output folders: the folder is made, not the ones above it.
        (
            vec!["rehearse", DEMO, "--plant", "single", "--out", "{dir}/a/b"],
            vec!["a/b", "does not exist"],
        ),
        (
            vec!["log", "{dir}/nope.mcap", "--csv", "{dir}/a/b"],
            vec!["nope.mcap"],
        ),
    ] {
        v.push(case(args.join(" "), &args, &wants));
    }
    v.push(
        case(
            "render --out /proc/nope",
            &[
                "render",
                "--waypoints",
                WP,
                "--out",
                "/proc/nope",
                "--frames",
                "2",
            ],
            &["/proc/nope"],
        )
        .gpu(),
    );
    v.push(case(
        "render a frame larger than the budget",
        &[
            "render",
            "--waypoints",
            WP,
            "--size",
            "8192x8192",
            "--frames",
            "1",
            "--out",
            "{dir}/f",
        ],
        &["pixels a frame", "--size", "budget"],
    ));
    v.push(
        case(
            "render --out into a missing folder",
            &[
                "render",
                "--waypoints",
                WP,
                "--out",
                "{dir}/a/frames",
                "--frames",
                "1",
            ],
            &["a/frames", "does not exist"],
        )
        .gpu(),
    );
    // Logs that are no logs, or broken ones.
    v.push(case(
        "log of a missing file",
        &["log", "{dir}/nope.mcap"],
        &["nope.mcap"],
    ));
    v.push(
        case(
            "log of an empty file",
            &["log", "{dir}/empty.mcap"],
            &["empty.mcap", "byte 0", "empty"],
        )
        .file("empty.mcap", String::new()),
    );
    v.push(
        case(
            "log of a text file",
            &["log", "{dir}/text.mcap"],
            &["text.mcap", "byte 0", "not an MCAP file"],
        )
        .file("text.mcap", "topic,type\n/a,b\n".into()),
    );
    let whole = small_log();
    v.push(
        case(
            "log of a truncated log",
            &["log", "{dir}/cut.mcap", "--csv", "{dir}/csv"],
            &["cut.mcap", "byte ", "truncated", "messages recovered"],
        )
        .bytes("cut.mcap", whole[..whole.len() / 2].to_vec()),
    );
    v.push(
        case(
            "log --topics of a topic it lacks",
            &[
                "log",
                "{dir}/ok.mcap",
                "--csv",
                "{dir}/csv",
                "--topics",
                "/nope",
            ],
            &["--topics", "/nope", "/sim/su_pose"],
        )
        .bytes("ok.mcap", whole),
    );
    v
}

/// A small whole log: 50 SU poses.
fn small_log() -> Vec<u8> {
    use acroboter::link::PoseStamped;
    let mut w = acroboter::log::LogWriter::new(std::io::Cursor::new(Vec::new())).expect("a writer");
    for k in 0..50u64 {
        let mut p = PoseStamped::default();
        p.pose.position.x = k as f64;
        w.write(&acroboter::log::SIM_SU_POSE, k * 10_000_000, &p)
            .expect("written");
    }
    w.finish().expect("closed").into_inner()
}

/// Run `c` in its own folder under `root`; the failure, if any.
fn run_case(c: &Case, root: &Path, index: usize) -> Result<(), String> {
    let dir = root.join(format!("case{index}"));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    for (name, text) in &c.files {
        std::fs::write(dir.join(name), text).map_err(|e| e.to_string())?;
    }
    let args: Vec<String> = c
        .args
        .iter()
        .map(|a| a.replace("{dir}", &dir.display().to_string()))
        .collect();
    let bin = env!("CARGO_BIN_EXE_acroboter");
    let mut cmd = if c.gpu {
        let mut cmd = Command::new(bin);
        cmd.args(&args);
        cmd
    } else {
        // 4 GiB of address space: an unbounded allocation aborts the case.
        let mut cmd = Command::new("sh");
        cmd.arg("-c")
            .arg("ulimit -v 4194304; exec \"$0\" \"$@\"")
            .arg(bin)
            .args(&args);
        cmd
    };
    let xdg = common::private_dir(&dir, "xdg");
    let mut child = cmd
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("XDG_RUNTIME_DIR", xdg)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("could not start: {e}"))?;
    let limit = Duration::from_secs(60);
    let started = Instant::now();
    let status = loop {
        match child.try_wait().map_err(|e| e.to_string())? {
            Some(s) => break s,
            None if started.elapsed() > limit => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("still running after {limit:?}: a hang"));
            }
            None => std::thread::sleep(Duration::from_millis(20)),
        }
    };
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    let failure = |why: &str| {
        Err(format!(
            "{why}\n  exit: {status}\n  stderr: {stderr}\n  stdout: {}",
            String::from_utf8_lossy(&out.stdout)
        ))
    };
    if status.code() != Some(1) {
        return failure("expected exit status 1");
    }
    if lines.len() != 1 || !lines[0].starts_with("error: ") {
        return failure("expected one line `error: …` on stderr");
    }
    for w in &c.wants {
        if !lines[0].contains(w.as_str()) {
            return failure(&format!("the error does not name `{w}`"));
        }
    }
    // Nothing written but the case's own inputs and the runtime folder.
    let left = files_under(&dir);
    let inputs: Vec<PathBuf> = c.files.iter().map(|(n, _)| dir.join(n)).collect();
    let stray: Vec<&PathBuf> = left
        .iter()
        .filter(|p| !inputs.contains(p) && !p.starts_with(dir.join("xdg")))
        .collect();
    if !stray.is_empty() {
        return failure(&format!("a failing run left files: {stray:?}"));
    }
    Ok(())
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files_under(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

#[test]
fn every_hostile_input_is_one_clear_error_in_bounded_time() {
    let root = common::temp_dir();
    let cases = cases();
    assert!(cases.len() > 150, "{} cases", cases.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(c) = cases.get(i) else { break };
                if let Err(why) = run_case(c, root.path(), i) {
                    failures.lock().unwrap().push(format!(
                        "{}: acroboter {}\n  {why}",
                        c.name,
                        c.args.join(" ")
                    ));
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} hostile cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// A failing run replaces nothing: outputs that were there stay as they
/// were when a later output of the same run cannot be written.
#[test]
fn a_failing_run_leaves_existing_outputs_as_they_were() {
    let dir = common::temp_dir();
    let d = dir.path();
    // plan: the CSV is fine, the summary cannot be written.
    let csv = d.join("plan.csv");
    std::fs::write(&csv, "old\n").unwrap();
    common::acroboter(["plan", "--path", RECT, "--out"])
        .arg(&csv)
        .args(["--summary", "/proc/nope/s.json"])
        .run()
        .fails_with(1);
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "old\n");
    // rehearse: sim.csv is a folder; report.json must not change.
    let out = d.join("out");
    std::fs::create_dir_all(out.join("sim.csv")).unwrap();
    std::fs::write(out.join("report.json"), "old report\n").unwrap();
    let e = common::acroboter(["rehearse", DEMO, "--plant", "single", "--out"])
        .arg(&out)
        .run()
        .fails_with(1)
        .stderr;
    assert!(e.contains("sim.csv"), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.join("report.json")).unwrap(),
        "old report\n"
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["report.json", "sim.csv"], "temporaries left");
}

/// A reader that goes away (`| head -1`) ends the listing quietly.
#[test]
fn a_closed_stdout_ends_quietly() {
    for args in [
        vec!["scene", "--fields"],
        vec!["scene", "--ranges"],
        vec!["plan", "--path", RECT],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_acroboter"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader goes away at once
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}
