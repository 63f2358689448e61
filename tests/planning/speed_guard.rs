//! How plans are computed may change, what they say may not: this pins the
//! outputs of the planner, the automatic durations and the gait against a
//! fixture
//! (`tests/fixtures/speed_guard.json`), to 1e-12 (absolute and relative), and
//! checks the automatic durations against a plain bisection.
//!
//! How: each case's result is printed with `{:?}` (shortest round-trip floats),
//! split into its text (names, enums, `NaN`, counts of things) and its numbers;
//! the text must match exactly and the numbers to the tolerance. A plan keeps
//! every 397th output sample in full and, per field, the sum and the sum of
//! magnitudes over all of them. `SPEED_GUARD_WRITE=1` rewrites the fixture.
#![allow(clippy::unwrap_used)]

use acroboter::inputs::{MovePath, Scene};
use acroboter::planning::{
    evaluate_path, plan, DurationOverride, Gait, Model, Path, PlanOptions, Segment,
};
use std::collections::BTreeMap;

use crate::common;
use common::guard::{self, plan_print, split, Print};

const RECTANGLE: &str = include_str!("../../assets/moves/paper_rectangle.ron");
const FIXTURE: &str = "tests/fixtures/speed_guard.json";

fn rectangle() -> MovePath {
    MovePath::from_ron_str(RECTANGLE, "paper_rectangle.ron").unwrap()
}

fn across() -> MovePath {
    MovePath::from_waypoint_list("0.3,0.3,-0.9;3.3,3.9,-1.2;0.3,3.9,-1.0;0.3,0.3,-0.9").unwrap()
}

fn cases() -> BTreeMap<String, Print> {
    let scene = Scene::prototype();
    let mut out = BTreeMap::new();
    let rect = rectangle();
    for model in [Model::Single, Model::Double, Model::Planar, Model::Spatial] {
        let mut opts = PlanOptions::new(model);
        opts.smoothness = Some(model.required_smoothness());
        opts.rate_hz = Some(1000.0);
        let p = plan(&scene, &rect, &opts).unwrap();
        out.insert(format!("rectangle_{}", model.name()), plan_print(&p));
    }
    // The bench's spatial plan (the move's own k = 4) and its gait on the samples.
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.rate_hz = Some(1000.0);
    let p = plan(&scene, &rect, &opts).unwrap();
    out.insert("rectangle_spatial_k4".into(), plan_print(&p));
    let g = Gait::plan(&scene, &p.samples[..]).unwrap();
    out.insert("gait_rectangle".into(), split(&format!("{g:?}")));
    let a = plan(&scene, &across(), &opts).unwrap();
    out.insert("across_spatial".into(), plan_print(&a));
    let g = Gait::plan(&scene, &a.samples[..]).unwrap();
    out.insert("gait_across".into(), split(&format!("{g:?}")));
    // Automatic durations, several models, and the paper's fit.
    for model in [Model::Single, Model::Double, Model::Spatial] {
        let mut opts = PlanOptions::new(model);
        opts.rate_hz = Some(1000.0);
        opts.durations = Some(DurationOverride::Auto);
        let p = plan(&scene, &rect, &opts).unwrap();
        out.insert(format!("rectangle_auto_{}", model.name()), plan_print(&p));
        let p = plan(&scene, &across(), &opts).unwrap();
        out.insert(format!("across_auto_{}", model.name()), plan_print(&p));
    }
    let mut opts = PlanOptions::new(Model::Single);
    opts.paper_fit = true;
    opts.rate_hz = Some(500.0);
    let p = plan(&scene, &rect, &opts).unwrap();
    out.insert("rectangle_paper_fit".into(), plan_print(&p));
    opts.durations = Some(DurationOverride::Auto);
    let p = plan(&scene, &rect, &opts).unwrap();
    out.insert("rectangle_paper_fit_auto".into(), plan_print(&p));
    // A path replanned mid-move (a cut segment and one from a moving state).
    let mut path = Path::new();
    path.push(Segment::rest_to_rest(0.0, 3.0, [0.5, 0.5, -0.8], [1.5, 1.0, -1.0], 6).unwrap());
    let path = path.replanned(1.3, [0.8, 1.6, -0.9], 2.5, 6).unwrap();
    let p = evaluate_path(
        &scene,
        path,
        Model::Spatial,
        6,
        1000.0,
        &acroboter::inputs::Budget::DEFAULT,
    )
    .unwrap();
    out.insert("replanned_spatial".into(), plan_print(&p));
    out
}

