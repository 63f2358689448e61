//! The scene file: the room, the anchor grid, the robot's geometry and masses, its limits.
//!
//! Scenes are RON files (`assets/scenes/prototype.ron` is the default and is
//! embedded in the binary). Every field is in SI units and its name says which.
//! [`Scene::from_ron_str`] parses and then [`Scene::validate`]s: a syntax or type
//! error names the file, line and column; a value that makes no physical sense
//! names the field by its dotted path (the same path `--set` takes), the value
//! and the rule it breaks.
//!
//! Frames (DESIGN.md): world z up, `z = 0` is the winch exit of the main cable,
//! the ceiling (anchor plane) is at `z = +room.ceiling_offset_m`, the floor at
//! `z = −(room.height_m − room.ceiling_offset_m)`. Anchor `(i, j)` is at
//! `(i·d, j·d, ceiling_offset_m)`.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The default scene, embedded so the tool runs with no files at hand.
pub const PROTOTYPE_RON: &str = include_str!("../../assets/scenes/prototype.ron");

/// Errors from loading, overriding or validating a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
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
    #[error("{file}: scene field `{field}` = {value}: {rule}")]
    Invalid {
        file: String,
        field: String,
        value: String,
        rule: String,
    },
    #[error("--set {key}: {message}")]
    Override { key: String, message: String },
}

/// An axis-aligned box in the world frame, metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// A name for messages ("table").
    pub name: String,
    /// Lower corner, world frame, m.
    pub min_m: [f64; 3],
    /// Upper corner, world frame, m.
    pub max_m: [f64; 3],
}

/// The room: a box from `min_xy_m` of the given size; the ceiling is its top.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Room {
    /// Lower corner of the room's floor plan, world x and y, m.
    pub min_xy_m: [f64; 2],
    /// Extent along world x, m.
    pub size_x_m: f64,
    /// Extent along world y, m.
    pub size_y_m: f64,
    /// Floor to ceiling, m.
    pub height_m: f64,
    /// Height of the ceiling (anchor plane) above the winch exit plane `z = 0`, m.
    pub ceiling_offset_m: f64,
}

/// The ceiling anchor lattice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Spacing `d` of the square lattice, m (also the crawler's bar length).
    pub spacing_m: f64,
    /// Number of anchors along x (i = 0 … count_x − 1).
    pub count_x: u32,
    /// Number of anchors along y (j = 0 … count_y − 1).
    pub count_y: u32,
    /// Anchors that are not there (a lamp, a beam), as `(i, j)`.
    #[serde(default)]
    pub missing: Vec<(u32, u32)>,
}

/// The climbing unit (planar RRT: bar R, midpoint R, telescopic arm T).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crawler {
    /// Shortest telescopic arm, m.
    pub arm_min_m: f64,
    /// Longest telescopic arm, m.
    pub arm_max_m: f64,
    /// Mass of the crawler, kg (drawn and simulated; not in the inverse models).
    pub mass_kg: f64,
    /// Largest bar angular speed about the gripped anchor (q1), rad/s.
    pub bar_speed_max_radps: f64,
    /// Largest bar angular acceleration (q1), rad/s².
    pub bar_accel_max_radps2: f64,
    /// Largest arm angular speed relative to the bar (q2), rad/s.
    pub arm_turn_speed_max_radps: f64,
    /// Largest arm angular acceleration (q2), rad/s².
    pub arm_turn_accel_max_radps2: f64,
    /// Largest telescopic arm speed (q3), m/s.
    pub arm_extension_speed_max_mps: f64,
    /// Largest telescopic arm acceleration (q3), m/s².
    pub arm_extension_accel_max_mps2: f64,
    /// Margin the gait planner keeps from both ends of the arm's range, m.
    pub arm_margin_m: f64,
}

/// The cable connector and the cable geometry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CableConnector {
    /// Mass of the CC, kg (`m_CC`).
    pub mass_kg: f64,
    /// Elevation `h` of the CC above the SU, m: above the point mass in `double`,
    /// above the attachment plane in `planar` and `spatial`.
    pub elevation_m: f64,
}

