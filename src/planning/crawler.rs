//! The climbing unit: RRT kinematics on the anchor grid and a gait that changes
//! anchors without disturbing the winch.
//!
//! Geometry (DESIGN.md, "The climbing unit"): a rigid bar of length `d` (the grid
//! spacing) with a gripper at each end turns about the gripped anchor `A` (joint
//! `q1`, the world-frame angle from `A` to the bar's free end). At the bar's
//! midpoint `M = A + d/2 (cos q1, sin q1)` a revolute joint turns a telescopic arm
//! (`q2`, relative to the bar) of length `q3 ∈ [arm_min, arm_max]` whose tip is the
//! winch, the CU point of the plan: `P = M + q3 (cos(q1 + q2), sin(q1 + q2))`.
//! The planar geometry lives in the anchor plane; the winch exit hangs
//! `ceiling_offset_m` below it, at `z = 0`.
//!
//! The bar angle is the redundant coordinate. When the bar points along a grid
//! edge its free end is over the neighbouring anchor: the crawler can clamp it
//! and release the other without moving the midpoint, so the winch does not move.
//! The midpoint is then at an *edge midpoint*, a node of the gait. A gait is a
//! sequence of holds at nodes and rest-to-rest rotations of the bar (±90° or 180°)
//! about one of the node's two anchors to a neighbouring node; a swap happens at
//! rest at a node whenever the next rotation turns about the other anchor.
//!
//! The planner is a dynamic programme over (decision time every 50 ms, node,
//! gripped end) on the CU path resampled every 10 ms. It minimises, in order, the
//! time integral of how far the winch is outside the arm's range (zero for a
//! sound gait), then maximises the worst arm slack clipped at the scene's margin,
//! then minimises rotations and swaps. Rotations may start every 100 ms, from the
//! best few states (a beam) whose hold is about to lose its margin. The arm's
//! angle and length then follow from inverse kinematics, exactly (to rounding),
//! so the winch follows the plan's CU path exactly. Every sample is checked
//! against the joint limits.

use crate::inputs::Scene;
use crate::planning::norm2;
use crate::planning::Segment;
use crate::planning::{Track, Violation};
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI};

/// An anchor of the grid, `(i, j)`.
pub type Anchor = (u32, u32);

/// Smoothness of the bar's rotations (C³: continuous jerk).
const BAR_SMOOTHNESS: usize = 3;

/// Unit vector of grid direction `k` (0: +x, 1: +y, 2: −x, 3: −y).
fn dir(k: i64) -> (i64, i64) {
    match k.rem_euclid(4) {
        0 => (1, 0),
        1 => (0, 1),
        2 => (-1, 0),
        _ => (0, -1),
    }
}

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
    pub t_s: f64,
    /// `q1` bar angle (rad), `q2` arm angle relative to the bar (rad), `q3` arm length (m).
    pub q: [f64; 3],
    pub qd: [f64; 3],
    pub qdd: [f64; 3],
    pub anchor: Anchor,
}

/// Joints and where the gripped anchor is (internal).
struct ArmState {
    anchor_xy: [f64; 2],
    state: JointState,
}

/// A swap of the gripped anchor, at rest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwapEvent {
    pub t_s: f64,
    pub from: Anchor,
    pub to: Anchor,
}

/// One phase of the gait: the bar about `anchor` from `q1_from` to `q1_to` over
/// `[t0, t1]` (a hold when they are equal).
#[derive(Clone, Debug, PartialEq)]
pub struct GaitPhase {
    pub t0_s: f64,
    pub t1_s: f64,
    pub anchor: Anchor,
    pub q1_from_rad: f64,
    pub q1_to_rad: f64,
    profile: Option<Segment>,
}

impl GaitPhase {
    fn hold(t0_s: f64, t1_s: f64, anchor: Anchor, q1: f64) -> GaitPhase {
        GaitPhase {
            t0_s,
            t1_s,
            anchor,
            q1_from_rad: q1,
            q1_to_rad: q1,
            profile: None,
        }
    }

    fn rotation(t0_s: f64, duration_s: f64, anchor: Anchor, from: f64, to: f64) -> GaitPhase {
        let profile = Segment::rest_to_rest(
            t0_s,
            duration_s,
            [from, 0.0, 0.0],
            [to, 0.0, 0.0],
            BAR_SMOOTHNESS,
        )
        .expect("bar smoothness is a supported order");
        GaitPhase {
            t0_s,
            t1_s: t0_s + duration_s,
            anchor,
            q1_from_rad: from,
            q1_to_rad: to,
            profile: Some(profile),
        }
    }

