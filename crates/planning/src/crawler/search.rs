//! The gait search: a dynamic programme over (decision time, node, gripped end).
//!
//! How it works: the CU path is resampled every [`FINE_S`]; for every node
//! near it the arm's slack while holding there is known at every fine step
//! (`hold_fine`) and, at its worst, over every decision interval of 50 ms
//! (`hold`). Each state (node, gripped end) at each decision step keeps its
//! best label ([`super::dp`]): it minimises the time integral of the winch's
//! distance outside the arm's range, then maximises the worst arm slack along
//! the whole move, clipped at the scene's margin (above the margin every gait
//! is as good), then minimises the number of rotations (2 each) and swaps (1
//! each).
//! From each state the crawler may hold one decision step or, every 100 ms,
//! rotate the bar about either end by ±90° or 180° to a neighbouring node; a
//! rotation is expanded only from the best few states (a beam) whose hold is
//! about to lose its margin, and from the best state. The best final state
//! leads back to the start and the rotations on the way.

use super::arcs::{kept_arcs, Arcs};
use super::dp::{Dp, BYTES_PER_STATE_STEP};
use super::gait::CuPath;
use super::grid::{Edge, Geometry};
use super::kinematics::wrap_angle;
use crate::norm2;
use acroboter_inputs::{Budget, BudgetError};
use std::f64::consts::{FRAC_PI_2, PI};

/// Resolution of the CU path for the gait search, s.
const FINE_S: f64 = 0.01;
/// Fine steps per decision step (the search decides every 50 ms).
pub(super) const DECIDE_EVERY: usize = 5;
/// Rotations may start every this many decision steps (every 100 ms).
pub(super) const ROTATE_EVERY: usize = 2;
/// Fine steps between checks of the winch's distance during a rotation (20 ms; the final sample check is exact).
const TURN_CHECK_EVERY: usize = 2;
// A rotation starts on a checked point (the checks keep the points apart).
const _: () = assert!((DECIDE_EVERY * ROTATE_EVERY).is_multiple_of(TURN_CHECK_EVERY));
/// Rotations are expanded only from the best this many states at each step (a beam).
pub(super) const BEAM: usize = 6;
/// The four rotations a bar can make about one anchor.
pub(super) const DELTAS: [f64; 4] = [FRAC_PI_2, -FRAC_PI_2, PI, -PI];

/// A search state: at rest at `edge`, gripping end `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct State {
    /// Index into [`Search::edges`].
    pub(super) edge: usize,
    /// The gripped end (0 or 1, as [`Edge::ends`]).
    pub(super) end: usize,
}

/// A rotation of the gait found by the search.
#[derive(Clone, Copy, Debug)]
pub(super) struct Step {
    /// Decision step at which it starts.
    pub(super) k: usize,
    /// The anchor it turns about.
    pub(super) pivot: (i64, i64),
    /// The bar's turn, rad.
    pub(super) delta: f64,
}

/// Where a rotation leads: (edge index, gripped end), per (edge, pivot end, delta).
pub(super) type Neighbours = Vec<[[Option<(usize, usize)>; 4]; 2]>;

/// The search's data over one CU path (see the module notes).
pub(super) struct Search<'g> {
    pub(super) geo: &'g Geometry,
    /// The actual spacing of the resampled path (about [`FINE_S`]), s.
    pub(super) step: f64,
    /// The CU path every [`FINE_S`].
    t: Vec<f64>,
    /// The CU path's x and y (m) at every [`TURN_CHECK_EVERY`]-th fine step,
    /// the points a rotation's check looks at, apart (a loop over them
    /// vectorises).
    checked_m: [Vec<f64>; 2],
    /// The nodes near the path whose two anchors are present.
    pub(super) edges: Vec<Edge>,
    /// Per edge: worst hold slack over each decision interval (empty: too far from the path).
    pub(super) hold: Vec<Vec<f64>>,
    /// Per edge: hold slack at every fine step (empty: too far from the path).
    pub(super) hold_fine: Vec<Vec<f64>>,
    /// Per (start direction 0..4, delta index): midpoint offsets from the
    /// pivot at each fine step, and the checked ones apart (kept per scene).
    pub(super) arcs: std::sync::Arc<Arcs>,
}

