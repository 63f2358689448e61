//! The rapier3d platform: it tracks the spatial plan within 0.2 mm at every
//! solver iteration count and step tried, its MC goes slack as a real cable
//! does, it reports the SU's contacts, and the fans recover a push and hold the
//! plate's yaw.

use crate::common;
use acroboter::inputs::{MovePath, Scene};
use acroboter::planning::Model;
use acroboter::planning::{plan, DurationOverride, Plan, PlanOptions};
use acroboter::plant::simulate_with_contacts;
use acroboter::plant::{simulate, Disturbance, PlantKind, SimOptions};
use common::{rectangle_plan_default_rate, waypoint_plan};

/// The paper's rectangle, spatial model, k = 6.
fn spatial_rectangle() -> Plan {
    rectangle_plan_default_rate(Model::Spatial, 6)
}

/// What limits the tracking: the ropes' iterated, slightly soft constraint solver
/// in f32 (the plan itself is exact: the reference plants follow it to 1e-11 m).
#[test]
fn a_spatial_plan_is_required() {
    let scene = Scene::prototype();
    let p = rectangle_plan_default_rate(Model::Single, 4);
    let e = simulate(&scene, &p, &SimOptions::new(&scene, PlantKind::Rapier))
        .unwrap_err()
        .to_string();
    assert!(e.contains("spatial"), "{e}");
}

#[test]
fn rapier_ropes_go_slack_when_the_winch_pays_out_too_fast() {
    let scene = Scene::prototype();
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.durations = Some(DurationOverride::Seconds(0.6));
    let p = waypoint_plan(&scene, "1.5,1.5,-0.8;1.5,1.5,-2.0", &opts);
    let run = simulate(&scene, &p, &SimOptions::new(&scene, PlantKind::Rapier)).unwrap();
    assert!(!run.slack.is_empty(), "a rope must go slack");
    assert!(run.slack[0].t0_s < 0.6, "{:?}", run.slack);
}

#[test]
fn contacts_with_obstacles_are_reported() {
    let scene = Scene::prototype();
    // Lower the SU onto the table (top at z = −1.83 m) and hold it there.
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.durations = Some(DurationOverride::Seconds(4.0));
    let p = waypoint_plan(&scene, "2.2,2.8,-1.2;2.2,2.8,-1.85", &opts);
    assert!(
        p.violations.iter().any(|v| v.rule == "obstacle:table"),
        "the plan warns first"
    );
    let (_, contacts) =
        simulate_with_contacts(&scene, &p, &SimOptions::new(&scene, PlantKind::Rapier)).unwrap();
    let c = contacts
        .iter()
        .find(|c| c.with == "table")
        .expect("contact with the table");
    assert!(c.interval.t0_s > 2.0 && c.interval.t0_s < 4.5, "{c:?}");
}

#[test]
fn fans_recover_a_push_on_the_rapier_platform() {
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let mut open = SimOptions::new(&scene, PlantKind::Rapier);
    open.disturbances
        .push(Disturbance::parse("t=3.0,dur=0.2,fx=6,fy=-3").unwrap());
    let mut closed = open.clone();
    closed.stabilise = true;
    let a = simulate(&scene, &p, &open).unwrap().metrics;
    let b = simulate(&scene, &p, &closed).unwrap().metrics;
    // Stated factor: at least 50× less residual swing with the fans.
    assert!(
        b.residual_swing_m * 50.0 < a.residual_swing_m,
        "open {} m, stabilised {} m",
        a.residual_swing_m,
        b.residual_swing_m
    );
    closed.failed_fans = vec![4];
    let c = simulate(&scene, &p, &closed).unwrap().metrics;
    assert!(
        c.residual_swing_m * 20.0 < a.residual_swing_m,
        "with a failed fan: {} m",
        c.residual_swing_m
    );
}

