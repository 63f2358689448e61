//! Truncated Taylor series ("jets") for exact time derivatives of the closed forms.
//!
//! The inverse models are rational functions of the SU path and its derivatives
//! (eq. 4, 5, 7 of the paper). The CU's velocity and acceleration are their time
//! derivatives. Writing those by hand is error prone, and finite differences are
//! not exact, so the models evaluate their formulas on jets: `Jet<N>` holds the
//! Taylor coefficients `c_k = f⁽ᵏ⁾(t) / k!` for `k < N`, and sums, products,
//! quotients and square roots follow the Cauchy-product recurrences. The result
//! is the exact derivative (to rounding) of the formula, up to order `N − 1`.

use std::ops::{Add, Mul, Neg, Sub};

/// `k!` for `k ≤ 12`.
pub const FACTORIAL: [f64; 13] = [
    1.0,
    1.0,
    2.0,
    6.0,
    24.0,
    120.0,
    720.0,
    5040.0,
    40320.0,
    362880.0,
    3628800.0,
    39916800.0,
    479001600.0,
];

/// `1 / k!` for `k ≤ 12` (multiplying is much cheaper than dividing in the hot loop).
pub const INV_FACTORIAL: [f64; 13] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362880.0,
    1.0 / 3628800.0,
    1.0 / 39916800.0,
    1.0 / 479001600.0,
];

/// Taylor coefficients of a scalar function of time, orders `0..N`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<const N: usize>(pub [f64; N]);

impl<const N: usize> Jet<N> {
    /// A constant: all derivatives zero.
    #[inline]
    pub fn constant(value: f64) -> Self {
        let mut c = [0.0; N];
        c[0] = value;
        Jet(c)
    }

    /// From the value and derivatives `d[0] = f, d[1] = f', …` (at least `N` of them).
    #[inline]
    pub fn from_derivatives(d: &[f64]) -> Self {
        let mut c = [0.0; N];
        for k in 0..N {
            c[k] = d[k] * INV_FACTORIAL[k];
        }
        Jet(c)
    }

    /// The `k`-th time derivative.
    #[inline]
    pub fn derivative(&self, k: usize) -> f64 {
        self.0[k] * FACTORIAL[k]
    }

    /// The value (order 0).
    #[inline]
    pub fn value(&self) -> f64 {
        self.0[0]
    }

    /// `1 / self`. The value must not be zero.
    #[inline]
    pub fn recip(&self) -> Self {
        let mut r = [0.0; N];
        let inv0 = 1.0 / self.0[0];
        r[0] = inv0;
        for n in 1..N {
            let mut s = 0.0;
            for j in 1..=n {
                s += self.0[j] * r[n - j];
            }
            r[n] = -s * inv0;
        }
        Jet(r)
    }

    /// `self / rhs`.
    #[inline]
    pub fn div(&self, rhs: &Self) -> Self {
        let mut q = [0.0; N];
        let inv0 = 1.0 / rhs.0[0];
        for n in 0..N {
            let mut s = self.0[n];
            for j in 1..=n {
                s -= rhs.0[j] * q[n - j];
            }
            q[n] = s * inv0;
        }
        Jet(q)
    }

    /// `√self`. The value must be positive.
    #[inline]
    pub fn sqrt(&self) -> Self {
        let mut r = [0.0; N];
        r[0] = self.0[0].sqrt();
        let inv = 0.5 / r[0];
        for n in 1..N {
            let mut s = self.0[n];
            for j in 1..n {
                s -= r[j] * r[n - j];
            }
            r[n] = s * inv;
        }
        Jet(r)
    }

    /// `self · k` for a constant `k`.
    #[inline]
    pub fn scale(&self, k: f64) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v *= k;
        }
        Jet(r)
    }

    /// `self + k` for a constant `k`.
    #[inline]
    pub fn offset(&self, k: f64) -> Self {
        let mut r = self.0;
        r[0] += k;
        Jet(r)
    }

    /// The first `M ≤ N` coefficients.
    #[inline]
    pub fn truncate<const M: usize>(&self) -> Jet<M> {
        debug_assert!(M <= N);
        let mut r = [0.0; M];
        r.copy_from_slice(&self.0[..M]);
        Jet(r)
    }

    /// The jet of the second time derivative, orders `0..M` (needs `M + 2 ≤ N`).
    #[inline]
    pub fn second_derivative<const M: usize>(&self) -> Jet<M> {
        debug_assert!(M + 2 <= N);
        let mut r = [0.0; M];
        for (k, v) in r.iter_mut().enumerate() {
            *v = ((k + 2) * (k + 1)) as f64 * self.0[k + 2];
        }
        Jet(r)
    }
}

impl<const N: usize> Add for Jet<N> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        let mut r = self.0;
        for k in 0..N {
            r[k] += rhs.0[k];
        }
        Jet(r)
    }
}

impl<const N: usize> Sub for Jet<N> {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        let mut r = self.0;
        for k in 0..N {
            r[k] -= rhs.0[k];
        }
        Jet(r)
    }
}

impl<const N: usize> Neg for Jet<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
}

impl<const N: usize> Mul for Jet<N> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        let mut r = [0.0; N];
        for n in 0..N {
            let mut s = 0.0;
            for j in 0..=n {
                s += self.0[j] * rhs.0[n - j];
            }
            r[n] = s;
        }
        Jet(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(t) = sin t at t0, as a jet.
    fn sin_jet<const N: usize>(t: f64) -> Jet<N> {
        let d: Vec<f64> = (0..N)
            .map(|k| match k % 4 {
                0 => t.sin(),
                1 => t.cos(),
                2 => -t.sin(),
                _ => -t.cos(),
            })
            .collect();
        Jet::from_derivatives(&d)
    }

    #[test]
    fn quotient_and_sqrt_match_closed_form_derivatives() {
        let t = 0.7;
        let s: Jet<4> = sin_jet(t);
        let two = Jet::<4>::constant(2.0);
        // g = sin / (2 + sin): g' = 2 cos / (2 + sin)²
        let g = s.div(&(two + s));
        let expect_d1 = 2.0 * t.cos() / (2.0 + t.sin()).powi(2);
        assert!(
            (g.derivative(1) - expect_d1).abs() < 1e-14,
            "{}",
            g.derivative(1)
        );
        // h = √(2 + sin): h'' = −sin/(2√u) − cos²/(4 u^{3/2})
        let u = 2.0 + t.sin();
        let h = (two + s).sqrt();
        let expect_d2 = -t.sin() / (2.0 * u.sqrt()) - t.cos().powi(2) / (4.0 * u.powf(1.5));
        assert!((h.derivative(2) - expect_d2).abs() < 1e-14);
        // recip agrees with div
        let r = (two + s).recip();
        let q = Jet::<4>::constant(1.0).div(&(two + s));
        for k in 0..4 {
            assert!((r.0[k] - q.0[k]).abs() < 1e-15);
        }
    }

    #[test]
    fn second_derivative_shifts_orders() {
        let t = 0.3;
        let s: Jet<6> = sin_jet(t);
        let dd: Jet<4> = s.second_derivative();
        // (sin)'' = −sin, whose derivatives are −sin, −cos, sin, cos
        assert!((dd.derivative(0) + t.sin()).abs() < 1e-15);
        assert!((dd.derivative(1) + t.cos()).abs() < 1e-15);
        assert!((dd.derivative(2) - t.sin()).abs() < 1e-14);
        assert!((dd.derivative(3) - t.cos()).abs() < 1e-13);
    }
}
