//! The scene's data: the room, the anchor grid, the robot's geometry and
//! masses, its limits, and the geometry that follows from them.
//!
//! How it works: plain serde structs, one per section of the file, every
//! field in SI units with the unit in its name; unknown fields are refused.
//! The methods at the end derive positions (floor, room bounds, anchors,
//! attachment points) in the world frame of the module notes.

use serde::{Deserialize, Serialize};
use std::fmt;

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

impl Grid {
    /// Whether each anchor is there, anchor `(i, j)` at index `j·count_x + i`
    /// (for lookups in loops; [`Scene::anchor_present`] answers one).
    pub fn presence(&self) -> Vec<bool> {
        let nx = self.count_x as usize;
        let mut present = vec![true; nx * self.count_y as usize];
        for &(i, j) in &self.missing {
            present[j as usize * nx + i as usize] = false;
        }
        present
    }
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
    /// Outcome tolerance: the largest distance of the simulated SU from the
    /// plan while a move is in force, m (a rehearsal fails the move beyond it).
    #[serde(default = "default_outcome_max_err_m")]
    pub outcome_max_err_m: f64,
    /// Outcome tolerance: the largest horizontal distance of the simulated SU
    /// from the target after a move's end, m.
    #[serde(default = "default_outcome_residual_swing_m")]
    pub outcome_residual_swing_m: f64,
}

/// The default outcome tolerance on the SU's distance from the plan, m.
pub const DEFAULT_OUTCOME_MAX_ERR_M: f64 = 0.10;
/// The default outcome tolerance on the residual swing after a move, m.
pub const DEFAULT_OUTCOME_RESIDUAL_SWING_M: f64 = 0.03;

fn default_outcome_max_err_m() -> f64 {
    DEFAULT_OUTCOME_MAX_ERR_M
}

fn default_outcome_residual_swing_m() -> f64 {
    DEFAULT_OUTCOME_RESIDUAL_SWING_M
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
    /// rapier plant: the part of an orienting cable's length error that its
    /// winch servo takes out each step (on top of the planned rate), in (0, 1].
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
    /// The room.
    pub room: Room,
    /// The ceiling's anchor grid.
    pub grid: Grid,
    /// The climbing unit.
    pub crawler: Crawler,
    /// The cable connector.
    pub cc: CableConnector,
    /// The swinging unit.
    pub su: SwingingUnit,
    /// The SU's ducted fans.
    pub fans: Fans,
    /// The limits every plan is checked against.
    pub limits: Limits,
    /// Planner defaults.
    pub planner: PlannerDefaults,
    /// Simulation defaults.
    pub sim: SimDefaults,
    /// Obstacles in the room (axis-aligned boxes).
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
}

impl Scene {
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

    /// Whether the SU's centre of mass at `p` (world frame, m; at `field`, for
    /// the message) lies inside the room: within its walls, above its floor
    /// and below the winch exit.
    pub fn check_in_room(&self, field: &str, p: [f64; 3]) -> Result<(), crate::Bad> {
        let (lo, hi) = self.room_bounds_m();
        let hi = [hi[0], hi[1], 0.0];
        for axis in 0..3 {
            if !(p[axis] >= lo[axis] && p[axis] <= hi[axis]) {
                return Err(crate::bad(
                    format!("{field}[{axis}]"),
                    crate::fmt_num(p[axis]),
                    format!(
                        "outside the room of scene `{}`: {} must be within {} … {} m",
                        self.name,
                        ["x", "y", "z"][axis],
                        crate::fmt_num((lo[axis] * 1e6).round() / 1e6),
                        crate::fmt_num((hi[axis] * 1e6).round() / 1e6)
                    ),
                ));
            }
        }
        Ok(())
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
}

impl fmt::Display for Obstacle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {:?}–{:?} m", self.name, self.min_m, self.max_m)
    }
}
