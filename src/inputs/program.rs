//! Move programs (`assets/programs/*.ron`): an operator's rehearsal as a file.
//!
//! A program is a start position (the SU at rest there), the session's plan
//! model, plant and stabiliser, a list of named moves and optional timed
//! disturbances (gusts, steady forces, fan failures, the stabiliser switched)
//! for what-if runs. Each move goes to a target with its duration (`Seconds(s)`
//! or `Auto`), a dwell after it and, optionally, its own plan model and start
//! time `at_s` on the session clock.
//!
//! How it runs: `crate::plant` lays a program out on a session's clock
//! (`MoveProgram::schedule`, `MoveProgram::from_session`); this module only
//! reads, checks and writes the file.
//!
//! Errors name the file, line and column, the field (`moves[1].dwell_s`), its
//! value and the rule. RON's own errors carry a position; rules checked after
//! parsing are placed with a small scanner ([`Locator`]) that records where each
//! field's value starts in the text.

use crate::inputs::Duration;
use crate::inputs::Model;
use crate::inputs::{PlantKind, MAX_SMOOTHNESS};
use serde::{Deserialize, Serialize};

/// Errors reading, checking or scheduling a program.
#[derive(Debug, thiserror::Error)]
pub enum ProgramError {
    #[error("{file}: cannot read: {cause}")]
    Io { file: String, cause: std::io::Error },
    #[error("{file}: cannot write: {cause}")]
    Write { file: String, cause: std::io::Error },
    /// RON that does not parse into a program (with the field being read).
    #[error("{file}:{line}:{col}: in `{field}`: {message}")]
    Syntax {
        file: String,
        line: usize,
        col: usize,
        field: String,
        message: String,
    },
    /// A value that parses but breaks a rule.
    #[error("{file}:{line}:{col}: `{field}` = {value}: {rule}")]
    Invalid {
        file: String,
        line: usize,
        col: usize,
        field: String,
        value: String,
        rule: String,
    },
    /// A rule broken by a program that has no file (built in code), or found
    /// only when it is scheduled on a session.
    #[error("`{field}` = {value}: {rule}")]
    Rule {
        field: String,
        value: String,
        rule: String,
    },
}

/// A timed disturbance or operator action, on the session clock.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ProgramDisturbance {
    /// A push on the SU: `force_n` (N, world frame) for `duration_s` from `at_s`.
    Gust {
        at_s: f64,
        duration_s: f64,
        force_n: [f64; 3],
    },
    /// The steady external force on the SU becomes `force_n` at `at_s` (N, world
    /// frame; until the next `Force`; `(0, 0, 0)` ends it).
    Force { at_s: f64, force_n: [f64; 3] },
    /// Fan `fan` (1-based, as `--fail-fan`) fails at `at_s` (or comes back,
    /// with `failed: false`).
    Fan {
        at_s: f64,
        fan: usize,
        #[serde(default = "yes")]
        failed: bool,
    },
    /// The fan stabiliser is switched on or off at `at_s`.
    Stabilise { at_s: f64, on: bool },
}

impl ProgramDisturbance {
    pub fn at_s(&self) -> f64 {
        match self {
            ProgramDisturbance::Gust { at_s, .. }
            | ProgramDisturbance::Force { at_s, .. }
            | ProgramDisturbance::Fan { at_s, .. }
            | ProgramDisturbance::Stabilise { at_s, .. } => *at_s,
        }
    }
}

/// One move of a program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgramMove {
    /// A name for the report ("shelf").
    #[serde(default)]
    pub name: String,
    /// Where the SU's centre of mass goes, world frame, m.
    pub target_m: [f64; 3],
    /// `Seconds(s)` or `Auto` (the shortest the scene's limits allow).
    #[serde(default = "auto")]
    pub duration: Duration,
    /// Rest at the target before the next move without `at_s`, s.
    #[serde(default)]
    pub dwell_s: f64,
    /// The plan model of this move; `None`: the program's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Model>,
    /// Start on the session clock, s; `None`: when the previous move has ended
    /// plus its dwell (the first: at 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_s: Option<f64>,
    /// Whether it was a keyboard jog in the viewer (for the record).
    #[serde(default, skip_serializing_if = "is_false")]
    pub jog: bool,
}