    /// The same phase on a clock `dt_s` later (its times less `dt_s`).
    pub fn shifted(&self, dt_s: f64) -> GaitPhase {
        match self.profile {
            None => GaitPhase::hold(
                self.t0_s - dt_s,
                self.t1_s - dt_s,
                self.anchor,
                self.q1_from_rad,
            ),
            Some(_) => GaitPhase::rotation(
                self.t0_s - dt_s,
                self.t1_s - self.t0_s,
                self.anchor,
                self.q1_from_rad,
                self.q1_to_rad,
            ),
        }
    }

    /// `(q1, q̇1, q̈1)` at `t`.
    #[inline]
    pub fn bar(&self, t_s: f64) -> [f64; 3] {
        match &self.profile {
            None => [self.q1_from_rad, 0.0, 0.0],
            Some(seg) => {
                let d = seg.eval_upto(t_s, 2);
                [d[0][0], d[0][1], d[0][2]]
            }
        }
    }

    pub fn is_rotation(&self) -> bool {
        self.profile.is_some()
    }
}

/// The crawler's plan over a CU path.
#[derive(Clone, Debug)]
pub struct Gait {
    pub spacing_m: f64,
    pub phases: Vec<GaitPhase>,
    pub swaps: Vec<SwapEvent>,
    /// Joint limits broken, and places where no gait exists.
    pub violations: Vec<Violation>,
}

/// Position, velocity and acceleration of the CU point at sample times.
pub trait CuPath {
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn t_s(&self, i: usize) -> f64;
    fn p(&self, i: usize) -> [f64; 2];
    fn v(&self, i: usize) -> [f64; 2];
    fn a(&self, i: usize) -> [f64; 2];
}

impl CuPath for [crate::planning::Sample] {
    fn len(&self) -> usize {
        <[crate::planning::Sample]>::len(self)
    }
    fn t_s(&self, i: usize) -> f64 {
        self[i].t_s
    }
    fn p(&self, i: usize) -> [f64; 2] {
        self[i].cu_m
    }
    fn v(&self, i: usize) -> [f64; 2] {
        self[i].cu_vel_mps
    }
    fn a(&self, i: usize) -> [f64; 2] {
        self[i].cu_acc_mps2
    }
}

/// The grid's present anchors and the crawler's limits, for planning.
struct Geometry {
    d: f64,
    nx: i64,
    ny: i64,
    present: Vec<bool>,
    arm_min: f64,
    arm_max: f64,
    margin: f64,
    bar_speed: f64,
    bar_accel: f64,
    /// max |s'| and |s''| of the bar's rest-to-rest profile over τ ∈ [0, 1].
    s1_max: f64,
    s2_max: f64,
}

impl Geometry {
    fn from_scene(scene: &Scene) -> Geometry {
        let g = &scene.grid;
        let (nx, ny) = (g.count_x as i64, g.count_y as i64);
        let mut present = vec![true; (nx * ny) as usize];
        for &(i, j) in &g.missing {
            present[(j as i64 * nx + i as i64) as usize] = false;
        }
        // Extremes of the unit step's first two derivatives.
        let unit = Segment::rest_to_rest(0.0, 1.0, [0.0; 3], [1.0, 0.0, 0.0], BAR_SMOOTHNESS)
            .expect("supported order");
        let (mut s1_max, mut s2_max) = (0.0f64, 0.0f64);
        for i in 0..=1000 {
            let d = unit.eval_upto(i as f64 / 1000.0, 2);
            s1_max = s1_max.max(d[0][1].abs());
            s2_max = s2_max.max(d[0][2].abs());
        }
        let c = &scene.crawler;
        Geometry {
            d: g.spacing_m,
            nx,
            ny,
            present,
            arm_min: c.arm_min_m,
            arm_max: c.arm_max_m,
            margin: c.arm_margin_m,
            bar_speed: c.bar_speed_max_radps,
            bar_accel: c.bar_accel_max_radps2,
            s1_max,
            s2_max,
        }
    }

    fn present(&self, a: (i64, i64)) -> bool {
        a.0 >= 0
            && a.1 >= 0
            && a.0 < self.nx
            && a.1 < self.ny
            && self.present[(a.1 * self.nx + a.0) as usize]
    }

    fn xy(&self, a: (i64, i64)) -> [f64; 2] {
        [a.0 as f64 * self.d, a.1 as f64 * self.d]
    }

