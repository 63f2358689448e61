//! Move files (`assets/moves/*.ron`) and the `--waypoints` syntax.
//!
//! A move is a start position (the SU at rest there) and a list of waypoints,
//! each reached by one rest-to-rest segment with its own duration (seconds or
//! `Auto`) and an optional dwell after it. Positions are the SU's centre of mass
//! in the world frame, m.
//!
//! How it works: the file goes through the inputs' RON loader; the checks after
//! parsing return the broken rule by its field's path (`waypoints[0].dwell_s`),
//! which the loader places at its line and column. A waypoint list has no file:
//! its errors name the point (`point 2 y`).

use super::loader::{parse, read_text, FileKind, LoadError, Origin, Source};
use super::ranges::count_within;
use super::rules::{bad, check_duration, check_position, check_rest, Bad};
use serde::{Deserialize, Serialize};

/// Highest supported smoothness order `k`: paths are polynomials of degree
/// 2k + 1 with derivatives up to 8 kept (DESIGN.md, "Smoothness").
pub const MAX_SMOOTHNESS: usize = 7;

/// The name of a move given as a `--waypoints` list.
const WAYPOINT_LIST_NAME: &str = "waypoints";

/// How long a segment takes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Duration {
    /// A fixed duration, s.
    Seconds(f64),
    /// The shortest duration that satisfies every limit of the scene.
    Auto,
}

impl Duration {
    /// The fixed duration, s; `None` for `Auto`.
    pub fn seconds(self) -> Option<f64> {
        match self {
            Duration::Seconds(s) => Some(s),
            Duration::Auto => None,
        }
    }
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
    /// A name for titles and reports.
    #[serde(default)]
    pub name: String,
    /// Free text for people (not used).
    #[serde(default)]
    pub notes: String,
    /// Where the SU starts, at rest, world frame, m.
    pub start: [f64; 3],
    /// Smoothness order `k` (the CLI's `--smoothness` overrides it).
    #[serde(default)]
    pub smoothness: Option<u32>,
    /// The targets in order, each reached by one segment.
    pub waypoints: Vec<Waypoint>,
    /// The file it was read from (none when made in code).
    #[serde(skip)]
    pub source: Source,
}

impl MovePath {
    /// Parse and check a move file's text (`file` names it in errors).
    pub fn from_ron_str(text: &str, file: &str) -> Result<MovePath, LoadError> {
        let mut m: MovePath = parse(text, "MovePath").map_err(|e| e.in_file(file))?;
        m.check()
            .map_err(|b| invalid(Origin::place(file, text, &b.field), b))?;
        m.source = Source::of(file, text);
        Ok(m)
    }

    /// Read a move file.
    pub fn load(path: &std::path::Path) -> Result<MovePath, LoadError> {
        let (file, text) = read_text(path)?;
        MovePath::from_ron_str(&text, &file)
    }

    /// From `"x,y,z;x,y,z;…"`: the first point is the start.
    pub fn from_waypoint_list(text: &str) -> Result<MovePath, LoadError> {
        let points = waypoint_list(text).map_err(|b| invalid(Origin::WaypointList, b))?;
        let m = MovePath {
            name: WAYPOINT_LIST_NAME.into(),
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
            source: Source::default(),
        };
        m.check().map_err(|mut b| {
            b.field = list_field(&b.field);
            invalid(Origin::WaypointList, b)
        })?;
        Ok(m)
    }

    /// Finite numbers, positive durations, non-negative dwells, at least one
    /// waypoint; `file` names the source in errors.
    pub fn validate(&self, file: &str) -> Result<(), LoadError> {
        self.check()
            .map_err(|b| invalid(Origin::File(file.to_string()), b))
    }

    /// Whether the start and every waypoint lie inside `scene`'s room (the
    /// first one outside is named by its index).
    pub fn check_in_scene(&self, scene: &crate::Scene) -> Result<(), LoadError> {
        // A `--waypoints` list names its points from 1 (the start is point 1).
        let listed = self.name == WAYPOINT_LIST_NAME;
        let origin = if listed {
            Origin::WaypointList
        } else {
            Origin::File(format!("move `{}`", self.name))
        };
        let start = if listed { "point 1" } else { "start" };
        let placed = |b: Bad| {
            let origin = self.source.origin_of_position(&b.field, origin.clone());
            invalid(origin, b)
        };
        scene.check_in_room(start, self.start).map_err(placed)?;
        for (i, w) in self.waypoints.iter().enumerate() {
            let field = if listed {
                format!("point {}", i + 2)
            } else {
                format!("waypoints[{i}].position_m")
            };
            scene.check_in_room(&field, w.position_m).map_err(placed)?;
        }
        Ok(())
    }

    fn check(&self) -> Result<(), Bad> {
        check_position("start", self.start)?;
        if self.waypoints.is_empty() {
            return Err(bad("waypoints", "[]", "needs at least one waypoint"));
        }
        count_within("count.waypoints", "waypoints (count)", self.waypoints.len())?;
        if let Some(k) = self.smoothness {
            if !(1..=MAX_SMOOTHNESS as u32).contains(&k) {
                return Err(bad(
                    "smoothness",
                    k,
                    format!("must be 1 … {}", MAX_SMOOTHNESS),
                ));
            }
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            check_position(&format!("waypoints[{i}].position_m"), w.position_m)?;
            check_duration(format!("waypoints[{i}].duration"), w.duration.seconds())?;
            check_rest(format!("waypoints[{i}].dwell_s"), w.dwell_s)?;
        }
        Ok(())
    }
}

/// A move field as a `--waypoints` list names it: `start[0]` → `point 1 x`,
/// `waypoints[1].position_m[2]` → `point 3 z` (the start is point 1).
fn list_field(field: &str) -> String {
    let axis = |a: &str| match a {
        "0" => "x",
        "1" => "y",
        _ => "z",
    };
    let index = |s: &str| -> Option<usize> { s.parse().ok() };
    if let Some(rest) = field.strip_prefix("start[") {
        return format!("point 1 {}", axis(rest.trim_end_matches(']')));
    }
    if let Some(rest) = field.strip_prefix("waypoints[") {
        if let Some((i, tail)) = rest.split_once(']') {
            if let (Some(i), Some(a)) = (index(i), tail.strip_prefix(".position_m[")) {
                return format!("point {} {}", i + 2, axis(a.trim_end_matches(']')));
            }
        }
    }
    field.to_string()
}

/// The points of `"x,y,z;x,y,z;…"` (at least two), m.
fn waypoint_list(text: &str) -> Result<Vec<[f64; 3]>, Bad> {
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
            "waypoints",
            format!("\"{text}\""),
            "needs at least two points: the start and one target",
        ));
    }
    Ok(points)
}

/// The broken rule `b` of a move, its value given at `origin`.
fn invalid(origin: Origin, b: Bad) -> LoadError {
    LoadError::invalid(FileKind::Move, origin, b)
}

#[cfg(test)]
mod room_tests {
    use crate::{MovePath, Scene};

    #[test]
    fn a_position_outside_the_room_is_named_at_its_line_and_column() {
        let text = "MovePath(\n    start: (1.0, 1.0, -0.8),\n    waypoints: [\n        (name: \"far\",\n         position_m: (30.0, 1.0, -0.8), duration: Seconds(2.0)),\n    ],\n)\n";
        let path = MovePath::from_ron_str(text, "far.ron").expect("parses and checks alone");
        let e = path
            .check_in_scene(&Scene::prototype())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("far.ron:5:22: `waypoints[0].position_m[0]` = 30: outside the room"),
            "{e}"
        );
    }
}
