//! The rapier3d platform: it tracks the spatial plan within 2 mm, its ropes go
//! slack as real cables do, it reports the SU's contacts, and the fans recover a
//! push.

mod common;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{DurationOverride, Plan, PlanOptions};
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
fn rapier_platform_tracks_the_spatial_plan_within_2_mm() {
    let scene = Scene::prototype();
    let run = simulate(
        &scene,
        &spatial_rectangle(),
        &SimOptions::new(&scene, PlantKind::Rapier),
    )
    .unwrap();
    let m = &run.metrics;
    assert!(m.max_err_m < 2e-3, "max error {} m", m.max_err_m);
    assert!(
        m.residual_swing_m < 2e-3,
        "residual swing {} m",
        m.residual_swing_m
    );
    assert!(run.slack.is_empty(), "{:?}", run.slack);
    assert!(m.real_time_factor > 1.0);
}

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
