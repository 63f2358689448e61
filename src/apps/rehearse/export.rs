//! `actuators.json`, beside `actuators.csv`: what a robot controller (and
//! [`super::check_export`]) needs to know before it runs the CSV.
//!
//! The format version and acroboter's version; SHA-256 content hashes of the
//! scene and the program (of their canonical RON, so a reformatted file with
//! the same values hashes the same) and of the CSV itself; the rate; every
//! column with its unit; the scene limits the export must keep; the required
//! start state (joints, gripping end and anchor, cable lengths, where the SU
//! hangs); and the verdict with every violation. An export is written only for
//! a program whose plans and simulated outcome pass, unless
//! `--allow-infeasible`, which the JSON then records.

use super::actuators::{is_fan_column, ActuatorRow, ACTUATOR_COLUMNS};
use super::report::Report;
use crate::inputs::{MoveProgram, Scene};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The export format's version; [`super::check_export`] refuses others.
pub const EXPORT_FORMAT_VERSION: u32 = 1;

/// The export format's name, as `actuators.json` spells it.
pub const EXPORT_FORMAT: &str = "acroboter-actuators";

/// SHA-256 of `bytes`, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// Bytes in lower-case hex (a digest as the metadata records it).
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A writer that hashes what goes through it (SHA-256).
pub struct HashingWriter<W> {
    inner: W,
    hash: Sha256,
}

impl<W: std::io::Write> HashingWriter<W> {
    /// Hash what is written to `inner`.
    pub fn new(inner: W) -> HashingWriter<W> {
        HashingWriter {
            inner,
            hash: Sha256::new(),
        }
    }
    /// The hash of everything written so far, in hex.
    pub fn hex(&self) -> String {
        hex(&self.hash.clone().finalize())
    }
}

impl<W: std::io::Write> std::io::Write for HashingWriter<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hash.update(&buf[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// The scene's content hash: SHA-256 of its canonical RON.
pub fn scene_hash(scene: &Scene) -> String {
    sha256_hex(scene.to_ron_string().as_bytes())
}

/// The program's content hash: SHA-256 of its canonical RON.
pub fn program_hash(program: &MoveProgram) -> String {
    sha256_hex(program.to_ron_string().as_bytes())
}

/// A column of the CSV and its unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Column {
    /// The header's name.
    pub name: String,
    /// SI unit (or `index`, `text`, `1|2`).
    pub unit: String,
}

/// The scene limits an export must keep (from the scene it was made on).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExportLimits {
    /// Grid spacing (the bar's length), m.
    pub spacing_m: f64,
    /// Telescopic arm range, m.
    pub arm_length_range_m: [f64; 2],
    /// Bar about the gripped anchor: speed rad/s, acceleration rad/s².
    pub bar_speed_max_radps: f64,
    /// See `bar_speed_max_radps`.
    pub bar_accel_max_radps2: f64,
    /// Arm relative to the bar: speed rad/s.
    pub arm_turn_speed_max_radps: f64,
    /// Arm relative to the bar: acceleration rad/s².
    pub arm_turn_accel_max_radps2: f64,
    /// Telescopic arm: speed m/s.
    pub arm_extension_speed_max_mps: f64,
    /// Telescopic arm: acceleration m/s².
    pub arm_extension_accel_max_mps2: f64,
    /// Main cable length range, m.
    pub mc_length_range_m: [f64; 2],
    /// Winch speed, m/s.
    pub winch_speed_max_mps: f64,
    /// Each fan's thrust limit, N.
    pub fan_thrust_max_n: f64,
}

impl ExportLimits {
    /// The limits of `scene`.
    pub fn of(scene: &Scene) -> ExportLimits {
        let c = &scene.crawler;
        ExportLimits {
            spacing_m: scene.grid.spacing_m,
            arm_length_range_m: [c.arm_min_m, c.arm_max_m],
            bar_speed_max_radps: c.bar_speed_max_radps,
            bar_accel_max_radps2: c.bar_accel_max_radps2,
            arm_turn_speed_max_radps: c.arm_turn_speed_max_radps,
            arm_turn_accel_max_radps2: c.arm_turn_accel_max_radps2,
            arm_extension_speed_max_mps: c.arm_extension_speed_max_mps,
            arm_extension_accel_max_mps2: c.arm_extension_accel_max_mps2,
            mc_length_range_m: [scene.limits.mc_length_min_m, scene.limits.mc_length_max_m],
            winch_speed_max_mps: scene.limits.winch_speed_max_mps,
            fan_thrust_max_n: scene.fans.thrust_max_n,
        }
    }
}

