//! Smooth SU trajectories: polynomial segments, multi-waypoint paths, replanning.
//!
//! A segment is a polynomial in normalised time `τ = (t − t₀)/T ∈ [0, 1]`:
//! - **rest to rest** with smoothness `k`: `p = p₀ + (p₁ − p₀)·s(τ)` where `s` has
//!   degree `2k + 1`, `s(0) = 0`, `s(1) = 1` and derivatives `1..=k` zero at both
//!   ends (k = 4: `126τ⁵ − 420τ⁶ + 540τ⁷ − 315τ⁸ + 70τ⁹`);
//! - **from a moving state to rest**, for replanning mid-move: per axis, the
//!   degree-`2k + 1` Hermite polynomial that matches position and derivatives
//!   `1..=k` of the current motion at `τ = 0` and is at rest on the target at
//!   `τ = 1`, so the path stays `Cᵏ` across the switch;
//! - **the paper's fit**: `s` a degree-6 least-squares fit of the step (see
//!   [`paper_fit_coefficients`]), which is only C⁰ at the joins (kept to reproduce
//!   the paper's Figure 3 and to show what it costs);
//! - **a dwell**: the SU held at rest.
//!
//! Derivatives are exact: each segment keeps, for every order `n ≤ 8`, the
//! coefficients of `dⁿp/dtⁿ` (the chain rule's `1/Tⁿ` folded in), expanded about
//! both ends, and evaluates them as dot products with the powers of the local
//! variable.

/// Highest derivative order that paths provide.
pub const MAX_ORDER: usize = 8;
/// Number of derivative orders kept (0..=MAX_ORDER).
pub const NDERIV: usize = MAX_ORDER + 1;
/// Highest supported smoothness order `k` (the files check it too).
pub use crate::inputs::MAX_SMOOTHNESS;
/// Most polynomial coefficients of a segment (degree 2·MAX_SMOOTHNESS + 1).
const NCOEF: usize = 2 * MAX_SMOOTHNESS + 2;

/// Position and time derivatives of the SU, `d[axis][order]`, SI units.
pub type Derivs = [[f64; NDERIV]; 3];

/// Errors building trajectories.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TrajectoryError {
    #[error("smoothness k = {0}: must be between 1 and {MAX_SMOOTHNESS}")]
    Smoothness(usize),
    #[error("segment {index}: duration {duration_s} s must be a finite number > 0")]
    Duration { index: usize, duration_s: f64 },
    #[error("{what} = {value}: must be finite")]
    NotFinite { what: String, value: f64 },
}

/// One polynomial, kept twice: expanded about τ = 0 and about τ = 1 (in σ = 1 − τ).
/// Each half of the segment is evaluated from the expansion about its own end, so
/// the values at the ends are the boundary data themselves, not a sum of large
/// alternating coefficients (for k = 7 those reach 10⁵ and would cost 1e-10 m).
/// `fwd[n][j]` multiplies `τʲ` in `dⁿp/dtⁿ`; `bwd[n][j]` multiplies `σʲ` in
/// `(−1)ⁿ dⁿp/dtⁿ`.
#[derive(Clone, Debug, PartialEq)]
struct PolyTable {
    degree: usize,
    fwd: [[f64; NCOEF]; NDERIV],
    bwd: [[f64; NCOEF]; NDERIV],
}

fn derivative_table(coeffs: &[f64], duration_s: f64) -> [[f64; NCOEF]; NDERIV] {
    let degree = coeffs.len() - 1;
    let mut table = [[0.0; NCOEF]; NDERIV];
    table[0][..coeffs.len()].copy_from_slice(coeffs);
    let inv_t = 1.0 / duration_s;
    for n in 1..NDERIV {
        for j in 0..degree {
            table[n][j] = table[n - 1][j + 1] * (j + 1) as f64 * inv_t;
        }
    }
    table
}

/// `(−1)ⁿ dⁿ`: the derivatives of the time-reversed motion.
fn time_reversed(d: &[f64]) -> [f64; NDERIV] {
    let mut r = [0.0; NDERIV];
    for (n, v) in d.iter().enumerate().take(NDERIV) {
        r[n] = if n % 2 == 0 { *v } else { -*v };
    }
    r
}

