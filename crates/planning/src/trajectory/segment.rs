//! One piece of a trajectory, valid over `[t₀, t₀ + T]`: rest to rest, from a
//! moving state to rest, the paper's fit, or a dwell.
//!
//! How it works: a segment keeps its shape (one scalar step `s(τ)` scaled
//! along the move, one polynomial per axis, or a point held) and evaluates the
//! position and its derivatives at `τ = (t − t₀)/T`, clamped to [0, 1].

use super::polynomial::{paper_fit_coefficients, PolyTable};
use super::{Derivs, TrajectoryError, MAX_ORDER, MAX_SMOOTHNESS, NDERIV};

/// What a segment evaluates.
#[derive(Clone, Debug, PartialEq)]
enum Shape {
    /// `p = start + delta·s(τ)`.
    Scalar {
        s: Box<PolyTable>,
        start: [f64; 3],
        delta: [f64; 3],
    },
    /// One polynomial per axis.
    PerAxis { axes: Box<[PolyTable; 3]> },
    /// At rest at `at`.
    Hold { at: [f64; 3] },
}

/// How a segment was made (reported in summaries).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// Rest to rest with smoothness `k`.
    RestToRest,
    /// From a moving state to rest (a replanned move).
    FromState,
    /// The paper's degree-6 fit.
    PaperFit,
    /// Held at rest.
    Dwell,
}

/// One piece of a path, valid for `t₀ ≤ t ≤ t₀ + T`.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Start time, s.
    pub t0_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// End point (where the segment comes to rest), world frame, m.
    pub end_m: [f64; 3],
    /// What kind of segment.
    pub kind: SegmentKind,
    shape: Shape,
}

impl Segment {
    /// Rest-to-rest of smoothness `k` from `start` to `end` over `duration_s`.
    pub fn rest_to_rest(
        t0_s: f64,
        duration_s: f64,
        start: [f64; 3],
        end: [f64; 3],
        k: usize,
    ) -> Result<Segment, TrajectoryError> {
        if k == 0 || k > MAX_SMOOTHNESS {
            return Err(TrajectoryError::Smoothness(k));
        }
        let mut s1 = [0.0; NDERIV];
        s1[0] = 1.0;
        let s = PolyTable::hermite(k, &[0.0; NDERIV], &s1, duration_s);
        Ok(Segment::scalar(
            t0_s,
            duration_s,
            start,
            end,
            s,
            SegmentKind::RestToRest,
        ))
    }

    /// The paper's degree-6 least-squares fit from `start` to `end`.
    pub fn paper_fit(t0_s: f64, duration_s: f64, start: [f64; 3], end: [f64; 3]) -> Segment {
        let s = PolyTable::from_coefficients(&paper_fit_coefficients(), duration_s);
        Segment::scalar(t0_s, duration_s, start, end, s, SegmentKind::PaperFit)
    }

    fn scalar(
        t0_s: f64,
        duration_s: f64,
        start: [f64; 3],
        end: [f64; 3],
        s: PolyTable,
        kind: SegmentKind,
    ) -> Segment {
        let delta = [end[0] - start[0], end[1] - start[1], end[2] - start[2]];
        Segment {
            t0_s,
            duration_s,
            end_m: end,
            kind,
            shape: Shape::Scalar {
                s: Box::new(s),
                start,
                delta,
            },
        }
    }

    /// From the current motion `state` (position and derivatives `1..=k`) to rest at `end`.
    pub fn from_state(
        t0_s: f64,
        duration_s: f64,
        state: &Derivs,
        end: [f64; 3],
        k: usize,
    ) -> Result<Segment, TrajectoryError> {
        if k == 0 || k > MAX_SMOOTHNESS {
            return Err(TrajectoryError::Smoothness(k));
        }
        let axes: [PolyTable; 3] = std::array::from_fn(|axis| {
            let mut target = [0.0; NDERIV];
            target[0] = end[axis];
            PolyTable::hermite(k, &state[axis], &target, duration_s)
        });
        Ok(Segment {
            t0_s,
            duration_s,
            end_m: end,
            kind: SegmentKind::FromState,
            shape: Shape::PerAxis {
                axes: Box::new(axes),
            },
        })
    }

    /// Held at rest at `at`.
    pub fn dwell(t0_s: f64, duration_s: f64, at: [f64; 3]) -> Segment {
        Segment {
            t0_s,
            duration_s,
            end_m: at,
            kind: SegmentKind::Dwell,
            shape: Shape::Hold { at },
        }
    }

    /// End time, s.
    pub fn t1_s(&self) -> f64 {
        self.t0_s + self.duration_s
    }

