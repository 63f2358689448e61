//! `acroboter plan` end to end: files written, columns, exit codes, one-line errors.

use crate::common;
use common::{acroboter, read_json, read_text, run_with_outputs, temp_dir, Csv, RECTANGLE_PATH};

#[test]
fn plan_writes_csv_and_summary_for_the_paper_rectangle() {
    let (_dir, csv, json) = run_with_outputs(
        &[
            "plan",
            "--path",
            RECTANGLE_PATH,
            "--model",
            "spatial",
            "--rate",
            "100",
        ],
        "plan",
    );
    let table = Csv::read(&csv);
    let (header, rows) = (&table.header, table.numbers());
    for col in [
        "t",
        "su_x",
        "su_y",
        "su_z",
        "cu_x",
        "cu_y",
        "mc_length",
        "mc_tension",
        "swing_rad",
        "cc_x",
        "cc_y",
        "cc_z",
        "oc1_length",
        "oc1_tension",
        "oc3_tension",
    ] {
        assert!(
            header.iter().any(|h| h == col),
            "missing column {col} in {header:?}"
        );
    }
    assert_eq!(rows.len(), 801, "8 s at 100 Hz plus t = 0");
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let summary = read_json(&json);
    assert_eq!(summary["duration_s"], 8.0);
    assert_eq!(summary["feasible"], true);
    assert_eq!(summary["model"], "spatial");
    assert!(summary["max_swing_rad"].as_f64().unwrap() > 0.05);
    assert!(summary["max_cu_speed_mps"].as_f64().unwrap() > 0.2);
    assert!(summary["max_cu_accel_mps2"].as_f64().unwrap() > 0.5);
    assert!(summary["violations"].as_array().unwrap().is_empty());
    assert_eq!(summary["segments"].as_array().unwrap().len(), 4);
}

#[test]
fn single_model_csv_has_no_cc_columns_and_full_precision() {
    let dir = temp_dir();
    let csv = dir.path().join("p.csv");
    acroboter([
        "plan",
        "--waypoints",
        "0,0,-0.82;0.3,0,-0.82",
        "--segment-duration",
        "2",
        "--model",
        "single",
        "--rate",
        "50",
    ])
    .arg("--out")
    .arg(&csv)
    .run()
    .ok();
    let text = read_text(&csv);
    let table = Csv::parse(&text);
    let (header, rows) = (&table.header, table.numbers());
    assert!(!header.iter().any(|h| h.starts_with("cc_")));
    // shortest round-trip f64: some values carry 15+ significant digits
    assert!(text
        .lines()
        .nth(10)
        .unwrap()
        .split(',')
        .any(|v| v.len() > 15));
    let last = rows.last().unwrap();
    assert_eq!(last[0], 2.0);
    assert!((last[1] - 0.3).abs() < 1e-12, "ends at the target");
}

#[test]
fn infeasible_move_exits_3_unless_allowed() {
    let args = [
        "plan",
        "--waypoints",
        "0,0,-0.9;2,0,-0.9",
        "--segment-duration",
        "0.5",
        "--model",
        "single",
    ];
    let stdout = acroboter(args).run().fails_with(3).stdout;
    assert!(
        stdout.contains("INFEASIBLE") && stdout.contains("CU speed"),
        "{stdout}"
    );
    acroboter(args).arg("--allow-infeasible").run().ok();
}