impl PolyTable {
    /// From coefficients `a_j` of `p(τ)`; the expansion about τ = 1 by Taylor shift.
    fn from_coefficients(coeffs: &[f64], duration_s: f64) -> PolyTable {
        let degree = coeffs.len() - 1;
        // q(σ) = p(1 − σ) = Σ_j a_j (1 − σ)^j → b_m = (−1)^m Σ_{j≥m} a_j C(j, m)
        let mut b = vec![0.0; degree + 1];
        for (m, bm) in b.iter_mut().enumerate() {
            let mut sum = 0.0;
            let mut binom = 1.0; // C(j, m) for j = m
            for j in m..=degree {
                if j > m {
                    binom = binom * j as f64 / (j - m) as f64;
                }
                sum += coeffs[j] * binom;
            }
            *bm = if m % 2 == 0 { sum } else { -sum };
        }
        PolyTable {
            degree,
            fwd: derivative_table(coeffs, duration_s),
            bwd: derivative_table(&b, duration_s),
        }
    }

    /// The Hermite polynomial of degree `2k + 1` with time derivatives `0..=k`
    /// equal to `start` at τ = 0 and `end` at τ = 1; both expansions solved directly.
    fn hermite(k: usize, start: &[f64], end: &[f64], duration_s: f64) -> PolyTable {
        let a = hermite_coefficients(k, start, end, duration_s);
        let b = hermite_coefficients(k, &time_reversed(end), &time_reversed(start), duration_s);
        PolyTable {
            degree: 2 * k + 1,
            fwd: derivative_table(&a, duration_s),
            bwd: derivative_table(&b, duration_s),
        }
    }

    /// The coefficients about τ = 0.
    fn coefficients(&self) -> &[f64] {
        &self.fwd[0][..=self.degree]
    }

    /// `dⁿp/dtⁿ` for n in 0..NDERIV at τ.
    #[inline]
    fn eval(&self, tau: f64, out: &mut [f64; NDERIV]) {
        self.eval_upto(tau, MAX_ORDER, out)
    }

    /// `dⁿp/dtⁿ` for n in 0..=max_order at τ (higher orders are computed too when
    /// it costs nothing). The powers of the local variable are formed once and each
    /// order is a fixed-length dot product with them (the tables are zero-padded), so
    /// the loops have constant trip counts and vectorise.
    #[inline]
    fn eval_upto(&self, tau: f64, max_order: usize, out: &mut [f64; NDERIV]) {
        let (table, x, flip) = if tau <= 0.5 {
            (&self.fwd, tau, false)
        } else {
            (&self.bwd, 1.0 - tau, true)
        };
        let mut pw = [1.0; NCOEF];
        for j in 1..NCOEF {
            pw[j] = pw[j - 1] * x;
        }
        let orders = (max_order + 1).min(NDERIV);
        for (o, row) in out.iter_mut().zip(table.iter()).take(orders) {
            let mut acc = [0.0; 4];
            for (r, p) in row.chunks_exact(4).zip(pw.chunks_exact(4)) {
                for l in 0..4 {
                    acc[l] += r[l] * p[l];
                }
            }
            *o = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
        if flip {
            for o in out.iter_mut().take(orders).skip(1).step_by(2) {
                *o = -*o;
            }
        }
    }
}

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
    RestToRest,
    FromState,
    PaperFit,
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

/// Coefficients of the rest-to-rest step `s(τ)` of smoothness `k` (degree `2k + 1`).
pub fn rest_to_rest_coefficients(k: usize) -> Result<Vec<f64>, TrajectoryError> {
    if k == 0 || k > MAX_SMOOTHNESS {
        return Err(TrajectoryError::Smoothness(k));
    }
    let mut start = [0.0; NDERIV];
    let mut end = [0.0; NDERIV];
    start[0] = 0.0;
    end[0] = 1.0;
    Ok(hermite_coefficients(k, &start, &end, 1.0))
}

/// The degree-`2k + 1` polynomial in τ whose derivatives `0..=k` (in time, with
/// `t = T·τ`) are `start` at τ = 0 and `end` at τ = 1.
///
/// Built from the closed-form two-point Hermite basis (no linear solve):
/// `p(τ) = Σₙ [ p⁽ⁿ⁾(0) τⁿ/n! (1−τ)^{k+1} Σ_{j≤k−n} C(k+j, j) τʲ
///            + (−1)ⁿ p⁽ⁿ⁾(1) (1−τ)ⁿ/n! τ^{k+1} Σ_{j≤k−n} C(k+j, j) (1−τ)ʲ ]`,
/// whose monomial coefficients are integers over `n!`, so a rest-to-rest step is exact.
fn hermite_coefficients(k: usize, start: &[f64], end: &[f64], duration_s: f64) -> Vec<f64> {
    fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; a.len() + b.len() - 1];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                r[i + j] += x * y;
            }
        }
        r
    }
    fn pow(a: &[f64], n: usize) -> Vec<f64> {
        (0..n).fold(vec![1.0], |acc, _| mul(&acc, a))
    }
    let binom = |n: usize, r: usize| -> f64 {
        (1..=r).fold(1.0, |acc, i| acc * (n + 1 - i) as f64 / i as f64)
    };
    let one_minus = [1.0, -1.0];
    let ncoef = 2 * k + 2;
    let mut p = vec![0.0; ncoef];
    let mut t_pow = 1.0;
    for n in 0..=k {
        let (d0, d1) = (start[n] * t_pow, end[n] * t_pow);
        t_pow *= duration_s;
        let inv_fact = 1.0 / crate::planning::FACTORIAL[n];
        if d0 != 0.0 {
            // τⁿ (1−τ)^{k+1} Σ_j C(k+j, j) τʲ
            let series: Vec<f64> = (0..=k - n).map(|j| binom(k + j, j)).collect();
            let mut mono = vec![0.0; n + 1];
            mono[n] = 1.0;
            let h = mul(&mul(&mono, &pow(&one_minus, k + 1)), &series);
            for (c, v) in p.iter_mut().zip(&h) {
                *c += d0 * inv_fact * v;
            }
        }
        if d1 != 0.0 {
            // (1−τ)ⁿ τ^{k+1} Σ_j C(k+j, j) (1−τ)ʲ
            let mut series = vec![0.0];
            for j in 0..=k - n {
                let term: Vec<f64> = pow(&one_minus, j)
                    .iter()
                    .map(|v| v * binom(k + j, j))
                    .collect();
                if series.len() < term.len() {
                    series.resize(term.len(), 0.0);
                }
                for (s, t) in series.iter_mut().zip(&term) {
                    *s += t;
                }
            }
            let mut mono = vec![0.0; k + 2];
            mono[k + 1] = 1.0;
            let h = mul(&mul(&pow(&one_minus, n), &mono), &series);
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            for (c, v) in p.iter_mut().zip(&h) {
                *c += sign * d1 * inv_fact * v;
            }
        }
    }
    p
}

