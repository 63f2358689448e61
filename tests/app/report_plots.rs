//! The rehearsal's plots: after a real `acroboter
//! rehearse`, every plot `report.md` links exists; each SVG parses as XML and
//! holds its title, its panels' headings, legends, labelled axes and ticks at
//! 1, 2 or 5 × 10ᵏ; its simulated curves are `sim.csv`'s values (read back
//! through the SVG's own tick labels, within two pixels); each PNG decodes at
//! the SVG's size and is not blank; `report.html` is self-contained with one
//! figure per move; a plan's violation is shaded at its time; two runs give
//! the same bytes; an older run's plots are removed; and hostile series (a
//! zero-length span, one sample, NaN) neither panic nor print NaN.
#![allow(clippy::unwrap_used)]

use acroboter::apps::rehearse::plots::chart::{
    png_bytes, size_px, svg, Figure, Panel, Series, Span, SpanKind,
};
use acroboter::apps::rehearse::plots::series::PANELS;
use std::path::{Path, PathBuf};

use crate::common;
use common::{acroboter, read_json, read_png, read_text, temp_dir, Csv};

/// One move fine, one far too fast ("dash": its plan breaks limits).
const SHORT: &str = common::SHORT_PROGRAM;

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

/// A text of the SVG: what it says, where, and its anchor.
struct Text {
    text: String,
    x: f64,
    y: f64,
    anchor: String,
}

fn texts(doc: &roxmltree::Document) -> Vec<Text> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| Text {
            text: n.text().unwrap_or_default().trim().to_string(),
            x: attr(n, "x"),
            y: attr(n, "y"),
            anchor: n.attribute("text-anchor").unwrap_or("start").to_string(),
        })
        .collect()
}

/// A panel's band of the figure (from its heading to the next one's), px.
fn band(doc: &roxmltree::Document, id: &str) -> (f64, f64) {
    let ts = texts(doc);
    let tops: Vec<f64> = PANELS
        .iter()
        .map(|p| {
            ts.iter()
                .find(|t| t.text == p.title)
                .unwrap_or_else(|| panic!("no heading {:?}", p.title))
                .y
        })
        .collect();
    let k = PANELS.iter().position(|p| p.id == id).unwrap();
    (tops[k], tops.get(k + 1).copied().unwrap_or(f64::INFINITY))
}

/// A linear map between pixels and values, fitted to tick labels
/// (value, pixel): value of pixel, and value units per pixel.
struct Fit {
    v0: f64,
    p0: f64,
    per_px: f64,
}

impl Fit {
    fn of(ticks: &[(f64, f64)]) -> Fit {
        let (a, b) = (ticks[0], ticks[ticks.len() - 1]);
        Fit {
            v0: a.0,
            p0: a.1,
            per_px: (b.0 - a.0) / (b.1 - a.1),
        }
    }
    fn v(&self, p: f64) -> f64 {
        self.v0 + (p - self.p0) * self.per_px
    }
}

/// A panel's mapping read from its tick labels: time on x, value on y.
struct Axes {
    t: Fit,
    v: Fit,
    /// The tick values, x then y.
    ticks: (Vec<f64>, Vec<f64>),
}

impl Axes {
    fn of(doc: &roxmltree::Document, id: &str) -> Axes {
        let (top, bottom) = band(doc, id);
        let numeric = |t: &Text, anchor: &str| {
            (t.anchor == anchor && t.y > top && t.y < bottom)
                .then(|| t.text.parse::<f64>().ok())
                .flatten()
        };
        let ts = texts(doc);
        let x: Vec<(f64, f64)> = ts
            .iter()
            .filter_map(|t| numeric(t, "middle").map(|v| (v, t.x)))
            .collect();
        let y: Vec<(f64, f64)> = ts
            .iter()
            .filter_map(|t| numeric(t, "end").map(|v| (v, t.y)))
            .collect();
        assert!(x.len() >= 3 && y.len() >= 3, "{id}: ticks {x:?} {y:?}");
        Axes {
            t: Fit::of(&x),
            v: Fit::of(&y),
            ticks: (
                x.iter().map(|p| p.0).collect(),
                y.iter().map(|p| p.0).collect(),
            ),
        }
    }
    /// Seconds and value units per pixel.
    fn px(&self) -> (f64, f64) {
        (self.t.per_px.abs(), self.v.per_px.abs())
    }
}

