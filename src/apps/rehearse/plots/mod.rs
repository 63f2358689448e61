//! The rehearsal's plots: per move one figure of stacked panels (the SU's
//! position planned against simulated, tracking error, swing angle, MC
//! length, cable tensions, fan thrusts; the plan's violations and the
//! session's warnings shaded), written as `plots/move-NN-NAME.svg` and `.png`
//! beside `report.md`, and all of them inline in `report.html`.
//!
//! How it works: the run is streamed (its history is dropped as it goes), so
//! the figures are drawn from the export itself: [`stage_plots`] reads the
//! staged `sim.csv` back once, in time order, gathering each move's samples
//! over its span (its start to the next move's, the last to the run's end)
//! into a [`MoveSeries`] of bounded size (min/max per time bucket), and when
//! a span is over draws its figure with plotters as SVG ([`chart::svg`]) and
//! PNG ([`chart::png_bytes`]), writes both through the same [`Staged`] set as
//! the other outputs, and drops it: memory holds one move at a time. `report.html` (`html`) then copies the staged SVGs in.
//! Plot files of an earlier run that this one does not write are removed at
//! the commit. Same export, same bytes.

pub mod chart;
mod html;
pub mod series;

pub use series::{CsvSamples, MoveSeries};

use super::report::{move_label, MoveReport, Report};
use super::RehearseError;
use crate::inputs::Staged;
use chart::{Figure, Span, SpanKind};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The plots' folder inside the output folder.
pub const PLOTS_DIR: &str = "plots";

/// The files of one move's figure.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureFiles {
    /// The move's place in the program, from 0.
    pub index: usize,
    /// The figure's title.
    pub title: String,
    /// The SVG, relative to the output folder (`plots/move-01-out.svg`).
    pub svg: String,
    /// The PNG, relative to the output folder.
    pub png: String,
    /// The PNG's width and height, px.
    pub size_px: (u32, u32),
}

/// `name` for a file name: lower-case ASCII letters and digits, runs of
/// anything else one `-`, at most 40 characters.
pub fn slug(name: &str) -> String {
    let mut s = String::new();
    for c in name.chars().flat_map(char::to_lowercase) {
        if c.is_ascii_alphanumeric() {
            s.push(c);
        } else if !s.ends_with('-') && !s.is_empty() {
            s.push('-');
        }
    }
    let s: String = s.chars().take(40).collect();
    s.trim_end_matches('-').to_string()
}

/// The file stem of move `index`'s figure among `moves` moves:
/// `move-NN-NAME` (NN from 1, as wide as the largest, at least two digits).
pub fn figure_stem(index: usize, name: &str, moves: usize) -> String {
    let width = moves.to_string().len().max(2);
    let slug = slug(name);
    if slug.is_empty() {
        format!("move-{:0width$}", index + 1)
    } else {
        format!("move-{:0width$}-{slug}", index + 1)
    }
}

/// Move `i`'s span on the time axis: its start to the next move's, the
/// last's to the run's end, s.
pub fn move_span(report: &Report, i: usize) -> (f64, f64) {
    let m = &report.moves[i];
    let end = report
        .moves
        .get(i + 1)
        .map_or(report.totals.simulated_s, |n| n.start_s);
    (m.start_s, end.max(m.start_s))
}

/// Move `i`'s figure with the panels of `series`.
pub fn move_figure(report: &Report, i: usize, series: &MoveSeries) -> Figure {
    let m: &MoveReport = &report.moves[i];
    let (t0, t1) = move_span(report, i);
    let mut spans: Vec<Span> = m
        .violations
        .iter()
        .map(|v| Span {
            t0_s: v.violation.first_t_s,
            t1_s: v.violation.last_t_s,
            kind: SpanKind::Violation,
            label: v.violation.rule.clone(),
        })
        .collect();
    spans.extend(
        report
            .warnings
            .iter()
            .filter(|w| w.t_end_s >= t0 && w.t_s <= t1)
            .map(|w| Span {
                t0_s: w.t_s,
                t1_s: w.t_end_s,
                kind: SpanKind::Warning,
                label: w.kind.clone(),
            }),
    );
    let mut rules: Vec<&str> = m
        .violations
        .iter()
        .map(|v| v.violation.rule.as_str())
        .collect();
    rules.dedup();
    let plan = if rules.is_empty() {
        "plan feasible".to_string()
    } else {
        format!("plan breaks {}", rules.join(", "))
    };
    let outcome = if m.outcome_ok {
        "outcome ok".to_string()
    } else {
        let rules: Vec<&str> = m
            .outcome_violations
            .iter()
            .map(|v| v.rule.as_str())
            .collect();
        format!("outcome failed ({})", rules.join(", "))
    };
    Figure {
        title: format!(
            "Move {} of {}: {}",
            i + 1,
            report.moves.len(),
            move_label(i, &m.name)
        ),
        subtitle: format!(
            "{t0:.3}–{t1:.3} s, planned {:.3} s ({}) · max error {:.1} mm · {plan} · {outcome}",
            m.duration_s,
            m.model,
            m.max_err_m * 1e3
        ),
        t0_s: t0,
        t1_s: t1,
        panels: series.panels(),
        spans,
    }
}

