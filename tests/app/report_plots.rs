//! The rehearsal's plots: after a real `acroboter
//! rehearse`, every plot `report.md` links exists; each SVG parses as XML and
//! holds its panels, curves, labelled axes and ticks at 1, 2 or 5 × 10ᵏ; its
//! simulated curves are `sim.csv`'s values (read back through the SVG's own
//! axes, within a pixel); each PNG decodes at the SVG's size and is not
//! blank; `report.html` is self-contained with one figure per move; a plan's
//! violation is shaded at its time; two runs give the same bytes; an older
//! run's plots are removed; and hostile series (a zero-length span, one
//! sample, NaN) neither panic nor print NaN.
#![allow(clippy::unwrap_used)]

use acroboter::apps::rehearse::plots::chart::{layout, Figure, Panel, Series, Span, SpanKind};
use acroboter::apps::rehearse::plots::raster::png_bytes;
use std::path::{Path, PathBuf};

use crate::common;
use common::{acroboter, read_json, read_png, read_text, temp_dir, Csv};

/// One move fine, one far too fast ("dash": its plan breaks limits).
const SHORT: &str = r#"MoveProgram(
    name: "short",
    start_m: (1.2, 1.2, -1.0),
    moves: [
        (name: "step", target_m: (1.35, 1.2, -1.0), duration: Seconds(2.0)),
        (name: "dash", target_m: (1.85, 1.3, -1.0), duration: Seconds(0.35), dwell_s: 0.2),
    ],
    settle_s: 0.3,
)
"#;

/// Rehearse `program` (a path) into `out` with `extra` arguments; the exit code.
fn rehearse(program: &Path, out: &Path, extra: &[&str]) -> Option<i32> {
    acroboter(["rehearse", "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .arg(program)
        .run()
        .code()
}

fn short_program(dir: &Path) -> PathBuf {
    let p = dir.join("short.ron");
    std::fs::write(&p, SHORT).unwrap();
    p
}

/// The relative links of `report.md` (`](target)`).
fn md_links(md: &str) -> Vec<String> {
    md.split("](")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .map(str::to_string)
        .collect()
}

fn attr(n: roxmltree::Node, name: &str) -> f64 {
    n.attribute(name)
        .unwrap_or_else(|| panic!("no {name} on {n:?}"))
        .parse()
        .unwrap_or_else(|e| panic!("{name} of {n:?}: {e}"))
}

fn data(n: roxmltree::Node, name: &str) -> f64 {
    attr(n, &format!("data-{name}"))
}

fn class_is(n: &roxmltree::Node, class: &str) -> bool {
    n.attribute("class") == Some(class)
}

/// A panel's mapping between pixels and values.
struct Axes {
    t0_s: f64,
    t1_s: f64,
    y0: f64,
    y1: f64,
    /// The plot area: x, y, width, height, px.
    area: [f64; 4],
}

impl Axes {
    fn of(panel: roxmltree::Node) -> Axes {
        let area = panel
            .descendants()
            .find(|n| class_is(n, "area"))
            .expect("a plot area");
        Axes {
            t0_s: data(panel, "t0-s"),
            t1_s: data(panel, "t1-s"),
            y0: data(panel, "y0"),
            y1: data(panel, "y1"),
            area: [
                attr(area, "x"),
                attr(area, "y"),
                attr(area, "width"),
                attr(area, "height"),
            ],
        }
    }
    fn t_of(&self, x: f64) -> f64 {
        self.t0_s + (x - self.area[0]) / self.area[2] * (self.t1_s - self.t0_s)
    }
    fn v_of(&self, y: f64) -> f64 {
        self.y1 - (y - self.area[1]) / self.area[3] * (self.y1 - self.y0)
    }
    /// Seconds and value units per pixel.
    fn px(&self) -> (f64, f64) {
        (
            (self.t1_s - self.t0_s) / self.area[2],
            (self.y1 - self.y0) / self.area[3],
        )
    }
}

/// The points of a series group (its paths' vertices and its dots), px.
fn series_points(series: roxmltree::Node) -> Vec<[f64; 2]> {
    let mut pts = Vec::new();
    for n in series.descendants() {
        if n.has_tag_name("path") {
            let d = n.attribute("d").unwrap();
            for p in d.split(['M', 'L']).filter(|s| !s.is_empty()) {
                let (x, y) = p.split_once(',').unwrap();
                pts.push([x.parse().unwrap(), y.parse().unwrap()]);
            }
        } else if n.has_tag_name("circle") {
            pts.push([attr(n, "cx"), attr(n, "cy")]);
        }
    }
    pts
}

fn assert_no_nan(svg: &str, what: &str) {
    for bad in ["NaN", "inf"] {
        assert!(!svg.contains(bad), "{what} holds {bad}");
    }
}

/// The figure's panels by quantity.
fn panels<'a>(doc: &'a roxmltree::Document<'a>) -> Vec<roxmltree::Node<'a, 'a>> {
    doc.descendants().filter(|n| class_is(n, "panel")).collect()
}

fn panel<'a>(doc: &'a roxmltree::Document<'a>, id: &str) -> roxmltree::Node<'a, 'a> {
    panels(doc)
        .into_iter()
        .find(|p| p.attribute("data-quantity") == Some(id))
        .unwrap_or_else(|| panic!("no panel {id}"))
}