    /// Shortest rest-to-rest rotation by `angle` within the bar's speed and acceleration.
    fn rotation_s(&self, angle: f64) -> f64 {
        let a = angle.abs();
        (a * self.s1_max / self.bar_speed).max((a * self.s2_max / self.bar_accel).sqrt())
    }

    /// Signed distance of the arm length `r` inside its range (negative: outside).
    fn arm_slack(&self, r: f64) -> f64 {
        (r - self.arm_min).min(self.arm_max - r)
    }
}

/// Where the crawler is at a node: gripping `pivot`, bar at `q1` (a multiple of π/2).
fn to_anchor(a: (i64, i64)) -> Anchor {
    (a.0 as u32, a.1 as u32)
}

/// Where a new gait takes the crawler over from a previous one (see
/// [`Gait::plan_from`]): holding `anchor` with the bar at `q1_rad`, or
/// turning towards that node in `turning` (on the new gait's clock).
#[derive(Clone, Debug)]
pub struct GaitStart {
    pub anchor: Anchor,
    pub q1_rad: f64,
    pub turning: Option<GaitPhase>,
}

impl GaitStart {
    /// Whether `gait` starts where this leaves the crawler: the same bar (on the
    /// same two anchors; the other gripper may take over at rest) at the same
    /// angle and rate.
    pub fn continued_by(&self, gait: &Gait, t_old_s: f64, old: &Gait) -> bool {
        let Some(p) = gait.phases.first() else {
            return false;
        };
        let q_old = old.phase_at(t_old_s).bar(t_old_s);
        let q_new = gait.phase_at(0.0).bar(0.0);
        let d = gait.spacing_m;
        let mid = |a: Anchor, q: f64| {
            [
                a.0 as f64 * d + 0.5 * d * q.cos(),
                a.1 as f64 * d + 0.5 * d * q.sin(),
            ]
        };
        let old_anchor = old.phase_at(t_old_s).anchor;
        if p.anchor == old_anchor {
            return (0..3).all(|k| (q_new[k] - q_old[k]).abs() < 1e-9);
        }
        let (a, b) = (mid(old_anchor, q_old[0]), mid(p.anchor, q_new[0]));
        (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9 && q_old[1].abs() < 1e-12 && q_new[1].abs() < 1e-12
    }

    /// How `gait` has the crawler at its time `t_s`, for a gait whose time 0 is
    /// there (None when `gait` has no phases).
    pub fn of(gait: &Gait, t_s: f64) -> Option<GaitStart> {
        if gait.phases.is_empty() {
            return None;
        }
        let p = gait.phase_at(t_s);
        Some(if p.is_rotation() && t_s < p.t1_s {
            GaitStart {
                anchor: p.anchor,
                q1_rad: p.q1_to_rad,
                turning: Some(p.shifted(t_s)),
            }
        } else {
            GaitStart {
                anchor: p.anchor,
                q1_rad: p.bar(t_s)[0],
                turning: None,
            }
        })
    }
}

impl Gait {
    /// Plan the gait for the CU path given by `cu` (at the plan's sample times).
    pub fn plan(scene: &Scene, cu: &(impl CuPath + ?Sized)) -> Gait {
        Gait::plan_from(scene, cu, None)
    }

