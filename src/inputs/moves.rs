//! Move files (`assets/moves/*.ron`) and the `--waypoints` syntax.
//!
//! A move is a start position (the SU at rest there) and a list of waypoints,
//! each reached by one rest-to-rest segment with its own duration (seconds or
//! `Auto`) and an optional dwell after it. Positions are the SU's centre of mass
//! in the world frame, m.

use serde::{Deserialize, Serialize};

/// Highest supported smoothness order `k`: paths are polynomials of degree
/// 2k + 1 with derivatives up to 8 kept (DESIGN.md, "Smoothness").
pub const MAX_SMOOTHNESS: usize = 7;

/// Errors reading moves.
#[derive(Debug, thiserror::Error)]
pub enum MoveError {
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        file: String,
        line: usize,
        col: usize,
        message: String,
    },
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: `{field}` = {value}: {rule}")]
    Invalid {
        file: String,
        field: String,
        value: String,
        rule: String,
    },
}

/// How long a segment takes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Duration {
    /// A fixed duration, s.
    Seconds(f64),
    /// The shortest duration that satisfies every limit of the scene.
    Auto,
}

/// One waypoint of a move.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// A name for reports ("A", "shelf").
    #[serde(default)]
    pub name: String,
    /// Target of the SU's centre of mass, world frame, m.
    pub position_m: [f64; 3],
    /// Duration of the segment that reaches it.
    #[serde(default = "auto")]
    pub duration: Duration,
    /// Rest at the waypoint after arriving, s.
    #[serde(default)]
    pub dwell_s: f64,
}

fn auto() -> Duration {
    Duration::Auto
}

/// A move file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovePath {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub notes: String,
    /// Where the SU starts, at rest, world frame, m.
    pub start: [f64; 3],
    /// Smoothness order `k` (the CLI's `--smoothness` overrides it).
    #[serde(default)]
    pub smoothness: Option<u32>,
    pub waypoints: Vec<Waypoint>,
}

impl MovePath {
    /// Parse and check a move file's text.
    pub fn from_ron_str(text: &str, file: &str) -> Result<MovePath, MoveError> {
        let m: MovePath = ron::from_str(text).map_err(|e| MoveError::Syntax {
            file: file.to_string(),
            line: e.position.line,
            col: e.position.col,
            message: e.code.to_string(),
        })?;
        m.validate(file)?;
        Ok(m)
    }

    /// Read a move file.
    pub fn load(path: &std::path::Path) -> Result<MovePath, MoveError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MoveError::Io {
            file: file.clone(),
            source,
        })?;
        MovePath::from_ron_str(&text, &file)
    }

    /// From `"x,y,z;x,y,z;…"`: the first point is the start.
    pub fn from_waypoint_list(text: &str) -> Result<MovePath, MoveError> {
        let file = "--waypoints";
        let bad = |field: String, value: String, rule: &str| MoveError::Invalid {
            file: file.into(),
            field,
            value,
            rule: rule.into(),
        };
        let mut points = Vec::new();
        for (k, part) in text.split(';').enumerate() {
            let part = part.trim();
            if part.is_empty() {
                continue;
            }
            let nums: Vec<&str> = part.split(',').map(str::trim).collect();
            if nums.len() != 3 {
                return Err(bad(
                    format!("point {}", k + 1),
                    format!("\"{part}\""),
                    "must be three numbers x,y,z (m), points separated by ';'",
                ));
            }
            let mut p = [0.0; 3];
            for (a, s) in nums.iter().enumerate() {
                p[a] = s.parse::<f64>().map_err(|_| {
                    bad(
                        format!("point {} {}", k + 1, ["x", "y", "z"][a]),
                        format!("\"{s}\""),
                        "must be a number (m)",
                    )
                })?;
            }
            points.push(p);
        }
        if points.len() < 2 {
            return Err(bad(
                "waypoints".into(),
                format!("\"{text}\""),
                "needs at least two points: the start and one target",
            ));
        }
        let m = MovePath {
            name: "waypoints".into(),
            notes: String::new(),
            start: points[0],
            smoothness: None,
            waypoints: points[1..]
                .iter()
                .enumerate()
                .map(|(i, p)| Waypoint {
                    name: format!("P{}", i + 1),
                    position_m: *p,
                    duration: Duration::Auto,
                    dwell_s: 0.0,
                })
                .collect(),
        };
        m.validate(file)?;
        Ok(m)
    }

    /// Finite numbers, positive durations, non-negative dwells, at least one waypoint.
    pub fn validate(&self, file: &str) -> Result<(), MoveError> {
        let bad = |field: String, value: String, rule: &str| MoveError::Invalid {
            file: file.into(),
            field,
            value,
            rule: rule.into(),
        };
        for a in 0..3 {
            if !self.start[a].is_finite() {
                return Err(bad(
                    format!("start[{a}]"),
                    format!("{}", self.start[a]),
                    "must be a finite number (m)",
                ));
            }
        }
        if self.start[2] >= 0.0 {
            return Err(bad(
                "start[2]".into(),
                format!("{}", self.start[2]),
                "the SU hangs below the winch exit: z must be < 0 m",
            ));
        }
        if self.waypoints.is_empty() {
            return Err(bad(
                "waypoints".into(),
                "[]".into(),
                "needs at least one waypoint",
            ));
        }
        if let Some(k) = self.smoothness {
            if !(1..=MAX_SMOOTHNESS as u32).contains(&k) {
                return Err(bad(
                    "smoothness".into(),
                    k.to_string(),
                    &format!("must be 1 … {}", MAX_SMOOTHNESS),
                ));
            }
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            for a in 0..3 {
                if !w.position_m[a].is_finite() {
                    return Err(bad(
                        format!("waypoints[{i}].position_m[{a}]"),
                        format!("{}", w.position_m[a]),
                        "must be a finite number (m)",
                    ));
                }
            }
            if w.position_m[2] >= 0.0 {
                return Err(bad(
                    format!("waypoints[{i}].position_m[2]"),
                    format!("{}", w.position_m[2]),
                    "the SU hangs below the winch exit: z must be < 0 m",
                ));
            }
            if let Duration::Seconds(s) = w.duration {
                if !(s.is_finite() && s > 0.0) {
                    return Err(bad(
                        format!("waypoints[{i}].duration"),
                        format!("Seconds({s})"),
                        "must be a finite number of seconds > 0, or Auto",
                    ));
                }
            }
            if !(w.dwell_s.is_finite() && w.dwell_s >= 0.0) {
                return Err(bad(
                    format!("waypoints[{i}].dwell_s"),
                    format!("{}", w.dwell_s),
                    "must be a finite number of seconds ≥ 0",
                ));
            }
        }
        Ok(())
    }
}
