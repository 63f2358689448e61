//! The pre-flight check of an export (`acroboter check actuators.csv`),
//! independent of how it was made: it reads the CSV and the `actuators.json`
//! beside it and checks them against a scene (and, if given, the program).
//!
//! Checked: the format and its version; the CSV's bytes against the recorded
//! hash, its header against the recorded columns, the scene's (and program's)
//! content hash; every value finite; the rows at the recorded rate; every joint
//! within its range, its rate (the column and the finite difference) within its
//! speed limit and the change of rate within its acceleration limit; the bar
//! turning only while it grips and the gripped anchor changing only with a
//! `grip`/`release` event onto a present neighbour anchor; the winch point
//! where the joints put it (forward kinematics); the cables' lengths and the
//! winch's speed; the fans' feedforward within their limit; the first row at
//! the required start state; and the verdict. Every problem is listed with
//! its row and column; any problem fails the check.

use super::export::{program_hash, scene_hash, ExportMeta, EXPORT_FORMAT, EXPORT_FORMAT_VERSION};
use crate::inputs::{MoveProgram, Scene};
use crate::planning::forward_kinematics;
use std::path::{Path, PathBuf};

/// Errors that stop the check before it can judge (unreadable files).
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// A file could not be read.
    #[error("{path}: cannot read: {cause}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        cause: std::io::Error,
    },
    /// `actuators.json` is not an export's metadata.
    #[error("{path}: not an acroboter export's metadata: {cause}")]
    Meta {
        /// The file.
        path: String,
        /// Why.
        cause: String,
    },
}

/// What the check found.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// The CSV checked.
    pub csv: PathBuf,
    /// Data rows read.
    pub rows: usize,
    /// Every problem, for people (row numbers count the header as row 1).
    pub problems: Vec<String>,
}

impl CheckReport {
    /// Whether the export may be sent to a robot.
    pub fn passed(&self) -> bool {
        self.problems.is_empty()
    }
}

/// Where `actuators.json` sits for `csv`.
pub fn meta_path(csv: &Path) -> PathBuf {
    csv.with_extension("json")
}

fn read(path: &Path) -> Result<Vec<u8>, CheckError> {
    std::fs::read(path).map_err(|cause| CheckError::Io {
        path: path.display().to_string(),
        cause,
    })
}

/// The columns a check reads by name.
struct Cols {
    index: std::collections::HashMap<String, usize>,
}

impl Cols {
    fn get(&self, row: &[String], name: &str) -> Option<f64> {
        row.get(*self.index.get(name)?)?.parse::<f64>().ok()
    }
}

/// Check `csv` (and its `actuators.json`) against `scene` and, when given, the
/// program it claims to come from.
pub fn check_export(
    csv: &Path,
    scene: &Scene,
    program: Option<&MoveProgram>,
) -> Result<CheckReport, CheckError> {
    check_export_files(csv, csv, &meta_path(csv), scene, program)
}

/// [`check_export`] of an export staged under other names: `csv_file` and
/// `meta_file` are read, `csv` names the CSV in the report. The CSV is read
/// a line at a time (hashed as it goes), so the check holds two rows, not
/// the file.
pub fn check_export_files(
    csv: &Path,
    csv_file: &Path,
    meta_file: &Path,
    scene: &Scene,
    program: Option<&MoveProgram>,
) -> Result<CheckReport, CheckError> {
    let meta_bytes = read(meta_file)?;
    let file = std::fs::File::open(csv_file).map_err(|cause| CheckError::Io {
        path: csv.display().to_string(),
        cause,
    })?;
    check_export_reader(
        (csv, std::io::BufReader::new(file)),
        &meta_bytes,
        scene,
        program,
    )
}