/// Gaussian elimination with partial pivoting on an augmented matrix `[A | b]`
/// (the paper fit's 5×5 normal equations).
fn solve_dense(mut m: Vec<Vec<f64>>) -> Vec<f64> {
    let n = m.len();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
            .unwrap_or(col);
        m.swap(col, piv);
        let p = m[col][col];
        for r in (col + 1)..n {
            let f = m[r][col] / p;
            for c in col..=n {
                m[r][c] -= f * m[col][c];
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let mut s = m[r][n];
        for c in (r + 1)..n {
            s -= m[r][c] * x[c];
        }
        x[r] = s / m[r][r];
    }
    x
}

/// Where the paper's fit takes its "crosses" (τ, s): the SU at rest on the start
/// for the first 15% of the side, at rest on the end for the last 15%, and half
/// way at mid-side.
pub const PAPER_FIT_DATA: [(f64, f64); 9] = [
    (0.0, 0.0),
    (0.05, 0.0),
    (0.10, 0.0),
    (0.15, 0.0),
    (0.5, 0.5),
    (0.85, 1.0),
    (0.90, 1.0),
    (0.95, 1.0),
    (1.0, 1.0),
];

/// The paper's 6th-order polynomial: `s(τ) = τ + τ(1 − τ)·q(τ)`, `q` of degree 4,
/// fitted by least squares to [`PAPER_FIT_DATA`]. It meets the end points exactly
/// (the path is continuous) but its derivatives do not vanish at the ends, so the
/// SU's velocity and acceleration, and with them the CU's position, jump at joins.
pub fn paper_fit_coefficients() -> Vec<f64> {
    // Basis φ_m(τ) = τ^{m+1}(1 − τ), m = 0..5; target s − τ.
    const M: usize = 5;
    let mut ata = vec![vec![0.0; M + 1]; M];
    for &(tau, s) in &PAPER_FIT_DATA {
        let phi: Vec<f64> = (0..M)
            .map(|m| tau.powi(m as i32 + 1) * (1.0 - tau))
            .collect();
        for r in 0..M {
            for c in 0..M {
                ata[r][c] += phi[r] * phi[c];
            }
            ata[r][M] += phi[r] * (s - tau);
        }
    }
    let q = solve_dense(ata);
    // s = τ + Σ q_m (τ^{m+1} − τ^{m+2})
    let mut a = vec![0.0; 7];
    a[1] = 1.0;
    for (m, qm) in q.iter().enumerate() {
        a[m + 1] += qm;
        a[m + 2] -= qm;
    }
    a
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
                for axis in 0..3 {
                    for n in 0..=max_order {
                        d[axis][n] = delta[axis] * sd[n];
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
}

/// A sequence of segments, each starting where and when the previous ends.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub segments: Vec<Segment>,
}

impl Path {
    /// An empty path (segments are added with [`Path::push`]).
    pub fn new() -> Path {
        Path {
            segments: Vec::new(),
        }
    }

    /// Append a segment; its start time must equal the path's end time.
    pub fn push(&mut self, seg: Segment) {
        debug_assert!((seg.t0_s - self.duration_s()).abs() < 1e-9);
        self.segments.push(seg);
    }

    /// Total duration, s.
    pub fn duration_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.t1_s())
    }

    /// Index of the segment that holds `t` (the later one at a join).
    pub fn segment_index(&self, t_s: f64) -> usize {
        let idx = self.segments.partition_point(|s| s.t0_s <= t_s);
        idx.saturating_sub(1)
            .min(self.segments.len().saturating_sub(1))
    }

    /// Index of the segment that holds `t`, the earlier one at a join (so a sample
    /// at a segment's end time is evaluated on that segment).
    #[inline]
    pub fn segment_index_before(&self, t_s: f64) -> usize {
        let idx = self.segments.partition_point(|s| s.t1_s() < t_s);
        idx.min(self.segments.len().saturating_sub(1))
    }

    /// Position and derivatives at `t`; before the start and after the end the SU is at rest there.
    pub fn eval(&self, t_s: f64) -> Derivs {
        self.eval_upto(t_s, MAX_ORDER)
    }

    /// [`Path::eval`] for orders `0..=max_order` only (higher ones are zero).
    pub fn eval_upto(&self, t_s: f64, max_order: usize) -> Derivs {
        if self.segments.is_empty() {
            return [[0.0; NDERIV]; 3];
        }
        let i = self.segment_index(t_s);
        let seg = &self.segments[i];
        if t_s > seg.t1_s() || t_s < seg.t0_s {
            let mut d = seg.eval_upto(t_s.clamp(seg.t0_s, seg.t1_s()), max_order);
            for axis in d.iter_mut() {
                for v in axis.iter_mut().skip(1) {
                    *v = 0.0;
                }
            }
            return d;
        }
        seg.eval_upto(t_s, max_order)
    }

    /// Start time of each join between segments, s.
    pub fn join_times_s(&self) -> Vec<f64> {
        self.segments.iter().skip(1).map(|s| s.t0_s).collect()
    }

    /// Derivatives just before (from the earlier segment) and just after a join.
    pub fn eval_at_join(&self, join: usize) -> (Derivs, Derivs) {
        let before = &self.segments[join];
        let after = &self.segments[join + 1];
        (before.eval(before.t1_s()), after.eval(after.t0_s))
    }

    /// The path up to `t_switch_s`, then from the motion there to rest at `target`
    /// over `duration_s`, continuous up to order `k` at the switch.
    pub fn replanned(
        &self,
        t_switch_s: f64,
        target: [f64; 3],
        duration_s: f64,
        k: usize,
    ) -> Result<Path, TrajectoryError> {
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(TrajectoryError::Duration {
                index: self.segments.len(),
                duration_s,
            });
        }
        let state = self.eval(t_switch_s);
        let mut kept: Vec<Segment> = Vec::new();
        for seg in &self.segments {
            if seg.t0_s >= t_switch_s {
                break;
            }
            let mut s = seg.clone();
            if s.t1_s() > t_switch_s {
                // Keep the polynomial (normalised by its own duration) but cut it short:
                // re-express it as a from-state segment would lose nothing, but keeping the
                // original table is exact; only the reported end changes.
                s = truncate(&s, t_switch_s);
            }
            kept.push(s);
        }
        let seg = Segment::from_state(t_switch_s, duration_s, &state, target, k)?;
        kept.push(seg);
        Ok(Path { segments: kept })
    }
}

impl Default for Path {
    fn default() -> Self {
        Path::new()
    }
}

/// A segment cut to end at `t_end_s`: the same polynomial restated over the shorter
/// interval. An odd-degree Hermite polynomial is rebuilt from its own derivatives at
/// the two new ends (the same polynomial, well conditioned at both); others by
/// rescaling their coefficients.
fn truncate(seg: &Segment, t_end_s: f64) -> Segment {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k4_step_is_the_known_nonic() {
        let c = rest_to_rest_coefficients(4).unwrap();
        let expect = [0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0];
        for (a, b) in c.iter().zip(expect.iter()) {
            assert!((a - b).abs() < 1e-9, "coefficients {c:?}");
        }
    }

    #[test]
    fn paper_fit_meets_end_points_but_not_rest() {
        let c = paper_fit_coefficients();
        assert_eq!(c.len(), 7);
        let s1: f64 = c.iter().sum();
        assert!((c[0]).abs() < 1e-15 && (s1 - 1.0).abs() < 1e-12);
        // velocity at the start is not zero: the fit is not C¹-rest.
        assert!(c[1].abs() > 1e-3, "s'(0) = {}", c[1]);
    }
}
