//! The plant's side of the speed guard: the viewer's preview
//! (a session's plans to a target, at rest and mid-move, automatic and given
//! durations) and the reference plants' runs, pinned against a fixture
//! (`tests/fixtures/speed_guard_plant.json`),
//! to 1e-12 (absolute and relative), printed as `tests/common/guard.rs` prints them.
#![allow(clippy::unwrap_used)]

use acroboter::inputs::{Duration, MovePath, Scene};
use acroboter::planning::{plan, Model, PlanOptions};
use acroboter::plant::{simulate, Integrator, PlantKind, Session, SessionConfig, SimOptions};
use std::collections::BTreeMap;

use crate::common;
use common::guard::{self, plan_print, series_print, split, Print};

const RECTANGLE: &str = include_str!("../../assets/moves/paper_rectangle.ron");
const FIXTURE: &str = "tests/fixtures/speed_guard_plant.json";

/// A run's print: all but the samples (and the wall clock's figures), then
/// the samples as a series.
fn run_print(r: &acroboter::plant::SimRun) -> Print {
    // The wall clock's figures are not outputs.
    let mut metrics = r.metrics.clone();
    metrics.real_time_factor = 0.0;
    metrics.wall_s = 0.0;
    let mut out = split(&format!(
        "{:?} {:?} {:?} {:?}",
        metrics, r.slack, r.saturation, r.divergence
    ));
    series_print(&mut out, &r.samples, 997);
    out
}

fn cases() -> BTreeMap<String, Print> {
    let scene = Scene::prototype();
    let mut out = BTreeMap::new();
    // The viewer's preview: a session at rest, then one mid-move.
    let config = SessionConfig {
        plant: PlantKind::Double,
        ..SessionConfig::default()
    };
    let mut s = Session::new(scene.clone(), [0.6, 0.6, -0.82], config).unwrap();
    for (i, target) in [[0.9, 0.6, -0.85], [1.6, 1.2, -1.1], [0.2, 2.0, -0.7]]
        .into_iter()
        .enumerate()
    {
        let r = s.plan_request(target, Duration::Auto).unwrap();
        out.insert(format!("preview_rest_{i}"), plan_print(&r.plan().unwrap()));
    }
    s.execute("go", [1.6, 1.2, -1.1], Duration::Auto, false)
        .unwrap();
    s.advance(0.6);
    for (i, target) in [[0.9, 0.6, -0.85], [2.0, 0.5, -0.9]]
        .into_iter()
        .enumerate()
    {
        let r = s.plan_request(target, Duration::Auto).unwrap();
        out.insert(
            format!("preview_moving_{i}"),
            plan_print(&r.plan().unwrap()),
        );
        let r = s.plan_request(target, Duration::Seconds(1.5)).unwrap();
        out.insert(
            format!("preview_moving_given_{i}"),
            plan_print(&r.plan().unwrap()),
        );
    }
    // The reference plants on their own plans (the sim bench's runs).
    let rect = MovePath::from_ron_str(RECTANGLE, "paper_rectangle.ron").unwrap();
    for (plant, model, k, integrator) in [
        (PlantKind::Double, Model::Double, 6, Integrator::Rk4),
        (PlantKind::Double, Model::Double, 6, Integrator::Dopri5),
        (PlantKind::Single, Model::Single, 4, Integrator::Rk4),
        (PlantKind::Double, Model::Spatial, 6, Integrator::Rk4),
    ] {
        let mut opts = PlanOptions::new(model);
        opts.smoothness = Some(k);
        let p = plan(&scene, &rect, &opts).unwrap();
        let mut so = SimOptions::new(&scene, plant);
        so.integrator = integrator;
        let run = simulate(&scene, &p, &so).unwrap();
        out.insert(
            format!(
                "sim_{}_{}_{}",
                plant.name(),
                model.name(),
                integrator.name()
            ),
            run_print(&run),
        );
    }
    out
}

#[test]
fn previews_and_runs_match_the_fixture() {
    guard::check_against_fixture(FIXTURE, cases());
}
