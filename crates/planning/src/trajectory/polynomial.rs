//! The polynomials of a trajectory: the two-ended coefficient tables that
//! segments evaluate, the Hermite polynomials they are made of, and the
//! paper's least-squares fit.
//!
//! How it works: a [`PolyTable`] keeps, for every derivative order, the
//! coefficients of `dⁿp/dtⁿ` in the normalised time, expanded about both ends;
//! Hermite polynomials come from the closed-form two-point basis (integer
//! coefficients over `n!`, no linear solve); the paper's fit solves its 5×5
//! normal equations.

use super::{TrajectoryError, MAX_ORDER, MAX_SMOOTHNESS, NCOEF, NDERIV};

/// One polynomial, kept twice: expanded about τ = 0 and about τ = 1 (in σ = 1 − τ).
/// Each half of the segment is evaluated from the expansion about its own end, so
/// the values at the ends are the boundary data themselves, not a sum of large
/// alternating coefficients (for k = 7 those reach 10⁵ and would cost 1e-10 m).
/// `fwd[n][j]` multiplies `τʲ` in `dⁿp/dtⁿ`; `bwd[n][j]` multiplies `σʲ` in
/// `(−1)ⁿ dⁿp/dtⁿ`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct PolyTable {
    /// Degree of the polynomial.
    pub(super) degree: usize,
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
    pub(super) fn from_coefficients(coeffs: &[f64], duration_s: f64) -> PolyTable {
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
    pub(super) fn hermite(k: usize, start: &[f64], end: &[f64], duration_s: f64) -> PolyTable {
        let a = hermite_coefficients(k, start, end, duration_s);
        let b = hermite_coefficients(k, &time_reversed(end), &time_reversed(start), duration_s);
        PolyTable {
            degree: 2 * k + 1,
            fwd: derivative_table(&a, duration_s),
            bwd: derivative_table(&b, duration_s),
        }
    }

    /// The coefficients about τ = 0.
    pub(super) fn coefficients(&self) -> &[f64] {
        &self.fwd[0][..=self.degree]
    }

    /// `dⁿp/dtⁿ` for n in 0..NDERIV at τ.
    #[inline]
    pub(super) fn eval(&self, tau: f64, out: &mut [f64; NDERIV]) {
        self.eval_upto(tau, MAX_ORDER, out)
    }

    /// `dⁿp/dtⁿ` for n in 0..=max_order at τ (higher orders are computed too when
    /// it costs nothing). The powers of the local variable are formed once and each
    /// order is a dot product with them in chunks of four (the tables are
    /// zero-padded, and every chunk is summed: skipping the chunks of zeros,
    /// by a loop or a branch per row, measured more instructions), so the
    /// inner loops have constant trip counts and vectorise.
    #[inline]
    pub(super) fn eval_upto(&self, tau: f64, max_order: usize, out: &mut [f64; NDERIV]) {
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
            // Row n holds degree + 1 − n coefficients, then zeros (adding
            // their products, zeros, does not change the sum): a constant
            // trip count, so the loop is unrolled and vectorised.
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
        let inv_fact = 1.0 / crate::FACTORIAL[n];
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