/// Runs `args`, checks exit code 1 and a one-line `error: ` on stderr, and returns it.
fn one_line_error(args: &[&str]) -> String {
    let err = acroboter(args).run().fails_with(1).stderr;
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// Each case's `args` end in a one-line error holding every one of its `wants`.
fn one_line_errors_hold(cases: &[(&[&str], &[&str])]) {
    for (args, wants) in cases {
        let e = one_line_error(args);
        for want in *wants {
            assert!(e.contains(want), "{args:?}: {want}: {e}");
        }
    }
}

const TWO_POINTS: &str = "0,0,-0.8;1,0,-0.8";

#[test]
fn bad_input_gives_one_line_errors_that_name_the_field() {
    one_line_errors_hold(&[
        (
            &["plan", "--waypoints", "0,0,-0.8;1,x,-0.8"],
            &["point 2 y", "\"x\""],
        ),
        (
            &["plan", "--waypoints", "0,0,-0.8"],
            &["at least two points"],
        ),
        (
            &["plan", "--waypoints", "0,0,-0.8;1,0,0.2"],
            &["z must be < 0"],
        ),
        (
            &["plan", "--waypoints", TWO_POINTS, "--set", "su.mass_kg=-3"],
            &["su.mass_kg", "-3"],
        ),
        (
            &["plan", "--waypoints", TWO_POINTS, "--set", "nonsense=1"],
            &["nonsense"],
        ),
        (
            &["plan", "--waypoints", TWO_POINTS, "--smoothness", "9"],
            &["--smoothness 9"],
        ),
        (
            &["plan", "--waypoints", TWO_POINTS, "--rate", "0"],
            &["--rate 0"],
        ),
        (
            &["plan", "--path", "/nonexistent/move.ron"],
            &["/nonexistent/move.ron"],
        ),
    ]);
    let dir = temp_dir();
    let bad = dir.path().join("bad_scene.ron");
    std::fs::write(&bad, "Scene(\n  name: \"x\",\n  gravity_mps2: ,\n)").unwrap();
    let e = one_line_error(&[
        "plan",
        "--waypoints",
        "0,0,-0.8;1,0,-0.8",
        "--scene",
        bad.to_str().unwrap(),
    ]);
    assert!(e.contains("bad_scene.ron:3:"), "{e}");
}

#[test]
fn set_changes_the_plan() {
    let dir = temp_dir();
    let run = |extra: &[&str], name: &str| {
        let csv = dir.path().join(name);
        acroboter([
            "plan",
            "--path",
            RECTANGLE_PATH,
            "--model",
            "double",
            "--rate",
            "10",
        ])
        .args(extra)
        .arg("--out")
        .arg(&csv)
        .run()
        .ok();
        Csv::read(&csv)
    };
    let a = run(&[], "a.csv");
    let base = a.numbers();
    let heavy = run(&["--set", "su.mass_kg=3.5", "--set", "h=0.4"], "b.csv").numbers();
    let tension = a.col("mc_tension");
    let cc_z = a.col("cc_z");
    assert!((base[0][tension] - 3.1 * 9.81).abs() < 1e-9);
    assert!((heavy[0][tension] - 3.8 * 9.81).abs() < 1e-9);
    assert!((heavy[0][cc_z] - (-0.82 + 0.4)).abs() < 1e-12);
}

#[test]
fn scene_subcommand_prints_a_scene_that_loads_back() {
    let text = acroboter(["scene", "--set", "m_su=3.0"]).run().ok().stdout;
    let scene = acroboter::inputs::Scene::from_ron_str(&text, "printed").unwrap();
    assert_eq!(scene.su.mass_kg, 3.0);
    let fields = acroboter(["scene", "--fields"]).run().stdout;
    assert!(fields.contains("cc.elevation_m = 0.5"), "{fields}");
}

#[test]
fn move_file_errors_name_line_column_and_field() {
    let dir = temp_dir();
    let bad = dir.path().join("m.ron");
    std::fs::write(&bad, "MovePath(\n  start: (0.0, 0.0, -0.8),\n  waypoints: [\n    (position_m: (1.0, 0.0 -0.8)),\n  ],\n)").unwrap();
    let e = one_line_error(&["plan", "--path", bad.to_str().unwrap()]);
    assert!(e.contains("m.ron:4:"), "{e}");
    std::fs::write(&bad, "MovePath(start: (0.0, 0.0, -0.8), waypoints: [(position_m: (1.0, 0.0, -0.8), duration: Seconds(-2.0))])").unwrap();
    let e = one_line_error(&["plan", "--path", bad.to_str().unwrap()]);
    assert!(
        e.contains("waypoints[0].duration") && e.contains("-2"),
        "{e}"
    );
    std::fs::write(&bad, "MovePath(start: (0.0, 0.0, -0.8), waypoints: [(position_m: (1.0, 0.0, -0.8), dwell_s: -1.0)])").unwrap();
    let e = one_line_error(&["plan", "--path", bad.to_str().unwrap()]);
    assert!(e.contains("waypoints[0].dwell_s"), "{e}");
    let e = one_line_error(&[
        "plan",
        "--waypoints",
        "0,0,-0.8;1,0,-0.8",
        "--segment-duration",
        "0",
    ]);
    assert!(e.contains("--segment-duration 0"), "{e}");
}

/// Regression tests for the review of the first three issues: inputs that used to
/// abort, produce NaN, or be silently ignored now give one-line errors.
#[test]
fn review_regressions_give_clear_errors() {
    one_line_errors_hold(&[
        (
            &[
                "plan",
                "--waypoints",
                TWO_POINTS,
                "--segment-duration",
                "2",
                "--rate",
                "1e12",
            ],
            &["1e12", "--rate"],
        ),
        (
            &[
                "simulate",
                "--path",
                RECTANGLE_PATH,
                "--plant",
                "single",
                "--cable-bias",
                "-2",
            ],
            &["--cable-bias -2", "from -1 to 1 m"],
        ),
        (
            &[
                "simulate",
                "--path",
                RECTANGLE_PATH,
                "--plant",
                "single",
                "--duration",
                "3",
            ],
            &["--duration 3", "8.000"],
        ),
        (
            &["plan", "--waypoints", TWO_POINTS, "--set", "fans.count=8"],
            &["fans.count", "8"],
        ),
    ]);
    let fields = acroboter(["scene", "--fields", "--set", "su.mass_kg=3.3"])
        .run()
        .stdout;
    assert!(
        fields.contains("room.min_xy_m.0 = -0.3"),
        "array entries listed: {fields}"
    );
    assert!(
        fields.contains("su.mass_kg = 3.3"),
        "the loaded scene's values"
    );
}
