//! The climbing unit's kinematics: the planar RRT arm between the gripped
//! anchor and the winch.
//!
//! How it works: the bar turns about the gripped anchor `A` (`q1`, world
//! frame), the arm about the bar's midpoint `M = A + d/2 (cos q1, sin q1)`
//! (`q2`, relative to the bar) and extends to `q3`; the winch is at
//! `P = M + q3 (cos(q1 + q2), sin(q1 + q2))`. Forward kinematics gives `P`;
//! inverse kinematics the arm for a bar angle and a winch position; [`arm_state`]
//! the arm's rates and accelerations, exactly, from the bar's and the winch's.

use serde::Serialize;
use std::f64::consts::PI;

use crate::norm2;

/// An anchor of the grid, `(i, j)`.
pub type Anchor = (u32, u32);

/// Wrap an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// Winch position from the gripped anchor's position and the joints `(q1, q2, q3)`.
pub fn forward_kinematics(spacing_m: f64, anchor_xy_m: [f64; 2], q: [f64; 3]) -> [f64; 2] {
    let half = 0.5 * spacing_m;
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    [
        anchor_xy_m[0] + half * c1 + q[2] * c12,
        anchor_xy_m[1] + half * s1 + q[2] * s12,
    ]
}

/// Arm angle and length that put the winch at `p` for bar angle `q1`
/// (the length may be outside the arm's range: the caller checks).
pub fn inverse_kinematics(
    spacing_m: f64,
    anchor_xy_m: [f64; 2],
    q1: f64,
    p: [f64; 2],
) -> (f64, f64) {
    let half = 0.5 * spacing_m;
    let vx = p[0] - anchor_xy_m[0] - half * q1.cos();
    let vy = p[1] - anchor_xy_m[1] - half * q1.sin();
    (wrap_angle(vy.atan2(vx) - q1), norm2(vx, vy))
}

/// Joint positions, rates and accelerations at one instant, and the gripped anchor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointState {
    /// Time, s.
    pub t_s: f64,
    /// `q1` bar angle (rad), `q2` arm angle relative to the bar (rad), `q3` arm length (m).
    pub q: [f64; 3],
    /// Rates of `q`: rad/s, rad/s, m/s.
    pub qd: [f64; 3],
    /// Accelerations of `q`: rad/s², rad/s², m/s².
    pub qdd: [f64; 3],
    /// The anchor the bar turns about.
    pub anchor: Anchor,
}

/// Joints and where the gripped anchor is.
pub(super) struct ArmState {
    /// The gripped anchor, world x and y, m.
    pub(super) anchor_xy: [f64; 2],
    pub(super) state: JointState,
}

/// The joints for the winch at `p` with velocity `v` and acceleration `a`, the
/// bar about `anchor` in the state `(q1, q̇1, q̈1)` with its sine and cosine;
/// the arm angle `q2` itself is left 0 (its rates are exact): the limit check
/// needs no `atan2`. Time is left 0.
#[inline]
pub(super) fn arm_state(
    spacing_m: f64,
    anchor: Anchor,
    bar: [f64; 3],
    (s1, c1): (f64, f64),
    p: [f64; 2],
    v: [f64; 2],
    a: [f64; 2],
) -> ArmState {
    let [q1, q1d, q1dd] = bar;
    let half = 0.5 * spacing_m;
    let anchor_xy = [anchor.0 as f64 * spacing_m, anchor.1 as f64 * spacing_m];
    let m = [anchor_xy[0] + half * c1, anchor_xy[1] + half * s1];
    let md = [-half * q1d * s1, half * q1d * c1];
    let mdd = [
        half * (-q1dd * s1 - q1d * q1d * c1),
        half * (q1dd * c1 - q1d * q1d * s1),
    ];
    // Arm vector and its derivatives.
    let w = [p[0] - m[0], p[1] - m[1]];
    let wd = [v[0] - md[0], v[1] - md[1]];
    let wdd = [a[0] - mdd[0], a[1] - mdd[1]];
    let r2 = w[0] * w[0] + w[1] * w[1];
    let r = r2.sqrt();
    let rd = (w[0] * wd[0] + w[1] * wd[1]) / r;
    let rdd = (wd[0] * wd[0] + wd[1] * wd[1] + w[0] * wdd[0] + w[1] * wdd[1] - rd * rd) / r;
    let phid = (w[0] * wd[1] - w[1] * wd[0]) / r2;
    let phidd =
        (w[0] * wdd[1] - w[1] * wdd[0]) / r2 - 2.0 * phid * (w[0] * wd[0] + w[1] * wd[1]) / r2;
    ArmState {
        anchor_xy,
        state: JointState {
            t_s: 0.0,
            q: [q1, 0.0, r],
            qd: [q1d, phid - q1d, rd],
            qdd: [q1dd, phidd - q1dd, rdd],
            anchor,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_kinematics_inverts_forward_kinematics() {
        let a = [1.2, 0.6];
        for &(q1, q2, q3) in &[(0.3, 1.2, 0.2), (-2.0, -0.4, 0.5), (3.0, 2.9, 0.07)] {
            let p = forward_kinematics(0.6, a, [q1, q2, q3]);
            let (r2, r3) = inverse_kinematics(0.6, a, q1, p);
            assert!((wrap_angle(r2 - q2)).abs() < 1e-12 && (r3 - q3).abs() < 1e-12);
        }
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
    }
}