/// A move program. See the module notes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoveProgram {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub notes: String,
    /// Where the SU starts, at rest, world frame, m.
    pub start_m: [f64; 3],
    /// The plan model of moves that name none (and of the initial hold).
    #[serde(default = "spatial")]
    pub model: Model,
    /// The plant; `None`: rapier (the command line's `--plant` overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<PlantKind>,
    /// Whether the fan stabiliser runs from the start.
    #[serde(default = "yes")]
    pub stabilise: bool,
    /// Smoothness `k`; `None`: what each move's model needs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothness: Option<usize>,
    /// Plan sample rate, Hz; `None`: the scene's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    pub moves: Vec<ProgramMove>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub disturbances: Vec<ProgramDisturbance>,
    /// Where the run ends on the session clock, s; `None`: the last move's end
    /// plus its dwell plus `settle_s` (and after the last gust).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
    /// How long to keep simulating after the last move when `end_s` is absent, s.
    #[serde(default = "settle_default")]
    pub settle_s: f64,
}

fn yes() -> bool {
    true
}
fn is_false(b: &bool) -> bool {
    !*b
}
fn auto() -> Duration {
    Duration::Auto
}
fn spatial() -> Model {
    Model::Spatial
}
/// Seconds simulated after the last move when a program gives no `end_s`.
pub const DEFAULT_SETTLE_S: f64 = 1.0;

fn settle_default() -> f64 {
    DEFAULT_SETTLE_S
}

/// A rule broken: the field's path, its value, the rule.
pub(crate) struct Bad {
    field: String,
    value: String,
    rule: String,
}

pub(crate) fn bad(
    field: impl Into<String>,
    value: impl std::fmt::Display,
    rule: impl Into<String>,
) -> Bad {
    Bad {
        field: field.into(),
        value: value.to_string(),
        rule: rule.into(),
    }
}

impl From<Bad> for ProgramError {
    fn from(b: Bad) -> ProgramError {
        ProgramError::Rule {
            field: b.field,
            value: b.value,
            rule: b.rule,
        }
    }
}

fn check_position(field: &str, p: [f64; 3]) -> Result<(), Bad> {
    for (a, v) in p.iter().enumerate() {
        if !v.is_finite() {
            return Err(bad(
                format!("{field}[{a}]"),
                v,
                "must be a finite number (m)",
            ));
        }
    }
    if p[2] >= 0.0 {
        return Err(bad(
            format!("{field}[2]"),
            p[2],
            "the SU hangs below the winch exit: z must be < 0 m",
        ));
    }
    Ok(())
}

fn check_time(field: String, t: f64) -> Result<(), Bad> {
    if !(t.is_finite() && t >= 0.0) {
        return Err(bad(
            field,
            t,
            "must be a finite time on the session clock ≥ 0 s",
        ));
    }
    Ok(())
}

fn check_force(field: String, f: [f64; 3]) -> Result<(), Bad> {
    for (a, v) in f.iter().enumerate() {
        if !v.is_finite() {
            return Err(bad(
                format!("{field}[{a}]"),
                v,
                "must be a finite force (N)",
            ));
        }
    }
    Ok(())
}

impl MoveProgram {
    /// Parse and check a program's text (`file` names it in errors).
    pub fn from_ron_str(text: &str, file: &str) -> Result<MoveProgram, ProgramError> {
        MoveProgram::from_ron_str_for(text, file, None)
    }

    /// [`MoveProgram::from_ron_str`] for a run on `plant` (`None`: the
    /// program's own): the rapier plant takes only `spatial` plans.
    pub fn from_ron_str_for(
        text: &str,
        file: &str,
        plant: Option<PlantKind>,
    ) -> Result<MoveProgram, ProgramError> {
        let p: MoveProgram = ron::from_str(text).map_err(|e| {
            let (line, col) = (e.position.line, e.position.col);
            let field = Locator::path_at(text, line, col);
            ProgramError::Syntax {
                file: file.to_string(),
                line,
                col,
                field: if field.is_empty() {
                    "MoveProgram".into()
                } else {
                    field
                },
                message: e.code.to_string(),
            }
        })?;
        if let Err(b) = p.check(plant) {
            let loc = Locator::new(text);
            let (line, col) = loc.find(&b.field);
            return Err(ProgramError::Invalid {
                file: file.to_string(),
                line,
                col,
                field: b.field,
                value: b.value,
                rule: b.rule,
            });
        }
        Ok(p)
    }

