//! The plant's side of the speed guard (issue #18): the viewer's preview
//! (a session's plans to a target, at rest and mid-move, automatic and given
//! durations) and the reference plants' runs, pinned against a fixture from
//! the code before the speed work (`tests/fixtures/speed_guard_plant.json`),
//! to 1e-12 (absolute and relative), printed as `speed_guard.rs` prints plans.
#![allow(clippy::unwrap_used)]

use acroboter::inputs::{Duration, MovePath, Scene};
use acroboter::planning::{plan, Model, Path, Plan, PlanOptions};
use acroboter::plant::{simulate, Integrator, PlantKind, Session, SessionConfig, SimOptions};
use std::collections::BTreeMap;

const RECTANGLE: &str = include_str!("../assets/moves/paper_rectangle.ron");
const FIXTURE: &str = "tests/fixtures/speed_guard_plant.json";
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

fn close(a: f64, b: f64, scale: f64) -> bool {
    a == b || (a - b).abs() <= TOL * (1.0 + a.abs().max(b.abs()).max(scale))
}

#[test]
fn previews_and_runs_match_the_fixture() {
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
