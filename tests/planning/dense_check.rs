//! Limits hold between samples: the verdict and the figures come from a dense
//! check of the continuous trajectory, so they are the same whatever the output
//! rate, a coarse rate never makes an infeasible move feasible, and a segment far
//! too short is reported as infeasible with finite figures.

use crate::common;
use acroboter::inputs::Scene;
use acroboter::planning::{DurationOverride, Model, Plan, PlanOptions, PlanStats};
use common::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::collections::BTreeSet;

/// A rushed move: 0.3 s for a 0.67 m move.
const RUSHED: &str = "0.6,0.6,-0.9;1.2,0.9,-1.0";

/// `w` planned with `model`, segments `dur` s (None: automatic), at `rate_hz`.
fn plan_at(w: &str, model: Model, dur: Option<f64>, rate_hz: f64) -> Plan {
    let mut opts = PlanOptions::new(model);
    opts.durations = Some(dur.map_or(DurationOverride::Auto, DurationOverride::Seconds));
    opts.rate_hz = Some(rate_hz);
    waypoint_plan(&Scene::prototype(), w, &opts)
}

fn rules(p: &Plan) -> BTreeSet<String> {
    p.violations.iter().map(|v| v.rule.clone()).collect()
}

/// The figures of the stats that are extremes, by name.
fn extremes(s: &PlanStats) -> [(&'static str, f64); 11] {
    [
        ("max_swing_rad", s.max_swing_rad),
        ("max_mc_swing_rad", s.max_mc_swing_rad),
        ("max_cu_speed_mps", s.max_cu_speed_mps),
        ("max_cu_accel_mps2", s.max_cu_accel_mps2),
        ("max_winch_speed_mps", s.max_winch_speed_mps),
        ("max_cu_lead_m", s.max_cu_lead_m),
        ("mc_length_min_m", s.mc_length_min_m),
        ("mc_length_max_m", s.mc_length_max_m),
        ("mc_tension_min_n", s.mc_tension_min_n),
        ("mc_tension_max_n", s.mc_tension_max_n),
        ("min_tension_margin_mps2", s.min_tension_margin_mps2),
    ]
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-6)
}

/// The plan at `rate_hz` and at 1 kHz agree: same rules broken, same worst
/// values and times, same extremes (to 1e-9); and no output sample at 1 kHz
/// goes beyond the dense extremes by more than the resolution's 1e-3.
fn same_verdict(w: &str, model: Model, dur: Option<f64>, rate_hz: f64) {
    let coarse = plan_at(w, model, dur, rate_hz);
    let fine = plan_at(w, model, dur, 1000.0);
    assert_eq!(rules(&coarse), rules(&fine), "{w} {dur:?} at {rate_hz} Hz");
    for (a, b) in coarse.violations.iter().zip(&fine.violations) {
        assert!(
            close(a.worst_value, b.worst_value, 1e-9) && (a.worst_t_s - b.worst_t_s).abs() < 1e-9,
            "{w} {dur:?} at {rate_hz} Hz: {a} vs {b}"
        );
        assert!(a.worst_value.is_finite());
    }
    for ((name, a), (_, b)) in extremes(&coarse.stats)
        .into_iter()
        .zip(extremes(&fine.stats))
    {
        assert!(a.is_finite() && close(a, b, 1e-9), "{name}: {a} vs {b}");
    }
    // Where the cable goes slack (z̈ + g through 0) the single model's CU has a
    // pole: its figures are unbounded there, and the rule says so; elsewhere no
    // output sample sees more than the dense check.
    if rules(&fine).contains("tension_margin") {
        return;
    }
    let s = &fine.stats;
    let seen = fine
        .samples
        .iter()
        .fold(0.0f64, |m, x| m.max(x.cu_vel_mps[0].hypot(x.cu_vel_mps[1])));
    assert!(
        seen <= s.max_cu_speed_mps * (1.0 + 1e-3) + 1e-12,
        "{seen} > {}",
        s.max_cu_speed_mps
    );
    let seen = fine
        .samples
        .iter()
        .fold(0.0f64, |m, x| m.max(x.mc_tension_n));
    assert!(
        seen <= s.mc_tension_max_n * (1.0 + 1e-3) + 1e-9,
        "{seen} > {}",
        s.mc_tension_max_n
    );
}

#[test]
fn the_rushed_example_breaks_the_same_rules_at_2_hz_and_at_1_khz() {
    let slow = plan_at(RUSHED, Model::Single, Some(0.3), 2.0);
    assert!(!slow.feasible(), "a coarse rate hid the violations");
    assert!(rules(&slow).contains("cu_speed"), "{:?}", rules(&slow));
    same_verdict(RUSHED, Model::Single, Some(0.3), 2.0);
    let v = slow
        .violations
        .iter()
        .find(|v| v.rule == "cu_speed")
        .expect("CU speed");
    assert!(v.worst_value > 1.0 && v.worst_value.is_finite(), "{v}");
}

