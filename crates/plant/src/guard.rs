//! The divergence guard: every plant's state is checked after every step, and
//! a run that has left physics behind stops there with a clear event (what,
//! when, where) instead of running on with nonsense.
//!
//! A state diverged when any of these holds:
//! - a position, velocity, attitude or the MC tension is not finite;
//! - the MC tension exceeds [`TENSION_FACTOR`] times the static load
//!   `(m_SU + m_CC) g` (no move of this robot comes near that);
//! - the SU is outside the room (by more than [`ROOM_MARGIN_M`]) or above the
//!   anchor plane, where no cable can hold it;
//! - the plate tilts more than [`TILT_MAX_RAD`] from the horizontal.

use acroboter_inputs::Scene;
use serde::Serialize;

/// How many times the static load the MC may carry before the run counts as diverged.
pub const TENSION_FACTOR: f64 = 5.0;

/// How far outside the room's walls and floor the SU's centre may be, m (the
/// plate's radius reaches the walls before its centre does).
pub const ROOM_MARGIN_M: f64 = 0.5;

/// The largest plate tilt from the horizontal before the run counts as diverged, rad (60°).
pub const TILT_MAX_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// Why and where a run diverged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Divergence {
    /// Session or simulation time, s.
    pub t_s: f64,
    /// `not_finite`, `tension`, `outside_room`, `above_ceiling` or `tilt`.
    pub rule: &'static str,
    /// The offending value (m, N or rad; NaN for `not_finite`).
    pub value: f64,
    /// The limit it passed.
    pub limit: f64,
    /// Where the SU was, world frame, m.
    pub su_m: [f64; 3],
    /// For people.
    pub message: String,
}

/// What the guard needs of a state (the plants' common fields).
#[derive(Clone, Copy, Debug)]
pub struct GuardInput {
    /// SU centre of mass, m.
    pub su_m: [f64; 3],
    /// SU velocity, m/s.
    pub su_vel_mps: [f64; 3],
    /// SU attitude, unit quaternion (x, y, z, w), world from SU.
    pub su_attitude_xyzw: [f64; 4],
    /// MC tension, N.
    pub mc_tension_n: f64,
}

impl GuardInput {
    /// The guard's view of a plant's state.
    pub fn of(st: &crate::PlantState) -> GuardInput {
        GuardInput {
            su_m: st.su_m,
            su_vel_mps: st.su_vel_mps,
            su_attitude_xyzw: st.su_attitude_xyzw,
            mc_tension_n: st.mc_tension_n,
        }
    }
}

/// The limits of the guard for one scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guard {
    tension_max_n: f64,
    room_lo_m: [f64; 3],
    room_hi_m: [f64; 3],
    ceiling_z_m: f64,
}

impl Guard {
    /// The guard for `scene` (its masses, gravity and room).
    pub fn new(scene: &Scene) -> Guard {
        let (lo, hi) = scene.room_bounds_m();
        Guard {
            tension_max_n: TENSION_FACTOR
                * (scene.su.mass_kg + scene.cc.mass_kg)
                * scene.gravity_mps2,
            room_lo_m: lo,
            room_hi_m: hi,
            ceiling_z_m: scene.room.ceiling_offset_m,
        }
    }

    /// The MC tension above which a run diverged, N.
    pub fn tension_max_n(&self) -> f64 {
        self.tension_max_n
    }