fn series<'a>(panel: roxmltree::Node<'a, 'a>, name: &str) -> roxmltree::Node<'a, 'a> {
    panel
        .descendants()
        .find(|n| class_is(n, "series") && n.attribute("data-name") == Some(name))
        .unwrap_or_else(|| panic!("no series {name}"))
}

/// Every point of `series` maps back to a value of `column` (scaled by
/// `scale`) that sim.csv holds within a pixel of its time, within a pixel.
fn assert_matches_csv(axes: &Axes, pts: &[[f64; 2]], csv: &Csv, column: &str, scale: f64) {
    let (t, c) = (csv.col("t"), csv.col(column));
    let rows: Vec<(f64, f64)> = csv
        .rows
        .iter()
        .map(|r| (r[t].parse().unwrap(), r[c].parse::<f64>().unwrap() * scale))
        .collect();
    let (dt, dv) = axes.px();
    assert!(pts.len() > 20, "{column}: {} points", pts.len());
    // Every point, and no more than ~2000 of them (decimated).
    assert!(pts.len() <= 2100, "{column}: {} points", pts.len());
    for (k, p) in pts.iter().enumerate() {
        let (ts, v) = (axes.t_of(p[0]), axes.v_of(p[1]));
        let near: Vec<f64> = rows
            .iter()
            .filter(|(rt, _)| (rt - ts).abs() <= dt)
            .map(|r| r.1)
            .collect();
        assert!(
            !near.is_empty(),
            "{column}: point {k} at {ts} s has no row near it"
        );
        let lo = near.iter().copied().fold(f64::INFINITY, f64::min) - dv;
        let hi = near.iter().copied().fold(f64::NEG_INFINITY, f64::max) + dv;
        assert!(
            (lo..=hi).contains(&v),
            "{column}: point {k} at {ts:.4} s is {v}, sim.csv has {lo}…{hi} there"
        );
    }
}

fn is_nice(step: f64) -> bool {
    let p = 10f64.powf(step.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|m| (step / p - m).abs() < 1e-6)
}