/// The points of the polylines and dots of colour `color` (`#RRGGBB`) in
/// panel `id`'s band, px.
fn curve_points(doc: &roxmltree::Document, id: &str, color: &str) -> Vec<[f64; 2]> {
    let (top, bottom) = band(doc, id);
    let mut pts = Vec::new();
    for n in doc.descendants() {
        if n.has_tag_name("polyline") && n.attribute("stroke") == Some(color) {
            for p in n.attribute("points").unwrap().split_whitespace() {
                let (x, y) = p.split_once(',').unwrap();
                pts.push([x.parse().unwrap(), y.parse().unwrap()]);
            }
        } else if n.has_tag_name("circle") && n.attribute("fill") == Some(color) {
            pts.push([attr(n, "cx"), attr(n, "cy")]);
        }
    }
    // Inside the panel's plot area (its white rectangle), so the legend's
    // swatches on the title line are not taken for data.
    let area = plot_area(doc, top, bottom);
    pts.retain(|p| {
        (area[0]..=area[0] + area[2]).contains(&p[0])
            && (area[1]..=area[1] + area[3]).contains(&p[1])
    });
    pts
}

/// The plot area (x, y, width, height, px) of the panel between `top` and
/// `bottom`: the white rectangle the curves are drawn on.
fn plot_area(doc: &roxmltree::Document, top: f64, bottom: f64) -> [f64; 4] {
    doc.descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("fill") == Some("#FFFFFF"))
        .map(|n| {
            [
                attr(n, "x"),
                attr(n, "y"),
                attr(n, "width"),
                attr(n, "height"),
            ]
        })
        .find(|r| r[1] > top && r[1] < bottom)
        .unwrap_or_else(|| panic!("no plot area between {top} and {bottom} px"))
}