/// The check over a CSV read line by line from `reader` (`csv` names it).
fn check_export_reader(
    (csv, mut reader): (&Path, impl std::io::BufRead),
    meta_bytes: &[u8],
    scene: &Scene,
    program: Option<&MoveProgram>,
) -> Result<CheckReport, CheckError> {
    use sha2::{Digest, Sha256};
    let meta_file = meta_path(csv);
    let meta: ExportMeta = serde_json::from_slice(meta_bytes).map_err(|e| CheckError::Meta {
        path: meta_file.display().to_string(),
        cause: e.to_string(),
    })?;
    let io = |cause| CheckError::Io {
        path: csv.display().to_string(),
        cause,
    };
    let mut hasher = Sha256::new();
    let mut buf = Vec::new();
    // One line (without its end) at a time, hashed with its end; None at the end.
    let mut next_line = |hasher: &mut Sha256| -> Result<Option<String>, CheckError> {
        buf.clear();
        let n = reader.read_until(b'\n', &mut buf).map_err(io)?;
        if n == 0 {
            return Ok(None);
        }
        hasher.update(&buf);
        let text = String::from_utf8_lossy(&buf);
        Ok(Some(text.trim_end_matches(['\n', '\r']).to_string()))
    };
    let mut p = Vec::new();
    let header: Vec<String> = next_line(&mut hasher)?
        .unwrap_or_default()
        .split(',')
        .map(String::from)
        .collect();
    let expected: Vec<&str> = meta.columns.iter().map(|c| c.name.as_str()).collect();
    if header != expected {
        p.push(format!(
            "header: `{}` is not the recorded columns `{}`",
            header.join(","),
            expected.join(",")
        ));
    }
    let cols = Cols {
        index: header
            .iter()
            .enumerate()
            .map(|(k, n)| (n.clone(), k))
            .collect(),
    };
    let mut rows = RowCheck::new(&meta, scene, &cols);
    let mut row_problems = Vec::new();
    let mut count = 0usize;
    while let Some(line) = next_line(&mut hasher)? {
        rows.row(
            count,
            line.split(',').map(String::from).collect(),
            &mut row_problems,
        );
        count += 1;
    }
    let csv_hash = super::export::hex(&hasher.finalize());
    let mut meta_problems = Vec::new();
    check_meta(&meta, &csv_hash, scene, program, &mut meta_problems);
    p.splice(0..0, meta_problems);
    if count != meta.rows {
        p.push(format!(
            "rows: {count} in the CSV, {} recorded in the metadata",
            meta.rows
        ));
    }
    p.extend(row_problems);
    Ok(CheckReport {
        csv: csv.to_path_buf(),
        rows: count,
        problems: p,
    })
}

fn check_meta(
    meta: &ExportMeta,
    csv_hash: &str,
    scene: &Scene,
    program: Option<&MoveProgram>,
    p: &mut Vec<String>,
) {
    if meta.format != EXPORT_FORMAT || meta.format_version != EXPORT_FORMAT_VERSION {
        p.push(format!(
            "format: `{}` version {} (this check reads `{EXPORT_FORMAT}` version {EXPORT_FORMAT_VERSION})",
            meta.format, meta.format_version
        ));
    }
    if csv_hash != meta.csv_sha256 {
        p.push(format!(
            "csv_sha256: the CSV hashes to {csv_hash}, the metadata records {}: the file was changed after it was written",
            meta.csv_sha256
        ));
    }
    let sh = scene_hash(scene);
    if sh != meta.scene_sha256 {
        p.push(format!(
            "scene_sha256: the export was made on scene `{}` ({}), not on this scene `{}` ({sh})",
            meta.scene_name, meta.scene_sha256, scene.name
        ));
    }
    if let Some(prog) = program {
        let ph = program_hash(prog);
        if ph != meta.program_sha256 {
            p.push(format!(
                "program_sha256: the export was made from program `{}` ({}), not from `{}` ({ph})",
                meta.program_name, meta.program_sha256, prog.name
            ));
        }
    }
    if !(meta.rate_hz.is_finite() && meta.rate_hz > 0.0) {
        p.push(format!("rate_hz = {}: must be a rate > 0", meta.rate_hz));
    }
    let v = &meta.verdict;
    if !v.plans_feasible || !v.outcome_ok {
        p.push(format!(
            "verdict: the program {} ({}){}",
            match (v.plans_feasible, v.outcome_ok) {
                (false, false) => "breaks plan limits and its simulated outcome fails",
                (false, true) => "breaks plan limits",
                _ => "fails its simulated outcome",
            },
            v.violations.join("; "),
            if v.allowed_infeasible {
                "; written with --allow-infeasible"
            } else {
                ""
            }
        ));
    }
}

/// A joint's column, its rate column and its limits.
struct Joint {
    pos: &'static str,
    rate: &'static str,
    speed_max: f64,
    accel_max: f64,
    range: Option<[f64; 2]>,
}

fn joints(m: &ExportMeta) -> [Joint; 4] {
    let l = &m.limits;
    [
        Joint {
            pos: "bar_heading_rad",
            rate: "bar_rate_radps",
            speed_max: l.bar_speed_max_radps,
            accel_max: l.bar_accel_max_radps2,
            range: None,
        },
        Joint {
            pos: "arm_angle_rad",
            rate: "arm_rate_radps",
            speed_max: l.arm_turn_speed_max_radps,
            accel_max: l.arm_turn_accel_max_radps2,
            range: None,
        },
        Joint {
            pos: "arm_length_m",
            rate: "arm_rate_mps",
            speed_max: l.arm_extension_speed_max_mps,
            accel_max: l.arm_extension_accel_max_mps2,
            range: Some(l.arm_length_range_m),
        },
        Joint {
            pos: "mc_length_m",
            rate: "mc_rate_mps",
            speed_max: l.winch_speed_max_mps,
            accel_max: f64::INFINITY,
            range: Some(l.mc_length_range_m),
        },
    ]
}