#[test]
fn the_demo_gets_a_figure_per_move_drawn_from_sim_csv() {
    let dir = temp_dir();
    let out = dir.path().join("demo");
    rehearse(Path::new("assets/programs/demo.ron"), &out, &[]);
    let report = read_json(&out.join("report.json"));
    let moves = report["moves"].as_array().unwrap();
    assert_eq!(moves.len(), 4);
    let md = read_text(&out.join("report.md"));
    let links = md_links(&md);
    assert!(links.contains(&"report.html".to_string()), "{md}");
    for l in &links {
        assert!(
            !l.starts_with('/') && !l.contains("://"),
            "not relative: {l}"
        );
        assert!(
            out.join(l).is_file(),
            "report.md links {l}, which is missing"
        );
    }
    let svgs: Vec<&String> = links.iter().filter(|l| l.ends_with(".svg")).collect();
    let pngs: Vec<&String> = links.iter().filter(|l| l.ends_with(".png")).collect();
    assert_eq!(svgs.len(), 4, "{links:?}");
    assert!(svgs[0].as_str() == "plots/move-01-out.svg", "{svgs:?}");
    assert!(
        pngs.contains(&&"plots/move-03-over-table.png".to_string()),
        "{pngs:?}"
    );
    let csv = Csv::read(&out.join("sim.csv"));
    for (i, (svg_path, m)) in svgs.iter().zip(moves).enumerate() {
        let text = read_text(&out.join(svg_path));
        assert_no_nan(&text, svg_path);
        let doc = roxmltree::Document::parse(&text)
            .unwrap_or_else(|e| panic!("{svg_path} is not XML: {e}"));
        let root = doc.root_element();
        assert!(root.has_tag_name("svg"));
        let title = doc
            .descendants()
            .find(|n| class_is(n, "title"))
            .and_then(|n| n.text())
            .unwrap();
        assert!(title.contains(m["name"].as_str().unwrap()), "{title}");
        let ids: Vec<&str> = panels(&doc)
            .iter()
            .filter_map(|p| p.attribute("data-quantity"))
            .collect();
        assert_eq!(
            ids,
            ["position", "error", "swing", "mc_length", "tension", "fans"]
        );
        // Labelled axes with units; legends; the time axis is the move's span.
        let labels: Vec<&str> = doc
            .descendants()
            .filter(|n| class_is(n, "ylabel"))
            .filter_map(|n| n.text())
            .collect();
        for unit in ["(m)", "(mm)", "(°)", "(N)"] {
            assert!(labels.iter().any(|l| l.ends_with(unit)), "{labels:?}");
        }
        assert!(doc
            .descendants()
            .any(|n| class_is(&n, "xlabel") && n.text().is_some_and(|t| t.contains("(s)"))));
        let pos = panel(&doc, "position");
        let curves: Vec<&str> = pos
            .children()
            .filter(|n| class_is(n, "series"))
            .filter_map(|n| n.attribute("data-name"))
            .collect();
        assert_eq!(
            curves,
            ["x", "x planned", "y", "y planned", "z", "z planned"]
        );
        let fans = panel(&doc, "fans")
            .children()
            .filter(|n| class_is(n, "series"))
            .count();
        assert_eq!(fans, 6, "the prototype has six fans");
        let axes = Axes::of(pos);
        let start = m["start_s"].as_f64().unwrap();
        let end = moves
            .get(i + 1)
            .map_or(report["totals"]["simulated_s"].as_f64().unwrap(), |n| {
                n["start_s"].as_f64().unwrap()
            });
        assert!((axes.t0_s - start).abs() < 1e-9 && (axes.t1_s - end).abs() < 1e-9);
        // Ticks: 1, 2 or 5 × 10ᵏ apart, each label where its value maps.
        for p in panels(&doc) {
            let axes = Axes::of(p);
            let ticks: Vec<(f64, f64)> = p
                .descendants()
                .filter(|n| class_is(n, "ytick"))
                .map(|n| {
                    (
                        n.text().unwrap().parse::<f64>().unwrap(),
                        attr(n, "y") - 4.0,
                    )
                })
                .collect();
            assert!(ticks.len() >= 3, "{ticks:?}");
            let step = ticks[1].0 - ticks[0].0;
            assert!(is_nice(step.abs()), "y step {step}");
            for (v, y) in &ticks {
                assert!(
                    (axes.v_of(*y) - v).abs() <= axes.px().1 * 1.01,
                    "tick {v} at {y}"
                );
            }
            let xt: Vec<f64> = p
                .descendants()
                .filter(|n| class_is(n, "xtick"))
                .map(|n| n.text().unwrap().parse::<f64>().unwrap())
                .collect();
            assert!(xt.len() >= 3 && is_nice(xt[1] - xt[0]), "{xt:?}");
        }
        // The simulated curves are sim.csv's values.
        for (name, col) in [
            ("x", "su_x"),
            ("y", "su_y"),
            ("z", "su_z"),
            ("x planned", "su_des_x"),
        ] {
            let pts = series_points(series(pos, name));
            assert_matches_csv(&axes, &pts, &csv, col, 1.0);
        }
        let err = panel(&doc, "error");
        let pts = series_points(series(err, "|SU − plan|"));
        assert_matches_csv(&Axes::of(err), &pts, &csv, "err", 1e3);
        let fan = panel(&doc, "fans");
        let pts = series_points(series(fan, "fan 2"));
        assert_matches_csv(&Axes::of(fan), &pts, &csv, "fan2", 1.0);
        // The PNG: the SVG's size, and drawn (many colours, the x curve's red).
        let png = out.join(svg_path.replace(".svg", ".png"));
        let (w, h, px) = read_png(&png);
        assert_eq!(
            (w as f64, h as f64),
            (attr(root, "width"), attr(root, "height"))
        );
        let channels = px.len() / (w * h) as usize;
        let mut colours = std::collections::BTreeSet::new();
        let mut red = 0;
        for p in px.chunks(channels) {
            colours.insert([p[0], p[1], p[2]]);
            red += usize::from(p[0] == 230 && p[1] == 80 && p[2] == 80);
        }
        assert!(colours.len() > 50, "{png:?}: {} colours", colours.len());
        assert!(red > 50, "{png:?}: {red} pixels of the x curve's red");
    }
    // report.html: self-contained, one figure per move.
    let html = read_text(&out.join("report.html"));
    for bad in ["http", "src=", "<script", "url(", "@import", "<link"] {
        assert!(!html.contains(bad), "report.html holds {bad}");
    }
    assert_no_nan(&html, "report.html");
    assert_eq!(html.matches("<figure").count(), 4);
    assert_eq!(html.matches("<svg").count(), 4);
    assert!(html.contains("over table"));
}