/// Where the robot must be before the first row runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StartState {
    /// Bar heading (end 1 → end 2), rad.
    pub bar_heading_rad: f64,
    /// Arm relative to the bar's heading, rad.
    pub arm_angle_rad: f64,
    /// Telescopic arm length, m.
    pub arm_length_m: f64,
    /// Which end grips (1 at the start).
    pub gripping_end: u8,
    /// The gripped anchor `(i, j)`.
    pub anchor: (u32, u32),
    /// Main cable length, m.
    pub mc_length_m: f64,
    /// Orienting cable lengths, m.
    pub oc_length_m: [f64; 3],
    /// The SU at rest here, world frame, m.
    pub su_m: [f64; 3],
}

/// The verdict the export was made under.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExportVerdict {
    /// Every move's plan holds every limit.
    pub plans_feasible: bool,
    /// Every move's simulated outcome keeps within its tolerances.
    pub outcome_ok: bool,
    /// Written despite a failing verdict (`--allow-infeasible`).
    pub allowed_infeasible: bool,
    /// Every plan and outcome violation, for people.
    pub violations: Vec<String>,
}

/// What `actuators.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExportMeta {
    /// [`EXPORT_FORMAT`].
    pub format: String,
    /// [`EXPORT_FORMAT_VERSION`].
    pub format_version: u32,
    /// acroboter's version that wrote it.
    pub acroboter_version: String,
    /// The scene's name and content hash.
    pub scene_name: String,
    /// SHA-256 of the scene's canonical RON.
    pub scene_sha256: String,
    /// The program's name.
    pub program_name: String,
    /// SHA-256 of the program's canonical RON.
    pub program_sha256: String,
    /// SHA-256 of `actuators.csv`'s bytes.
    pub csv_sha256: String,
    /// Rows per second, Hz.
    pub rate_hz: f64,
    /// Rows in the CSV (the header not counted).
    pub rows: usize,
    /// The CSV's columns in order, with units.
    pub columns: Vec<Column>,
    /// `feedforward` (the plan's fan thrusts) or `omitted`.
    pub fan_columns: String,
    /// The limits the export keeps.
    pub limits: ExportLimits,
    /// The state the first row starts from.
    pub start: StartState,
    /// The verdict it was written under.
    pub verdict: ExportVerdict,
}

/// The metadata of an export of `rows` rows starting with `first` (its CSV
/// hashing to `csv_sha256`) made on `scene` for `program`, judged by `report`.
pub fn export_meta(
    scene: &Scene,
    program: &MoveProgram,
    report: &Report,
    (first, rows): (Option<&ActuatorRow>, usize),
    csv_sha256: String,
    fans: bool,
    allowed_infeasible: bool,
) -> ExportMeta {
    let columns = ACTUATOR_COLUMNS
        .iter()
        .filter(|c| fans || !is_fan_column(c.0))
        .map(|c| Column {
            name: c.0.into(),
            unit: c.1.into(),
        })
        .collect();
    let start = StartState {
        bar_heading_rad: first.map_or(f64::NAN, |r| r.bar_heading_rad[0]),
        arm_angle_rad: first.map_or(f64::NAN, |r| r.arm_angle_rad[0]),
        arm_length_m: first.map_or(f64::NAN, |r| r.arm_length_m[0]),
        gripping_end: 1,
        anchor: first.map_or((0, 0), |r| r.anchor),
        mc_length_m: first.map_or(f64::NAN, |r| r.mc_length_m[0]),
        oc_length_m: first.map_or([f64::NAN; 3], |r| r.oc_length_m),
        su_m: program.start_m,
    };
    let mut violations: Vec<String> = report
        .moves
        .iter()
        .flat_map(|m| m.violations.iter().map(|v| v.message.clone()))
        .collect();
    violations.extend(
        report
            .moves
            .iter()
            .flat_map(|m| m.outcome_violations.iter().map(|v| v.message.clone())),
    );
    ExportMeta {
        format: EXPORT_FORMAT.into(),
        format_version: EXPORT_FORMAT_VERSION,
        acroboter_version: env!("CARGO_PKG_VERSION").into(),
        scene_name: scene.name.clone(),
        scene_sha256: scene_hash(scene),
        program_name: program.name.clone(),
        program_sha256: program_hash(program),
        csv_sha256,
        rate_hz: report.totals.rate_hz,
        rows,
        columns,
        fan_columns: if fans { "feedforward" } else { "omitted" }.into(),
        limits: ExportLimits::of(scene),
        start,
        verdict: ExportVerdict {
            plans_feasible: report.totals.feasible,
            outcome_ok: report.totals.outcome_ok,
            allowed_infeasible,
            violations,
        },
    }
}