/// The crawler's bar and arm move with the gait: at every step the bar's midpoint
/// is half a spacing from a present anchor, and the arm's far end (twice the arm's
/// centre minus the bar's midpoint) is over the winch body.
#[test]
fn crawler_bodies_follow_the_gait() {
    use acroboter::plant::{CommandSource, PlanCommands, Plant};
    let scene = Scene::prototype();
    // automatic duration: as fast as the cables and the crawler allow
    let opts = PlanOptions::new(Model::Spatial);
    let p = waypoint_plan(&scene, "0.3,1.2,-0.9;2.4,1.2,-0.9", &opts);
    assert!(p.feasible(), "{:?}", p.violations);
    assert!(!p.gait.swaps.is_empty());
    let so = SimOptions::new(&scene, PlantKind::Rapier);
    let cmds = PlanCommands::new(&scene, &p, &so);
    let mut plant = acroboter::plant::RapierPlant::new(&scene, &p, &so, &cmds.at(0.0)).unwrap();
    let d = scene.grid.spacing_m;
    let dt = so.step_s;
    let steps = (p.path.duration_s() / dt) as usize;
    for i in 0..steps {
        let t = i as f64 * dt;
        plant.step(&cmds, t, dt, &[0.0; 6], [0.0; 3]);
        let (bar, arm, winch) = plant.crawler_pose();
        let tip = [2.0 * arm[0] - bar[0], 2.0 * arm[1] - bar[1]];
        let off = (tip[0] - winch[0]).hypot(tip[1] - winch[1]);
        assert!(
            off < 1e-5,
            "arm tip {off} m from the winch at t = {}",
            t + dt
        );
        let near = (0..7)
            .flat_map(|i| (0..8).map(move |j| (i, j)))
            .map(|(i, j)| ((bar[0] - i as f64 * d).hypot(bar[1] - j as f64 * d) - 0.5 * d).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 1e-5,
            "bar midpoint not half a spacing from an anchor at t = {}",
            t + dt
        );
        assert!((bar[2] - scene.room.ceiling_offset_m).abs() < 1e-6);
    }
}

/// Four waypoints from a seeded LCG in the middle of the room, automatic
/// durations (the `rope_sweep` example's `random` path).
fn spatial_random(seed: u64) -> Plan {
    let mut next = common::seeded_unit(seed);
    let pts: Vec<String> = (0..4)
        .map(|_| {
            let (x, y, z) = (0.6 + 2.4 * next(), 0.6 + 2.4 * next(), -1.5 + 0.7 * next());
            format!("{x:.3},{y:.3},{z:.3}")
        })
        .collect();
    let path = MovePath::from_waypoint_list(&pts.join(";")).expect("the seeded waypoints parse");
    let p = plan(
        &Scene::prototype(),
        &path,
        &PlanOptions::new(Model::Spatial),
    )
    .expect("the seeded path plans");
    assert!(p.feasible(), "{:?}", p.violations);
    p
}

/// Largest distance of the run's MC tension from the plan's at the same time, N.
fn mc_tension_error(scene: &Scene, p: &Plan, run: &acroboter::plant::SimRun) -> f64 {
    let params = acroboter::planning::ModelParams::from_scene(scene);
    let end = p.path.duration_s();
    let mut worst = 0.0f64;
    for s in &run.samples {
        let mut d = p
            .path
            .eval_upto(s.t_s.min(end), p.model.required_smoothness());
        if s.t_s >= end {
            d.iter_mut().for_each(|axis| axis[1..].fill(0.0));
        }
        let want = acroboter::planning::solve(p.model, &params, s.t_s.min(end), &d).mc_tension_n;
        worst = worst.max((s.mc_tension_n - want).abs());
    }
    worst
}

/// Open loop, the SU stays within 0.2 mm of the plan, no cable is reported
/// slack (the plans' cables never drop below 7.5 N) and the MC tension is within
/// 0.5 N of the plan's, for every solver iteration count from 4 to 32 and a step
/// of 1 ms or 0.5 ms, on the rectangle and a random path. Measured
/// (`cargo run --example rope_sweep`): at most 0.06 mm and 0.41 N.
#[test]
fn rapier_platform_converges_for_every_solver_setting() {
    let base = Scene::prototype();
    for (name, p) in [
        ("rectangle", spatial_rectangle()),
        ("random", spatial_random(7)),
    ] {
        for step_s in [1e-3, 0.5e-3] {
            for iterations in [4, 8, 16, 32] {
                let mut scene = base.clone();
                scene.sim.rapier_solver_iterations = iterations;
                let mut opts = SimOptions::new(&scene, PlantKind::Rapier);
                opts.step_s = step_s;
                opts.settle_window_s = 1.0;
                opts.output_every = ((0.01 / step_s).round() as usize).max(1);
                let run = simulate(&scene, &p, &opts).unwrap();
                let at = format!("{name}, {iterations} iterations, step {step_s} s");
                let m = &run.metrics;
                assert!(m.max_err_m < 0.2e-3, "{at}: max error {} m", m.max_err_m);
                assert!(run.slack.is_empty(), "{at}: slack {:?}", run.slack);
                let dt = mc_tension_error(&scene, &p, &run);
                assert!(dt < 0.5, "{at}: MC tension {dt} N from the plan's");
            }
        }
    }
}

