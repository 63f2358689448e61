//! The gait: holds at nodes and the bar's rest-to-rest rotations between
//! them, laid out from the search's result; the joints at any time; where a
//! new gait takes over from an old one.
//!
//! How it works: a rotation's bar angle is a C³ rest-to-rest polynomial
//! (degree 7, [`Segment::rest_to_rest`]) from one multiple of π/2 to another;
//! a hold keeps the angle. [`Gait::plan_within`] runs the search (from the node
//! a previous gait left, when there is one), then lays the phases out: a hold
//! until each rotation, a swap of the gripped anchor at rest when the rotation
//! turns about the other end, the rotation, and a final hold. The arm follows
//! from inverse kinematics at any instant ([`Gait::joints_at`]).

use super::grid::Geometry;
use super::kinematics::{arm_state, wrap_angle, Anchor, JointState};
use super::search::{Search, State, Step};
use crate::{Bound, Sample, Segment, Subject, Track, Violation};
use acroboter_inputs::{Budget, BudgetError, Scene};
use serde::Serialize;
use std::f64::consts::PI;

/// Smoothness of the bar's rotations (C³: continuous jerk).
pub(super) const BAR_SMOOTHNESS: usize = 3;

/// A swap of the gripped anchor, at rest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwapEvent {
    /// When, s.
    pub t_s: f64,
    /// The anchor released.
    pub from: Anchor,
    /// The anchor gripped from then on.
    pub to: Anchor,
}

/// One phase of the gait: the bar about `anchor` from `q1_from` to `q1_to` over
/// `[t0, t1]` (a hold when they are equal).
#[derive(Clone, Debug, PartialEq)]
pub struct GaitPhase {
    /// Start, s.
    pub t0_s: f64,
    /// End, s.
    pub t1_s: f64,
    /// The gripped anchor the bar turns about.
    pub anchor: Anchor,
    /// Bar angle `q1` at the start, world frame, rad.
    pub q1_from_rad: f64,
    /// Bar angle `q1` at the end, world frame, rad.
    pub q1_to_rad: f64,
    /// The rotation's polynomial (`None`: a hold).
    profile: Option<Segment>,
}

impl GaitPhase {
    /// The bar held at `q1` about `anchor` over `[t0, t1]`.
    pub(super) fn hold(t0_s: f64, t1_s: f64, anchor: Anchor, q1: f64) -> GaitPhase {
        GaitPhase {
            t0_s,
            t1_s,
            anchor,
            q1_from_rad: q1,
            q1_to_rad: q1,
            profile: None,
        }
    }

    /// A rest-to-rest rotation of the bar about `anchor` from `from` to `to`.
    pub(super) fn rotation(
        t0_s: f64,
        duration_s: f64,
        anchor: Anchor,
        from: f64,
        to: f64,
    ) -> GaitPhase {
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
                let d = seg.eval_axis_upto(t_s, 0, 2);
                [d[0], d[1], d[2]]
            }
        }
    }

    /// Whether the bar turns in this phase (else it is held).
    pub fn is_rotation(&self) -> bool {
        self.profile.is_some()
    }
}

/// The crawler's plan over a CU path.
#[derive(Clone, Debug)]
pub struct Gait {
    /// Grid spacing `d` (the bar's length), m.
    pub spacing_m: f64,
    /// Holds and rotations, in time order, covering the whole path.
    pub phases: Vec<GaitPhase>,
    /// Changes of the gripped anchor, in time order.
    pub swaps: Vec<SwapEvent>,
    /// Joint limits broken, and places where no gait exists.
    pub violations: Vec<Violation>,
}

/// Position, velocity and acceleration of the CU point at sample times
/// (shared by the threads that check a gait in parallel blocks).
pub trait CuPath: Sync {
    /// Number of samples.
    fn len(&self) -> usize;
    /// Whether there are no samples.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Time of sample `i`, s.
    fn t_s(&self, i: usize) -> f64;
    /// CU position at sample `i`, world x and y, m.
    fn p(&self, i: usize) -> [f64; 2];
    /// CU velocity at sample `i`, m/s.
    fn v(&self, i: usize) -> [f64; 2];
    /// CU acceleration at sample `i`, m/s².
    fn a(&self, i: usize) -> [f64; 2];
}

