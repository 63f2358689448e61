//! The gait search's dynamic programme: the best label of every (decision
//! step, state) of a [`Search`], and the way back from the best at the end.
//!
//! How it works: see [`super::search`]'s notes. Only the labels of the steps
//! a move from the step being expanded can reach are kept (a ring), with how
//! each was reached packed in 8 bytes for every step.

use super::search::{Neighbours, Search, State, Step, BEAM, DECIDE_EVERY, DELTAS, ROTATE_EVERY};
use std::f64::consts::PI;

/// The memory of one state at one decision step that lasts the whole run
/// (its [`Back`]; the labels live only in the ring), bytes.
pub(super) const BYTES_PER_STATE_STEP: usize = std::mem::size_of::<Back>();

/// How a label was reached, packed in 64 bits: the previous state index
/// (bits 28 and up: 2³⁶ states, far past any budget), how many decision steps
/// back it was (bits 4–27: 2²⁴ steps of 50 ms, 9.7 days, where the slowest
/// bar the scene's ranges allow turns 180° in minutes), and the move (bits
/// 0–3: 0 a start, 1 a hold, 2 + 4 · pivot end + the index into [`DELTAS`] a
/// rotation).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Back(u64);

/// A rotation: the pivot end and the index into [`DELTAS`].
type Rotation = (usize, usize);

impl Back {
    /// A start label's: reached from nothing.
    const START: Back = Back(0);

    /// From state `psi`, `dk` decision steps back, by a hold (`rot` None) or
    /// the rotation about `pivot_end` by [`DELTAS`]`[di]`.
    fn new(psi: usize, dk: usize, rot: Option<Rotation>) -> Back {
        let code = rot.map_or(1, |(pivot_end, di)| 2 + 4 * pivot_end + di) as u64;
        Back((psi as u64) << 28 | ((dk as u64) & 0xff_ffff) << 4 | code)
    }

    /// The previous state index, steps back and rotation; None for a start.
    fn unpack(self) -> Option<(usize, usize, Option<Rotation>)> {
        let code = (self.0 & 0xf) as usize;
        let dk = ((self.0 >> 4) & 0xff_ffff) as usize;
        let psi = (self.0 >> 28) as usize;
        match code {
            0 => None,
            1 => Some((psi, dk, None)),
            c => Some((psi, dk, Some(((c - 2) / 4, (c - 2) % 4)))),
        }
    }
}

/// Best way found to a state (how: its [`Back`], kept apart). Ranked by
/// `deficit` (the integral over time of how far the winch is outside the
/// arm's range, m·s: zero for a sound gait), then `slack` (the worst arm
/// slack, clipped at the margin), then `cost`.
#[derive(Clone, Copy, Debug)]
struct Label {
    deficit: f64,
    slack: f64,
    cost: u32,
}

impl Label {
    const NONE: Label = Label {
        deficit: f64::INFINITY,
        slack: f64::NEG_INFINITY,
        cost: u32::MAX,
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

thread_local! {
    /// The last run's [`Dp::backs`] on this thread, for the next run's.
    static BACKS_KEPT: std::cell::Cell<Vec<Back>> = const { std::cell::Cell::new(Vec::new()) };
}

impl Drop for Dp<'_, '_> {
    fn drop(&mut self) {
        // Kept up to 64 MiB (a huge search's memory is given back).
        let backs = std::mem::take(&mut self.backs);
        if backs.capacity() * std::mem::size_of::<Back>() <= 64 << 20 {
            BACKS_KEPT.with(|b| b.set(backs));
        }
    }
}

/// One run of the dynamic programme: the best label of every (decision step,
/// state), a state being `2 · edge + gripped end`.
///
/// Only the labels of the steps a move from the step being expanded can reach
/// are kept (a ring of `window` steps: a hold reaches the next step, the
/// longest rotation `window − 1` steps on); how each was reached is kept for
/// every step, packed in 8 bytes, to walk back from the end.
pub(super) struct Dp<'s, 'g> {
    s: &'s Search<'g>,
    n_dec: usize,
    n_states: usize,
    /// Steps in the ring of labels.
    window: usize,
    /// The labels of steps `k` (at `(k % window) · n_states`) in the window.
    labels: Vec<Label>,
    /// How each (step, state)'s label was reached, at `k · n_states + state`
    /// (written with the label: an entry is read only where a label was
    /// kept, so the memory is reused from run to run without clearing it).
    backs: Vec<Back>,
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
    pub(super) fn new(s: &'s Search<'g>) -> Dp<'s, 'g> {
        let n_dec = s.n_dec();
        let n_states = 2 * s.edges.len();
        let lead = ((s.geo.rotation_s(PI) + 0.25) / (DECIDE_EVERY as f64 * s.step)).ceil() as usize;
        // A rotation from step k ends at step k + (arc length − 1) / DECIDE_EVERY
        // (rounded up); a hold at k + 1.
        let window = 2 + s
            .arcs
            .points
            .iter()
            .map(|arc| arc.len().saturating_sub(1).div_ceil(DECIDE_EVERY))
            .max()
            .unwrap_or(0);
        Dp {
            s,
            n_dec,
            n_states,
            window,
            labels: vec![Label::NONE; window * n_states],
            backs: {
                let mut backs = BACKS_KEPT.with(|b| b.take());
                backs.resize((n_dec + 1) * n_states, Back::START);
                backs
            },
            neighbours: s.neighbours(),
            next_bad: s.next_bad(),
            lead,
            turns: vec![(usize::MAX, 0.0, 0.0); 8 * s.edges.len()],
            ranked_buf: Vec::new(),
        }
    }

    /// Where step `k`'s label of state `si` is in the ring.
    fn slot(&self, k: usize, si: usize) -> usize {
        (k % self.window) * self.n_states + si
    }

    /// Step `k`'s label of state `si`.
    fn label(&self, k: usize, si: usize) -> Label {
        self.labels[self.slot(k, si)]
    }

    /// Keep `cand` as step `k`'s label of state `si` (reached by `back`) if it
    /// is better than the one there; `base` is `slot(k, 0)`.
    fn relax(&mut self, base: usize, k: usize, si: usize, cand: Label, back: Back) {
        let at = base + si;
        if cand.better_than(&self.labels[at]) {
            self.labels[at] = cand;
            self.backs[k * self.n_states + si] = back;
        }
    }

    /// The start labels: at nodes that reach the start (all near ones if none
    /// does), or only at the given node, from decision step `k0`.
    pub(super) fn seed(&mut self, start: Option<((i64, i64), f64)>, k0: usize) {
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
                let at = self.slot(k0, 2 * ei + end);
                self.backs[k0 * self.n_states + 2 * ei + end] = Back::START;
                self.labels[at] = Label {
                    deficit: (-h[k0]).max(0.0) * s.step,
                    slack: h[k0].min(s.geo.margin),
                    cost: 0,
                };
            }
        }
    }