#[test]
fn outputs_match_the_fixture() {
    guard::check_against_fixture(FIXTURE, cases());
}

/// The lone-segment check as it was: every point fed to a [`Checker`] in
/// turn, stopping after each 16 once a time-scalable rule is broken.
fn plain_check(scene: &Scene, model: Model, seg: &Segment) -> Option<String> {
    use acroboter::planning::{check_steps, solve, Checker, ModelParams, CHECK_STEP_MAX_S};
    let params = ModelParams::from_scene(scene);
    let mut checker = Checker::new(scene, model);
    let order = model.required_smoothness();
    let steps = check_steps(seg.degree(), seg.duration_s, CHECK_STEP_MAX_S);
    for (i, t) in common::check_instants(seg, steps).enumerate() {
        checker.see(&solve(model, &params, t, &seg.eval_upto(t, order)));
        if i % 16 == 15 && checker.any_time_scalable() {
            break;
        }
    }
    checker
        .violations()
        .into_iter()
        .find(|v| v.time_scalable)
        .map(|v| v.rule)
}

/// The automatic duration as it was: a bisection checking every duration in full.
fn plain_auto_duration(
    scene: &Scene,
    model: Model,
    (from, to): ([f64; 3], [f64; 3]),
    k: usize,
    paper_fit: bool,
) -> (f64, Option<String>) {
    let (t_min, t_max) = (
        scene.planner.auto_duration_min_s,
        scene.planner.auto_duration_max_s,
    );
    let check = |t: f64| {
        let seg = if paper_fit {
            Segment::paper_fit(0.0, t, from, to)
        } else {
            Segment::rest_to_rest(0.0, t, from, to, k).unwrap()
        };
        plain_check(scene, model, &seg)
    };
    if check(t_min).is_none() {
        return (t_min, None);
    }
    if let Some(rule) = check(t_max) {
        return (t_max, Some(rule));
    }
    let (mut lo, mut hi) = (t_min, t_max);
    let mut binding = check(lo);
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        match check(mid) {
            Some(rule) => {
                lo = mid;
                binding = Some(rule);
            }
            None => hi = mid,
        }
    }
    let mut t = (hi * 1000.0).ceil() / 1000.0;
    for _ in 0..100 {
        match check(t) {
            None => break,
            Some(rule) => {
                binding = Some(rule);
                t = ((t * 1.01) * 1000.0).ceil() / 1000.0;
            }
        }
    }
    (t.min(t_max), binding)
}