impl CuPath for [Sample] {
    fn len(&self) -> usize {
        <[Sample]>::len(self)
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

/// A grid node's anchor as the gait names it.
fn to_anchor(a: (i64, i64)) -> Anchor {
    (a.0 as u32, a.1 as u32)
}

/// Where a new gait takes the crawler over from a previous one (see
/// [`Gait::plan_within`]): holding `anchor` with the bar at `q1_rad`, or
/// turning towards that node in `turning` (on the new gait's clock).
#[derive(Clone, Debug)]
pub struct GaitStart {
    /// The gripped anchor.
    pub anchor: Anchor,
    /// The bar angle `q1` (at the end of `turning`, if any), world frame, rad.
    pub q1_rad: f64,
    /// The rotation the crawler is in, to finish first.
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

/// A node the crawler is on: the gripped anchor (grid indices) and the bar angle, rad.
type Node = ((i64, i64), f64);

/// The search's answer: the start state and the rotations.
type Found = (State, Vec<Step>);

/// Run the search for a crawler that `start` places (a free start when None):
/// a rotation to finish first (kept only when the search did start from its end
/// node) and the result; falls back to a start at time 0 when none from the
/// rotation's end is found.
fn search_from(
    search: &Search,
    start: Option<&GaitStart>,
    given: Option<Node>,
    t_end: f64,
) -> (Option<GaitPhase>, Option<Found>) {
    // A rotation to finish first: the search starts where and when it ends.
    let turning = start
        .and_then(|g| g.turning.clone())
        .filter(|r| r.t1_s > 0.0 && r.t1_s < t_end);
    let k0 = turning
        .as_ref()
        .map_or(0, |r| search.decision_at_or_after(r.t1_s));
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
    (turning, result)
}

impl Gait {
    /// Plan the gait for the CU path given by `cu` (at the plan's sample times).
    pub fn plan(scene: &Scene, cu: &(impl CuPath + ?Sized)) -> Result<Gait, BudgetError> {
        Gait::plan_within(scene, cu, None, &Budget::DEFAULT)
    }

    /// [`Gait::plan`] for a crawler that takes over where `start` says, as a
    /// previous gait left it (a session switching plans): the search starts from
    /// that node only, so the joints are continuous at the switch; a crawler
    /// caught mid-rotation (`start.turning`, on the new clock) first finishes the
    /// turn and the search starts from its node when it ends. Falls back to a free
    /// start when that node is not near the CU path or does not reach it then.
    /// The search's tables must fit in `budget` (checked before they are made).
    pub fn plan_within(
        scene: &Scene,
        cu: &(impl CuPath + ?Sized),
        start: Option<&GaitStart>,
        budget: &Budget,
    ) -> Result<Gait, BudgetError> {
        let (mut gait, follows) = Gait::phases_from(scene, cu, start, budget)?;
        if follows {
            gait.check(scene, cu);
        }
        Ok(gait)
    }

    /// [`Gait::plan_within`] without the joint-limit check: the gait and
    /// whether its phases follow the CU path (false: no node near it, the
    /// violation said so), so that a [`GaitCheck`](super::GaitCheck) can check
    /// it at other times than `cu`'s.
    pub fn phases_from(
        scene: &Scene,
        cu: &(impl CuPath + ?Sized),
        start: Option<&GaitStart>,
        budget: &Budget,
    ) -> Result<(Gait, bool), BudgetError> {
        let geo = Geometry::from_scene(scene);
        let mut gait = Gait {
            spacing_m: geo.d,
            phases: Vec::new(),
            swaps: Vec::new(),
            violations: Vec::new(),
        };
        if cu.is_empty() {
            return Ok((gait, false));
        }
        let search = Search::new(&geo, cu, budget)?;
        let t_end = cu.t_s(cu.len() - 1);
        let given = start.map(|g| ((g.anchor.0 as i64, g.anchor.1 as i64), g.q1_rad));
        match search_from(&search, start, given, t_end) {
            (_, None) => {
                gait.no_node_near(cu.p(0), t_end);
                Ok((gait, false))
            }
            (turning, Some((first, steps))) => {
                gait.lay_out(&search, (first, steps), given, turning, t_end);
                Ok((gait, true))
            }
        }
    }

    /// No gait: the violation (at the CU's start `p0`) and a hold at the origin.
    fn no_node_near(&mut self, p0: [f64; 2], t_end: f64) {
        let mut v = Track::new(
            "gait",
            "no pair of present anchors near the CU path (distance to the grid)",
            0.0,
            Bound::Max,
            "m",
            false,
        )
        .of(Subject::Cu);
        v.see(0.0, f64::INFINITY, [p0[0], p0[1], 0.0]);
        self.violations.extend(v.violation());
        self.phases.push(GaitPhase::hold(0.0, t_end, (0, 0), 0.0));
    }

    /// The phases and swaps of the search's answer: the rotation to finish
    /// first, then a hold until each rotation (a swap before it when it turns
    /// about the other end), and a final hold to `t_end`.
    fn lay_out(
        &mut self,
        search: &Search,
        (first, steps): Found,
        given: Option<Node>,
        turning: Option<GaitPhase>,
        t_end: f64,
    ) {
        let edge = &search.edges[first.edge];
        let mut gripped = edge.ends()[first.end];
        let mut q1 = edge.angle_from(first.end);
        // Continue the given bar angle itself (not only modulo a turn).
        if let Some((a, qg)) = given {
            if a == gripped && wrap_angle(q1 - qg).abs() < 1e-6 {
                q1 = qg;
            }
        }
        let mut t_now = 0.0;
        if let Some(r) = turning {
            t_now = r.t1_s;
            self.phases.push(r);
        }
        for st in steps {
            let t_start = search.decision_t(st.k);
            if t_start > t_now {
                self.phases
                    .push(GaitPhase::hold(t_now, t_start, to_anchor(gripped), q1));
            }
            if st.pivot != gripped {
                self.swaps.push(SwapEvent {
                    t_s: t_start,
                    from: to_anchor(gripped),
                    to: to_anchor(st.pivot),
                });
                gripped = st.pivot;
                q1 = wrap_angle(q1 + PI);
            }
            let duration = search.geo.rotation_s(st.delta);
            self.phases.push(GaitPhase::rotation(
                t_start,
                duration,
                to_anchor(gripped),
                q1,
                q1 + st.delta,
            ));
            q1 += st.delta;
            t_now = t_start + duration;
        }
        self.phases.push(GaitPhase::hold(
            t_now,
            t_now.max(t_end),
            to_anchor(gripped),
            q1,
        ));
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
        let arm = arm_state(self.spacing_m, phase.anchor, bar, (s1, c1), p, v, a);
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
}
