//! The series a move's figure plots, read back from `sim.csv` and decimated
//! as they come, so a figure holds a bounded number of points however long
//! its move is.
//!
//! How it works: [`CsvSamples`] reads the export back row by row into
//! [`SimSample`]s (columns by their header's names; a column the plant does
//! not write is NaN). A [`MoveSeries`] splits its move's span into
//! [`BUCKETS`] equal time buckets and keeps per curve and bucket the lowest
//! and the highest sample (with their times) and whether a non-finite value
//! fell in it; its points are each bucket's two extremes in time order, a gap
//! after a bucket with a non-finite value. Every point drawn is a sample of
//! the export, and the peaks are kept. [`PANELS`] lists the quantities with
//! the viewer's names, units and colours (`src/apps/viewer/plots.rs`).

use super::chart::{Panel, Rgb, Series};
use crate::plant::SimSample;
use std::io::BufRead;

/// Time buckets per move: at most twice as many points per curve.
pub const BUCKETS: usize = 1000;

/// One curve: legend name, colour, dashed (the plan), value in the panel's unit.
pub struct CurveDef {
    /// Its legend name.
    pub name: &'static str,
    /// Its colour (the viewer's).
    pub color: Rgb,
    /// Dashed: what the plan wants.
    pub dashed: bool,
    /// Its value of a sample.
    pub value: fn(&SimSample) -> f64,
    /// Drawn only for a fan the scene has (its index), else always.
    pub fan: Option<usize>,
}

/// One panel of the figure.
pub struct PanelDef {
    /// Its id, title, axis label, unit and smallest span (see [`Panel`]).
    pub id: &'static str,
    /// Its heading.
    pub title: &'static str,
    /// Its y axis's label.
    pub axis: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Its y axis's smallest span, in the unit.
    pub min_span: f64,
    /// Its curves.
    pub curves: &'static [CurveDef],
}

const RED: Rgb = [230, 80, 80];
const GREEN: Rgb = [80, 180, 80];
const BLUE: Rgb = [80, 120, 240];
const PURPLE: Rgb = [160, 120, 240];
const TEAL: Rgb = [60, 190, 190];

const fn c(name: &'static str, color: Rgb, dashed: bool, value: fn(&SimSample) -> f64) -> CurveDef {
    CurveDef {
        name,
        color,
        dashed,
        value,
        fan: None,
    }
}

const fn fan(k: usize, name: &'static str, color: Rgb, value: fn(&SimSample) -> f64) -> CurveDef {
    CurveDef {
        name,
        color,
        dashed: false,
        value,
        fan: Some(k),
    }
}

/// The panels, top to bottom (the viewer's quantities, names and colours).
pub const PANELS: [PanelDef; 6] = [
    PanelDef {
        id: "position",
        title: "SU position, planned (dashed) and simulated",
        axis: "SU position",
        unit: "m",
        min_span: 0.05,
        curves: &[
            c("x", RED, false, |s| s.su_m[0]),
            c("x planned", [255, 170, 170], true, |s| s.su_des_m[0]),
            c("y", GREEN, false, |s| s.su_m[1]),
            c("y planned", [170, 240, 170], true, |s| s.su_des_m[1]),
            c("z", BLUE, false, |s| s.su_m[2]),
            c("z planned", [170, 190, 255], true, |s| s.su_des_m[2]),
        ],
    },
    PanelDef {
        id: "error",
        title: "tracking error",
        axis: "error",
        unit: "mm",
        min_span: 5.0,
        curves: &[c("|SU − plan|", [240, 160, 40], false, |s| s.err_m * 1e3)],
    },
    PanelDef {
        id: "swing",
        title: "swing angle",
        axis: "swing",
        unit: "°",
        min_span: 2.0,
        curves: &[c("swing", [220, 120, 200], false, |s| {
            s.swing_rad().to_degrees()
        })],
    },
    PanelDef {
        id: "mc_length",
        title: "main cable length",
        axis: "MC length",
        unit: "m",
        min_span: 0.05,
        curves: &[c("MC", PURPLE, false, |s| s.mc_length_m)],
    },
    PanelDef {
        id: "tension",
        title: "cable tensions",
        axis: "tension",
        unit: "N",
        min_span: 2.0,
        curves: &[
            c("MC", PURPLE, false, |s| s.mc_tension_n),
            c("CC–SU", TEAL, false, |s| {
                s.link_tension_n.unwrap_or(f64::NAN)
            }),
        ],
    },
    PanelDef {
        id: "fans",
        title: "fan thrusts",
        axis: "thrust",
        unit: "N",
        min_span: 1.0,
        curves: &[
            fan(0, "fan 1", RED, |s| s.fan_thrust_n[0]),
            fan(1, "fan 2", GREEN, |s| s.fan_thrust_n[1]),
            fan(2, "fan 3", BLUE, |s| s.fan_thrust_n[2]),
            fan(3, "fan 4", [230, 180, 40], |s| s.fan_thrust_n[3]),
            fan(4, "fan 5", [160, 80, 220], |s| s.fan_thrust_n[4]),
            fan(5, "fan 6", TEAL, |s| s.fan_thrust_n[5]),
        ],
    },
];