    /// [`Gait::plan`] for a crawler that takes over where `start` says, as a
    /// previous gait left it (a session switching plans): the search starts from
    /// that node only, so the joints are continuous at the switch; a crawler
    /// caught mid-rotation (`start.turning`, on the new clock) first finishes the
    /// turn and the search starts from its node when it ends. Falls back to a free
    /// start when that node is not near the CU path or does not reach it then.
    pub fn plan_from(
        scene: &Scene,
        cu: &(impl CuPath + ?Sized),
        start: Option<&GaitStart>,
    ) -> Gait {
        let geo = Geometry::from_scene(scene);
        let mut gait = Gait {
            spacing_m: geo.d,
            phases: Vec::new(),
            swaps: Vec::new(),
            violations: Vec::new(),
        };
        if cu.is_empty() {
            return gait;
        }
        let search = Search::new(&geo, cu);
        let t_end = cu.t_s(cu.len() - 1);
        // A rotation to finish first: the search starts where and when it ends.
        let turning = start
            .and_then(|g| g.turning.clone())
            .filter(|r| r.t1_s > 0.0 && r.t1_s < t_end);
        let k0 = turning
            .as_ref()
            .map_or(0, |r| search.decision_at_or_after(r.t1_s));
        let given = start.map(|g| ((g.anchor.0 as i64, g.anchor.1 as i64), g.q1_rad));
        let result = search.run(given, k0);
        // Keep the rotation only when the search did start from its end node.
        let turning = turning.filter(|_| {
            result.as_ref().is_some_and(|(st, _)| {
                let e = &search.edges[st.edge];
                given.is_some_and(|(a, q1)| {
                    e.ends()[st.end] == a && wrap_angle(e.angle_from(st.end) - q1).abs() < 1e-6
                })
            })
        });
        let result = match (&turning, k0) {
            (None, k) if k > 0 => search.run(given, 0),
            _ => result,
        };
        match result {
            None => {
                let p0 = cu.p(0);
                let mut v = Track::new(
                    "gait",
                    "no pair of present anchors near the CU path (distance to the grid)",
                    0.0,
                    true,
                    "m",
                    false,
                );
                v.subject = "CU";
                v.see(0.0, f64::INFINITY, [p0[0], p0[1], 0.0]);
                gait.violations.extend(v.violation());
                gait.phases.push(GaitPhase::hold(0.0, t_end, (0, 0), 0.0));
                return gait;
            }
            Some((start, steps)) => {
                let edge = &search.edges[start.edge];
                let mut gripped = edge.ends()[start.end];
                let mut q1 = edge.angle_from(start.end);
                // Continue the given bar angle itself (not only modulo a turn).
                if let Some((a, qg)) = given {
                    if a == gripped && wrap_angle(q1 - qg).abs() < 1e-6 {
                        q1 = qg;
                    }
                }
                let mut t_now = 0.0;
                if let Some(r) = &turning {
                    gait.phases.push(r.clone());
                    t_now = r.t1_s;
                }
                for st in steps {
                    let t_start = search.decision_t(st.k);
                    if t_start > t_now {
                        gait.phases
                            .push(GaitPhase::hold(t_now, t_start, to_anchor(gripped), q1));
                    }
                    if st.pivot != gripped {
                        gait.swaps.push(SwapEvent {
                            t_s: t_start,
                            from: to_anchor(gripped),
                            to: to_anchor(st.pivot),
                        });
                        gripped = st.pivot;
                        q1 = wrap_angle(q1 + PI);
                    }
                    let duration = geo.rotation_s(st.delta);
                    gait.phases.push(GaitPhase::rotation(
                        t_start,
                        duration,
                        to_anchor(gripped),
                        q1,
                        q1 + st.delta,
                    ));
                    q1 += st.delta;
                    t_now = t_start + duration;
                }
                gait.phases.push(GaitPhase::hold(
                    t_now,
                    t_now.max(t_end),
                    to_anchor(gripped),
                    q1,
                ));
            }
        }
        gait.check(scene, cu);
        gait
    }

    /// The phase that holds `t` (the last one after the end).
    #[inline]
    pub fn phase_at(&self, t_s: f64) -> &GaitPhase {
        let k = self.phases.partition_point(|p| p.t1_s < t_s);
        &self.phases[k.min(self.phases.len() - 1)]
    }

    /// Joints at `t` for the CU at `p` with velocity `v` and acceleration `a`
    /// (the arm follows from inverse kinematics, with exact rates).
    pub fn joints_at(&self, t_s: f64, p: [f64; 2], v: [f64; 2], a: [f64; 2]) -> JointState {
        let phase = self.phase_at(t_s);
        let bar = phase.bar(t_s);
        let (s1, c1) = bar[0].sin_cos();
        let arm = self.arm_state(phase, bar, (s1, c1), p, v, a);
        let half = 0.5 * self.spacing_m;
        let w = [
            p[0] - (arm.anchor_xy[0] + half * c1),
            p[1] - (arm.anchor_xy[1] + half * s1),
        ];
        let mut j = arm.state;
        j.q[1] = wrap_angle(w[1].atan2(w[0]) - bar[0]);
        j.t_s = t_s;
        j
    }