/// The CU path every [`FINE_S`] (about): times and positions, the last sample kept.
fn resample(cu: &(impl CuPath + ?Sized)) -> (Vec<f64>, Vec<[f64; 2]>) {
    let n = cu.len();
    let dt = if n > 1 { cu.t_s(1) - cu.t_s(0) } else { FINE_S };
    let stride = ((FINE_S / dt).round() as usize).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    let t = idx.iter().map(|&i| cu.t_s(i)).collect();
    let p = idx.iter().map(|&i| cu.p(i)).collect();
    (t, p)
}

/// The x and y (m) of every [`TURN_CHECK_EVERY`]-th of `pts`, apart: the
/// points a rotation's check looks at, for a loop that vectorises.
pub(super) fn checked_apart(pts: &[[f64; 2]]) -> [Vec<f64>; 2] {
    std::array::from_fn(|axis| {
        pts.iter()
            .step_by(TURN_CHECK_EVERY)
            .map(|q| q[axis])
            .collect()
    })
}

/// The edges of present anchors whose midpoint comes within reach of the
/// bounding box of the path `p`.
fn edges_near(geo: &Geometry, p: &[[f64; 2]]) -> Vec<Edge> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in p {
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
    edges
}

/// The arm's slack holding at `e` at every point of the path whose x and y
/// (m) are `px` and `py` (empty when the path never comes within a grid
/// spacing of the arm's range).
fn hold_slack(geo: &Geometry, e: &Edge, [px, py]: &[Vec<f64>; 2]) -> Vec<f64> {
    let m = e.midpoint(geo.d);
    // A node whose every point is farther than the arm's reach and a grid
    // spacing (by a margin over rounding) is known to be empty without the
    // square roots: its slack is below −d everywhere. Looked at eight points
    // at a time (the loop vectorises); a NaN point is not far.
    let far2 = (geo.arm_max + geo.d) * (geo.arm_max + geo.d) * (1.0 + 1e-9);
    let near = |(cx, cy): (&[f64], &[f64])| {
        cx.iter().zip(cy).fold(false, |near, (x, y)| {
            let (dx, dy) = (x - m[0], y - m[1]);
            let d2 = dx * dx + dy * dy;
            near | (d2 <= far2 || d2.is_nan())
        })
    };
    if geo.arm_min - geo.d < 0.0 && !px.chunks(8).zip(py.chunks(8)).any(near) {
        return Vec::new();
    }
    // `arm_slack` with the lesser of its two sides chosen by a comparison
    // (the same value: both sides are NaN together, and neither is −0).
    let slack: Vec<f64> = px
        .iter()
        .zip(py)
        .map(|(x, y)| {
            let r = norm2(x - m[0], y - m[1]);
            let (above_min, below_max) = (r - geo.arm_min, geo.arm_max - r);
            if above_min < below_max {
                above_min
            } else {
                below_max
            }
        })
        .collect();
    if slack.iter().all(|&s| s < -geo.d) {
        Vec::new()
    } else {
        slack
    }
}

/// The worst of `slack` over each of the `n_dec + 1` decision intervals (a
/// NaN ignored, as `f64::min` would: the comparison keeps the least so far).
fn worst_per_decision(slack: &[f64], n_dec: usize) -> Vec<f64> {
    if slack.is_empty() {
        return Vec::new();
    }
    (0..=n_dec)
        .map(|k| {
            let a = k * DECIDE_EVERY;
            let b = ((k + 1) * DECIDE_EVERY).min(slack.len() - 1);
            slack[a.min(b)..=b]
                .iter()
                .fold(f64::INFINITY, |least, &s| if s < least { s } else { least })
        })
        .collect()
}