    /// Degree of the segment's polynomial in τ (0 for a dwell): with the duration,
    /// what sets how densely the planner checks it.
    pub fn degree(&self) -> usize {
        match &self.shape {
            Shape::Scalar { s, .. } => s.degree,
            Shape::PerAxis { axes } => axes.iter().map(|a| a.degree).max().unwrap_or(0),
            Shape::Hold { .. } => 0,
        }
    }

    /// Start point, world frame, m.
    pub fn start_m(&self) -> [f64; 3] {
        let d = self.eval(self.t0_s);
        [d[0][0], d[1][0], d[2][0]]
    }

    /// Position and derivatives at time `t` (τ clamped to [0, 1]).
    #[inline]
    pub fn eval(&self, t_s: f64) -> Derivs {
        self.eval_upto(t_s, MAX_ORDER)
    }

    /// Position and derivatives `0..=max_order` at time `t`; higher orders are zero.
    #[inline]
    pub fn eval_upto(&self, t_s: f64, max_order: usize) -> Derivs {
        let mut d = [[0.0; NDERIV]; 3];
        let tau = ((t_s - self.t0_s) / self.duration_s).clamp(0.0, 1.0);
        match &self.shape {
            Shape::Scalar { s, start, delta } => {
                let mut sd = [0.0; NDERIV];
                s.eval_upto(tau, max_order, &mut sd);
                // Every order, the ones above `max_order` kept zero: a
                // constant trip count (unrolled, no bounds checks).
                for axis in 0..3 {
                    for n in 0..NDERIV {
                        let v = delta[axis] * sd[n];
                        d[axis][n] = if n <= max_order { v } else { 0.0 };
                    }
                    d[axis][0] += start[axis];
                }
            }
            Shape::PerAxis { axes } => {
                for axis in 0..3 {
                    axes[axis].eval_upto(tau, max_order, &mut d[axis]);
                }
            }
            Shape::Hold { at } => {
                for axis in 0..3 {
                    d[axis][0] = at[axis];
                }
            }
        }
        d
    }

    /// One axis of [`Segment::eval_upto`] (the same values, the other axes not
    /// worked out): orders `0..=max_order` of `axis` at `t`.
    #[inline]
    pub fn eval_axis_upto(&self, t_s: f64, axis: usize, max_order: usize) -> [f64; NDERIV] {
        let mut d = [0.0; NDERIV];
        let tau = ((t_s - self.t0_s) / self.duration_s).clamp(0.0, 1.0);
        match &self.shape {
            Shape::Scalar { s, start, delta } => {
                let mut sd = [0.0; NDERIV];
                s.eval_upto(tau, max_order, &mut sd);
                for n in 0..=max_order.min(MAX_ORDER) {
                    d[n] = delta[axis] * sd[n];
                }
                d[0] += start[axis];
            }
            Shape::PerAxis { axes } => axes[axis].eval_upto(tau, max_order, &mut d),
            Shape::Hold { at } => d[0] = at[axis],
        }
        d
    }

    /// A segment cut to end at `t_end_s`: the same polynomial restated over the shorter
    /// interval. An odd-degree Hermite polynomial is rebuilt from its own derivatives at
    /// the two new ends (the same polynomial, well conditioned at both); others by
    /// rescaling their coefficients.
    pub(super) fn cut_at(&self, t_end_s: f64) -> Segment {
        let seg = self;
        let new_t = t_end_s - seg.t0_s;
        let r = new_t / seg.duration_s;
        let restate = |p: &PolyTable| -> PolyTable {
            if p.degree % 2 == 1 && p.degree < NDERIV {
                let k = (p.degree - 1) / 2;
                let mut a = [0.0; NDERIV];
                let mut b = [0.0; NDERIV];
                p.eval(0.0, &mut a);
                p.eval(r, &mut b);
                PolyTable::hermite(k, &a, &b, new_t)
            } else {
                let coeffs: Vec<f64> = p
                    .coefficients()
                    .iter()
                    .enumerate()
                    .map(|(j, a)| a * r.powi(j as i32))
                    .collect();
                PolyTable::from_coefficients(&coeffs, new_t)
            }
        };
        let shape = match &seg.shape {
            Shape::Scalar { s, start, delta } => Shape::Scalar {
                s: Box::new(restate(s)),
                start: *start,
                delta: *delta,
            },
            Shape::PerAxis { axes } => Shape::PerAxis {
                axes: Box::new([restate(&axes[0]), restate(&axes[1]), restate(&axes[2])]),
            },
            Shape::Hold { at } => Shape::Hold { at: *at },
        };
        let mut out = Segment {
            t0_s: seg.t0_s,
            duration_s: new_t,
            end_m: seg.end_m,
            kind: seg.kind,
            shape,
        };
        let e = out.eval(t_end_s);
        out.end_m = [e[0][0], e[1][0], e[2][0]];
        out
    }
}