#[test]
fn a_violation_is_shaded_at_its_time_and_the_bytes_repeat() {
    let dir = temp_dir();
    let program = short_program(dir.path());
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for out in [&a, &b] {
        assert_eq!(rehearse(&program, out, &["--plant", "single"]), Some(3));
    }
    let report = read_json(&a.join("report.json"));
    let dash = &report["moves"][1];
    let violations = dash["violations"].as_array().unwrap();
    assert!(!violations.is_empty());
    let text = read_text(&a.join("plots/move-02-dash.svg"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    for p in panels(&doc) {
        let axes = Axes::of(p);
        let rects: Vec<roxmltree::Node> = p
            .descendants()
            .filter(|n| class_is(n, "violation"))
            .collect();
        assert_eq!(rects.len(), violations.len());
        for v in violations {
            let (first, last) = (
                v["first_t_s"].as_f64().unwrap(),
                v["last_t_s"].as_f64().unwrap(),
            );
            let r = rects
                .iter()
                .find(|r| r.attribute("data-label") == v["rule"].as_str())
                .unwrap_or_else(|| panic!("no span for {v}"));
            let (x, w) = (attr(*r, "x"), attr(*r, "width"));
            let dt = axes.px().0;
            let fill = r.attribute("fill-opacity").unwrap().parse::<f64>().unwrap();
            assert!(fill > 0.0 && fill < 1.0, "translucent");
            if (last - first) / dt >= 2.0 {
                assert!(
                    (axes.t_of(x) - first).abs() <= dt,
                    "{v}: from {}",
                    axes.t_of(x)
                );
                assert!(
                    (axes.t_of(x + w) - last).abs() <= dt,
                    "{v}: to {}",
                    axes.t_of(x + w)
                );
            } else {
                let mid = axes.t_of(x + w / 2.0);
                assert!((mid - (first + last) / 2.0).abs() <= dt, "{v}: at {mid}");
            }
        }
    }
    // The step's figure has none.
    let step = read_text(&a.join("plots/move-01-step.svg"));
    assert!(!step.contains("class=\"violation\""));
    // Two runs: the same plots and page, byte for byte.
    let mut names: Vec<String> = std::fs::read_dir(a.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "move-01-step.png",
            "move-01-step.svg",
            "move-02-dash.png",
            "move-02-dash.svg"
        ]
    );
    for n in names
        .iter()
        .map(|n| format!("plots/{n}"))
        .chain(["report.html".into()])
    {
        let (x, y) = (
            std::fs::read(a.join(&n)).unwrap(),
            std::fs::read(b.join(&n)).unwrap(),
        );
        assert!(x == y, "{n} differs between two runs");
    }
    // A later run of one move removes the second move's plots; --no-plots
    // removes the page and the figures, and report.md names none.
    let one = dir.path().join("one.ron");
    std::fs::write(
        &one,
        SHORT.replace(
            r#"(name: "dash", target_m: (1.85, 1.3, -1.0), duration: Seconds(0.35), dwell_s: 0.2),"#,
            "",
        ),
    )
    .unwrap();
    let passed = |code: Option<i32>| matches!(code, Some(0) | Some(4));
    assert!(passed(rehearse(&one, &a, &["--plant", "single"])));
    assert!(a.join("plots/move-01-step.svg").is_file());
    assert!(!a.join("plots/move-02-dash.svg").exists());
    assert!(!a.join("plots/move-02-dash.png").exists());
    assert_eq!(
        rehearse(&one, &a, &["--plant", "single", "--no-plots"]),
        Some(0)
    );
    assert!(!a.join("report.html").exists() && !a.join("plots/move-01-step.png").exists());
    assert!(!read_text(&a.join("report.md")).contains("plots/"));
}

fn hostile_figure(t0_s: f64, t1_s: f64, points: Vec<Option<[f64; 2]>>) -> Figure {
    Figure {
        title: "Move 1 of 1: <odd> & \"quoted\"".into(),
        subtitle: String::new(),
        t0_s,
        t1_s,
        panels: vec![Panel {
            id: "position",
            title: "SU position",
            axis: "SU position",
            unit: "m",
            min_span: 0.05,
            series: vec![Series {
                name: "x".into(),
                color: [230, 80, 80],
                dashed: false,
                points,
            }],
        }],
        spans: vec![Span {
            t0_s: f64::NAN,
            t1_s: 1.0,
            kind: SpanKind::Violation,
            label: "nan".into(),
        }],
    }
}

#[test]
fn hostile_series_neither_panic_nor_print_nan() {
    let cases = [
        (
            "zero-length span",
            hostile_figure(2.0, 2.0, vec![Some([2.0, 1.0])]),
        ),
        (
            "one sample",
            hostile_figure(0.0, 1.0, vec![Some([0.5, 1.0])]),
        ),
        (
            "NaN and infinity",
            hostile_figure(
                0.0,
                1.0,
                vec![
                    Some([0.0, 1.0]),
                    Some([0.1, f64::NAN]),
                    Some([0.2, 1.1]),
                    Some([0.3, 1.2]),
                    Some([f64::NAN, 1.0]),
                    Some([0.5, f64::INFINITY]),
                    None,
                ],
            ),
        ),
        (
            "only NaN",
            hostile_figure(0.0, 1.0, vec![Some([0.0, f64::NAN])]),
        ),
        (
            "no points",
            hostile_figure(f64::NAN, f64::INFINITY, Vec::new()),
        ),
        (
            "backwards",
            hostile_figure(3.0, 1.0, vec![Some([2.0, -1e300]), Some([2.5, 1e300])]),
        ),
    ];
    for (what, fig) in cases {
        let d = layout(&fig);
        let svg = d.svg(true);
        assert_no_nan(&svg, what);
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(doc.descendants().any(|n| class_is(&n, "area")), "{what}");
        let png = png_bytes(&d).unwrap_or_else(|e| panic!("{what}: {e}"));
        let info = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        assert_eq!(
            (info.info().width, info.info().height),
            (d.width_px, d.height_px),
            "{what}"
        );
    }
}
