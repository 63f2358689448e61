//! The gait search: a dynamic programme over (decision time, node, gripped end).
//!
//! How it works: the CU path is resampled every [`FINE_S`]; for every node
//! near it the arm's slack while holding there is known at every fine step
//! (`hold_fine`) and, at its worst, over every decision interval of 50 ms
//! (`hold`). Each state (node, gripped end) at each decision step keeps its
//! best [`Label`]: it minimises the time integral of the winch's distance
//! outside the arm's range, then maximises the worst arm slack along the whole
//! move, clipped at the scene's margin (above the margin every gait is as
//! good), then minimises the number of rotations (2 each) and swaps (1 each).
//! From each state the crawler may hold one decision step or, every 100 ms,
//! rotate the bar about either end by ±90° or 180° to a neighbouring node; a
//! rotation is expanded only from the best few states (a beam) whose hold is
//! about to lose its margin, and from the best state. The best final state
//! leads back to the start and the rotations on the way.

use super::arcs::{kept_arcs, Arcs};
use super::gait::CuPath;
use super::grid::{Edge, Geometry};
use super::kinematics::wrap_angle;
use crate::inputs::{Budget, BudgetError};
use crate::planning::norm2;
use std::f64::consts::{FRAC_PI_2, PI};

/// Resolution of the CU path for the gait search, s.
const FINE_S: f64 = 0.01;
/// Fine steps per decision step (the search decides every 50 ms).
const DECIDE_EVERY: usize = 5;
/// Rotations may start every this many decision steps (every 100 ms).
const ROTATE_EVERY: usize = 2;
/// Fine steps between checks of the winch's distance during a rotation (20 ms; the final sample check is exact).
const TURN_CHECK_EVERY: usize = 2;
/// Rotations are expanded only from the best this many states at each step (a beam).
const BEAM: usize = 6;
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

/// The search's data over one CU path (see the module notes).
pub(super) struct Search<'g> {
    pub(super) geo: &'g Geometry,
    /// The actual spacing of the resampled path (about [`FINE_S`]), s.
    step: f64,
    /// The CU path every [`FINE_S`].
    t: Vec<f64>,
    p: Vec<[f64; 2]>,
    /// The nodes near the path whose two anchors are present.
    pub(super) edges: Vec<Edge>,
    /// Per edge: worst hold slack over each decision interval (empty: too far from the path).
    hold: Vec<Vec<f64>>,
    /// Per edge: hold slack at every fine step (empty: too far from the path).
    hold_fine: Vec<Vec<f64>>,
    /// Per (start direction 0..4, delta index): midpoint offsets from the pivot at each fine step.
    arcs: std::sync::Arc<Arcs>,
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

/// The arm's slack holding at `e` at every point of `p` (empty when the path
/// never comes within a grid spacing of the arm's range).
fn hold_slack(geo: &Geometry, e: &Edge, p: &[[f64; 2]]) -> Vec<f64> {
    let m = e.midpoint(geo.d);
    // A node whose every point is farther than the arm's reach and a grid
    // spacing (by a margin over rounding) is known to be empty without the
    // square roots: its slack is below −d everywhere.
    let far2 = (geo.arm_max + geo.d) * (geo.arm_max + geo.d) * (1.0 + 1e-9);
    if geo.arm_min - geo.d < 0.0
        && p.iter().all(|q| {
            let (dx, dy) = (q[0] - m[0], q[1] - m[1]);
            dx * dx + dy * dy > far2
        })
    {
        return Vec::new();
    }
    let slack: Vec<f64> = p
        .iter()
        .map(|q| geo.arm_slack(norm2(q[0] - m[0], q[1] - m[1])))
        .collect();
    if slack.iter().all(|&s| s < -geo.d) {
        Vec::new()
    } else {
        slack
    }
}

/// The worst of `slack` over each of the `n_dec + 1` decision intervals.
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
                .cloned()
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

