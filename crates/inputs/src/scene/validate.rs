//! The scene's rules: every value checked for physical sense, one function
//! per section of the file.
//!
//! How it works: [`Scene::check`] runs the sections in file order (gravity,
//! room, grid, crawler, cc, su, fans, limits, planner, sim, obstacles) and
//! stops at the first broken rule, which it returns as a [`Bad`] with the
//! field's dotted path; the caller says where the value came from. Rules that
//! relate two fields name the other one and its value.

use super::{
    fmt_f, Crawler, Fans, Limits, Obstacle, PlannerDefaults, Room, Scene, SimDefaults, SwingingUnit,
};
use crate::{bad, count_within, within, Bad};

/// `v` at `field` within its range in the one table ([`crate::RANGES`]).
fn n(field: &str, v: f64) -> Result<(), Bad> {
    within(field, field, v)
}

/// Each `(field, value)` within its range, in order; the first that is not.
fn each(fields: &[(&str, f64)]) -> Result<(), Bad> {
    fields.iter().try_for_each(|&(field, v)| n(field, v))
}

/// A `lower`–`upper` pair of `(field, value)`: each within its range, and the
/// lower value below the upper one.
fn ordered(lower: (&str, f64), upper: (&str, f64)) -> Result<(), Bad> {
    each(&[lower, upper])?;
    less_than(lower.0, lower.1, upper.0, upper.1)
}

/// Most anchors a grid may have (count_x × count_y): what the gait's search
/// and the renderer hold comfortably.
pub const MAX_GRID_ANCHORS: u64 = 250_000;

/// `v` (at `field`) below `upper` (at `upper_field`).
fn less_than(field: &str, v: f64, upper_field: &str, upper: f64) -> Result<(), Bad> {
    if v >= upper {
        return Err(bad(
            field,
            fmt_f(v),
            format!("must be less than {upper_field} = {}", fmt_f(upper)),
        ));
    }
    Ok(())
}

/// `v` (at `field`) at most the plate's radius; `what` says what must lie on the plate.
fn on_plate(field: &str, v: f64, plate_radius_m: f64, what: &str) -> Result<(), Bad> {
    if v > plate_radius_m {
        return Err(bad(
            field,
            fmt_f(v),
            format!("{what} (≤ su.plate_radius_m = {})", fmt_f(plate_radius_m)),
        ));
    }
    Ok(())
}

impl Scene {
    /// Check every value for physical sense; the first broken rule.
    pub(crate) fn check(&self) -> Result<(), Bad> {
        n("gravity_mps2", self.gravity_mps2)?;
        room(&self.room)?;
        self.grid()?;
        crawler(&self.crawler)?;
        n("cc.mass_kg", self.cc.mass_kg)?;
        n("cc.elevation_m", self.cc.elevation_m)?;
        su(&self.su)?;
        fans(&self.fans, self.su.plate_radius_m)?;
        limits(&self.limits, self.gravity_mps2)?;
        planner(&self.planner)?;
        sim(&self.sim)?;
        obstacles(&self.obstacles)
    }