    /// The best (at most [`BEAM`]) states reached at step `k`, best first, in a
    /// total order close to `better_than` (without its tolerances).
    fn ranked(&self, k: usize, mut ranked: Vec<usize>) -> Vec<usize> {
        let (n, labels) = (
            self.n_states,
            &self.labels[self.slot(k, 0)..][..self.n_states],
        );
        ranked.clear();
        ranked.extend((0..n).filter(|&si| labels[si].reached()));
        let order = |a: &usize, b: &usize| {
            let (la, lb) = (&labels[*a], &labels[*b]);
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
    pub(super) fn expand(&mut self, k: usize) {
        let s = self.s;
        let n = self.n_states;
        let buf = std::mem::take(&mut self.ranked_buf);
        let ranked = self.ranked(k, buf);
        let best_here = ranked.first().copied();
        let (here, next) = (self.slot(k, 0), self.slot(k + 1, 0));
        for si in 0..n {
            let cur = self.labels[here + si];
            if !cur.reached() {
                continue;
            }
            let ei = si / 2;
            let h = &s.hold[ei];
            if h.is_empty() {
                continue;
            }
            self.relax(
                next,
                k + 1,
                si,
                Label {
                    deficit: cur.deficit + (-h[k + 1]).max(0.0) * DECIDE_EVERY as f64 * s.step,
                    slack: cur.slack.min(h[k + 1]).min(s.geo.margin),
                    cost: cur.cost,
                },
                Back::new(si, 1, None),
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
        // Step k's labels are done with: their place in the ring is step k + window's.
        self.labels[here..here + n].fill(Label::NONE);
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
            let ai = dir0 * 4 + di;
            let arc = &s.arcs.points[ai];
            if arc.is_empty() {
                continue; // longer than the path
            }
            let ke = (f0 + arc.len() - 1).div_ceil(DECIDE_EVERY);
            if ke > self.n_dec {
                continue;
            }
            let memo = &mut self.turns[(2 * ei + pivot_end) * 4 + di];
            if memo.0 != k {
                let (turning, deficit) = s.turn_slack(x_m, ai, f0, nei, ke);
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
                self.slot(ke, 0),
                ke,
                2 * nei + nend,
                Label {
                    deficit: cur.deficit + deficit + (-s.hold[nei][ke]).max(0.0) * s.step,
                    slack,
                    cost: cur.cost + 2 + swap,
                },
                Back::new(si, ke - k, Some((pivot_end, di))),
            );
        }
    }

    /// The best final state, then back to the start: the start state and the rotations.
    pub(super) fn best(&self) -> Option<(State, Vec<Step>)> {
        let n = self.n_states;
        let (mut si, _) = (0..n)
            .map(|si| (si, self.label(self.n_dec, si)))
            .filter(|(_, l)| l.reached())
            .fold(None::<(usize, Label)>, |best, (si, l)| match best {
                Some((_, b)) if !l.better_than(&b) => best,
                _ => Some((si, l)),
            })?;
        let mut k = self.n_dec;
        let mut steps = Vec::new();
        while let Some((psi, dk, rot)) = self.backs[k * n + si].unpack() {
            let pk = k - dk;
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

#[cfg(test)]
mod tests {
    use super::Back;

    /// Every move, with the state index and the steps back at their small
    /// and large ends, unpacks to what was packed.
    #[test]
    fn backs_unpack_to_what_was_packed() {
        let moves =
            std::iter::once(None).chain((0..2).flat_map(|pe| (0..4).map(move |di| Some((pe, di)))));
        for rot in moves {
            for psi in [0, 1, 2, 1023, 1 << 20, (1 << 36) - 1] {
                for dk in [1, 2, 37, 0xffff, 0xff_ffff] {
                    assert_eq!(Back::new(psi, dk, rot).unpack(), Some((psi, dk, rot)));
                }
            }
        }
        assert_eq!(Back::START.unpack(), None);
    }
}
