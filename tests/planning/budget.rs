//! Hostile inputs against the run budget: values that would make
//! a command allocate or loop without bound — sample counts from the rate,
//! the duration or a tiny bar speed, long moves, many waypoints and moves,
//! long simulations and renders — must each end, within seconds, with exit
//! 1 and one line naming the value and the budget (never a panic, an abort
//! or a hang); a few are legitimate and must give a correct result.

use crate::common;
use common::{acroboter, temp_dir, DEMO_PATH};
use std::time::{Duration, Instant};

const WP: &str = "0.6,0.6,-0.9;1.2,0.9,-1.0";

/// A program of `moves` moves of `duration` each, as RON.
fn program(moves: usize, duration: &str) -> String {
    let mut text = String::from(
        "MoveProgram(name: \"hostile\", start_m: (1.2, 1.2, -0.9), model: spatial, stabilise: true, moves: [\n",
    );
    for k in 0..moves {
        let x = if k % 2 == 0 { 1.5 } else { 1.2 };
        text += &format!("  (name: \"m{k}\", target_m: ({x}, 1.2, -0.9), duration: {duration}),\n");
    }
    text += "], disturbances: [])\n";
    text
}

/// `n` waypoints along a zig-zag, as `--waypoints` takes them.
fn waypoints(n: usize) -> String {
    (0..n)
        .map(|k| format!("{},1.2,-0.9", if k % 2 == 0 { 1.2 } else { 1.5 }))
        .collect::<Vec<_>>()
        .join(";")
}

/// Runs `args` and checks it exits 1 within `limit` with one `error:` line
/// that holds every one of `expect`.
fn refused(args: &[String], expect: &[&str], limit: Duration) {
    let dir = temp_dir();
    let started = Instant::now();
    let out = acroboter(args)
        .runtime_dir_in(dir.path())
        .run()
        .fails_with(1);
    let took = started.elapsed();
    // Waypoint lists run long: name the command by its first words.
    let args: Vec<String> = args.iter().map(|a| a.chars().take(60).collect()).collect();
    let lines: Vec<&str> = out.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: one line, got {:?}", out.stderr);
    assert!(lines[0].starts_with("error: "), "{args:?}: {}", lines[0]);
    for e in expect {
        assert!(lines[0].contains(e), "{args:?}: `{e}` not in {}", lines[0]);
    }
    assert!(took < limit, "{args:?}: took {took:?}");
}

fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

#[test]
fn hostile_values_are_refused_quickly_with_the_value_and_the_budget() {
    let dir = temp_dir();
    let out = dir.path().join("out");
    let out = out.to_str().expect("UTF-8 path");
    let fast = Duration::from_secs(10);
    let budget = "over the run budget";
    let plan = |extra: &[&str]| {
        let mut a = strings(&["plan", "--waypoints", WP]);
        a.extend(strings(extra));
        a
    };
    let sim = |extra: &[&str]| {
        let mut a = strings(&["simulate", "--waypoints", WP]);
        a.extend(strings(extra));
        a
    };
    let rehearse = |extra: &[&str]| {
        let mut a = strings(&["rehearse", DEMO_PATH, "--plant", "single", "--out", out]);
        a.extend(strings(extra));
        a
    };
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        // Samples from the rate (each value within its range; the ranges
        // refuse 1e9 Hz at the door, tests/app/hostile.rs).
        (
            plan(&["--rate", "100000", "--segment-duration", "60"]),
            vec!["plan:", "samples", budget],
        ),
        (
            plan(&["--rate", "20000", "--segment-duration", "600"]),
            vec!["plan:", "samples", budget],
        ),
        (
            plan(&[
                "--set",
                "planner.rate_hz=100000",
                "--segment-duration",
                "100",
            ]),
            vec!["plan:", "samples", budget],
        ),
        (
            rehearse(&["--set", "planner.rate_hz=100000", "--budget-mb", "20"]),
            vec!["plan:", "samples", "over the run budget of 20.0 MiB"],
        ),
        // Samples from the duration.
        (
            plan(&["--segment-duration", "3600"]),
            vec!["plan:", "samples", budget],
        ),
        (
            plan(&["--segment-duration", "3000", "--rate", "2000"]),
            vec!["plan:", "samples", budget],
        ),
        // Anchor-grid cells (the scene's ranges keep the grid in the room:
        // a small budget shows the check), and the budget flag itself.
        (
            plan(&["--budget-mb", "0.01"]),
            vec!["anchor grid", "cells", "10.2 KiB"],
        ),
        (
            plan(&["--budget-mb", "0.5"]),
            vec!["plan:", "samples", "512.0 KiB"],
        ),
        // Many waypoints.
        (
            strings(&["plan", "--waypoints", &waypoints(9999), "--rate", "5000"]),
            vec!["plan:", "samples", budget],
        ),
        (
            strings(&["plan", "--waypoints", &waypoints(3000), "--rate", "20000"]),
            vec!["plan:", "samples", budget],
        ),
        // Plant steps and recorded rows.
        (
            sim(&["--step", "1e-5", "--duration", "1000"]),
            vec!["simulate:", "plant steps", budget],
        ),
        (
            sim(&["--duration", "86400"]),
            vec!["simulate:", "plant steps", budget],
        ),
        (
            sim(&["--duration", "30000"]),
            vec!["simulate:", "plant steps", budget],
        ),
        // Frames.
        (
            strings(&[
                "render",
                "--waypoints",
                WP,
                "--duration",
                "86400",
                "--out",
                out,
            ]),
            vec!["render:", "frames", budget],
        ),
        (
            strings(&[
                "render",
                "--waypoints",
                WP,
                "--frames",
                "200000",
                "--out",
                out,
            ]),
            vec!["render:", "frames", budget],
        ),
    ];
    for (args, expect) in &cases {
        refused(args, expect, fast);
    }
}

#[test]
fn long_and_many_moves_in_a_program_are_refused_before_they_are_all_planned() {
    let dir = temp_dir();
    let cases = [
        (program(10, "Seconds(3600.0)"), "plant steps"),
        (program(1, "Seconds(3600.0)"), "samples"),
        (program(9_999, "Seconds(3.0)"), "plant steps"),
    ];
    for (k, (text, what)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("p{k}.ron"));
        std::fs::write(&path, text).expect("write the program");
        let args = vec![
            "rehearse".to_string(),
            path.display().to_string(),
            "--plant".into(),
            "single".into(),
            "--out".into(),
            dir.path().join("out").display().to_string(),
        ];
        refused(
            &args,
            &[what, "over the run budget"],
            Duration::from_secs(20),
        );
    }
}

#[test]
fn tiny_bar_speeds_and_accelerations_give_a_result_quickly() {
    // A short move needs no rotation: the slow bar is planned around, fast.
    // The lowest the ranges allow (lower ones are refused at the door,
    // tests/app/hostile.rs).
    for set in [
        "crawler.bar_speed_max_radps=0.01",
        "crawler.bar_accel_max_radps2=0.01",
    ] {
        let started = Instant::now();
        let out = acroboter([
            "plan",
            "--waypoints",
            WP,
            "--set",
            set,
            "--allow-infeasible",
        ])
        .run();
        assert!(
            matches!(out.code(), Some(0) | Some(1)),
            "{set}: {} {}",
            out.status,
            out.stderr
        );
        assert!(started.elapsed() < Duration::from_secs(10), "{set}");
    }
}
