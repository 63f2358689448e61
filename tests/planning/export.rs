//! The actuator export is fit for a robot: `acroboter check` accepts what a
//! passing rehearsal writes and refuses a hand-corrupted export with its
//! reason; the fans' columns are the plan's feedforward, whatever the
//! rehearsal's disturbances; a simulated outcome that breaks a tolerance fails
//! the run with the move, the rule and the time.

use crate::common;

use common::{acroboter, read_json, read_text, temp_dir, Csv, DEMO, DEMO_PATH};
use std::path::Path;

/// Rehearse `program` (a path) into `out`, expecting exit `code`; stdout.
fn rehearse(program: &Path, out: &Path, extra: &[&str], code: i32) -> String {
    let o = acroboter(["rehearse", "--plant", "double", "--out"])
        .arg(out)
        .args(extra)
        .arg(program)
        .run();
    if code == 0 {
        o.ok().stdout
    } else {
        o.fails_with(code).stdout
    }
}

/// Rewrite the CSV with `edit` applied to data row `row` (0-based), and put
/// the new file's hash in the metadata so that only `edit` is wrong.
fn corrupt(dir: &Path, row: usize, edit: impl Fn(&mut Vec<String>, &Csv)) {
    let csv_path = dir.join("actuators.csv");
    let text = read_text(&csv_path);
    let table = Csv::parse(&text);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[row + 1].split(',').map(String::from).collect();
    edit(&mut cells, &table);
    lines[row + 1] = cells.join(",");
    let new = lines.join("\n") + "\n";
    std::fs::write(&csv_path, &new).expect("write the corrupted CSV");
    let meta_path = dir.join("actuators.json");
    let mut meta = read_json(&meta_path);
    meta["csv_sha256"] = acroboter::apps::rehearse::sha256_hex(new.as_bytes()).into();
    let json = serde_json::to_string_pretty(&meta).expect("metadata as JSON");
    std::fs::write(&meta_path, json).expect("write the metadata");
}

fn check(dir: &Path, extra: &[&str]) -> common::Output {
    acroboter(["check"])
        .arg(dir.join("actuators.csv"))
        .args(extra)
        .run()
}

#[test]
fn check_accepts_a_passing_export_and_refuses_each_corruption_with_its_reason() {
    let tmp = temp_dir();
    let good = tmp.path().join("good");
    let stdout = rehearse(Path::new(DEMO_PATH), &good, &[], 0);
    assert!(
        stdout.contains("check") && stdout.contains("OK"),
        "{stdout}"
    );
    let ok = check(&good, &["--program", DEMO_PATH]).ok().stdout;
    assert!(ok.contains("OK"), "{ok}");
    let meta = read_json(&good.join("actuators.json"));
    assert_eq!(meta["format"], "acroboter-actuators");
    assert_eq!(meta["format_version"], 1);
    assert_eq!(meta["verdict"]["plans_feasible"], true);
    assert_eq!(meta["verdict"]["outcome_ok"], true);
    assert_eq!(meta["start"]["gripping_end"], 1);
    assert_eq!(meta["scene_sha256"].as_str().unwrap().len(), 64);

    // Each corruption on a fresh copy, with the reason it must give.
    let copy = |name: &str| {
        let d = tmp.path().join(name);
        std::fs::create_dir_all(&d).unwrap();
        for f in ["actuators.csv", "actuators.json"] {
            std::fs::copy(good.join(f), d.join(f)).unwrap();
        }
        d
    };
    // a joint jump in the middle of the run
    let d = copy("jump");
    corrupt(&d, 400, |c, t| {
        let k = t.col("bar_heading_rad");
        c[k] = (c[k].parse::<f64>().unwrap() + 0.2).to_string();
    });
    let out = check(&d, &[]).fails_with(5).stdout;
    assert!(
        out.contains("row 402")
            && out.contains("bar_heading_rad")
            && out.contains("not continuous"),
        "{out}"
    );
    // the arm beyond its range (and so the winch not where the row says)
    let d = copy("limit");
    corrupt(&d, 300, |c, t| c[t.col("arm_length_m")] = "0.9".into());
    let out = check(&d, &[]).fails_with(5).stdout;
    assert!(
        out.contains("row 302") && out.contains("arm_length_m") && out.contains("outside"),
        "{out}"
    );
    // a rate above its speed limit
    let d = copy("speed");
    corrupt(&d, 200, |c, t| c[t.col("mc_rate_mps")] = "0.9".into());
    let out = check(&d, &[]).fails_with(5).stdout;
    assert!(
        out.contains("mc_rate_mps") && out.contains("speed limit"),
        "{out}"
    );
    // the CSV edited without updating the metadata: the hash gives it away
    let d = copy("hash");
    let text = read_text(&d.join("actuators.csv")).replacen("0.005,", "0.006,", 1);
    std::fs::write(d.join("actuators.csv"), text).unwrap();
    let out = check(&d, &[]).fails_with(5).stdout;
    assert!(out.contains("csv_sha256"), "{out}");
    // another scene than the one it was made on
    let out = check(&good, &["--set", "crawler.arm_max_m=0.5"])
        .fails_with(5)
        .stdout;
    assert!(out.contains("scene_sha256"), "{out}");
    // another program
    let other = tmp.path().join("other.ron");
    std::fs::write(&other, DEMO.replace("name: \"demo\"", "name: \"other\"")).unwrap();
    let out = check(&good, &["--program", other.to_str().unwrap()])
        .fails_with(5)
        .stdout;
    assert!(out.contains("program_sha256"), "{out}");
    // a gripper change without its event
    let d = copy("grip");
    let t = Csv::read(&d.join("actuators.csv"));
    let swap = t
        .rows
        .iter()
        .position(|r| r[t.col("gripper_event")].contains(";release "))
        .expect("the demo swaps anchors");
    corrupt(&d, swap, |c, t| c[t.col("gripper_event")] = String::new());
    let out = check(&d, &[]).fails_with(5).stdout;
    assert!(out.contains("without a grip and a release event"), "{out}");
    // no metadata at all
    let d = copy("nometa");
    std::fs::remove_file(d.join("actuators.json")).unwrap();
    let err = check(&d, &[]).fails_with(1).stderr;
    assert!(
        err.starts_with("error: ") && err.contains("actuators.json"),
        "{err}"
    );
}