    /// The grid: a spacing, at least one anchor each way, missing anchors on
    /// the grid, and the first and last anchors in the room.
    fn grid(&self) -> Result<(), Bad> {
        let g = &self.grid;
        n("grid.spacing_m", g.spacing_m)?;
        n("grid.count_x", f64::from(g.count_x))?;
        n("grid.count_y", f64::from(g.count_y))?;
        let anchors = u64::from(g.count_x) * u64::from(g.count_y);
        if anchors > MAX_GRID_ANCHORS {
            return Err(bad(
                "grid.count_y",
                g.count_y,
                format!(
                    "a grid of {} × {} = {anchors} anchors: at most {MAX_GRID_ANCHORS}",
                    g.count_x, g.count_y
                ),
            ));
        }
        count_within("count.missing_anchors", "grid.missing", g.missing.len())?;
        for (k, &(i, j)) in g.missing.iter().enumerate() {
            if i >= g.count_x || j >= g.count_y {
                return Err(bad(
                    format!("grid.missing.{k}"),
                    format!("({i}, {j})"),
                    format!(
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
                    let (field, value) =
                        [("grid.count_x", g.count_x), ("grid.count_y", g.count_y)][axis];
                    return Err(bad(
                        field,
                        value,
                        format!(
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
        Ok(())
    }
}

/// The room: a finite corner, positive extents, the ceiling below its top.
fn room(r: &Room) -> Result<(), Bad> {
    each(&[
        ("room.min_xy_m.0", r.min_xy_m[0]),
        ("room.min_xy_m.1", r.min_xy_m[1]),
        ("room.size_x_m", r.size_x_m),
        ("room.size_y_m", r.size_y_m),
        ("room.height_m", r.height_m),
        ("room.ceiling_offset_m", r.ceiling_offset_m),
    ])?;
    less_than(
        "room.ceiling_offset_m",
        r.ceiling_offset_m,
        "room.height_m",
        r.height_m,
    )
}

/// The crawler: an arm range wider than twice its margin, positive limits.
fn crawler(c: &Crawler) -> Result<(), Bad> {
    ordered(
        ("crawler.arm_min_m", c.arm_min_m),
        ("crawler.arm_max_m", c.arm_max_m),
    )?;
    each(&[
        ("crawler.mass_kg", c.mass_kg),
        ("crawler.bar_speed_max_radps", c.bar_speed_max_radps),
        ("crawler.bar_accel_max_radps2", c.bar_accel_max_radps2),
        (
            "crawler.arm_turn_speed_max_radps",
            c.arm_turn_speed_max_radps,
        ),
        (
            "crawler.arm_turn_accel_max_radps2",
            c.arm_turn_accel_max_radps2,
        ),
        (
            "crawler.arm_extension_speed_max_mps",
            c.arm_extension_speed_max_mps,
        ),
        (
            "crawler.arm_extension_accel_max_mps2",
            c.arm_extension_accel_max_mps2,
        ),
        ("crawler.arm_margin_m", c.arm_margin_m),
    ])?;
    if 2.0 * c.arm_margin_m >= c.arm_max_m - c.arm_min_m {
        return Err(bad(
            "crawler.arm_margin_m",
            fmt_f(c.arm_margin_m),
            format!(
                "twice the margin must be less than the arm's range ({} m)",
                fmt_f(c.arm_max_m - c.arm_min_m)
            ),
        ));
    }
    Ok(())
}

/// The swinging unit: positive sizes, attachment points and rod ends on the plate.
fn su(su: &SwingingUnit) -> Result<(), Bad> {
    each(&[
        ("su.mass_kg", su.mass_kg),
        ("su.plate_radius_m", su.plate_radius_m),
        ("su.plate_thickness_m", su.plate_thickness_m),
        ("su.attachment_radius_m", su.attachment_radius_m),
    ])?;
    on_plate(
        "su.attachment_radius_m",
        su.attachment_radius_m,
        su.plate_radius_m,
        "attachment points must lie on the plate",
    )?;
    each(&[
        (
            "su.attachment_first_angle_rad",
            su.attachment_first_angle_rad,
        ),
        ("su.attachment_height_m", su.attachment_height_m),
        ("su.planar_a_m", su.planar_a_m),
        ("su.planar_b_m", su.planar_b_m),
    ])?;
    for (field, v) in [
        ("su.planar_a_m", su.planar_a_m),
        ("su.planar_b_m", su.planar_b_m),
    ] {
        on_plate(
            field,
            v,
            su.plate_radius_m,
            "the rod's ends must lie on the plate",
        )?;
    }
    n("su.yaw_rad", su.yaw_rad)
}

/// The fans: three to six, on the plate, with a positive thrust.
fn fans(f: &Fans, plate_radius_m: f64) -> Result<(), Bad> {
    n("fans.count", f64::from(f.count))?;
    n("fans.radius_m", f.radius_m)?;
    on_plate(
        "fans.radius_m",
        f.radius_m,
        plate_radius_m,
        "fans must sit on the plate",
    )?;
    n("fans.first_angle_rad", f.first_angle_rad)?;
    n("fans.thrust_max_n", f.thrust_max_n)
}

/// The limits: positive rates, a tension margin below gravity, a swing below
/// the horizontal, a cable range.
fn limits(l: &Limits, gravity_mps2: f64) -> Result<(), Bad> {
    each(&[
        ("limits.cu_speed_max_mps", l.cu_speed_max_mps),
        ("limits.outcome_max_err_m", l.outcome_max_err_m),
        (
            "limits.outcome_residual_swing_m",
            l.outcome_residual_swing_m,
        ),
        ("limits.cu_accel_max_mps2", l.cu_accel_max_mps2),
        ("limits.winch_speed_max_mps", l.winch_speed_max_mps),
        ("limits.cable_tension_min_n", l.cable_tension_min_n),
        ("limits.tension_margin_min_mps2", l.tension_margin_min_mps2),
    ])?;
    if l.tension_margin_min_mps2 >= gravity_mps2 {
        return Err(bad(
            "limits.tension_margin_min_mps2",
            fmt_f(l.tension_margin_min_mps2),
            format!(
                "must be less than gravity_mps2 = {} (else the SU could not hang at rest)",
                fmt_f(gravity_mps2)
            ),
        ));
    }
    n("limits.swing_max_rad", l.swing_max_rad)?;
    if l.swing_max_rad >= std::f64::consts::FRAC_PI_2 {
        return Err(bad(
            "limits.swing_max_rad",
            fmt_f(l.swing_max_rad),
            "must be less than π/2 (a cable cannot swing above horizontal)",
        ));
    }
    ordered(
        ("limits.mc_length_min_m", l.mc_length_min_m),
        ("limits.mc_length_max_m", l.mc_length_max_m),
    )?;
    n("limits.clearance_min_m", l.clearance_min_m)
}

/// The planner: a positive rate and an automatic-duration range.
fn planner(p: &PlannerDefaults) -> Result<(), Bad> {
    n("planner.rate_hz", p.rate_hz)?;
    ordered(
        ("planner.auto_duration_min_s", p.auto_duration_min_s),
        ("planner.auto_duration_max_s", p.auto_duration_max_s),
    )
}

/// The simulation: a step of at most 0.1 s, non-negative gains, a solver iteration.
fn sim(sd: &SimDefaults) -> Result<(), Bad> {
    each(&[
        ("sim.step_s", sd.step_s),
        ("sim.settle_window_s", sd.settle_window_s),
        ("sim.settle_tol_m", sd.settle_tol_m),
        ("sim.kp_n_per_m", sd.kp_n_per_m),
        ("sim.kd_ns_per_m", sd.kd_ns_per_m),
        ("sim.kp_yaw_nm_per_rad", sd.kp_yaw_nm_per_rad),
        ("sim.kd_yaw_nms_per_rad", sd.kd_yaw_nms_per_rad),
        (
            "sim.rapier_solver_iterations",
            f64::from(sd.rapier_solver_iterations),
        ),
        (
            "sim.rapier_winch_motor_factor",
            sd.rapier_winch_motor_factor,
        ),
    ])
}

/// The obstacles: finite boxes with each lower corner below the upper one.
fn obstacles(obstacles: &[Obstacle]) -> Result<(), Bad> {
    count_within("count.obstacles", "obstacles", obstacles.len())?;
    for (k, o) in obstacles.iter().enumerate() {
        for axis in 0..3 {
            n(&format!("obstacles.{k}.min_m.{axis}"), o.min_m[axis])?;
            n(&format!("obstacles.{k}.max_m.{axis}"), o.max_m[axis])?;
            if o.min_m[axis] >= o.max_m[axis] {
                return Err(bad(
                    format!("obstacles.{k}.min_m.{axis}"),
                    fmt_f(o.min_m[axis]),
                    format!(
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