    /// Read a program file.
    pub fn load(path: &std::path::Path) -> Result<MoveProgram, ProgramError> {
        MoveProgram::load_for(path, None)
    }

    /// Read a program file for a run on `plant` (see [`MoveProgram::from_ron_str_for`]).
    pub fn load_for(
        path: &std::path::Path,
        plant: Option<PlantKind>,
    ) -> Result<MoveProgram, ProgramError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|cause| ProgramError::Io {
            file: file.clone(),
            cause,
        })?;
        MoveProgram::from_ron_str_for(&text, &file, plant)
    }

    /// The program as pretty RON (one line per move and disturbance); every
    /// number in its shortest exact form, so it loads back to an equal program.
    pub fn to_ron_string(&self) -> String {
        let pretty = ron::ser::PrettyConfig::new()
            .depth_limit(2)
            .struct_names(false);
        // Serialising plain data (strings, numbers, enums) cannot fail.
        let body = ron::ser::to_string_pretty(self, pretty)
            .unwrap_or_else(|e| format!("/* cannot serialise: {e} */"));
        format!("MoveProgram{body}\n")
    }

    /// Write the program as pretty RON (through a temporary file, renamed).
    pub fn save(&self, path: &std::path::Path) -> Result<(), ProgramError> {
        let file = path.display().to_string();
        let tmp = path.with_extension(format!("ron.tmp{}", std::process::id()));
        std::fs::write(&tmp, self.to_ron_string())
            .and_then(|_| std::fs::rename(&tmp, path))
            .map_err(|cause| ProgramError::Write { file, cause })
    }

    /// Check every rule that needs no scene, for a run on `plant` (`None`: the
    /// program's own).
    pub fn validate(&self, plant: Option<PlantKind>) -> Result<(), ProgramError> {
        self.check(plant).map_err(ProgramError::from)
    }

    fn check(&self, plant: Option<PlantKind>) -> Result<(), Bad> {
        check_position("start_m", self.start_m)?;
        if let Some(k) = self.smoothness {
            if !(1..=MAX_SMOOTHNESS).contains(&k) {
                return Err(bad(
                    "smoothness",
                    format!("Some({k})"),
                    format!("must be 1 … {}", MAX_SMOOTHNESS),
                ));
            }
        }
        if let Some(r) = self.rate_hz {
            if !(r.is_finite() && r > 0.0) {
                return Err(bad(
                    "rate_hz",
                    format!("Some({r})"),
                    "must be a finite number of hertz > 0",
                ));
            }
        }
        let plant = plant.or(self.plant).unwrap_or(PlantKind::Rapier);
        let needs_spatial = "the rapier plant needs the spatial plan model (three orienting cables): use `spatial` or another plant";
        if plant == PlantKind::Rapier && self.model != Model::Spatial {
            return Err(bad("model", self.model, needs_spatial));
        }
        if self.moves.is_empty() {
            return Err(bad("moves", "[]", "needs at least one move"));
        }
        let mut last_at: Option<(usize, f64)> = None;
        for (i, m) in self.moves.iter().enumerate() {
            check_position(&format!("moves[{i}].target_m"), m.target_m)?;
            if let Duration::Seconds(s) = m.duration {
                if !(s.is_finite() && s > 0.0) {
                    return Err(bad(
                        format!("moves[{i}].duration"),
                        format!("Seconds({s})"),
                        "must be a finite number of seconds > 0, or Auto",
                    ));
                }
            }
            if !(m.dwell_s.is_finite() && m.dwell_s >= 0.0) {
                return Err(bad(
                    format!("moves[{i}].dwell_s"),
                    m.dwell_s,
                    "must be a finite number of seconds ≥ 0",
                ));
            }
            if let Some(model) = m.model {
                if plant == PlantKind::Rapier && model != Model::Spatial {
                    return Err(bad(
                        format!("moves[{i}].model"),
                        format!("Some({model})"),
                        needs_spatial,
                    ));
                }
            }
            if let Some(t) = m.at_s {
                check_time(format!("moves[{i}].at_s"), t)?;
                if let Some((j, tj)) = last_at {
                    if t < tj {
                        return Err(bad(
                            format!("moves[{i}].at_s"),
                            format!("Some({t})"),
                            format!("moves start in order: not before moves[{j}].at_s = {tj} s"),
                        ));
                    }
                }
                last_at = Some((i, t));
            }
        }
        for (i, d) in self.disturbances.iter().enumerate() {
            let f = |name: &str| format!("disturbances[{i}].{name}");
            check_time(f("at_s"), d.at_s())?;
            match d {
                ProgramDisturbance::Gust {
                    duration_s,
                    force_n,
                    ..
                } => {
                    if !(duration_s.is_finite() && *duration_s > 0.0) {
                        return Err(bad(
                            f("duration_s"),
                            duration_s,
                            "must be a finite number of seconds > 0",
                        ));
                    }
                    check_force(f("force_n"), *force_n)?;
                }
                ProgramDisturbance::Force { force_n, .. } => check_force(f("force_n"), *force_n)?,
                ProgramDisturbance::Fan { fan, .. } => {
                    if !(1..=6).contains(fan) {
                        return Err(bad(
                            f("fan"),
                            fan,
                            "fans are numbered from 1 (at most 6 on a plate)",
                        ));
                    }
                }
                ProgramDisturbance::Stabilise { .. } => {}
            }
        }
        if let Some(e) = self.end_s {
            check_time("end_s".into(), e)?;
            let last = self
                .moves
                .iter()
                .filter_map(|m| m.at_s)
                .chain(self.disturbances.iter().map(ProgramDisturbance::at_s))
                .fold(0.0, f64::max);
            if e < last {
                return Err(bad(
                    "end_s",
                    format!("Some({e})"),
                    format!("must not be before the last timed event, at {last} s"),
                ));
            }
        }
        if !(self.settle_s.is_finite() && self.settle_s >= 0.0) {
            return Err(bad(
                "settle_s",
                self.settle_s,
                "must be a finite number of seconds ≥ 0",
            ));
        }
        Ok(())
    }
}