#[test]
fn the_fans_columns_are_feedforward_with_or_without_a_gust() {
    let tmp = temp_dir();
    let calm_program = tmp.path().join("calm.ron");
    let a = DEMO.find("disturbances: [").unwrap();
    let b = a + DEMO[a..].find("],").unwrap() + 2;
    std::fs::write(
        &calm_program,
        format!("{}disturbances: [],{}", &DEMO[..a], &DEMO[b..]),
    )
    .unwrap();
    let (gusty, calm) = (tmp.path().join("gusty"), tmp.path().join("calm"));
    rehearse(Path::new(DEMO_PATH), &gusty, &[], 0);
    rehearse(&calm_program, &calm, &[], 0);
    let (g, c) = (
        Csv::read(&gusty.join("actuators.csv")),
        Csv::read(&calm.join("actuators.csv")),
    );
    assert_eq!(g.rows.len(), c.rows.len());
    let fans: Vec<usize> = (1..=6)
        .map(|f| g.col(&format!("fan{f}_feedforward_n")))
        .collect();
    for (rg, rc) in g.rows.iter().zip(&c.rows) {
        for &k in &fans {
            assert_eq!(
                rg[k], rc[k],
                "fan column {} differs at t = {}",
                g.header[k], rg[0]
            );
        }
    }
    // the simulated runs did differ: the gust is in sim.csv, not in the export
    assert_ne!(
        read_text(&gusty.join("sim.csv")),
        read_text(&calm.join("sim.csv"))
    );
    // --no-fans leaves them out, and the metadata says so
    let lean = tmp.path().join("lean");
    rehearse(Path::new(DEMO_PATH), &lean, &["--no-fans"], 0);
    let l = Csv::read(&lean.join("actuators.csv"));
    assert!(
        !l.header.iter().any(|h| h.starts_with("fan")),
        "{:?}",
        l.header
    );
    assert_eq!(
        read_json(&lean.join("actuators.json"))["fan_columns"],
        "omitted"
    );
    check(&lean, &[]).ok();
}

#[test]
fn an_outcome_beyond_its_tolerance_fails_with_the_move_the_rule_and_the_time() {
    let tmp = temp_dir();
    let program = tmp.path().join("shove.ron");
    // the demo with the stabiliser off and a hard shove while crossing
    let text = DEMO
        .replace("stabilise: true", "stabilise: false")
        .replace("force_n: (5.0, -2.0, 0.0)", "force_n: (12.0, -6.0, 0.0)");
    std::fs::write(&program, text).unwrap();
    let out = tmp.path().join("out");
    let stdout = rehearse(&program, &out, &[], 4);
    assert!(stdout.contains("outcome FAILED"), "{stdout}");
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["totals"]["feasible"], true, "the plans hold");
    assert_eq!(report["totals"]["outcome_ok"], false);
    let failed: Vec<&serde_json::Value> = report["moves"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["outcome_ok"] == false)
        .collect();
    assert!(!failed.is_empty());
    let v = &failed[0]["outcome_violations"][0];
    assert_eq!(v["rule"], "max_error");
    let t = v["t_s"].as_f64().unwrap();
    assert!(
        t >= 0.0
            && v["message"]
                .as_str()
                .unwrap()
                .starts_with(failed[0]["name"].as_str().unwrap()),
        "{v}"
    );
    assert!(
        !out.join("actuators.csv").exists(),
        "an export for a failed outcome"
    );
    // a looser tolerance lets the same run pass
    rehearse(
        &program,
        &tmp.path().join("loose"),
        &["--max-error", "5", "--max-residual-swing", "5"],
        0,
    );
}
