//! The joint limits, checked at every sample of a gait.
//!
//! How it works: one pass over the CU path in time order advances the phase
//! with the samples (a hold's sine and cosine computed once), takes the joints
//! from the bar's state and the winch's ([`arm_state`]) and feeds each limit's
//! [`Track`]: the arm's length range, then the speed and acceleration of the
//! bar, the arm's turn and its extension. The bar's limits get a relative
//! tolerance of 1e-9: its rotations are timed to meet them exactly.

use super::gait::{CuPath, Gait};
use super::kinematics::arm_state;
use crate::inputs::{Crawler, Scene};
use crate::planning::Track;

impl Gait {
    /// Check every sample against the joint limits.
    pub(super) fn check(&mut self, scene: &Scene, cu: &(impl CuPath + ?Sized)) {
        let mut tracks = joint_tracks(&scene.crawler);
        // One pass in time order: the phase advances with the samples, and a hold's
        // sine and cosine are computed once.
        let mut k = 0usize;
        let mut hold_sc = None;
        for i in 0..cu.len() {
            let t = cu.t_s(i);
            while k + 1 < self.phases.len() && self.phases[k].t1_s < t {
                k += 1;
                hold_sc = None;
            }
            let phase = &self.phases[k];
            let bar = phase.bar(t);
            let sc = if phase.is_rotation() {
                bar[0].sin_cos()
            } else {
                *hold_sc.get_or_insert_with(|| bar[0].sin_cos())
            };
            let j = arm_state(
                self.spacing_m,
                phase.anchor,
                bar,
                sc,
                cu.p(i),
                cu.v(i),
                cu.a(i),
            )
            .state;
            let p = cu.p(i);
            let at = [p[0], p[1], 0.0];
            tracks[0].see(t, j.q[2], at);
            tracks[1].see(t, j.q[2], at);
            tracks[2].see(t, j.qd[0].abs(), at);
            tracks[3].see(t, j.qdd[0].abs(), at);
            tracks[4].see(t, j.qd[1].abs(), at);
            tracks[5].see(t, j.qdd[1].abs(), at);
            tracks[6].see(t, j.qd[2].abs(), at);
            tracks[7].see(t, j.qdd[2].abs(), at);
        }
        self.violations
            .extend(tracks.iter().filter_map(|t| t.violation()));
    }
}

/// The eight joint limits as tracks, in the order `check` feeds them.
fn joint_tracks(c: &Crawler) -> [Track; 8] {
    let mut tracks = [
        Track::new(
            "arm_length_min",
            "telescopic arm length (q3): no gait keeps the winch on the CU path",
            c.arm_min_m,
            false,
            "m",
            false,
        ),
        Track::new(
            "arm_length_max",
            "telescopic arm length (q3): no gait keeps the winch on the CU path",
            c.arm_max_m,
            true,
            "m",
            false,
        ),
        Track::new(
            "bar_speed",
            "bar angular speed (q1)",
            c.bar_speed_max_radps * (1.0 + 1e-9),
            true,
            "rad/s",
            true,
        ),
        Track::new(
            "bar_accel",
            "bar angular acceleration (q1)",
            c.bar_accel_max_radps2 * (1.0 + 1e-9),
            true,
            "rad/s²",
            true,
        ),
        Track::new(
            "arm_turn_speed",
            "arm angular speed (q2)",
            c.arm_turn_speed_max_radps,
            true,
            "rad/s",
            true,
        ),
        Track::new(
            "arm_turn_accel",
            "arm angular acceleration (q2)",
            c.arm_turn_accel_max_radps2,
            true,
            "rad/s²",
            true,
        ),
        Track::new(
            "arm_extension_speed",
            "telescopic arm speed (q3)",
            c.arm_extension_speed_max_mps,
            true,
            "m/s",
            true,
        ),
        Track::new(
            "arm_extension_accel",
            "telescopic arm acceleration (q3)",
            c.arm_extension_accel_max_mps2,
            true,
            "m/s²",
            true,
        ),
    ];
    for t in tracks.iter_mut() {
        t.subject = "CU";
    }
    tracks
}