/// Where each field's value starts in a RON text, by its path
/// (`moves[1].dwell_s`): a scanner that skips strings and comments and tracks
/// brackets, commas and `name:` pairs. Lines and columns count from 1, columns
/// in bytes, as RON's own errors do.
pub struct Locator {
    spots: Vec<(String, usize, usize)>,
}

struct Frame {
    index: usize,
    field: Option<String>,
    is_struct: bool,
}

fn path_of(frames: &[Frame]) -> String {
    let mut p = String::new();
    for (k, f) in frames.iter().enumerate() {
        match &f.field {
            Some(name) => {
                if !p.is_empty() {
                    p.push('.');
                }
                p.push_str(name);
            }
            None if !f.is_struct && k > 0 => p.push_str(&format!("[{}]", f.index)),
            None => {}
        }
    }
    p
}

impl Locator {
    /// Scan `text`.
    pub fn new(text: &str) -> Locator {
        let mut spots = Vec::new();
        scan(text, None, &mut spots);
        Locator { spots }
    }

    /// Where the value of `path` starts; else where its nearest recorded parent
    /// starts; else the top (1, 1).
    pub fn find(&self, path: &str) -> (usize, usize) {
        let mut p = path;
        loop {
            if let Some(s) = self.spots.iter().find(|s| s.0 == p) {
                return (s.1, s.2);
            }
            match p.rfind(['.', '[']) {
                Some(k) => p = &p[..k],
                None => return (1, 1),
            }
        }
    }

    /// The path being read at `line`, `col` of `text` (where RON stopped).
    pub fn path_at(text: &str, line: usize, col: usize) -> String {
        let mut spots = Vec::new();
        scan(text, Some((line, col)), &mut spots).unwrap_or_default()
    }
}