/// At the scene's default (4 iterations, 1 ms) with the settle window.
#[test]
fn rapier_platform_tracks_the_spatial_plan_within_0_2_mm() {
    let scene = Scene::prototype();
    let run = simulate(
        &scene,
        &spatial_rectangle(),
        &SimOptions::new(&scene, PlantKind::Rapier),
    )
    .unwrap();
    let m = &run.metrics;
    assert!(m.max_err_m < 0.2e-3, "max error {} m", m.max_err_m);
    assert!(
        m.residual_swing_m < 0.2e-3,
        "residual swing {} m",
        m.residual_swing_m
    );
    assert!(run.slack.is_empty(), "{:?}", run.slack);
    assert!(m.real_time_factor > 1.0);
}

/// The SU's yaw in a sample, rad.
fn yaw_of(s: &acroboter::plant::SimSample) -> f64 {
    let [x, y, z, w] = s.su_attitude_xyzw;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// Equal fan thrusts turn the plate at the moment's rate, and once they stop
/// the plate turns on at a constant rate (rapier keeps a body's user torque
/// until it is cleared: the fans' moments would pile up step after step and
/// make any proportional yaw gain unstable).
#[test]
fn fan_moments_act_only_while_the_fans_blow() {
    use acroboter::plant::{CommandSource, PlanCommands, Plant};
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let so = SimOptions::new(&scene, PlantKind::Rapier);
    let cmds = PlanCommands::new(&scene, &p, &so);
    let c0 = cmds.at(0.0);
    let mut plant = acroboter::plant::RapierPlant::new(&scene, &p, &so, &c0).unwrap();
    let thrust = [0.01; 6];
    let dt = so.step_s;
    let mut rates = Vec::new();
    for i in 0..300 {
        let on = if i < 100 { thrust } else { [0.0; 6] };
        plant.step(&cmds, 0.0, dt, &on, [0.0; 3]);
        rates.push(plant.state(&c0, &on, [0.0; 3]).su_yaw_rate_radps);
    }
    let su = &scene.su;
    let i_z = 0.5 * su.mass_kg * su.plate_radius_m.powi(2);
    let want = 6.0 * 0.01 * scene.fans.radius_m * 0.1 / i_z;
    assert!(
        (rates[99] - want).abs() < 0.02 * want,
        "{} rad/s after 0.1 s, want {want}",
        rates[99]
    );
    assert!(
        (rates[299] - rates[99]).abs() < 0.01 * want,
        "{} rad/s 0.2 s after the fans stopped, {} when they did",
        rates[299],
        rates[99]
    );
}

/// With the scene's yaw gains the fans bring the plate's yaw back to the plan's
/// after the push; with the damping alone it stays where the push left it.
#[test]
fn a_yaw_gain_holds_the_plate_on_the_rapier_platform() {
    let scene = Scene::prototype();
    assert!(scene.sim.kp_yaw_nm_per_rad > 0.0);
    let p = spatial_rectangle();
    let mut opts = SimOptions::new(&scene, PlantKind::Rapier);
    opts.disturbances
        .push(Disturbance::parse("t=3.0,dur=0.2,fx=6,fy=-3").unwrap());
    opts.stabilise = true;
    let run = simulate(&scene, &p, &opts).unwrap();
    let worst = run
        .samples
        .iter()
        .map(|s| yaw_of(s).abs())
        .fold(0.0, f64::max);
    let last = yaw_of(run.samples.last().unwrap()).abs();
    assert!(
        worst < 0.01 && last < 1e-4,
        "yaw up to {worst} rad, {last} at the end"
    );
    let mut damped = scene.clone();
    damped.sim.kp_yaw_nm_per_rad = 0.0;
    let run = simulate(&damped, &p, &opts).unwrap();
    let drift = yaw_of(run.samples.last().unwrap()).abs();
    assert!(
        drift > 100.0 * last,
        "damping alone leaves {drift} rad, the gain {last}"
    );
}