    /// The joints from the bar's state `(q1, q̇1, q̈1)` and its sine and cosine; the
    /// arm angle `q2` itself is left 0 (its rates are exact): the limit check needs
    /// no `atan2`.
    #[inline]
    fn arm_state(
        &self,
        phase: &GaitPhase,
        bar: [f64; 3],
        (s1, c1): (f64, f64),
        p: [f64; 2],
        v: [f64; 2],
        a: [f64; 2],
    ) -> ArmState {
        let [q1, q1d, q1dd] = bar;
        let half = 0.5 * self.spacing_m;
        let anchor_xy = [
            phase.anchor.0 as f64 * self.spacing_m,
            phase.anchor.1 as f64 * self.spacing_m,
        ];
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
                anchor: phase.anchor,
            },
        }
    }

    /// Check every sample against the joint limits.
    fn check(&mut self, scene: &Scene, cu: &(impl CuPath + ?Sized)) {
        let c = &scene.crawler;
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
            let j = self
                .arm_state(phase, bar, sc, cu.p(i), cu.v(i), cu.a(i))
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

/// Resolution of the CU path for the gait search, s.
const FINE_S: f64 = 0.01;
/// Fine steps per decision step (the search decides every 50 ms).
const DECIDE_EVERY: usize = 5;
/// Rotations may start every this many decision steps (every 100 ms).
const ROTATE_EVERY: usize = 2;
/// Fine steps between checks of the winch's distance during a rotation (20 ms; the final sample check is exact).
const TURN_CHECK_EVERY: usize = 2;

/// A node of the gait: the bar along the grid edge from anchor `a` in direction
/// `k` (0: +x, 1: +y), its midpoint at the edge's middle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Edge {
    a: (i64, i64),
    k: i64,
}

impl Edge {
    fn ends(&self) -> [(i64, i64); 2] {
        let (dx, dy) = dir(self.k);
        [self.a, (self.a.0 + dx, self.a.1 + dy)]
    }
    /// Bar angle when gripping end `e` (pointing at the other end).
    fn angle_from(&self, e: usize) -> f64 {
        (self.k + 2 * e as i64) as f64 * FRAC_PI_2
    }
    fn midpoint(&self, d: f64) -> [f64; 2] {
        let (dx, dy) = dir(self.k);
        [
            (self.a.0 as f64 + 0.5 * dx as f64) * d,
            (self.a.1 as f64 + 0.5 * dy as f64) * d,
        ]
    }
    /// The edge from anchor `x` in grid direction `k` (any integer).
    fn from_anchor(x: (i64, i64), k: i64) -> (Edge, usize) {
        let k = k.rem_euclid(4);
        if k < 2 {
            (Edge { a: x, k }, 0)
        } else {
            let (dx, dy) = dir(k);
            (
                Edge {
                    a: (x.0 + dx, x.1 + dy),
                    k: k - 2,
                },
                1,
            )
        }
    }
}

/// A search state: at rest at `edge`, gripping end `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct State {
    edge: usize,
    end: usize,
}

/// A rotation of the gait found by the search.
#[derive(Clone, Copy, Debug)]
struct Step {
    /// Decision step at which it starts.
    k: usize,
    pivot: (i64, i64),
    delta: f64,
}

/// How a label was reached: previous decision step, previous state index, and the
/// rotation if any (pivot end, index into [`DELTAS`]).
type Back = (usize, usize, Option<(usize, usize)>);

/// Where a rotation leads: (edge index, gripped end), per (edge, pivot end, delta).
type Neighbours = Vec<[[Option<(usize, usize)>; 4]; 2]>;

/// Best way found to a state, and how. Ranked by `deficit` (the integral over time
/// of how far the winch is outside the arm's range, m·s: zero for a sound gait),
/// then `slack` (the worst arm slack, clipped at the margin), then `cost`.
#[derive(Clone, Copy, Debug)]
struct Label {
    deficit: f64,
    slack: f64,
    cost: u32,
    back: Option<Back>,
}

impl Label {
    const NONE: Label = Label {
        deficit: f64::INFINITY,
        slack: f64::NEG_INFINITY,
        cost: u32::MAX,
        back: None,
    };
    fn reached(&self) -> bool {
        self.deficit < f64::INFINITY
    }
    fn better_than(&self, o: &Label) -> bool {
        if (self.deficit - o.deficit).abs() > 1e-9 {
            return self.deficit < o.deficit;
        }
        self.slack > o.slack + 1e-12 || (self.slack >= o.slack - 1e-12 && self.cost < o.cost)
    }
}

/// Rotations are expanded only from the best this many states at each step (a beam).
const BEAM: usize = 6;

/// The four rotations a bar can make about one anchor.
const DELTAS: [f64; 4] = [FRAC_PI_2, -FRAC_PI_2, PI, -PI];