/// One bucket of one curve: its lowest and highest finite samples (time,
/// value) and whether a non-finite value fell in it.
#[derive(Clone, Copy, Debug, Default)]
struct Bucket {
    min: Option<[f64; 2]>,
    max: Option<[f64; 2]>,
    gap: bool,
}

/// A move's curves being gathered (see the module notes).
pub struct MoveSeries {
    t0_s: f64,
    width_s: f64,
    /// Per panel, per curve drawn: its buckets.
    curves: Vec<Vec<(&'static CurveDef, Vec<Bucket>)>>,
    /// Samples taken.
    pub samples: usize,
}

impl MoveSeries {
    /// Empty series over `[t0_s, t1_s]` for a scene of `fans` fans.
    pub fn new(t0_s: f64, t1_s: f64, fans: usize) -> MoveSeries {
        let span = t1_s - t0_s;
        let width_s = if span.is_finite() && span > 0.0 {
            span / BUCKETS as f64
        } else {
            1.0
        };
        let curves = PANELS
            .iter()
            .map(|p| {
                p.curves
                    .iter()
                    .filter(|c| c.fan.is_none_or(|k| k < fans))
                    .map(|c| (c, Vec::new()))
                    .collect()
            })
            .collect();
        MoveSeries {
            t0_s,
            width_s,
            curves,
            samples: 0,
        }
    }

    /// Take sample `s`.
    pub fn push(&mut self, s: &SimSample) {
        if !s.t_s.is_finite() {
            return;
        }
        let k = ((s.t_s - self.t0_s) / self.width_s).floor();
        let k = if k.is_finite() {
            k.clamp(0.0, (BUCKETS - 1) as f64) as usize
        } else {
            0
        };
        self.samples += 1;
        for panel in &mut self.curves {
            for (def, buckets) in panel.iter_mut() {
                if buckets.len() <= k {
                    buckets.resize(k + 1, Bucket::default());
                }
                let b = &mut buckets[k];
                let v = (def.value)(s);
                if !v.is_finite() {
                    b.gap = true;
                    continue;
                }
                if b.min.is_none_or(|m| v < m[1]) {
                    b.min = Some([s.t_s, v]);
                }
                if b.max.is_none_or(|m| v > m[1]) {
                    b.max = Some([s.t_s, v]);
                }
            }
        }
    }

    /// The panels with their points (a curve with no finite value is left out).
    pub fn panels(&self) -> Vec<Panel> {
        PANELS
            .iter()
            .zip(&self.curves)
            .map(|(def, curves)| Panel {
                id: def.id,
                title: def.title,
                axis: def.axis,
                unit: def.unit,
                min_span: def.min_span,
                series: curves
                    .iter()
                    .filter(|(_, b)| b.iter().any(|b| b.min.is_some()))
                    .map(|(c, buckets)| Series {
                        name: c.name.to_string(),
                        color: c.color,
                        dashed: c.dashed,
                        points: points(buckets),
                    })
                    .collect(),
            })
            .collect()
    }
}

/// The points of `buckets`: each one's extremes in time order, a gap after
/// one that held a non-finite value.
fn points(buckets: &[Bucket]) -> Vec<Option<[f64; 2]>> {
    let mut out = Vec::new();
    for b in buckets {
        match (b.min, b.max) {
            (Some(lo), Some(hi)) if lo[0] == hi[0] => out.push(Some(lo)),
            (Some(lo), Some(hi)) if lo[0] < hi[0] => out.extend([Some(lo), Some(hi)]),
            (Some(lo), Some(hi)) => out.extend([Some(hi), Some(lo)]),
            _ => {}
        }
        if b.gap {
            out.push(None);
        }
    }
    out
}

/// `sim.csv` read back as samples (see the module notes).
pub struct CsvSamples<R> {
    lines: std::io::Lines<R>,
    /// Per field of [`SimSample`] (in [`fields`] order): its column, if written.
    columns: Vec<Option<usize>>,
}

/// The columns a sample is read from, in the order [`CsvSamples`] fills them:
/// the writer's (`plant::write_samples_csv`) but `fans_saturated`.
fn fields() -> impl Iterator<Item = &'static str> {
    use crate::plant::{CC_COLUMNS, LINK_TENSION_COLUMN, SAMPLE_COLUMNS};
    SAMPLE_COLUMNS
        .into_iter()
        .filter(|c| *c != "fans_saturated")
        .chain(CC_COLUMNS)
        .chain([LINK_TENSION_COLUMN])
}

