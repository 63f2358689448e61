//! The simulated response on the reference plants: each plant reproduces its own
//! plan; DESIGN.md's cross-model figure; energy conservation; slack; the fan
//! stabiliser against open loop; a failed fan; model mismatch.

use crate::common;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{DurationOverride, Plan, PlanOptions};
use acroboter::plant::{
    simulate, Disturbance, Integrator, PlantKind, SimOptions, CC_COLUMNS, LINK_TENSION_COLUMN,
    SAMPLE_COLUMNS,
};
use common::{acroboter, read_json, temp_dir, waypoint_plan, Csv, RECTANGLE_PATH};

/// The paper's rectangle planned with `model`, smoothness `k`.
fn rectangle(model: Model, k: usize) -> Plan {
    common::rectangle_plan_default_rate(model, k)
}

#[test]
fn each_reference_plant_tracks_its_own_plan_within_1e_5() {
    let scene = Scene::prototype();
    for (plant, model, k) in [
        (PlantKind::Single, Model::Single, 4),
        (PlantKind::Double, Model::Double, 6),
        (PlantKind::Double, Model::Spatial, 6),
    ] {
        for integrator in [Integrator::Rk4, Integrator::Dopri5] {
            let mut o = SimOptions::new(&scene, plant);
            o.integrator = integrator;
            let run = simulate(&scene, &rectangle(model, k), &o).unwrap();
            let m = &run.metrics;
            assert!(
                m.max_err_m < 1e-5,
                "{plant:?} plant, {model} plan, {integrator:?}: max error {} m",
                m.max_err_m
            );
            assert!(m.residual_swing_m < 1e-5);
            assert!(run.slack.is_empty());
            assert!(
                m.peak_mc_tension_n > 28.0 && m.peak_mc_tension_n < 33.0,
                "{}",
                m.peak_mc_tension_n
            );
        }
    }
}

/// DESIGN.md: "A forward simulation of the exact double pendulum driven by the
/// `single` plan misses the path by about 10 mm." (It would miss by far more with
/// the printed eq. 7, and by nothing if the plant ignored the CC's mass.)
#[test]
fn the_double_plant_driven_by_the_single_plan_misses_by_about_10_mm() {
    let scene = Scene::prototype();
    let run = simulate(
        &scene,
        &rectangle(Model::Single, 4),
        &SimOptions::new(&scene, PlantKind::Double),
    )
    .unwrap();
    let e = run.metrics.max_err_m * 1e3;
    assert!((9.0..=11.0).contains(&e), "max error {e} mm");
    // and with k = 4 the double plan's own corner jumps cost about as much
    let run = simulate(
        &scene,
        &rectangle(Model::Double, 4),
        &SimOptions::new(&scene, PlantKind::Double),
    )
    .unwrap();
    assert!(
        run.metrics.max_err_m > 5e-3,
        "k = 4 double plan: {}",
        run.metrics.max_err_m
    );
}

/// A single-model plan that holds the SU at `at` (`x,y,z`) for `seconds`.
fn hold_plan(scene: &Scene, at: &str, seconds: f64) -> Plan {
    let mut opts = PlanOptions::new(Model::Single);
    opts.durations = Some(DurationOverride::Seconds(seconds));
    waypoint_plan(scene, &format!("{at};{at}"), &opts)
}

/// A pendulum pushed once and then left alone for 60 s keeps its energy: RK4 at
/// 1 kHz drifts by less than 1e-9 of the swing's energy (stated bound).
#[test]
fn passive_pendulum_energy_drift_over_60_s_is_bounded() {
    let scene = Scene::prototype();
    let p = hold_plan(&scene, "1.5,1.5,-0.82", 0.5);
    for plant in [PlantKind::Single, PlantKind::Double] {
        let mut o = SimOptions::new(&scene, plant);
        o.settle_window_s = 60.0;
        o.disturbances
            .push(Disturbance::parse("t=0.0,dur=0.2,fx=4,fy=2").unwrap());
        let run = simulate(&scene, &p, &o).unwrap();
        let m = scene.su.mass_kg;
        let g = scene.gravity_mps2;
        let energy = |s: &acroboter::plant::SimSample| {
            acroboter::plant::point_mass_energy_j(m, g, s.su_m, s.su_vel_mps)
        };
        let after: Vec<_> = run.samples.iter().filter(|s| s.t_s >= 0.3).collect();
        let e0 = energy(after[0]);
        let bottom = m * g * -0.82;
        let swing = e0 - bottom;
        assert!(swing > 1e-3, "the push must set it swinging ({swing} J)");
        if plant == PlantKind::Single {
            let drift = after
                .iter()
                .map(|s| (energy(s) - e0).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "passive pendulum, 60 s, RK4 at 1 kHz: energy drift {drift:.3e} J of {swing:.3e} J"
            );
            assert!(
                drift < 1e-9 * swing.max(1.0),
                "energy drift {drift} J of {swing} J"
            );
        } else {
            // the CC's energy is not in the SU's: check the swing does not grow
            let amp = after
                .iter()
                .map(|s| (s.su_m[0] - 1.5).hypot(s.su_m[1] - 1.5))
                .fold(0.0, f64::max);
            assert!(amp < 0.2, "swing amplitude {amp} m");
        }
    }
}