/// The swinging unit: a horizontal plate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwingingUnit {
    /// Mass `m_SU`, kg.
    pub mass_kg: f64,
    /// Plate radius, m.
    pub plate_radius_m: f64,
    /// Plate thickness, m (the SU is checked as a cylinder centred on its centre of mass).
    pub plate_thickness_m: f64,
    /// Radius of the three orienting-cable attachment points, m.
    pub attachment_radius_m: f64,
    /// Angle of the first attachment point in the SU frame, rad; the others follow at +120°, +240°.
    pub attachment_first_angle_rad: f64,
    /// Height `c` of the attachment plane above the centre of mass, m.
    pub attachment_height_m: f64,
    /// Planar model: distance `a` from the centre of mass to the rod's first end, m.
    pub planar_a_m: f64,
    /// Planar model: distance `b` from the centre of mass to the rod's second end, m.
    pub planar_b_m: f64,
    /// The SU's constant yaw during a move (the rod's direction in `planar`), rad.
    pub yaw_rad: f64,
}

/// The ducted fans on the SU plate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fans {
    /// Number of fans, evenly spaced.
    pub count: u32,
    /// Radius of the fan centres, m.
    pub radius_m: f64,
    /// Angle of the first fan in the SU frame, rad.
    pub first_angle_rad: f64,
    /// Largest thrust magnitude of one fan (either direction along the tangent), N.
    pub thrust_max_n: f64,
}

/// The limits every plan is checked against.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Largest CU (winch point) speed, m/s.
    pub cu_speed_max_mps: f64,
    /// Largest CU acceleration, m/s².
    pub cu_accel_max_mps2: f64,
    /// Largest winch (MC length) rate, m/s.
    pub winch_speed_max_mps: f64,
    /// Smallest tension in any cable, N.
    pub cable_tension_min_n: f64,
    /// Smallest `z̈ + g` of the SU (the MC stays taut while it is positive), m/s².
    pub tension_margin_min_mps2: f64,
    /// Largest swing angle from the vertical (SU load line and MC), rad.
    pub swing_max_rad: f64,
    /// Shortest main cable, m.
    pub mc_length_min_m: f64,
    /// Longest main cable (winch capacity), m.
    pub mc_length_max_m: f64,
    /// Smallest clearance between the SU and the walls, floor and obstacles, m.
    pub clearance_min_m: f64,
}

/// Planner defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerDefaults {
    /// Sample rate of the plan, Hz.
    pub rate_hz: f64,
    /// Shortest segment that automatic duration may choose, s.
    pub auto_duration_min_s: f64,
    /// Longest segment that automatic duration may choose, s.
    pub auto_duration_max_s: f64,
}

/// Simulation defaults and the fan stabiliser's gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimDefaults {
    /// Plant step, s.
    pub step_s: f64,
    /// Simulated time after the plan ends, to measure the residual swing, s.
    pub settle_window_s: f64,
    /// The SU counts as settled once its error stays below this, m.
    pub settle_tol_m: f64,
    /// Stabiliser: horizontal force per metre of position error, N/m.
    pub kp_n_per_m: f64,
    /// Stabiliser: horizontal force per m/s of velocity error, N·s/m.
    pub kd_ns_per_m: f64,
    /// Stabiliser: yaw moment per radian of yaw error (rapier plant), N·m/rad.
    pub kp_yaw_nm_per_rad: f64,
    /// Stabiliser: yaw moment per rad/s of yaw rate (rapier plant), N·m·s/rad.
    pub kd_yaw_nms_per_rad: f64,
    /// rapier plant: constraint solver iterations per step.
    pub rapier_solver_iterations: u32,
    /// rapier plant: gain of the rope motors that drive each winch at its planned rate.
    pub rapier_winch_motor_factor: f64,
}

/// A whole scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A name for titles and reports.
    pub name: String,
    /// Gravitational acceleration along −z, m/s².
    pub gravity_mps2: f64,
    pub room: Room,
    pub grid: Grid,
    pub crawler: Crawler,
    pub cc: CableConnector,
    pub su: SwingingUnit,
    pub fans: Fans,
    pub limits: Limits,
    pub planner: PlannerDefaults,
    pub sim: SimDefaults,
    /// Obstacles in the room (axis-aligned boxes).
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
}