/// The bar counts as at rest for a swap below this rate, rad/s (a rotation's
/// polynomial starts within one row of the swap).
const BAR_REST_RADPS: f64 = 1e-3;

/// Relative slack on speed and acceleration limits (the plan samples the
/// limits exactly; finite differences of a smooth curve overshoot a little).
const LIMIT_SLACK: f64 = 1.02;

/// The rows' checks, one row at a time (the row before is kept for the
/// steps between rows).
struct RowCheck<'a> {
    meta: &'a ExportMeta,
    scene: &'a Scene,
    cols: &'a Cols,
    js: [Joint; 4],
    prev: Option<Vec<String>>,
    /// Set once more than 50 problems were found: later rows are only counted.
    full: bool,
}

impl<'a> RowCheck<'a> {
    fn new(meta: &'a ExportMeta, scene: &'a Scene, cols: &'a Cols) -> RowCheck<'a> {
        RowCheck {
            meta,
            scene,
            cols,
            js: joints(meta),
            prev: None,
            full: false,
        }
    }

    /// Check row `k` (from 0; line `k + 2` of the file).
    fn row(&mut self, k: usize, row: Vec<String>, p: &mut Vec<String>) {
        if self.full {
            return;
        }
        let (meta, scene, cols) = (self.meta, self.scene, self.cols);
        let dt = 1.0 / meta.rate_hz;
        let text = |row: &[String], name: &str| -> String {
            cols.index
                .get(name)
                .and_then(|&k| row.get(k))
                .cloned()
                .unwrap_or_default()
        };
        let line = k + 2;
        if p.len() > 50 {
            p.push("… more problems left out".into());
            self.full = true;
            return;
        }
        if row.len() != cols.index.len() {
            p.push(format!(
                "row {line}: {} values for {} columns",
                row.len(),
                cols.index.len()
            ));
            return;
        }
        for (name, &c) in &cols.index {
            if name == "gripper_event" {
                continue;
            }
            if !row[c].parse::<f64>().is_ok_and(f64::is_finite) {
                p.push(format!(
                    "row {line}: `{name}` = {:?}: must be a finite number",
                    row[c]
                ));
            }
        }
        let get = |name: &str| cols.get(&row, name).unwrap_or(f64::NAN);
        for j in &self.js {
            let (q, qd) = (get(j.pos), get(j.rate));
            if let Some([lo, hi]) = j.range {
                if !(q >= lo - 1e-9 && q <= hi + 1e-9) {
                    p.push(format!(
                        "row {line}: `{}` = {q}: outside {lo} … {hi}",
                        j.pos
                    ));
                }
            }
            if qd.abs() > j.speed_max * LIMIT_SLACK + 1e-9 {
                p.push(format!(
                    "row {line}: `{}` = {qd}: above the speed limit {}",
                    j.rate, j.speed_max
                ));
            }
        }
        for f in 1..=6 {
            let name = format!("fan{f}_feedforward_n");
            if cols.index.contains_key(&name) && get(&name).abs() > meta.limits.fan_thrust_max_n {
                p.push(format!(
                    "row {line}: `{name}` = {}: above the thrust limit {} N",
                    get(&name),
                    meta.limits.fan_thrust_max_n
                ));
            }
        }
        check_kinematics(scene, line, &get, p);
        if k == 0 {
            check_start(meta, &get, &text(&row, "gripper_event"), p);
        }
        if let Some(prev) = &self.prev {
            let pget = |name: &str| cols.get(prev, name).unwrap_or(f64::NAN);
            check_step(
                &self.js,
                dt,
                line,
                &get,
                &pget,
                &text(&row, "gripper_event"),
                scene,
                p,
            );
        }
        self.prev = Some(row);
    }
}

fn check_kinematics(scene: &Scene, line: usize, get: &dyn Fn(&str) -> f64, p: &mut Vec<String>) {
    let (i, j) = (get("anchor_i"), get("anchor_j"));
    let whole = i >= 0.0 && j >= 0.0 && i.fract() == 0.0 && j.fract() == 0.0;
    if !(whole && scene.anchor_present(i as u32, j as u32)) {
        p.push(format!(
            "row {line}: anchor ({i}, {j}) is not a present anchor of the scene"
        ));
        return;
    }
    let end = get("gripping_end");
    let flip = if end == 2.0 {
        std::f64::consts::PI
    } else {
        0.0
    };
    let heading = get("bar_heading_rad");
    let q = [
        heading + flip,
        get("arm_angle_rad") + flip,
        get("arm_length_m"),
    ];
    let d = scene.grid.spacing_m;
    let cu = forward_kinematics(d, [i * d, j * d], q);
    let err = (cu[0] - get("cu_x_m")).hypot(cu[1] - get("cu_y_m"));
    if err.is_nan() || err >= 1e-6 {
        p.push(format!(
            "row {line}: the joints put the winch at ({:.6}, {:.6}) m, the row says ({}, {}): {:.3e} m apart",
            cu[0],
            cu[1],
            get("cu_x_m"),
            get("cu_y_m"),
            err
        ));
    }
}

fn check_start(meta: &ExportMeta, get: &dyn Fn(&str) -> f64, event: &str, p: &mut Vec<String>) {
    let s = &meta.start;
    for (name, want) in [
        ("bar_heading_rad", s.bar_heading_rad),
        ("arm_angle_rad", s.arm_angle_rad),
        ("arm_length_m", s.arm_length_m),
        ("mc_length_m", s.mc_length_m),
        ("anchor_i", s.anchor.0 as f64),
        ("anchor_j", s.anchor.1 as f64),
        ("gripping_end", s.gripping_end as f64),
    ] {
        if (get(name) - want).abs() > 1e-9 {
            p.push(format!(
                "row 2: `{name}` = {}: the required start state says {want}",
                get(name)
            ));
        }
    }
    if !event.starts_with("grip ") {
        p.push(format!(
            "row 2: `gripper_event` = {event:?}: the first row must grip its anchor"
        ));
    }
}

#[allow(clippy::too_many_arguments)]
fn check_step(
    js: &[Joint; 4],
    dt: f64,
    line: usize,
    get: &dyn Fn(&str) -> f64,
    pget: &dyn Fn(&str) -> f64,
    event: &str,
    scene: &Scene,
    p: &mut Vec<String>,
) {
    let step = get("t_s") - pget("t_s");
    if (step - dt).abs() > 1e-6 * dt.max(1e-3) {
        p.push(format!(
            "row {line}: `t_s` steps {step} s from the row before: the rate says {dt} s"
        ));
    }
    let h = step.max(1e-12);
    for j in js {
        let dq = get(j.pos) - pget(j.pos);
        // The position must move as its rate says (trapezoid), within a
        // millimetre or milliradian plus what the limits allow per row.
        let mean_rate = 0.5 * (get(j.rate) + pget(j.rate));
        let jump = (dq - mean_rate * h).abs();
        if jump > 1e-3 + 0.5 * j.accel_max.min(1e3) * h * h
            || dq.abs() > j.speed_max * LIMIT_SLACK * h + 1e-6
        {
            p.push(format!(
                "row {line}: `{}` jumps {dq:+.6} in {h} s (its rate allows {:.6}): not continuous",
                j.pos,
                j.speed_max * h
            ));
        }
        let accel = (get(j.rate) - pget(j.rate)) / h;
        if accel.abs() > j.accel_max * LIMIT_SLACK + 1e-6 {
            p.push(format!(
                "row {line}: `{}` changes at {accel:.4} per s²: above the acceleration limit {}",
                j.rate, j.accel_max
            ));
        }
    }
    let (a, b) = (
        (pget("anchor_i"), pget("anchor_j")),
        (get("anchor_i"), get("anchor_j")),
    );
    if a != b {
        let neighbour = (a.0 - b.0).abs() + (a.1 - b.1).abs() == 1.0;
        if !event.contains("grip ") || !event.contains("release ") {
            p.push(format!(
                "row {line}: the gripped anchor changes from {a:?} to {b:?} without a grip and a release event"
            ));
        } else if !neighbour {
            p.push(format!(
                "row {line}: a swap from anchor {a:?} to {b:?}, which is not its neighbour at {} m",
                scene.grid.spacing_m
            ));
        }
        // The bar must be at rest when its grippers change (the arm may turn).
        if get("bar_rate_radps").abs() > BAR_REST_RADPS {
            p.push(format!(
                "row {line}: a swap while `bar_rate_radps` = {}: grippers change only with the bar at rest",
                get("bar_rate_radps")
            ));
        }
    } else if !event.is_empty() {
        p.push(format!(
            "row {line}: `gripper_event` = {event:?} but the gripped anchor stays {a:?}"
        ));
    }
}