    /// `None` while the state at `t_s` is physical; the first rule it breaks otherwise.
    pub fn check(&self, t_s: f64, s: &GuardInput) -> Option<Divergence> {
        let at = |rule, value, limit, message: String| Divergence {
            t_s,
            rule,
            value,
            limit,
            su_m: s.su_m,
            message: format!("at t = {t_s:.3} s {message}"),
        };
        let finite = s
            .su_m
            .iter()
            .chain(&s.su_vel_mps)
            .chain(&s.su_attitude_xyzw)
            .all(|v| v.is_finite())
            && !s.mc_tension_n.is_infinite();
        if !finite {
            return Some(at(
                "not_finite",
                f64::NAN,
                f64::NAN,
                "the simulated state is not finite: the plant diverged".into(),
            ));
        }
        if s.mc_tension_n > self.tension_max_n {
            return Some(at(
                "tension",
                s.mc_tension_n,
                self.tension_max_n,
                format!(
                    "the MC tension reached {:.1} N, above {TENSION_FACTOR}× the static load ({:.1} N)",
                    s.mc_tension_n, self.tension_max_n
                ),
            ));
        }
        let p = s.su_m;
        if p[2] > self.ceiling_z_m {
            return Some(at(
                "above_ceiling",
                p[2],
                self.ceiling_z_m,
                format!(
                    "the SU rose to z = {:.3} m, above the anchor plane at {:.3} m",
                    p[2], self.ceiling_z_m
                ),
            ));
        }
        let outside = (0..3).find(|&k| {
            p[k] < self.room_lo_m[k] - ROOM_MARGIN_M
                || (k < 2 && p[k] > self.room_hi_m[k] + ROOM_MARGIN_M)
        });
        if let Some(k) = outside {
            return Some(at(
                "outside_room",
                p[k],
                if p[k] < self.room_lo_m[k] {
                    self.room_lo_m[k]
                } else {
                    self.room_hi_m[k]
                },
                format!(
                    "the SU left the room: ({:.3}, {:.3}, {:.3}) m",
                    p[0], p[1], p[2]
                ),
            ));
        }
        let [x, y, _, _] = s.su_attitude_xyzw;
        let cos_tilt = (1.0 - 2.0 * (x * x + y * y)).clamp(-1.0, 1.0);
        let tilt = cos_tilt.acos();
        if tilt > TILT_MAX_RAD {
            return Some(at(
                "tilt",
                tilt,
                TILT_MAX_RAD,
                format!(
                    "the plate tilted {:.1}° from the horizontal (at most {:.0}°)",
                    tilt.to_degrees(),
                    TILT_MAX_RAD.to_degrees()
                ),
            ));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn calm() -> GuardInput {
        GuardInput {
            su_m: [1.0, 1.0, -0.9],
            su_vel_mps: [0.1, 0.0, 0.0],
            su_attitude_xyzw: [0.0, 0.0, 0.0, 1.0],
            mc_tension_n: 30.0,
        }
    }

    #[test]
    fn each_rule_trips_alone_and_a_calm_state_passes() {
        let g = Guard::new(&Scene::prototype());
        assert_eq!(g.check(0.0, &calm()), None);
        let tilt = |deg: f64| {
            let h = deg.to_radians() / 2.0;
            [h.sin(), 0.0, 0.0, h.cos()]
        };
        type Edit = Box<dyn Fn(&mut GuardInput)>;
        let cases: [(&str, Edit); 7] = [
            ("not_finite", Box::new(|s| s.su_m[0] = f64::NAN)),
            ("not_finite", Box::new(|s| s.su_vel_mps[2] = f64::INFINITY)),
            ("tension", Box::new(|s| s.mc_tension_n = 4499.0)),
            ("above_ceiling", Box::new(|s| s.su_m[2] = 2.43)),
            ("outside_room", Box::new(|s| s.su_m[0] = -5.0)),
            ("outside_room", Box::new(|s| s.su_m[2] = -9.0)),
            ("tilt", Box::new(move |s| s.su_attitude_xyzw = tilt(87.0))),
        ];
        for (rule, edit) in cases {
            let mut s = calm();
            edit(&mut s);
            let d = g
                .check(2.5, &s)
                .unwrap_or_else(|| panic!("{rule} not caught"));
            assert_eq!(d.rule, rule);
            assert!(d.message.starts_with("at t = 2.500 s"), "{}", d.message);
        }
        let mut s = calm();
        s.su_attitude_xyzw = tilt(30.0);
        assert_eq!(g.check(0.0, &s), None, "30° of tilt is within the limit");
        assert!((g.tension_max_n() - 5.0 * 3.1 * 9.81).abs() < 1e-9);
    }
}