/// Scan `text`, recording `(path, line, col)` of every `name:` value; with
/// `stop`, return the path at that position.
fn scan(
    text: &str,
    stop: Option<(usize, usize)>,
    spots: &mut Vec<(String, usize, usize)>,
) -> Option<String> {
    let b = text.as_bytes();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    let mut frames: Vec<Frame> = Vec::new();
    // Advance one byte, keeping line and column.
    let step = |i: &mut usize, line: &mut usize, col: &mut usize| {
        if b[*i] == b'\n' {
            *line += 1;
            *col = 1;
        } else {
            *col += 1;
        }
        *i += 1;
    };
    while i < b.len() {
        if let Some(s) = stop {
            if (line, col) >= s {
                // At a closing bracket the field is done: name its container.
                if matches!(b[i], b')' | b']' | b'}') {
                    if let Some(f) = frames.last_mut() {
                        f.field = None;
                    }
                }
                return Some(path_of(&frames));
            }
        }
        let c = b[i];
        match c {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    step(&mut i, &mut line, &mut col);
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let mut depth = 0usize;
                while i < b.len() {
                    if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                        depth += 1;
                        step(&mut i, &mut line, &mut col);
                    } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                        depth -= 1;
                        step(&mut i, &mut line, &mut col);
                        if depth == 0 {
                            step(&mut i, &mut line, &mut col);
                            break;
                        }
                    }
                    step(&mut i, &mut line, &mut col);
                }
            }
            b'"' | b'\'' => {
                step(&mut i, &mut line, &mut col);
                while i < b.len() && b[i] != c {
                    if b[i] == b'\\' {
                        step(&mut i, &mut line, &mut col);
                        if i >= b.len() {
                            break;
                        }
                    }
                    step(&mut i, &mut line, &mut col);
                }
                if i < b.len() {
                    step(&mut i, &mut line, &mut col);
                }
            }
            b'(' | b'[' | b'{' => {
                frames.push(Frame {
                    index: 0,
                    field: None,
                    is_struct: false,
                });
                step(&mut i, &mut line, &mut col);
            }
            b')' | b']' | b'}' => {
                frames.pop();
                step(&mut i, &mut line, &mut col);
            }
            b',' => {
                if let Some(f) = frames.last_mut() {
                    f.index += 1;
                    f.field = None;
                }
                step(&mut i, &mut line, &mut col);
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let start = i;
                // A raw string r"…" / r#"…"#.
                if c == b'r' && matches!(b.get(i + 1), Some(b'"') | Some(b'#')) {
                    let mut hashes = 0;
                    step(&mut i, &mut line, &mut col);
                    while i < b.len() && b[i] == b'#' {
                        hashes += 1;
                        step(&mut i, &mut line, &mut col);
                    }
                    if i < b.len() && b[i] == b'"' {
                        step(&mut i, &mut line, &mut col);
                        loop {
                            if i >= b.len() {
                                break;
                            }
                            if b[i] == b'"'
                                && b[i + 1..]
                                    .iter()
                                    .take(hashes)
                                    .filter(|&&h| h == b'#')
                                    .count()
                                    == hashes
                            {
                                for _ in 0..=hashes {
                                    if i < b.len() {
                                        step(&mut i, &mut line, &mut col);
                                    }
                                }
                                break;
                            }
                            step(&mut i, &mut line, &mut col);
                        }
                        continue;
                    }
                }
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    step(&mut i, &mut line, &mut col);
                }
                let ident = &text[start..i];
                // `name:` (after spaces) makes a field.
                let mut j = i;
                while j < b.len() && (b[j] == b' ' || b[j] == b'\t') {
                    j += 1;
                }
                if j < b.len() && b[j] == b':' {
                    while i <= j {
                        step(&mut i, &mut line, &mut col);
                    }
                    while i < b.len() && b[i].is_ascii_whitespace() {
                        step(&mut i, &mut line, &mut col);
                    }
                    if let Some(f) = frames.last_mut() {
                        f.field = Some(ident.to_string());
                        f.is_struct = true;
                    }
                    spots.push((path_of(&frames), line, col));
                }
            }
            _ => step(&mut i, &mut line, &mut col),
        }
    }
    stop.map(|_| path_of(&frames))
}