fn assert_no_nan(svg: &str, what: &str) {
    for bad in ["NaN", "inf"] {
        assert!(!svg.contains(bad), "{what} holds {bad}");
    }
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
    let (dt, dv) = (2.0 * dt, 2.0 * dv);
    assert!(pts.len() > 20, "{column}: {} points", pts.len());
    // Every point, and no more than ~2000 of them (decimated).
    assert!(pts.len() <= 2100, "{column}: {} points", pts.len());
    for (k, p) in pts.iter().enumerate() {
        let (ts, v) = (axes.t.v(p[0]), axes.v.v(p[1]));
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
        let ts = texts(&doc);
        let said = |what: &str| ts.iter().any(|t| t.text == what);
        let title = format!("Move {} of 4: ", i + 1);
        assert!(
            ts.iter().any(|t| t.text.starts_with(&title)
                && t.text.contains(m["name"].as_str().unwrap())),
            "no title {title}"
        );
        // Headings, legends and axes labelled with units, in order.
        let headings: Vec<f64> = PANELS
            .iter()
            .map(|p| ts.iter().find(|t| t.text == p.title).unwrap().y)
            .collect();
        assert!(headings.windows(2).all(|w| w[0] < w[1]), "{headings:?}");
        for name in [
            "x",
            "x planned",
            "y",
            "y planned",
            "z",
            "z planned",
            "|SU − plan|",
        ] {
            assert!(said(name), "no legend {name}");
        }
        for k in 1..=6 {
            assert!(said(&format!("fan {k}")), "the prototype has six fans");
        }
        for label in [
            "SU position (m)",
            "error (mm)",
            "swing (°)",
            "MC length (m)",
            "tension (N)",
            "thrust (N)",
        ] {
            assert!(said(label), "no axis {label}");
        }
        assert!(said("time on the session clock (s)"));
        // Ticks: 1, 2 or 5 × 10ᵏ apart; the time axis within the move's span.
        let start = m["start_s"].as_f64().unwrap();
        let end = moves
            .get(i + 1)
            .map_or(report["totals"]["simulated_s"].as_f64().unwrap(), |n| {
                n["start_s"].as_f64().unwrap()
            });
        for p in &PANELS {
            let axes = Axes::of(&doc, p.id);
            let (xt, yt) = &axes.ticks;
            assert!(is_nice((yt[1] - yt[0]).abs()), "{}: y ticks {yt:?}", p.id);
            assert!(is_nice(xt[1] - xt[0]), "{}: x ticks {xt:?}", p.id);
            assert!(xt[0] >= start - 1e-9 && xt[xt.len() - 1] <= end + 1e-9);
            // The time axis spans the move: its first tick is within a step
            // of the start, its last within a step of the end.
            assert!(xt[0] - start <= xt[1] - xt[0] + 1e-9, "{xt:?} from {start}");
            assert!(
                end - xt[xt.len() - 1] <= xt[1] - xt[0] + 1e-9,
                "{xt:?} to {end}"
            );
        }
        // The simulated curves are sim.csv's values.
        let pos = Axes::of(&doc, "position");
        for (color, col) in [
            ("#E65050", "su_x"),
            ("#50B450", "su_y"),
            ("#5078F0", "su_z"),
            ("#FFAAAA", "su_des_x"),
        ] {
            let pts = curve_points(&doc, "position", color);
            assert_matches_csv(&pos, &pts, &csv, col, 1.0);
        }
        let pts = curve_points(&doc, "error", "#F0A028");
        assert_matches_csv(&Axes::of(&doc, "error"), &pts, &csv, "err", 1e3);
        let pts = curve_points(&doc, "fans", "#50B450");
        assert_matches_csv(&Axes::of(&doc, "fans"), &pts, &csv, "fan2", 1.0);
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
    assert!(texts(&doc).iter().any(|t| t.text == "plan violation"));
    let shaded: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("rect")
                && n.attribute("fill") == Some("#E63C3C")
                && n.attribute("opacity") == Some("0.22")
        })
        .collect();
    for p in &PANELS {
        let axes = Axes::of(&doc, p.id);
        let (top, bottom) = band(&doc, p.id);
        let rects: Vec<&roxmltree::Node> = shaded
            .iter()
            .filter(|r| attr(**r, "y") > top && attr(**r, "y") < bottom)
            .collect();
        assert_eq!(rects.len(), violations.len(), "{}", p.id);
        let dt = 2.0 * axes.px().0;
        for v in violations {
            let (first, last) = (
                v["first_t_s"].as_f64().unwrap(),
                v["last_t_s"].as_f64().unwrap(),
            );
            let found = rects.iter().any(|r| {
                let (x, w) = (attr(**r, "x"), attr(**r, "width"));
                if (last - first) / dt >= 1.0 {
                    (axes.t.v(x) - first).abs() <= dt && (axes.t.v(x + w) - last).abs() <= dt
                } else {
                    (axes.t.v(x + w / 2.0) - (first + last) / 2.0).abs() <= dt
                }
            });
            assert!(found, "{}: no span for {v}", p.id);
        }
    }
    // The step's figure has none.
    let step = read_text(&a.join("plots/move-01-step.svg"));
    assert!(!step.contains("#E63C3C"));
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
        let svg = svg(&fig).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_no_nan(&svg, what);
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(
            texts(&doc).iter().any(|t| t.text == fig.title),
            "{what}: the title"
        );
        assert!(doc.descendants().any(|n| n.has_tag_name("rect")), "{what}");
        let png = png_bytes(&fig).unwrap_or_else(|e| panic!("{what}: {e}"));
        let info = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        assert_eq!(
            (info.info().width, info.info().height),
            size_px(&fig),
            "{what}"
        );
    }
}