impl<'g> Search<'g> {
    /// The search's data for the CU path `cu` (not empty).
    /// Its tables (per edge near the path: the hold slack at every fine step
    /// and per decision step, the labels of both ends) must fit in `budget`.
    pub(super) fn new(
        geo: &'g Geometry,
        cu: &(impl CuPath + ?Sized),
        budget: &Budget,
    ) -> Result<Search<'g>, BudgetError> {
        let (t, p) = resample(cu);
        let step = if t.len() > 1 { t[1] - t[0] } else { FINE_S };
        let edges = edges_near(geo, &p);
        let n_dec = (t.len() - 1).div_ceil(DECIDE_EVERY);
        let per_edge_step = 8 + (8 + 8 + 2 * std::mem::size_of::<Label>()).div_ceil(DECIDE_EVERY);
        budget.check(
            "crawler gait",
            t.len() as f64 * edges.len() as f64,
            "(fine step, node) pairs",
            per_edge_step,
            "shorten the move or lower the grid near its path",
        )?;
        let hold_fine: Vec<Vec<f64>> = edges.iter().map(|e| hold_slack(geo, e, &p)).collect();
        let hold = hold_fine
            .iter()
            .map(|slack| worst_per_decision(slack, n_dec))
            .collect();
        let arcs = kept_arcs(geo, step, t.len());
        Ok(Search {
            geo,
            step,
            t,
            p,
            edges,
            hold,
            hold_fine,
            arcs,
        })
    }

    /// The number of decision steps (the last one at the path's end).
    fn n_dec(&self) -> usize {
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
        for k in k0.min(dp.n_dec)..dp.n_dec {
            dp.expand(k);
        }
        dp.best()
    }

    /// Per (edge, pivot end, delta): the edge and gripped end a rotation leads to.
    fn neighbours(&self) -> Neighbours {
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
    fn next_bad(&self) -> Vec<Vec<usize>> {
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
    fn start_state(&self, a: (i64, i64), q1: f64, k0: usize) -> Option<(usize, usize)> {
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
    /// `x_m` along `arc` from fine step `f0`, and then rests on edge `nei` up to
    /// decision step `ke`.
    fn turn_slack(
        &self,
        x_m: [f64; 2],
        arc: &[[f64; 2]],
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
        let (mut r2_min, mut r2_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut deficit = 0.0;
        let mut j = 0;
        while j < arc.len() && f0 + j < self.p.len() {
            let q = self.p[f0 + j];
            let m = [x_m[0] + arc[j][0], x_m[1] + arc[j][1]];
            let (dx, dy) = (q[0] - m[0], q[1] - m[1]);
            let r2 = dx * dx + dy * dy;
            r2_min = r2_min.min(r2);
            r2_max = r2_max.max(r2);
            if !(r2 > inside_lo && r2 < inside_hi) {
                let sl = geo.arm_slack(r2.sqrt());
                deficit += (-sl).max(0.0) * TURN_CHECK_EVERY as f64 * self.step;
            }
            j += TURN_CHECK_EVERY;
        }
        let mut turning = if r2_max >= r2_min {
            geo.arm_slack(r2_min.sqrt())
                .min(geo.arm_slack(r2_max.sqrt()))
        } else {
            f64::INFINITY // no point seen (or none but NaN)
        };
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
        (turning, deficit)
    }
}

/// One run of the dynamic programme: the best label of every (decision step,
/// state), a state being `2 · edge + gripped end`.
struct Dp<'s, 'g> {
    s: &'s Search<'g>,
    n_dec: usize,
    n_states: usize,
    labels: Vec<Label>,
    neighbours: Neighbours,
    next_bad: Vec<Vec<usize>>,
    /// A rotation is only worth considering when the hold loses its margin
    /// within this many decision steps (one long rotation, and a little).
    lead: usize,
    /// Per (edge, pivot end, delta): the decision step of the last rotation
    /// looked at and its `(turning slack, deficit)`. Both gripped ends of a
    /// node make the same rotations about the same anchor: found once.
    turns: Vec<(usize, f64, f64)>,
    /// The memory of [`Dp::ranked`]'s answer, reused step to step.
    ranked_buf: Vec<usize>,
}

impl<'s, 'g> Dp<'s, 'g> {
    fn new(s: &'s Search<'g>) -> Dp<'s, 'g> {
        let n_dec = s.n_dec();
        let n_states = 2 * s.edges.len();
        let lead = ((s.geo.rotation_s(PI) + 0.25) / (DECIDE_EVERY as f64 * s.step)).ceil() as usize;
        Dp {
            s,
            n_dec,
            n_states,
            labels: vec![Label::NONE; (n_dec + 1) * n_states],
            neighbours: s.neighbours(),
            next_bad: s.next_bad(),
            lead,
            turns: vec![(usize::MAX, 0.0, 0.0); 8 * s.edges.len()],
            ranked_buf: Vec::new(),
        }
    }

    fn relax(&mut self, at: usize, cand: Label) {
        if cand.better_than(&self.labels[at]) {
            self.labels[at] = cand;
        }
    }

    /// The start labels: at nodes that reach the start (all near ones if none
    /// does), or only at the given node, from decision step `k0`.
    fn seed(&mut self, start: Option<((i64, i64), f64)>, k0: usize) {
        let s = self.s;
        let any_reaches = s
            .hold_fine
            .iter()
            .any(|h| h.first().is_some_and(|&x| x >= 0.0));
        let given = start.and_then(|(a, q1)| s.start_state(a, q1, k0));
        for (ei, h) in s.hold.iter().enumerate() {
            if h.is_empty() || (given.is_none() && any_reaches && s.hold_fine[ei][0] < 0.0) {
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
                self.labels[k0 * self.n_states + 2 * ei + end] = Label {
                    deficit: (-h[k0]).max(0.0) * s.step,
                    slack: h[k0].min(s.geo.margin),
                    cost: 0,
                    back: None,
                };
            }
        }
    }

    /// The best (at most [`BEAM`]) states reached at step `k`, best first, in a
    /// total order close to `better_than` (without its tolerances).
    fn ranked(&self, k: usize, mut ranked: Vec<usize>) -> Vec<usize> {
        let (n, labels) = (self.n_states, &self.labels);
        ranked.clear();
        ranked.extend((0..n).filter(|&si| labels[k * n + si].reached()));
        let order = |a: &usize, b: &usize| {
            let (la, lb) = (&labels[k * n + *a], &labels[k * n + *b]);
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
        ranked
    }

    /// From every state reached at step `k`: hold one decision step; rotate
    /// from states where the crawler can be now (the winch within the arm's
    /// range) whose hold loses its margin soon, and from the best state (so a
    /// crawler the CU has outrun can catch up).
    fn expand(&mut self, k: usize) {
        let s = self.s;
        let n = self.n_states;
        let buf = std::mem::take(&mut self.ranked_buf);
        let ranked = self.ranked(k, buf);
        let best_here = ranked.first().copied();
        for si in 0..n {
            let cur = self.labels[k * n + si];
            if !cur.reached() {
                continue;
            }
            let ei = si / 2;
            let h = &s.hold[ei];
            if h.is_empty() {
                continue;
            }
            self.relax(
                (k + 1) * n + si,
                Label {
                    deficit: cur.deficit + (-h[k + 1]).max(0.0) * DECIDE_EVERY as f64 * s.step,
                    slack: cur.slack.min(h[k + 1]).min(s.geo.margin),
                    cost: cur.cost,
                    back: Some((k, si, None)),
                },
            );
            let soon_bad = self.next_bad[ei][k].saturating_sub(k) <= self.lead;
            let here_ok = h[k] >= 0.0 && soon_bad && ranked.contains(&si);
            if !k.is_multiple_of(ROTATE_EVERY) || !(here_ok || best_here == Some(si)) {
                continue;
            }
            for pivot_end in 0..2 {
                self.rotate(k, si, cur, pivot_end);
            }
        }
        self.ranked_buf = ranked;
    }

    /// The four rotations about end `pivot_end` of state `si`'s node, from step `k`.
    fn rotate(&mut self, k: usize, si: usize, cur: Label, pivot_end: usize) {
        let s = self.s;
        let (ei, end) = (si / 2, si % 2);
        let x_m = s.geo.xy(s.edges[ei].ends()[pivot_end]);
        let dir0 = (s.edges[ei].k + 2 * pivot_end as i64).rem_euclid(4) as usize;
        for di in 0..4 {
            let Some((nei, nend)) = self.neighbours[ei][pivot_end][di] else {
                continue;
            };
            if s.hold[nei].is_empty() {
                continue;
            }
            let f0 = k * DECIDE_EVERY;
            let arc = &s.arcs[dir0 * 4 + di];
            if arc.is_empty() {
                continue; // longer than the path
            }
            let ke = (f0 + arc.len() - 1).div_ceil(DECIDE_EVERY);
            if ke > self.n_dec {
                continue;
            }
            let memo = &mut self.turns[(2 * ei + pivot_end) * 4 + di];
            if memo.0 != k {
                let (turning, deficit) = s.turn_slack(x_m, arc, f0, nei, ke);
                *memo = (k, turning, deficit);
            }
            let (turning, deficit) = (memo.1, memo.2);
            let swap = u32::from(pivot_end != end);
            let slack = cur
                .slack
                .min(turning)
                .min(s.hold[nei][ke])
                .min(s.geo.margin);
            self.relax(
                ke * self.n_states + 2 * nei + nend,
                Label {
                    deficit: cur.deficit + deficit + (-s.hold[nei][ke]).max(0.0) * s.step,
                    slack,
                    cost: cur.cost + 2 + swap,
                    back: Some((k, si, Some((pivot_end, di)))),
                },
            );
        }
    }

    /// The best final state, then back to the start: the start state and the rotations.
    fn best(&self) -> Option<(State, Vec<Step>)> {
        let n = self.n_states;
        let (mut si, _) = (0..n)
            .map(|si| (si, self.labels[self.n_dec * n + si]))
            .filter(|(_, l)| l.reached())
            .fold(None::<(usize, Label)>, |best, (si, l)| match best {
                Some((_, b)) if !l.better_than(&b) => best,
                _ => Some((si, l)),
            })?;
        let mut k = self.n_dec;
        let mut steps = Vec::new();
        while let Some((pk, psi, rot)) = self.labels[k * n + si].back {
            if let Some((pivot_end, di)) = rot {
                steps.push(Step {
                    k: pk,
                    pivot: self.s.edges[psi / 2].ends()[pivot_end],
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