impl<'g> Search<'g> {
    /// The search's data for the CU path `cu` (not empty).
    /// Its tables (per edge near the path: the hold slack at every fine step
    /// and per decision step, and for both ends how each decision step's
    /// label was reached) must fit in `budget`.
    pub(super) fn new(
        geo: &'g Geometry,
        cu: &(impl CuPath + ?Sized),
        budget: &Budget,
    ) -> Result<Search<'g>, BudgetError> {
        let (t, p) = resample(cu);
        let step = if t.len() > 1 { t[1] - t[0] } else { FINE_S };
        let edges = edges_near(geo, &p);
        let n_dec = (t.len() - 1).div_ceil(DECIDE_EVERY);
        let per_edge_step = 8 + (8 + 8 + 2 * BYTES_PER_STATE_STEP).div_ceil(DECIDE_EVERY);
        budget.check(
            "crawler gait",
            t.len() as f64 * edges.len() as f64,
            "(fine step, node) pairs",
            per_edge_step,
            "shorten the move or lower the grid near its path",
        )?;
        let path_m: [Vec<f64>; 2] = std::array::from_fn(|axis| p.iter().map(|q| q[axis]).collect());
        let hold_fine: Vec<Vec<f64>> = edges.iter().map(|e| hold_slack(geo, e, &path_m)).collect();
        let hold = hold_fine
            .iter()
            .map(|slack| worst_per_decision(slack, n_dec))
            .collect();
        let arcs = kept_arcs(geo, step, t.len());
        Ok(Search {
            geo,
            step,
            t,
            checked_m: checked_apart(&p),
            edges,
            hold,
            hold_fine,
            arcs,
        })
    }

    /// The number of decision steps (the last one at the path's end).
    pub(super) fn n_dec(&self) -> usize {
        (self.t.len() - 1).div_ceil(DECIDE_EVERY)
    }

    /// The time of decision step `k`, s.
    pub(super) fn decision_t(&self, k: usize) -> f64 {
        self.t[(k * DECIDE_EVERY).min(self.t.len() - 1)]
    }

    fn edge_index(&self, e: &Edge) -> Option<usize> {
        self.edges.iter().position(|x| x == e)
    }

    /// The first decision step at or after `t_s`.
    pub(super) fn decision_at_or_after(&self, t_s: f64) -> usize {
        let n_dec = self.n_dec();
        (0..=n_dec)
            .find(|&k| self.decision_t(k) >= t_s - 1e-9)
            .unwrap_or(n_dec)
    }

    /// The best gait: its start state and rotations, or None when no node is
    /// near. With `start` (gripping anchor `a`, bar at `q1`), from that node
    /// only, from decision step `k0`.
    pub(super) fn run(
        &self,
        start: Option<((i64, i64), f64)>,
        k0: usize,
    ) -> Option<(State, Vec<Step>)> {
        if self.edges.is_empty() {
            return None;
        }
        let mut dp = Dp::new(self);
        dp.seed(start, k0);
        for k in k0.min(self.n_dec())..self.n_dec() {
            dp.expand(k);
        }
        dp.best()
    }

    /// Per (edge, pivot end, delta): the edge and gripped end a rotation leads to.
    pub(super) fn neighbours(&self) -> Neighbours {
        self.edges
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
            .collect()
    }

    /// Per edge and decision step: the first step at or after it whose hold
    /// loses the margin (`usize::MAX`: none).
    pub(super) fn next_bad(&self) -> Vec<Vec<usize>> {
        self.hold
            .iter()
            .map(|h| {
                let mut nb = vec![usize::MAX; h.len()];
                let mut next = usize::MAX;
                for k in (0..h.len()).rev() {
                    if h[k] < self.geo.margin {
                        next = k;
                    }
                    nb[k] = next;
                }
                nb
            })
            .collect()
    }

    /// The state of the node the crawler is on (gripping `a`, bar at `q1`),
    /// when it is near and reaches the CU at decision step `k0`: a node that
    /// does not (the previous gait left the crawler out of range) is no start.
    pub(super) fn start_state(&self, a: (i64, i64), q1: f64, k0: usize) -> Option<(usize, usize)> {
        (0..self.edges.len())
            .flat_map(|ei| (0..2).map(move |end| (ei, end)))
            .find(|&(ei, end)| {
                let e = &self.edges[ei];
                !self.hold[ei].is_empty()
                    && self.hold_fine[ei]
                        .get((k0 * DECIDE_EVERY).min(self.hold_fine[ei].len().saturating_sub(1)))
                        .is_some_and(|&h| h >= 0.0)
                    && e.ends()[end] == a
                    && wrap_angle(e.angle_from(end) - q1).abs() < 1e-6
            })
    }

    /// The arm's worst slack and its deficit (m·s) while the bar turns about
    /// `x_m` along arc `ai` of [`Search::arcs`] from fine step `f0` (a
    /// multiple of [`TURN_CHECK_EVERY`]), and then rests on edge `nei` up to
    /// decision step `ke`.
    pub(super) fn turn_slack(
        &self,
        x_m: [f64; 2],
        ai: usize,
        f0: usize,
        nei: usize,
        ke: usize,
    ) -> (f64, f64) {
        // The worst slack is the shortest or the longest arm's (the square
        // root and the slack are monotonic, so this is exactly the least
        // slack point by point); a point's deficit is only worked out where
        // the square may be outside the range (else it adds zero).
        let geo = self.geo;
        let (inside_lo, inside_hi) = (
            geo.arm_min * geo.arm_min * (1.0 + 1e-9),
            geo.arm_max * geo.arm_max * (1.0 - 1e-9),
        );
        // The points checked: every TURN_CHECK_EVERY-th of the arc, on the
        // path from f0 (while both last).
        debug_assert_eq!(f0 % TURN_CHECK_EVERY, 0);
        let [ax, ay] = &self.arcs.checked_m[ai];
        let [px, py] = &self.checked_m;
        let from = (f0 / TURN_CHECK_EVERY).min(px.len());
        let n = ax.len().min(px.len() - from);
        let (ax, ay, px, py) = (&ax[..n], &ay[..n], &px[from..][..n], &py[from..][..n]);
        let r2_at = |i: usize| {
            let (dx, dy) = (px[i] - (x_m[0] + ax[i]), py[i] - (x_m[1] + ay[i]));
            dx * dx + dy * dy
        };
        // A point's deficit: zero (or −0) inside the range, where the
        // square root is at least the shortest arm and at most the longest.
        let point_deficit =
            |r2: f64| (-geo.arm_slack(r2.sqrt())).max(0.0) * TURN_CHECK_EVERY as f64 * self.step;
        // Four points at a time: the least and greatest square (a NaN square
        // changes neither, as `min` and `max` ignore it) and, where any of
        // the four may be outside the range, their deficits added in order
        // (the zeros of the points inside change no sum that starts at +0).
        let (mut lo, mut hi) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
        let mut deficit = 0.0;
        let lanes = n - n % 4;
        for i in (0..lanes).step_by(4) {
            let r2: [f64; 4] = std::array::from_fn(|l| r2_at(i + l));
            let mut outside = false;
            for l in 0..4 {
                lo[l] = if r2[l] < lo[l] { r2[l] } else { lo[l] };
                hi[l] = if r2[l] > hi[l] { r2[l] } else { hi[l] };
                outside |= !(r2[l] > inside_lo && r2[l] < inside_hi);
            }
            if outside {
                for r2 in r2 {
                    deficit += point_deficit(r2);
                }
            }
        }
        for i in lanes..n {
            let r2 = r2_at(i);
            lo[0] = if r2 < lo[0] { r2 } else { lo[0] };
            hi[0] = if r2 > hi[0] { r2 } else { hi[0] };
            if !(r2 > inside_lo && r2 < inside_hi) {
                deficit += point_deficit(r2);
            }
        }
        let r2_min = lo.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let r2_max = hi.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        let arc_len = self.arcs.points[ai].len();
        let mut turning = if r2_max >= r2_min {
            geo.arm_slack(r2_min.sqrt())
                .min(geo.arm_slack(r2_max.sqrt()))
        } else {
            f64::INFINITY // no point seen (or none but NaN)
        };
        // At rest on the new node from the rotation's end to step ke.
        let fine = &self.hold_fine[nei];
        let (f_end, f_ke) = (
            (f0 + arc_len - 1).min(fine.len() - 1),
            (ke * DECIDE_EVERY).min(fine.len() - 1),
        );
        for &sl in &fine[f_end..=f_ke] {
            turning = turning.min(sl);
            deficit += (-sl).max(0.0) * self.step;
        }
        (turning, deficit)
    }
}