#[test]
fn automatic_durations_are_those_of_a_plain_bisection() {
    let scene = Scene::prototype();
    let moves = [
        ([0.0, 0.0, -0.82], [0.3, 0.0, -0.82]),
        ([0.3, 0.0, -0.82], [0.3, 0.4, -0.69]),
        ([0.6, 0.6, -0.82], [0.9, 0.6, -0.85]),
        ([0.3, 0.3, -0.9], [3.3, 3.9, -1.2]),
        ([3.3, 3.9, -1.2], [0.3, 3.9, -1.0]),
        ([1.0, 1.0, -0.5], [1.0, 1.0, -1.6]),
        ([2.0, 2.0, -1.0], [2.05, 2.0, -1.0]),
        ([0.5, 3.0, -0.7], [3.5, 0.5, -1.5]),
    ];
    let mut checked = 0;
    for model in [Model::Single, Model::Double, Model::Planar, Model::Spatial] {
        for (k, paper_fit) in [(4, false), (6, false), (3, false), (4, true)] {
            for &m in &moves {
                let want = plain_auto_duration(&scene, model, m, k, paper_fit);
                let got = acroboter::planning::auto_duration(&scene, model, m.0, m.1, k, paper_fit)
                    .unwrap();
                assert_eq!(got, want, "{} k = {k} fit {paper_fit} {m:?}", model.name());
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 128);
}

/// A model, its smoothness, whether the paper's fit, and the move's ends (m).
type RandomMove = (Model, usize, bool, [f64; 3], [f64; 3]);

/// Seeded random rest-to-rest moves in the room (a 64-bit LCG, so every run
/// draws the same ones): each model, smoothness and the paper's fit.
fn random_moves(n: usize, seed: u64) -> Vec<RandomMove> {
    let mut unit = common::seeded_unit(seed);
    let point = |unit: &mut dyn FnMut() -> f64| {
        [0.2 + 3.3 * unit(), 0.2 + 3.7 * unit(), -1.6 + 1.0 * unit()]
    };
    let models = [Model::Single, Model::Double, Model::Planar, Model::Spatial];
    let kinds = [(3, false), (4, false), (6, false), (7, false), (4, true)];
    (0..n)
        .map(|i| {
            let from = point(&mut unit);
            // Every third move short (a few centimetres), where the bracket is tight.
            let to = if i % 3 == 0 {
                let p = point(&mut unit);
                [
                    from[0] + 0.05 * (p[0] - 1.85),
                    from[1] + 0.05 * (p[1] - 2.05),
                    from[2],
                ]
            } else {
                point(&mut unit)
            };
            let (k, fit) = kinds[i % kinds.len()];
            (models[(i / kinds.len()) % models.len()], k, fit, from, to)
        })
        .collect()
}

/// Each move's automatic duration against the plain bisection's; returns how
/// many differ (printed). Where they differ, the verdict is not monotonic in
/// the duration (a CU speed broken again at longer durations, as in
/// `double`): the two bisections then find different edges of a clean
/// stretch, and the duration returned must still break no rule.
fn random_moves_match_a_plain_bisection(n: usize, seed: u64) -> usize {
    let scene = Scene::prototype();
    let mut differ = 0;
    for (model, k, fit, from, to) in random_moves(n, seed) {
        let want = plain_auto_duration(&scene, model, (from, to), k, fit);
        let got = acroboter::planning::auto_duration(&scene, model, from, to, k, fit).unwrap();
        if got != want {
            eprintln!(
                "{} k = {k} fit {fit} {from:?} -> {to:?}: {got:?}, plain {want:?}",
                model.name()
            );
            differ += 1;
            let seg = if fit {
                Segment::paper_fit(0.0, got.0, from, to)
            } else {
                Segment::rest_to_rest(0.0, got.0, from, to, k).unwrap()
            };
            let rule = plain_check(&scene, model, &seg);
            assert!(
                rule.is_none() || got.0 >= scene.planner.auto_duration_max_s,
                "{got:?} breaks {rule:?}"
            );
        }
    }
    differ
}

#[test]
fn random_moves_have_the_automatic_durations_of_a_plain_bisection() {
    assert_eq!(random_moves_match_a_plain_bisection(400, 18), 0);
}

/// The long run: `cargo test --release --test planning speed_guard:: -- --ignored`.
#[test]
#[ignore = "5000 moves, about 20 s in release; CI runs the 400-move cut"]
fn many_random_moves_have_the_automatic_durations_of_a_plain_bisection() {
    // Two of these moves (`double`, k = 4) have a CU speed that is broken
    // again at longer durations; the code before this search found the same
    // two durations.
    let differ = random_moves_match_a_plain_bisection(5000, 2026);
    assert!(differ <= 2, "{differ} moves differ");
}