#[test]
fn a_winch_paying_out_faster_than_the_su_can_fall_goes_slack() {
    let scene = Scene::prototype();
    let mut opts = PlanOptions::new(Model::Single);
    opts.durations = Some(DurationOverride::Seconds(0.6));
    let p = waypoint_plan(&scene, "1.5,1.5,-0.6;1.5,1.5,-2.0", &opts);
    assert!(
        p.violations.iter().any(|v| v.rule == "tension_margin"),
        "the plan itself says so"
    );
    let run = simulate(&scene, &p, &SimOptions::new(&scene, PlantKind::Single)).unwrap();
    assert!(!run.slack.is_empty(), "slack must be reported");
    let iv = run.slack[0];
    assert!(
        iv.t0_s > 0.0 && iv.t1_s < 0.6 && iv.t1_s > iv.t0_s,
        "{iv:?}"
    );
}

#[test]
fn the_stabiliser_removes_the_swing_a_push_leaves() {
    let scene = Scene::prototype();
    let p = rectangle(Model::Double, 6);
    let push = Disturbance::parse("t=3.0,dur=0.2,fx=6,fy=-3").unwrap();
    let mut open = SimOptions::new(&scene, PlantKind::Double);
    open.disturbances.push(push);
    let mut closed = open.clone();
    closed.stabilise = true;
    let a = simulate(&scene, &p, &open).unwrap().metrics;
    let b = simulate(&scene, &p, &closed).unwrap().metrics;
    assert!(
        a.residual_swing_m > 0.05,
        "the push leaves {} m of swing open loop",
        a.residual_swing_m
    );
    // Stated factor: at least 100× less residual swing with the fans.
    assert!(
        b.residual_swing_m * 100.0 < a.residual_swing_m,
        "open {} m, stabilised {} m",
        a.residual_swing_m,
        b.residual_swing_m
    );
    assert!(b.max_err_m < a.max_err_m && b.settle_s < a.settle_s);
}

#[test]
fn a_failed_fan_degrades_but_does_not_break_the_run() {
    let scene = Scene::prototype();
    let p = rectangle(Model::Double, 6);
    let mut o = SimOptions::new(&scene, PlantKind::Double);
    o.stabilise = true;
    o.disturbances
        .push(Disturbance::parse("t=3.0,dur=0.2,fx=6,fy=-3").unwrap());
    let healthy = simulate(&scene, &p, &o).unwrap();
    o.failed_fans = vec![1];
    let failed = simulate(&scene, &p, &o).unwrap();
    assert!(
        failed.samples.iter().all(|s| s.fan_thrust_n[1] == 0.0),
        "fan 2 gives nothing"
    );
    assert!(failed.samples.iter().any(|s| s.fan_thrust_n[0] != 0.0));
    assert!(failed.metrics.max_err_m >= healthy.metrics.max_err_m * 0.999);
    assert!(
        failed.metrics.residual_swing_m < 0.01,
        "still recovers: {}",
        failed.metrics.residual_swing_m
    );
    o.failed_fans = vec![7];
    assert!(
        simulate(&scene, &p, &o).is_err(),
        "a fan the scene does not have"
    );
}

#[test]
fn model_mismatch_shows_in_the_error() {
    let scene = Scene::prototype();
    let p = rectangle(Model::Double, 6);
    let mut o = SimOptions::new(&scene, PlantKind::Double);
    o.plant_su_mass_kg = Some(3.4);
    let heavy = simulate(&scene, &p, &o).unwrap();
    assert!(
        heavy.metrics.max_err_m > 1e-4,
        "SU mass mismatch: {}",
        heavy.metrics.max_err_m
    );
    let mut o = SimOptions::new(&scene, PlantKind::Single);
    o.cable_length_bias_m = 0.01;
    let biased = simulate(&scene, &rectangle(Model::Single, 4), &o).unwrap();
    // 1 cm lower at rest, and a longer pendulum than the plan expects swings a little
    let e = biased.metrics.max_err_m;
    assert!((0.0099..0.015).contains(&e), "1 cm longer cable: {e}");
}

#[test]
fn disturbance_specs_are_checked() {
    assert!(Disturbance::parse("t=1,dur=0.1,fx=5").is_ok());
    let e = Disturbance::parse("t=1,fx=5").unwrap_err().to_string();
    assert!(e.contains("dur"), "{e}");
    let e = Disturbance::parse("t=1,dur=0.1,fq=5")
        .unwrap_err()
        .to_string();
    assert!(e.contains("fq"), "{e}");
    let e = Disturbance::parse("t=1,dur=x").unwrap_err().to_string();
    assert!(e.contains("`x`"), "{e}");
}