#[test]
fn the_paper_rectangle_and_the_automatic_durations_do_not_depend_on_the_rate() {
    same_verdict(
        "0,0,-0.82;0.3,0,-0.82;0.3,0.4,-1.02",
        Model::Spatial,
        Some(2.0),
        7.0,
    );
    same_verdict("0.3,0.3,-0.9;2.1,1.5,-1.2", Model::Single, None, 3.0);
    let auto = plan_at("0.3,0.3,-0.9;2.1,1.5,-1.2", Model::Single, None, 2.0);
    let fine = plan_at("0.3,0.3,-0.9;2.1,1.5,-1.2", Model::Single, None, 1000.0);
    assert_eq!(auto.segments[0].duration_s, fine.segments[0].duration_s);
    assert!(auto.feasible(), "{:?}", auto.violations);
}

#[test]
fn a_millisecond_segment_is_infeasible_with_finite_figures() {
    // The shortest segment the ranges allow (1e-9 s is refused at the door).
    for rate in [2.0, 1000.0] {
        let p = plan_at(RUSHED, Model::Single, Some(1e-3), rate);
        assert!(!p.feasible(), "feasible from {} samples", p.samples.len());
        assert!(p.violations.iter().any(|v| v.time_scalable));
        for v in &p.violations {
            assert!(v.worst_value.is_finite() && v.limit.is_finite(), "{v}");
            assert!(
                !v.to_string().contains("NaN") && !v.to_string().contains("inf"),
                "{v}"
            );
        }
        for (name, x) in extremes(&p.stats) {
            assert!(x.is_finite(), "{name} = {x}");
        }
    }
}

#[test]
fn the_binary_says_infeasible_at_any_rate() {
    let mut texts = Vec::new();
    for rate in ["2", "1000"] {
        let out = acroboter([
            "plan",
            "--waypoints",
            RUSHED,
            "--segment-duration",
            "0.3",
            "--rate",
            rate,
        ])
        .run()
        .fails_with(3);
        assert!(out.stdout.contains("INFEASIBLE"), "{}", out.stdout);
        assert!(
            out.stdout.contains("CU speed above the maximum"),
            "{}",
            out.stdout
        );
        // the figures line is the same whatever the rate
        let figures = out
            .stdout
            .lines()
            .find(|l| l.contains("CU speed ≤"))
            .expect("a figures line")
            .to_string();
        texts.push(figures);
    }
    assert_eq!(texts[0], texts[1]);
}

#[test]
fn the_binary_writes_no_non_finite_figure_for_a_millisecond_segment() {
    let dir = temp_dir();
    let (csv, json) = (dir.path().join("p.csv"), dir.path().join("p.json"));
    let out = acroboter([
        "plan",
        "--waypoints",
        RUSHED,
        "--segment-duration",
        "0.001",
        "--rate",
        "1000",
    ])
    .outputs(&csv, &json)
    .run()
    .fails_with(3);
    let bad = |text: &str| {
        text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.'))
            .any(|w| matches!(w, "NaN" | "nan" | "inf" | "Infinity"))
    };
    assert!(
        out.stdout.contains("INFEASIBLE") && !bad(&out.stdout),
        "{}",
        out.stdout
    );
    // serde writes a non-finite number as null
    let v = read_json(&json);
    let stats = v["stats"].as_object().expect("stats");
    for (key, x) in stats {
        assert!(
            x.is_number() || key == "cable_tension_min_n",
            "stats.{key} = {x}"
        );
    }
    let violations = v["violations"].as_array().expect("violations");
    assert!(!violations.is_empty());
    for x in violations {
        for key in ["worst_value", "limit", "first_t_s", "last_t_s", "worst_t_s"] {
            assert!(x[key].is_number(), "{key} in {x}");
        }
    }
    assert!(!bad(&read_text(&csv)), "the CSV has a non-finite figure");
}

/// Random waypoint moves, durations and output rates from 1 Hz to 2 kHz.
fn move_cases() -> impl Strategy<Value = (String, f64, f64, bool)> {
    (
        proptest::collection::vec((0.3f64..3.3, 0.3f64..3.9, -1.8f64..-0.8), 2..4),
        0.05f64..3.0,
        0.0f64..(2000f64).log10(),
        any::<bool>(),
    )
        .prop_map(|(pts, dur, lg, spatial)| {
            let w = pts
                .iter()
                .map(|(x, y, z)| format!("{x:.3},{y:.3},{z:.3}"))
                .collect::<Vec<_>>()
                .join(";");
            (w, dur, 10f64.powf(lg), spatial)
        })
}

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(32, 13))]
    /// Seeded and short, for CI.
    #[test]
    fn the_verdict_does_not_depend_on_the_output_rate((w, dur, rate, spatial) in move_cases()) {
        let model = if spatial { Model::Spatial } else { Model::Single };
        same_verdict(&w, model, Some(dur), rate);
    }
}

proptest! {
    #![proptest_config(config(200, 1313))]
    /// The longer run: `cargo test --release --test planning dense_check:: -- --ignored`.
    #[test]
    #[ignore]
    fn the_verdict_does_not_depend_on_the_output_rate_long((w, dur, rate, spatial) in move_cases()) {
        let model = if spatial { Model::Spatial } else { Model::Single };
        same_verdict(&w, model, Some(dur), rate);
    }
}