impl<R: BufRead> CsvSamples<R> {
    /// A reader of `csv` (its header read now).
    pub fn new(csv: R) -> std::io::Result<CsvSamples<R>> {
        let mut lines = csv.lines();
        let header = lines.next().transpose()?.unwrap_or_default();
        let names: Vec<&str> = header.split(',').collect();
        let columns = fields()
            .map(|f| names.iter().position(|n| *n == f))
            .collect();
        Ok(CsvSamples { lines, columns })
    }
}

impl<R: BufRead> Iterator for CsvSamples<R> {
    type Item = std::io::Result<SimSample>;

    fn next(&mut self) -> Option<Self::Item> {
        let line = match self.lines.next()? {
            Ok(l) => l,
            Err(e) => return Some(Err(e)),
        };
        let cells: Vec<&str> = line.split(',').collect();
        let v: Vec<f64> = self
            .columns
            .iter()
            .map(|c| {
                c.and_then(|c| cells.get(c))
                    .and_then(|s| s.trim().parse().ok())
                    .unwrap_or(f64::NAN)
            })
            .collect();
        Some(Ok(SimSample {
            t_s: v[0],
            su_m: [v[1], v[2], v[3]],
            su_vel_mps: [f64::NAN; 3],
            su_des_m: [v[4], v[5], v[6]],
            err_m: v[7],
            cu_m: [v[8], v[9]],
            mc_length_m: v[10],
            mc_tension_n: v[11],
            fan_thrust_n: [v[12], v[13], v[14], v[15], v[16], v[17]],
            fans_saturated: false,
            // The file writes NaN (or leaves out the column) for a value the run does not have.
            cc_m: v[18].is_finite().then_some([v[18], v[19], v[20]]),
            link_tension_n: (!v[21].is_nan()).then_some(v[21]),
            su_attitude_xyzw: [0.0, 0.0, 0.0, 1.0],
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t_s: f64, x: f64) -> SimSample {
        let text = format!("t,su_x\n{t_s},{x}\n");
        let mut r = CsvSamples::new(std::io::Cursor::new(text)).expect("header");
        r.next().expect("a row").expect("read")
    }

    #[test]
    fn buckets_keep_the_peaks_and_mark_the_gaps() {
        let mut m = MoveSeries::new(0.0, 1.0, 3);
        // 10 000 samples: a spike at 0.5 s must survive, a NaN gives a gap.
        for k in 0..10_000 {
            let t = k as f64 / 10_000.0;
            let x = if k == 5_000 {
                9.0
            } else if k == 7_000 {
                f64::NAN
            } else {
                t
            };
            m.push(&sample(t, x));
        }
        let panels = m.panels();
        let x = &panels[0].series[0];
        assert_eq!(x.name, "x");
        assert!(x.points.len() <= 2 * BUCKETS + 10, "{}", x.points.len());
        assert!(x.points.contains(&Some([0.5, 9.0])));
        assert_eq!(x.points.iter().filter(|p| p.is_none()).count(), 1);
        // Only the curves with a finite value; three fans.
        assert_eq!(panels[0].series.len(), 1);
        assert!(panels[5].series.is_empty());
    }

    #[test]
    fn a_zero_length_span_and_a_single_sample_are_fine() {
        let mut m = MoveSeries::new(2.0, 2.0, 6);
        m.push(&sample(2.0, 1.0));
        let p = m.panels();
        assert_eq!(p[0].series[0].points, vec![Some([2.0, 1.0])]);
    }
}