/// `acroboter simulate` of the rectangle on the double plant, k = 6.
fn simulate_double_k6() -> common::Bin {
    acroboter([
        "simulate",
        "--path",
        RECTANGLE_PATH,
        "--plant",
        "double",
        "--smoothness",
        "6",
    ])
}

#[test]
fn simulate_command_writes_csv_and_summary() {
    let dir = temp_dir();
    let csv = dir.path().join("sim.csv");
    let json = dir.path().join("sim.json");
    simulate_double_k6()
        .args([
            "--stabilise",
            "--disturb",
            "t=3,dur=0.2,fx=5",
            "--rate",
            "100",
        ])
        .arg("--out")
        .arg(&csv)
        .arg("--summary")
        .arg(&json)
        .run()
        .ok();
    let table = Csv::read(&csv);
    let mut columns = SAMPLE_COLUMNS.to_vec();
    columns.extend(CC_COLUMNS);
    columns.push(LINK_TENSION_COLUMN);
    assert_eq!(table.header, columns, "the double plant's columns");
    assert_eq!(table.rows.len(), 1101, "11 s at 100 Hz, after the header");
    let s = read_json(&json);
    for k in [
        "max_err_m",
        "rms_err_m",
        "residual_swing_m",
        "settle_s",
        "real_time_factor",
    ] {
        assert!(s[k].is_number(), "{k}: {}", s[k]);
    }
    let bad = acroboter(["simulate", "--path", RECTANGLE_PATH, "--disturb", "t=1"])
        .run()
        .fails_with(1);
    assert!(bad.stderr.contains("dur"));
}

/// The plant interface on its own, with a command source of the test's making: a
/// pivot that starts gliding at constant velocity under a resting pendulum. The
/// SU swings, and the minimal coordinates keep its cable exactly 0.9 m long
/// (no constraint drift), step by step through `Plant::step`.
#[test]
fn plant_interface_steps_a_reference_plant_with_any_command_source() {
    use acroboter::plant::{ActuatorCommand, CommandSource, Plant, ReferencePlant};
    struct Glide;
    impl CommandSource for Glide {
        fn at(&self, t: f64) -> ActuatorCommand {
            ActuatorCommand {
                t_s: t,
                s: [0.3 * t, 0.1 * t, 0.0],
                s_vel: [0.3, 0.1, 0.0],
                s_acc: [0.0; 3],
                l1: [0.9, 0.0, 0.0],
                l2: None,
                oc_length_m: [f64::NAN; 3],
                oc_rate_mps: [f64::NAN; 3],
                su_des: [0.3 * t, 0.1 * t, -0.9],
                su_des_vel: [0.3, 0.1],
            }
        }
    }
    let scene = Scene::prototype();
    let opts = SimOptions::new(&scene, PlantKind::Single);
    let mut plant = ReferencePlant::new(&scene, &opts, &Glide.at(0.0));
    let dt = 1e-3;
    let mut t = 0.0;
    for _ in 0..2000 {
        plant.step(&Glide, t, dt, &[0.0; 6], [0.0; 3]);
        t += dt;
    }
    let st = plant.state(&Glide.at(t), &[0.0; 6], [0.0; 3]);
    let c = Glide.at(t);
    let l = ((st.su_m[0] - c.s[0]).powi(2)
        + (st.su_m[1] - c.s[1]).powi(2)
        + (st.su_m[2] - c.s[2]).powi(2))
    .sqrt();
    assert!((l - 0.9).abs() < 1e-12, "cable length {l}");
    assert!(st.mc_tension_n > 0.0 && !st.slack);
}

#[test]
fn compare_shows_open_loop_and_stabilised_side_by_side() {
    let dir = temp_dir();
    let json = dir.path().join("c.json");
    let text = simulate_double_k6()
        .args(["--disturb", "t=3,dur=0.2,fx=6,fy=-3", "--compare"])
        .arg("--summary")
        .arg(&json)
        .run()
        .ok()
        .stdout;
    assert!(
        text.contains("open loop")
            && text.contains("stabilised")
            && text.contains("residual swing (mm)"),
        "{text}"
    );
    let s = read_json(&json);
    let open = s["open_loop"]["residual_swing_m"].as_f64().unwrap();
    let closed = s["residual_swing_m"].as_f64().unwrap();
    assert!(closed * 100.0 < open, "open {open}, stabilised {closed}");
    // Open loop never settles within the window: said in words, not as the
    // window's length; the stabilised run settles.
    let row = text
        .lines()
        .find(|l| l.contains("settle time after end"))
        .unwrap_or_else(|| panic!("no settle row: {text}"));
    let cells: Vec<&str> = row.split_whitespace().rev().take(2).collect();
    assert_eq!(cells[1], "never", "{row}");
    assert!(cells[0].parse::<f64>().is_ok(), "{row}");
    assert_eq!(s["settled"], serde_json::json!(true), "{s}");
}