/// Short names that `--set` accepts besides the dotted field paths.
pub const SET_ALIASES: &[(&str, &str)] = &[
    ("m_su", "su.mass_kg"),
    ("m_cc", "cc.mass_kg"),
    ("h", "cc.elevation_m"),
    ("c", "su.attachment_height_m"),
    ("g", "gravity_mps2"),
    ("d", "grid.spacing_m"),
];

impl Scene {
    /// The embedded prototype scene.
    pub fn prototype() -> Scene {
        Scene::from_ron_str(PROTOTYPE_RON, "<embedded prototype.ron>")
            .expect("the embedded prototype scene is valid (tested)")
    }

    /// Parse and validate; `file` names the source in errors.
    pub fn from_ron_str(text: &str, file: &str) -> Result<Scene, SceneError> {
        let scene: Scene = ron::from_str(text).map_err(|e| SceneError::Syntax {
            file: file.to_string(),
            line: e.position.line,
            col: e.position.col,
            message: e.code.to_string(),
        })?;
        scene.validate(file)?;
        Ok(scene)
    }

    /// Read, parse and validate a scene file.
    pub fn load(path: &std::path::Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            file: file.clone(),
            source,
        })?;
        Scene::from_ron_str(&text, &file)
    }

    /// The scene as RON text.
    pub fn to_ron_string(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .expect("a scene always serialises")
    }

    /// Override one field by its dotted path (or an alias in [`SET_ALIASES`]);
    /// the value is a number, `true`/`false`, or a RON/JSON literal. Validates after.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), SceneError> {
        let path = SET_ALIASES
            .iter()
            .find(|(a, _)| *a == key)
            .map(|(_, p)| *p)
            .unwrap_or(key);
        let err = |message: String| SceneError::Override {
            key: key.to_string(),
            message,
        };
        let mut tree = serde_json::to_value(&*self).expect("a scene always serialises");
        let mut node = &mut tree;
        for part in path.split('.') {
            let next = match node {
                serde_json::Value::Object(map) => map.get_mut(part),
                serde_json::Value::Array(items) => {
                    part.parse::<usize>().ok().and_then(|i| items.get_mut(i))
                }
                _ => None,
            };
            node = next.ok_or_else(|| {
                err(format!(
                    "no scene field `{path}` (fields: {}; aliases: {})",
                    Scene::field_names().join(", "),
                    SET_ALIASES
                        .iter()
                        .map(|(a, p)| format!("{a}={p}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?;
        }
        let new_value: serde_json::Value = serde_json::from_str(value)
            .or_else(|_| ron::from_str::<serde_json::Value>(value))
            .unwrap_or_else(|_| serde_json::Value::String(value.to_string()));
        if std::mem::discriminant(node) != std::mem::discriminant(&new_value) {
            return Err(err(format!(
                "`{value}` is not of the field's type (the field holds {node})"
            )));
        }
        *node = new_value;
        let scene: Scene =
            serde_json::from_value(tree).map_err(|e| err(format!("`{value}`: {e}")))?;
        scene.validate(&format!("--set {key}={value}"))?;
        *self = scene;
        Ok(())
    }

    /// Every numeric leaf of the prototype scene by its dotted path (for `--set`).
    pub fn field_names() -> Vec<String> {
        let scene: Scene = ron::from_str(PROTOTYPE_RON).expect("embedded scene parses");
        scene.numeric_fields().into_iter().map(|(k, _)| k).collect()
    }

    /// Every numeric leaf of this scene, by the dotted path `--set` takes (array
    /// entries by index: `room.min_xy_m.0`), with its value.
    pub fn numeric_fields(&self) -> Vec<(String, serde_json::Value)> {
        fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, serde_json::Value)>) {
            let join = |k: &str| {
                if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                }
            };
            match v {
                serde_json::Value::Object(map) => {
                    for (k, v) in map {
                        walk(&join(k), v, out);
                    }
                }
                serde_json::Value::Array(items) => {
                    for (i, v) in items.iter().enumerate() {
                        walk(&join(&i.to_string()), v, out);
                    }
                }
                serde_json::Value::Number(_) => out.push((prefix.to_string(), v.clone())),
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(
            "",
            &serde_json::to_value(self).expect("a scene always serialises"),
            &mut out,
        );
        out
    }

    /// z of the floor, world frame, m.
    pub fn floor_z_m(&self) -> f64 {
        -(self.room.height_m - self.room.ceiling_offset_m)
    }

    /// Room bounds `[min, max]`, world frame, m.
    pub fn room_bounds_m(&self) -> ([f64; 3], [f64; 3]) {
        let r = &self.room;
        (
            [r.min_xy_m[0], r.min_xy_m[1], self.floor_z_m()],
            [
                r.min_xy_m[0] + r.size_x_m,
                r.min_xy_m[1] + r.size_y_m,
                r.ceiling_offset_m,
            ],
        )
    }

    /// Position of anchor `(i, j)`, world frame, m.
    pub fn anchor_m(&self, i: u32, j: u32) -> [f64; 3] {
        let d = self.grid.spacing_m;
        [i as f64 * d, j as f64 * d, self.room.ceiling_offset_m]
    }

    /// Whether anchor `(i, j)` exists.
    pub fn anchor_present(&self, i: u32, j: u32) -> bool {
        i < self.grid.count_x && j < self.grid.count_y && !self.grid.missing.contains(&(i, j))
    }

    /// Attachment points of the orienting cables in the SU frame (origin at the centre of mass), m.
    pub fn attachments_in_su_m(&self) -> [[f64; 3]; 3] {
        let su = &self.su;
        let mut p = [[0.0; 3]; 3];
        for (k, pk) in p.iter_mut().enumerate() {
            let a = su.attachment_first_angle_rad + k as f64 * 2.0 * std::f64::consts::PI / 3.0;
            *pk = [
                su.attachment_radius_m * a.cos(),
                su.attachment_radius_m * a.sin(),
                su.attachment_height_m,
            ];
        }
        p
    }

    /// Check every value for physical sense. `file` names the source in errors.
    pub fn validate(&self, file: &str) -> Result<(), SceneError> {
        let bad = |field: &str, value: String, rule: &str| SceneError::Invalid {
            file: file.to_string(),
            field: field.to_string(),
            value,
            rule: rule.to_string(),
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, fmt_f(v), "must be a finite number > 0"))
            }
        };
        let non_negative = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(bad(field, fmt_f(v), "must be a finite number ≥ 0"))
            }
        };
        let finite = |field: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(field, fmt_f(v), "must be a finite number"))
            }
        };

        positive("gravity_mps2", self.gravity_mps2)?;
        let r = &self.room;
        finite("room.min_xy_m.0", r.min_xy_m[0])?;
        finite("room.min_xy_m.1", r.min_xy_m[1])?;
        positive("room.size_x_m", r.size_x_m)?;
        positive("room.size_y_m", r.size_y_m)?;
        positive("room.height_m", r.height_m)?;
        non_negative("room.ceiling_offset_m", r.ceiling_offset_m)?;
        if r.ceiling_offset_m >= r.height_m {
            return Err(bad(
                "room.ceiling_offset_m",
                fmt_f(r.ceiling_offset_m),
                &format!("must be less than room.height_m = {}", fmt_f(r.height_m)),
            ));
        }

        let g = &self.grid;
        positive("grid.spacing_m", g.spacing_m)?;
        if g.count_x == 0 {
            return Err(bad("grid.count_x", "0".into(), "must be at least 1"));
        }
        if g.count_y == 0 {
            return Err(bad("grid.count_y", "0".into(), "must be at least 1"));
        }
        for (k, &(i, j)) in g.missing.iter().enumerate() {
            if i >= g.count_x || j >= g.count_y {
                return Err(bad(
                    &format!("grid.missing.{k}"),
                    format!("({i}, {j})"),
                    &format!(
                        "must name an anchor of the grid (i < {}, j < {})",
                        g.count_x, g.count_y
                    ),
                ));
            }
        }
        let (room_min, room_max) = self.room_bounds_m();
        for (i, j) in [(0, 0), (g.count_x - 1, g.count_y - 1)] {
            let a = self.anchor_m(i, j);
            for axis in 0..2 {
                if a[axis] < room_min[axis] || a[axis] > room_max[axis] {
                    let field = if axis == 0 {
                        "grid.count_x"
                    } else {
                        "grid.count_y"
                    };
                    let value = if axis == 0 { g.count_x } else { g.count_y };
                    return Err(bad(
                        field,
                        value.to_string(),
                        &format!(
                            "anchor ({i}, {j}) at {} = {} m lies outside the room ({} … {} m); \
                             anchor (i, j) is at (i·d, j·d)",
                            ["x", "y"][axis],
                            fmt_f(a[axis]),
                            fmt_f(room_min[axis]),
                            fmt_f(room_max[axis])
                        ),
                    ));
                }
            }
        }

        let c = &self.crawler;
        positive("crawler.arm_min_m", c.arm_min_m)?;
        positive("crawler.arm_max_m", c.arm_max_m)?;
        if c.arm_min_m >= c.arm_max_m {
            return Err(bad(
                "crawler.arm_min_m",
                fmt_f(c.arm_min_m),
                &format!(
                    "must be less than crawler.arm_max_m = {}",
                    fmt_f(c.arm_max_m)
                ),
            ));
        }
        positive("crawler.mass_kg", c.mass_kg)?;
        positive("crawler.bar_speed_max_radps", c.bar_speed_max_radps)?;
        positive("crawler.bar_accel_max_radps2", c.bar_accel_max_radps2)?;
        positive(
            "crawler.arm_turn_speed_max_radps",
            c.arm_turn_speed_max_radps,
        )?;
        positive(
            "crawler.arm_turn_accel_max_radps2",
            c.arm_turn_accel_max_radps2,
        )?;
        positive(
            "crawler.arm_extension_speed_max_mps",
            c.arm_extension_speed_max_mps,
        )?;
        positive(
            "crawler.arm_extension_accel_max_mps2",
            c.arm_extension_accel_max_mps2,
        )?;
        non_negative("crawler.arm_margin_m", c.arm_margin_m)?;
        if 2.0 * c.arm_margin_m >= c.arm_max_m - c.arm_min_m {
            return Err(bad(
                "crawler.arm_margin_m",
                fmt_f(c.arm_margin_m),
                &format!(
                    "twice the margin must be less than the arm's range ({} m)",
                    fmt_f(c.arm_max_m - c.arm_min_m)
                ),
            ));
        }

        positive("cc.mass_kg", self.cc.mass_kg)?;
        positive("cc.elevation_m", self.cc.elevation_m)?;

        let su = &self.su;
        positive("su.mass_kg", su.mass_kg)?;
        positive("su.plate_radius_m", su.plate_radius_m)?;
        positive("su.plate_thickness_m", su.plate_thickness_m)?;
        positive("su.attachment_radius_m", su.attachment_radius_m)?;
        if su.attachment_radius_m > su.plate_radius_m {
            return Err(bad(
                "su.attachment_radius_m",
                fmt_f(su.attachment_radius_m),
                &format!(
                    "attachment points must lie on the plate (≤ su.plate_radius_m = {})",
                    fmt_f(su.plate_radius_m)
                ),
            ));
        }
        finite(
            "su.attachment_first_angle_rad",
            su.attachment_first_angle_rad,
        )?;
        non_negative("su.attachment_height_m", su.attachment_height_m)?;
        positive("su.planar_a_m", su.planar_a_m)?;
        positive("su.planar_b_m", su.planar_b_m)?;
        for (field, v) in [
            ("su.planar_a_m", su.planar_a_m),
            ("su.planar_b_m", su.planar_b_m),
        ] {
            if v > su.plate_radius_m {
                return Err(bad(
                    field,
                    fmt_f(v),
                    &format!(
                        "the rod's ends must lie on the plate (≤ su.plate_radius_m = {})",
                        fmt_f(su.plate_radius_m)
                    ),
                ));
            }
        }
        finite("su.yaw_rad", su.yaw_rad)?;

        let f = &self.fans;
        if !(3..=6).contains(&f.count) {
            return Err(bad(
                "fans.count",
                f.count.to_string(),
                "must be 3 … 6 (three fans at least to push in any horizontal direction and turn; the fan drivers take six)",
            ));
        }
        positive("fans.radius_m", f.radius_m)?;
        if f.radius_m > su.plate_radius_m {
            return Err(bad(
                "fans.radius_m",
                fmt_f(f.radius_m),
                &format!(
                    "fans must sit on the plate (≤ su.plate_radius_m = {})",
                    fmt_f(su.plate_radius_m)
                ),
            ));
        }
        finite("fans.first_angle_rad", f.first_angle_rad)?;
        positive("fans.thrust_max_n", f.thrust_max_n)?;

        let l = &self.limits;
        positive("limits.cu_speed_max_mps", l.cu_speed_max_mps)?;
        positive("limits.cu_accel_max_mps2", l.cu_accel_max_mps2)?;
        positive("limits.winch_speed_max_mps", l.winch_speed_max_mps)?;
        non_negative("limits.cable_tension_min_n", l.cable_tension_min_n)?;
        non_negative("limits.tension_margin_min_mps2", l.tension_margin_min_mps2)?;
        if l.tension_margin_min_mps2 >= self.gravity_mps2 {
            return Err(bad(
                "limits.tension_margin_min_mps2",
                fmt_f(l.tension_margin_min_mps2),
                &format!(
                    "must be less than gravity_mps2 = {} (else the SU could not hang at rest)",
                    fmt_f(self.gravity_mps2)
                ),
            ));
        }
        positive("limits.swing_max_rad", l.swing_max_rad)?;
        if l.swing_max_rad >= std::f64::consts::FRAC_PI_2 {
            return Err(bad(
                "limits.swing_max_rad",
                fmt_f(l.swing_max_rad),
                "must be less than π/2 (a cable cannot swing above horizontal)",
            ));
        }
        positive("limits.mc_length_min_m", l.mc_length_min_m)?;
        positive("limits.mc_length_max_m", l.mc_length_max_m)?;
        if l.mc_length_min_m >= l.mc_length_max_m {
            return Err(bad(
                "limits.mc_length_min_m",
                fmt_f(l.mc_length_min_m),
                &format!(
                    "must be less than limits.mc_length_max_m = {}",
                    fmt_f(l.mc_length_max_m)
                ),
            ));
        }
        non_negative("limits.clearance_min_m", l.clearance_min_m)?;

        let p = &self.planner;
        positive("planner.rate_hz", p.rate_hz)?;
        positive("planner.auto_duration_min_s", p.auto_duration_min_s)?;
        positive("planner.auto_duration_max_s", p.auto_duration_max_s)?;
        if p.auto_duration_min_s >= p.auto_duration_max_s {
            return Err(bad(
                "planner.auto_duration_min_s",
                fmt_f(p.auto_duration_min_s),
                &format!(
                    "must be less than planner.auto_duration_max_s = {}",
                    fmt_f(p.auto_duration_max_s)
                ),
            ));
        }

        let sd = &self.sim;
        positive("sim.step_s", sd.step_s)?;
        if sd.step_s > 0.1 {
            return Err(bad("sim.step_s", fmt_f(sd.step_s), "must be at most 0.1 s"));
        }
        non_negative("sim.settle_window_s", sd.settle_window_s)?;
        positive("sim.settle_tol_m", sd.settle_tol_m)?;
        non_negative("sim.kp_n_per_m", sd.kp_n_per_m)?;
        non_negative("sim.kd_ns_per_m", sd.kd_ns_per_m)?;
        non_negative("sim.kp_yaw_nm_per_rad", sd.kp_yaw_nm_per_rad)?;
        non_negative("sim.kd_yaw_nms_per_rad", sd.kd_yaw_nms_per_rad)?;
        if sd.rapier_solver_iterations == 0 {
            return Err(bad(
                "sim.rapier_solver_iterations",
                "0".into(),
                "must be at least 1",
            ));
        }
        non_negative(
            "sim.rapier_winch_motor_factor",
            sd.rapier_winch_motor_factor,
        )?;

        for (k, o) in self.obstacles.iter().enumerate() {
            for axis in 0..3 {
                finite(&format!("obstacles.{k}.min_m.{axis}"), o.min_m[axis])?;
                finite(&format!("obstacles.{k}.max_m.{axis}"), o.max_m[axis])?;
                if o.min_m[axis] >= o.max_m[axis] {
                    return Err(bad(
                        &format!("obstacles.{k}.min_m.{axis}"),
                        fmt_f(o.min_m[axis]),
                        &format!(
                            "obstacle `{}`: must be less than max_m.{axis} = {}",
                            o.name,
                            fmt_f(o.max_m[axis])
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A float for messages: shortest round-trip form.
pub fn fmt_f(v: f64) -> String {
    format!("{v}")
}

impl fmt::Display for Obstacle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {:?}–{:?} m", self.name, self.min_m, self.max_m)
    }
}
