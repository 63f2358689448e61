//! `report.html`: the report's tables and every move's figure inline, one
//! self-contained page (inline SVG and CSS; no script, no font, no link out),
//! so it opens offline and can be mailed as one file.

use super::super::report::{move_label, Report};
use super::FigureFiles;
use std::io::{Read, Write};
use std::path::PathBuf;

const STYLE: &str = "body{font-family:Ubuntu,'DejaVu Sans',Arial,sans-serif;margin:2em auto;max-width:1000px;color:#1e1e24;background:#f8f9fb}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccd;padding:3px 8px;font-size:14px}\
td.n{text-align:right}.bad{color:#c82828;font-weight:bold}figure{margin:2em 0}figcaption{font-size:14px;color:#555}\
svg{max-width:100%;height:auto;background:#fff}";

/// Write the page of `report` with the figures `figures` (their staged
/// SVGs' paths beside them) into `w`.
pub fn write_html(
    report: &Report,
    figures: &[(FigureFiles, PathBuf)],
    w: &mut impl Write,
) -> std::io::Result<()> {
    let title = if report.program.is_empty() {
        "rehearsal".to_string()
    } else {
        report.program.clone()
    };
    let t = &report.totals;
    writeln!(
        w,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">"
    )?;
    writeln!(
        w,
        "<title>Rehearsal: {}</title>\n<style>{STYLE}</style>\n</head>\n<body>",
        escape(&title)
    )?;
    writeln!(w, "<h1>Rehearsal: {}</h1>", escape(&title))?;
    writeln!(
        w,
        "<p>Scene <code>{}</code>, plant <code>{:?}</code>, plan model <code>{}</code>, stabiliser {}; {:.3} s simulated; samples at {} Hz. Plans: {}. Outcome: {}.</p>",
        escape(&report.scene),
        report.plant,
        report.plan_model,
        if report.stabilise { "on" } else { "off" },
        t.simulated_s,
        t.rate_hz,
        if t.feasible { "every move holds every limit".to_string() } else { format!("<span class=\"bad\">{} of {} infeasible</span>", t.infeasible_moves, t.moves) },
        if t.outcome_ok { "ok".to_string() } else { format!("<span class=\"bad\">{} of {} failed</span>", t.failed_outcomes, t.moves) },
    )?;
    writeln!(w, "<table>\n<tr><th>#</th><th>move</th><th>start (s)</th><th>duration (s)</th><th>max error (mm)</th><th>RMS error (mm)</th><th>residual swing (mm)</th><th>plan</th><th>outcome</th></tr>")?;
    for m in &report.moves {
        writeln!(
            w,
            "<tr><td class=\"n\">{}</td><td><a href=\"#move-{}\">{}</a></td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td>{}</td><td>{}</td></tr>",
            m.index + 1,
            m.index + 1,
            escape(&move_label(m.index, &m.name)),
            m.start_s,
            m.duration_s,
            m.max_err_m * 1e3,
            m.rms_err_m * 1e3,
            m.residual_swing_m * 1e3,
            if m.feasible { "feasible" } else { "<span class=\"bad\">infeasible</span>" },
            if m.outcome_ok { "ok" } else { "<span class=\"bad\">failed</span>" },
        )?;
    }
    writeln!(w, "</table>")?;
    let notes: Vec<String> = report
        .moves
        .iter()
        .flat_map(|m| {
            m.violations
                .iter()
                .map(|v| {
                    format!(
                        "<code>{}</code>: {}",
                        escape(&v.violation.rule),
                        escape(&v.message)
                    )
                })
                .chain(m.outcome_violations.iter().map(|v| {
                    format!(
                        "outcome <code>{}</code>: {}",
                        escape(&v.rule),
                        escape(&v.message)
                    )
                }))
        })
        .chain(report.warnings.iter().map(|w| {
            format!(
                "warning <code>{}</code> {:.3}–{:.3} s: {}",
                escape(&w.kind),
                w.t_s,
                w.t_end_s,
                escape(&w.text)
            )
        }))
        .collect();
    if !notes.is_empty() {
        writeln!(w, "<ul>")?;
        for n in notes {
            writeln!(w, "<li>{n}</li>")?;
        }
        writeln!(w, "</ul>")?;
    }
    for (f, svg_tmp) in figures {
        let mut svg = String::new();
        std::fs::File::open(svg_tmp)?.read_to_string(&mut svg)?;
        // HTML knows the SVG namespace: the page names no address.
        let svg = svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
        writeln!(
            w,
            "<figure id=\"move-{}\" class=\"move\">\n{}<figcaption>{} (files: {}, {})</figcaption>\n</figure>",
            f.index + 1,
            svg,
            escape(&f.title),
            escape(&f.svg),
            escape(&f.png)
        )?;
    }
    writeln!(w, "</body>\n</html>")?;
    Ok(())
}

/// `text` with `&`, `<`, `>` and `"` escaped for HTML, control characters
/// but tab as spaces.
fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            c if (c as u32) < 0x20 && c != '\t' => s.push(' '),
            c => s.push(c),
        }
    }
    s
}
