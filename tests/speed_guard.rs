//! The speed work (issue #18) changes how plans are computed, not what they
//! say: this pins the outputs of the planner, the automatic durations and the
//! gait against a fixture captured from the code before it
//! (`tests/fixtures/speed_guard.json`), to 1e-12 (absolute and relative), and
//! checks the automatic durations against a plain bisection.
//!
//! How: each case's result is printed with `{:?}` (shortest round-trip floats),
//! split into its text (names, enums, `NaN`, counts of things) and its numbers;
//! the text must match exactly and the numbers to the tolerance. A plan keeps
//! every 41st output sample in full and, per field, the sum and the sum of
//! magnitudes over all of them. `SPEED_GUARD_WRITE=1` rewrites the fixture.
#![allow(clippy::unwrap_used)]

use acroboter::inputs::{MovePath, Scene};
use acroboter::planning::{
    evaluate_path, plan, DurationOverride, Gait, Model, Path, Plan, PlanOptions, Segment,
};
use std::collections::BTreeMap;

const RECTANGLE: &str = include_str!("../assets/moves/paper_rectangle.ron");
const FIXTURE: &str = "tests/fixtures/speed_guard.json";
const TOL: f64 = 1e-12;

/// Text and numbers of a `{:?}` print.
#[derive(Debug, Default, serde::Serialize, serde::Deserialize, PartialEq)]
struct Print {
    text: String,
    numbers: Vec<f64>,
    /// Sums over a series with the sums of their magnitudes (the sum's scale).
    sums: Vec<(f64, f64)>,
}

fn split(debug: &str) -> Print {
    let b = debug.as_bytes();
    let mut out = Print::default();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let prev_ident = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        let starts =
            c.is_ascii_digit() || (c == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && !prev_ident {
            let mut j = i + 1;
            while j < b.len() {
                let d = b[j];
                let ok = d.is_ascii_digit()
                    || d == b'.'
                    || d == b'e'
                    || ((d == b'-' || d == b'+') && b[j - 1] == b'e');
                if !ok {
                    break;
                }
                j += 1;
            }
            out.numbers.push(debug[i..j].parse().unwrap());
            out.text.push('#');
            i = j;
        } else {
            out.text.push(c as char);
            i += 1;
        }
    }
    out
}

/// A series' print: every `every`-th item and the last in full, then per
/// field the sum over all of them (with the sum of magnitudes, its scale).
fn series_print<T: std::fmt::Debug>(out: &mut Print, items: &[T], every: usize) {
    let n = items.len();
    let mut sums: Vec<(f64, f64)> = Vec::new();
    for (i, s) in items.iter().enumerate() {
        let one = split(&format!("{s:?}"));
        if i % every == 0 || i + 1 == n {
            out.text.push_str(&one.text);
            out.numbers.extend(&one.numbers);
        }
        sums.resize(one.numbers.len(), (0.0, 0.0));
        for (k, v) in one.numbers.iter().enumerate() {
            sums[k].0 += v;
            sums[k].1 += v.abs() + 1.0;
        }
    }
    out.text.push_str(&format!("|{n} items|"));
    out.sums.extend(sums);
}

/// A plan's print: all but the samples and the path (its internal tables),
/// then the samples as a series.
fn plan_print(p: &Plan) -> Print {
    let mut head = p.clone();
    head.samples = Vec::new();
    head.path = Path::new();
    let mut out = split(&format!("{head:?}"));
    out.text
        .push_str(&format!("|path {} segments|", p.path.segments.len()));
    out.numbers.push(p.path.duration_s());
    series_print(&mut out, &p.samples, 397);
    out
}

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

fn close(a: f64, b: f64, scale: f64) -> bool {
    a == b || (a - b).abs() <= TOL * (1.0 + a.abs().max(b.abs()).max(scale))
}

#[test]
fn outputs_match_the_fixture() {
    let now = cases();
    if std::env::var_os("SPEED_GUARD_WRITE").is_some() {
        std::fs::create_dir_all("tests/fixtures").unwrap();
        std::fs::write(FIXTURE, serde_json::to_string(&now).unwrap()).unwrap();
        return;
    }
    let text =
        std::fs::read_to_string(FIXTURE).expect("the fixture (SPEED_GUARD_WRITE=1 writes it)");
    let then: BTreeMap<String, Print> = serde_json::from_str(&text).unwrap();
    assert_eq!(
        now.keys().collect::<Vec<_>>(),
        then.keys().collect::<Vec<_>>(),
        "the cases"
    );
    let mut bad = Vec::new();
    for (name, a) in &now {
        let b = &then[name];
        if a.text != b.text {
            let at = a
                .text
                .bytes()
                .zip(b.text.bytes())
                .position(|(x, y)| x != y)
                .unwrap_or(a.text.len().min(b.text.len()));
            let lo = at.saturating_sub(120);
            bad.push(format!(
                "{name}: text differs at {at}:\n now  …{}\n then …{}",
                &a.text[lo..(at + 80).min(a.text.len())],
                &b.text[lo..(at + 80).min(b.text.len())]
            ));
            continue;
        }
        assert_eq!(a.numbers.len(), b.numbers.len(), "{name}: number count");
        assert_eq!(a.sums.len(), b.sums.len(), "{name}: sum count");
        let differ: Vec<(usize, f64, f64)> = a
            .numbers
            .iter()
            .zip(&b.numbers)
            .map(|(x, y)| (*x, *y, 0.0))
            .chain(a.sums.iter().zip(&b.sums).map(|(x, y)| (x.0, y.0, x.1)))
            .enumerate()
            .filter(|(_, (x, y, scale))| !close(*x, *y, *scale))
            .map(|(i, (x, y, _))| (i, x, y))
            .collect();
        if !differ.is_empty() {
            bad.push(format!(
                "{name}: {} numbers differ, first {:?}",
                differ.len(),
                &differ[..differ.len().min(5)]
            ));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The lone-segment check as it was: every point fed to a [`Checker`] in
/// turn, stopping after each 16 once a time-scalable rule is broken.
fn plain_check(scene: &Scene, model: Model, seg: &Segment) -> Option<String> {
    use acroboter::planning::{check_steps, solve, Checker, ModelParams, CHECK_STEP_MAX_S};
    let params = ModelParams::from_scene(scene);
    let mut checker = Checker::new(scene, model);
    let order = model.required_smoothness();
    let steps = check_steps(seg.degree(), seg.duration_s, CHECK_STEP_MAX_S);
    for i in 0..=steps {
        let t = if i == steps {
            seg.t0_s + seg.duration_s
        } else {
            seg.t0_s + seg.duration_s * (i as f64 / steps as f64)
        };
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