/// The gait search: a dynamic programme over (decision time, node, gripped end).
/// It minimises the time integral of the winch's distance outside the arm's
/// range, then maximises the worst arm slack along the whole move, clipped at the
/// scene's margin (above the margin every gait is as good), then minimises the
/// number of rotations (2 each) and swaps (1 each).
struct Search<'g> {
    geo: &'g Geometry,
    /// The actual spacing of the resampled path (about [`FINE_S`]), s.
    step: f64,
    /// The CU path every [`FINE_S`].
    t: Vec<f64>,
    p: Vec<[f64; 2]>,
    edges: Vec<Edge>,
    /// Per edge: worst hold slack over each decision interval (empty: too far from the path).
    hold: Vec<Vec<f64>>,
    /// Per edge: hold slack at every fine step (empty: too far from the path).
    hold_fine: Vec<Vec<f64>>,
    /// Per (start direction 0..4, delta index): midpoint offsets from the pivot at each fine step.
    arcs: Vec<Vec<[f64; 2]>>,
}

impl<'g> Search<'g> {
    fn new(geo: &'g Geometry, cu: &(impl CuPath + ?Sized)) -> Search<'g> {
        let n = cu.len();
        let dt = if n > 1 { cu.t_s(1) - cu.t_s(0) } else { FINE_S };
        let stride = ((FINE_S / dt).round() as usize).max(1);
        let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        let t: Vec<f64> = idx.iter().map(|&i| cu.t_s(i)).collect();
        let p: Vec<[f64; 2]> = idx.iter().map(|&i| cu.p(i)).collect();
        let step = if t.len() > 1 { t[1] - t[0] } else { FINE_S };
        // Edges whose midpoint comes within reach of the path's bounding box.
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in &p {
            for a in 0..2 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
        }
        let reach = geo.arm_max + 0.5 * geo.d;
        let mut edges = Vec::new();
        for j in 0..geo.ny {
            for i in 0..geo.nx {
                for k in 0..2 {
                    let e = Edge { a: (i, j), k };
                    let [a, b] = e.ends();
                    let m = e.midpoint(geo.d);
                    let near = (0..2).all(|ax| m[ax] >= lo[ax] - reach && m[ax] <= hi[ax] + reach);
                    if near && geo.present(a) && geo.present(b) {
                        edges.push(e);
                    }
                }
            }
        }
        let n_dec = (t.len() - 1).div_ceil(DECIDE_EVERY);
        let hold_fine: Vec<Vec<f64>> = edges
            .iter()
            .map(|e| {
                let m = e.midpoint(geo.d);
                let slack: Vec<f64> = p
                    .iter()
                    .map(|q| geo.arm_slack(norm2(q[0] - m[0], q[1] - m[1])))
                    .collect();
                if slack.iter().all(|&s| s < -geo.d) {
                    Vec::new()
                } else {
                    slack
                }
            })
            .collect();
        let hold = hold_fine
            .iter()
            .map(|slack| {
                if slack.is_empty() {
                    return Vec::new();
                }
                (0..=n_dec)
                    .map(|k| {
                        let a = k * DECIDE_EVERY;
                        let b = ((k + 1) * DECIDE_EVERY).min(slack.len() - 1);
                        slack[a.min(b)..=b]
                            .iter()
                            .cloned()
                            .fold(f64::INFINITY, f64::min)
                    })
                    .collect()
            })
            .collect();
        let mut arcs = Vec::with_capacity(16);
        for dir0 in 0..4 {
            for delta in DELTAS {
                let duration = geo.rotation_s(delta);
                let theta0 = dir0 as f64 * FRAC_PI_2;
                let rot = GaitPhase::rotation(0.0, duration, (0, 0), theta0, theta0 + delta);
                let steps = (duration / step).ceil() as usize;
                arcs.push(
                    (0..=steps)
                        .map(|j| {
                            let q1 = rot.bar((j as f64 * step).min(duration))[0];
                            [0.5 * geo.d * q1.cos(), 0.5 * geo.d * q1.sin()]
                        })
                        .collect(),
                );
            }
        }
        Search {
            geo,
            step,
            t,
            p,
            edges,
            hold,
            hold_fine,
            arcs,
        }
    }

    fn decision_t(&self, k: usize) -> f64 {
        self.t[(k * DECIDE_EVERY).min(self.t.len() - 1)]
    }

    fn edge_index(&self, e: &Edge) -> Option<usize> {
        self.edges.iter().position(|x| x == e)
    }

    /// The best gait: its start state and rotations, or None when no node is near.
    /// The first decision step at or after `t_s`.
    fn decision_at_or_after(&self, t_s: f64) -> usize {
        let n_dec = (self.t.len() - 1).div_ceil(DECIDE_EVERY);
        (0..=n_dec)
            .find(|&k| self.decision_t(k) >= t_s - 1e-9)
            .unwrap_or(n_dec)
    }

    /// The search; with `start`, from that node only, from decision step `k0`.
    fn run(&self, start: Option<((i64, i64), f64)>, k0: usize) -> Option<(State, Vec<Step>)> {
        let geo = self.geo;
        let n_edges = self.edges.len();
        if n_edges == 0 {
            return None;
        }
        let n_dec = (self.t.len() - 1).div_ceil(DECIDE_EVERY);
        let n_states = 2 * n_edges;
        let mut labels = vec![Label::NONE; (n_dec + 1) * n_states];
        // Neighbours: per (edge, pivot end, delta) → (new edge index, new end).
        let neighbours: Neighbours = self
            .edges
            .iter()
            .map(|e| {
                std::array::from_fn(|end| {
                    std::array::from_fn(|di| {
                        let x = e.ends()[end];
                        let dk = (DELTAS[di] / FRAC_PI_2).round() as i64;
                        let k_now = e.k + 2 * end as i64;
                        let (ne, nend) = Edge::from_anchor(x, k_now + dk);
                        self.edge_index(&ne).map(|i| (i, nend))
                    })
                })
            })
            .collect();
        // Start at nodes that reach the start (all near ones if none does).
        let any_reaches = self
            .hold_fine
            .iter()
            .any(|h| h.first().is_some_and(|&s| s >= 0.0));
        // A given start: only the node the crawler is on (gripping `a`, bar at `q1`).
        let given = start.and_then(|(a, q1)| {
            (0..self.edges.len())
                .flat_map(|ei| (0..2).map(move |end| (ei, end)))
                .find(|&(ei, end)| {
                    let e = &self.edges[ei];
                    // A node that does not reach the CU now is no start (the
                    // previous gait left the crawler out of range): start afresh.
                    !self.hold[ei].is_empty()
                        && self.hold_fine[ei]
                            .get(
                                (k0 * DECIDE_EVERY).min(self.hold_fine[ei].len().saturating_sub(1)),
                            )
                            .is_some_and(|&h| h >= 0.0)
                        && e.ends()[end] == a
                        && wrap_angle(e.angle_from(end) - q1).abs() < 1e-6
                })
        });
        for (ei, h) in self.hold.iter().enumerate() {
            if h.is_empty() || (given.is_none() && any_reaches && self.hold_fine[ei][0] < 0.0) {
                continue;
            }
            if given.is_none() && k0 > 0 {
                continue; // only a given start can begin late
            }
            let k0 = k0.min(h.len() - 1);
            for end in 0..2 {
                if given.is_some_and(|g| g != (ei, end)) {
                    continue;
                }
                labels[k0 * n_states + 2 * ei + end] = Label {
                    deficit: (-h[k0]).max(0.0) * self.step,
                    slack: h[k0].min(geo.margin),
                    cost: 0,
                    back: None,
                };
            }
        }
        let relax = |labels: &mut Vec<Label>, at: usize, cand: Label| {
            if cand.better_than(&labels[at]) {
                labels[at] = cand;
            }
        };
        // Per edge, the first decision step at or after k whose hold loses the margin:
        // a rotation is only worth considering when that comes within one long
        // rotation (and a little) of now.
        let lead =
            ((geo.rotation_s(PI) + 0.25) / (DECIDE_EVERY as f64 * self.step)).ceil() as usize;
        let next_bad: Vec<Vec<usize>> = self
            .hold
            .iter()
            .map(|h| {
                let mut nb = vec![usize::MAX; h.len()];
                let mut next = usize::MAX;
                for k in (0..h.len()).rev() {
                    if h[k] < geo.margin {
                        next = k;
                    }
                    nb[k] = next;
                }
                nb
            })
            .collect();
        for k in k0.min(n_dec)..n_dec {
            // Rotations are expanded from states where the crawler can be now (the
            // winch within the arm's range) and whose hold loses its margin soon, and
            // from the best state (so a crawler the CU has outrun can catch up).
            let mut ranked: Vec<usize> = (0..n_states)
                .filter(|&si| labels[k * n_states + si].reached())
                .collect();
            // A total order close to `better_than` (without its tolerances).
            let order = |a: &usize, b: &usize| {
                let (la, lb) = (&labels[k * n_states + *a], &labels[k * n_states + *b]);
                la.deficit
                    .total_cmp(&lb.deficit)
                    .then(lb.slack.total_cmp(&la.slack))
                    .then(la.cost.cmp(&lb.cost))
            };
            if ranked.len() > BEAM {
                ranked.select_nth_unstable_by(BEAM - 1, order);
                ranked.truncate(BEAM);
            }
            ranked.sort_by(order);
            let best_here = ranked.first().copied();
            for si in 0..n_states {
                let cur = labels[k * n_states + si];
                if !cur.reached() {
                    continue;
                }
                let (ei, end) = (si / 2, si % 2);
                let h = &self.hold[ei];
                if h.is_empty() {
                    continue;
                }
                // Hold one decision step.
                relax(
                    &mut labels,
                    (k + 1) * n_states + si,
                    Label {
                        deficit: cur.deficit
                            + (-h[k + 1]).max(0.0) * DECIDE_EVERY as f64 * self.step,
                        slack: cur.slack.min(h[k + 1]).min(geo.margin),
                        cost: cur.cost,
                        back: Some((k, si, None)),
                    },
                );
                let soon_bad = next_bad[ei][k].saturating_sub(k) <= lead;
                let here_ok = h[k] >= 0.0 && soon_bad && ranked.contains(&si);
                if k % ROTATE_EVERY != 0 || !(here_ok || best_here == Some(si)) {
                    continue;
                }
                // Rotate about either end.
                for pivot_end in 0..2 {
                    let x = self.edges[ei].ends()[pivot_end];
                    let x_m = geo.xy(x);
                    let dir0 = (self.edges[ei].k + 2 * pivot_end as i64).rem_euclid(4) as usize;
                    for di in 0..4 {
                        let Some((nei, nend)) = neighbours[ei][pivot_end][di] else {
                            continue;
                        };
                        if self.hold[nei].is_empty() {
                            continue;
                        }
                        let f0 = k * DECIDE_EVERY;
                        let arc = &self.arcs[dir0 * 4 + di];
                        let ke = (f0 + arc.len() - 1).div_ceil(DECIDE_EVERY);
                        if ke > n_dec {
                            continue;
                        }
                        let mut turning = f64::INFINITY;
                        let mut deficit = 0.0;
                        let mut j = 0;
                        while j < arc.len() && f0 + j < self.p.len() {
                            let q = self.p[f0 + j];
                            let m = [x_m[0] + arc[j][0], x_m[1] + arc[j][1]];
                            let sl = geo.arm_slack(norm2(q[0] - m[0], q[1] - m[1]));
                            turning = turning.min(sl);
                            deficit += (-sl).max(0.0) * TURN_CHECK_EVERY as f64 * self.step;
                            j += TURN_CHECK_EVERY;
                        }
                        // At rest on the new node from the rotation's end to step ke.
                        let fine = &self.hold_fine[nei];
                        let (f_end, f_ke) = (
                            (f0 + arc.len() - 1).min(fine.len() - 1),
                            (ke * DECIDE_EVERY).min(fine.len() - 1),
                        );
                        for &sl in &fine[f_end..=f_ke] {
                            turning = turning.min(sl);
                            deficit += (-sl).max(0.0) * self.step;
                        }
                        let swap = u32::from(pivot_end != end);
                        let slack = cur
                            .slack
                            .min(turning)
                            .min(self.hold[nei][ke])
                            .min(geo.margin);
                        relax(
                            &mut labels,
                            ke * n_states + 2 * nei + nend,
                            Label {
                                deficit: cur.deficit
                                    + deficit
                                    + (-self.hold[nei][ke]).max(0.0) * self.step,
                                slack,
                                cost: cur.cost + 2 + swap,
                                back: Some((k, si, Some((pivot_end, di)))),
                            },
                        );
                    }
                }
            }
        }
        // The best final state, then back to the start.
        let (mut si, _) = (0..n_states)
            .map(|si| (si, labels[n_dec * n_states + si]))
            .filter(|(_, l)| l.reached())
            .fold(None::<(usize, Label)>, |best, (si, l)| match best {
                Some((_, b)) if !l.better_than(&b) => best,
                _ => Some((si, l)),
            })?;
        let mut k = n_dec;
        let mut steps = Vec::new();
        while let Some((pk, psi, rot)) = labels[k * n_states + si].back {
            if let Some((pivot_end, di)) = rot {
                steps.push(Step {
                    k: pk,
                    pivot: self.edges[psi / 2].ends()[pivot_end],
                    delta: DELTAS[di],
                });
            }
            k = pk;
            si = psi;
        }
        steps.reverse();
        Some((
            State {
                edge: si / 2,
                end: si % 2,
            },
            steps,
        ))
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