/// Draw, write and stage one figure; its staged SVG's path.
fn stage_figure(
    report: &Report,
    i: usize,
    series: &MoveSeries,
    dir: &Path,
    outputs: &mut Staged,
    out: &mut Vec<(FigureFiles, PathBuf)>,
) -> Result<(), RehearseError> {
    let fig = move_figure(report, i, series);
    let stem = figure_stem(i, &report.moves[i].name, report.moves.len());
    let (svg, png) = (
        format!("{PLOTS_DIR}/{stem}.svg"),
        format!("{PLOTS_DIR}/{stem}.png"),
    );
    let svg_tmp = outputs.file(&dir.join(&svg), |f| {
        f.write_all(chart::svg(&fig).map_err(std::io::Error::other)?.as_bytes())
    })?;
    outputs.file(&dir.join(&png), |f| {
        f.write_all(&chart::png_bytes(&fig).map_err(std::io::Error::other)?)
    })?;
    let size_px = chart::size_px(&fig);
    out.push((
        FigureFiles {
            index: i,
            title: fig.title,
            svg,
            png,
            size_px,
        },
        svg_tmp,
    ));
    Ok(())
}

/// Draw every move's figure from the staged `sim.csv` at `sim_csv` (a scene
/// of `fans` fans), stage the SVGs and PNGs in `dir/plots` and `report.html`
/// in `dir` (see the module notes); the figures' files, in move order.
pub fn stage_plots(
    report: &Report,
    sim_csv: &Path,
    fans: usize,
    dir: &Path,
    outputs: &mut Staged,
) -> Result<Vec<FigureFiles>, RehearseError> {
    let plots = dir.join(PLOTS_DIR);
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |cause| RehearseError::Io { path, cause }
    };
    std::fs::create_dir_all(&plots).map_err(io(&plots))?;
    let file = std::fs::File::open(sim_csv).map_err(io(sim_csv))?;
    let samples = CsvSamples::new(std::io::BufReader::new(file)).map_err(io(sim_csv))?;
    let n = report.moves.len();
    let spans: Vec<(f64, f64)> = (0..n).map(|i| move_span(report, i)).collect();
    let mut done = Vec::with_capacity(n);
    // The moves whose span is open, oldest first; the next to open.
    let mut live: Vec<(usize, MoveSeries)> = Vec::new();
    let mut next = 0;
    const EPS_S: f64 = 1e-9;
    for s in samples {
        let s = s.map_err(io(sim_csv))?;
        while next < n && spans[next].0 <= s.t_s + EPS_S {
            live.push((next, MoveSeries::new(spans[next].0, spans[next].1, fans)));
            next += 1;
        }
        while live
            .first()
            .is_some_and(|(i, _)| spans[*i].1 < s.t_s - EPS_S)
        {
            let (i, series) = live.remove(0);
            stage_figure(report, i, &series, dir, outputs, &mut done)?;
        }
        for (_, series) in &mut live {
            series.push(&s);
        }
    }
    while next < n {
        live.push((next, MoveSeries::new(spans[next].0, spans[next].1, fans)));
        next += 1;
    }
    for (i, series) in live {
        stage_figure(report, i, &series, dir, outputs, &mut done)?;
    }
    let keep: Vec<PathBuf> = done
        .iter()
        .flat_map(|(f, _)| [dir.join(&f.svg), dir.join(&f.png)])
        .collect();
    remove_plots(dir, &keep, outputs);
    outputs.file(&dir.join("report.html"), |f| {
        html::write_html(report, &done, f)
    })?;
    Ok(done.into_iter().map(|(f, _)| f).collect())
}

/// Remove at the commit the plot files of an earlier run in `dir/plots`
/// (`move-*.svg`, `move-*.png`) that are not in `keep`.
pub fn remove_plots(dir: &Path, keep: &[PathBuf], outputs: &mut Staged) {
    let Ok(entries) = std::fs::read_dir(dir.join(PLOTS_DIR)) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let ours = name.starts_with("move-") && (name.ends_with(".svg") || name.ends_with(".png"));
        if ours && !keep.contains(&e.path()) {
            outputs.remove_at_commit(&e.path());
        }
    }
}

/// `report.md`'s section on the plots: a link to `report.html`, a table of
/// every figure's SVG and PNG (relative links), and the PNGs shown.
pub fn plots_markdown(figures: &[FigureFiles]) -> String {
    if figures.is_empty() {
        return String::new();
    }
    let mut s = String::from("\n## Plots\n\n");
    s += "Per move, over its span (its start to the next move's): the SU's position planned (dashed) against simulated, tracking error, swing angle, MC length, cable tensions and fan thrusts; the plan's violations shaded red, the session's warnings orange. All in one page: [report.html](report.html) (self-contained, opens offline).\n\n";
    s += "| # | figure | SVG | PNG |\n|---|---|---|---|\n";
    for f in figures {
        s += &format!(
            "| {} | {} | [{}]({}) | [{}]({}) |\n",
            f.index + 1,
            f.title.replace('|', "\\|"),
            f.svg,
            f.svg,
            f.png,
            f.png
        );
    }
    s += "\n";
    for f in figures {
        s += &format!("![{}]({})\n\n", f.title.replace(['[', ']'], ""), f.png);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_predictable() {
        assert_eq!(slug("Over the table!"), "over-the-table");
        assert_eq!(slug("  ünï "), "n");
        assert_eq!(figure_stem(0, "out", 4), "move-01-out");
        assert_eq!(figure_stem(9, "", 120), "move-010");
    }
}
