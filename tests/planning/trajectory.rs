//! Trajectories: exact derivatives (against finite differences computed here),
//! continuity at joins and replans up to order k, rest at both ends.
#![allow(clippy::needless_range_loop)]

use acroboter::planning::{
    paper_fit_coefficients, rest_to_rest_coefficients, Derivs, Path, Segment, NDERIV,
};
use proptest::prelude::*;

/// Central finite difference of derivative `n − 1` gives derivative `n`. The error
/// of the difference is rounding (∝ |f⁽ⁿ⁻¹⁾|/h) plus truncation (∝ h²|f⁽ⁿ⁺²⁾|), so
/// the tolerance is relative to the neighbouring orders' size.
fn fd_check(f: impl Fn(f64) -> Derivs, t: f64, max_order: usize, tol_rel: f64) {
    let h = 1e-5;
    let a = f(t - h);
    let b = f(t + h);
    let c = f(t);
    for axis in 0..3 {
        for n in 1..=max_order {
            let fd = (b[axis][n - 1] - a[axis][n - 1]) / (2.0 * h);
            let exact = c[axis][n];
            let next = if n + 1 < NDERIV {
                c[axis][n + 1].abs()
            } else {
                0.0
            };
            let scale = 1.0 + exact.abs() + c[axis][n - 1].abs() + next;
            assert!(
                (fd - exact).abs() <= tol_rel * scale,
                "axis {axis} order {n} at t = {t}: analytic {exact}, finite difference {fd}"
            );
        }
    }
}

#[test]
fn rest_to_rest_derivatives_match_finite_differences_to_order_8() {
    for k in [4, 6] {
        let seg = Segment::rest_to_rest(1.0, 2.0, [0.1, -0.2, -0.8], [0.4, 0.3, -0.6], k).unwrap();
        for i in 1..20 {
            let t = 1.0 + 2.0 * i as f64 / 20.0;
            fd_check(|t| seg.eval(t), t, 8, 1e-5);
        }
    }
}

#[test]
fn rest_to_rest_is_at_rest_at_both_ends_up_to_order_k_and_not_beyond() {
    for k in [2, 4, 6, 7] {
        let seg = Segment::rest_to_rest(0.0, 1.5, [0.0; 3], [1.0, 2.0, -0.5], k).unwrap();
        let a = seg.eval(0.0);
        let b = seg.eval(1.5);
        assert_eq!([a[0][0], a[1][0], a[2][0]], [0.0, 0.0, 0.0]);
        assert!(
            (b[0][0] - 1.0).abs() < 1e-9 && (b[2][0] + 0.5).abs() < 1e-9,
            "k={k}: end {:?}",
            [b[0][0], b[2][0]]
        );
        for n in 1..=k {
            for axis in 0..3 {
                assert!(
                    a[axis][n].abs() < 1e-9 && b[axis][n].abs() < 1e-9,
                    "k={k} order {n}"
                );
            }
        }
        // order k+1 is not zero: the polynomial is exactly C^k at rest
        assert!(
            a[0][k + 1].abs() > 1e-3,
            "k={k}: derivative k+1 should not vanish"
        );
    }
}

#[test]
fn smoothstep_matches_the_binomial_closed_form() {
    // s(τ) = τ^{k+1} Σ_j C(k+j, j) (k+1 … ) — the standard form: Σ_{j=0}^{k} C(k+j, j) (1−τ)^j τ^{k+1}
    let binom =
        |n: u64, r: u64| -> f64 { (1..=r).fold(1.0, |acc, i| acc * (n + 1 - i) as f64 / i as f64) };
    for k in [3usize, 4, 6] {
        let c = rest_to_rest_coefficients(k).unwrap();
        for i in 0..=10 {
            let tau = i as f64 / 10.0;
            let poly: f64 = c
                .iter()
                .enumerate()
                .map(|(j, a)| a * tau.powi(j as i32))
                .sum();
            let closed: f64 = (0..=k as u64)
                .map(|j| binom(k as u64 + j, j) * (1.0 - tau).powi(j as i32))
                .sum::<f64>()
                * tau.powi(k as i32 + 1);
            assert!(
                (poly - closed).abs() < 1e-9,
                "k={k} τ={tau}: {poly} vs {closed}"
            );
        }
    }
}

#[test]
fn replanning_mid_move_is_continuous_up_to_order_k() {
    for k in [4, 6] {
        let mut path = Path::new();
        path.push(Segment::rest_to_rest(0.0, 2.0, [0.0, 0.0, -0.8], [0.5, 0.2, -0.7], k).unwrap());
        let t_switch = 0.83;
        let new = path.replanned(t_switch, [0.1, 0.6, -0.9], 1.7, k).unwrap();
        let before = path.eval(t_switch);
        let after = new.eval(t_switch);
        let kept = new.segments[0].eval(t_switch);
        for axis in 0..3 {
            for n in 0..=k {
                let scale = 1.0 + before[axis][n].abs();
                assert!(
                    (before[axis][n] - after[axis][n]).abs() < 1e-8 * scale,
                    "k={k} axis {axis} order {n}: {} before the switch, {} after",
                    before[axis][n],
                    after[axis][n]
                );
                assert!(
                    (kept[axis][n] - before[axis][n]).abs() < 1e-8 * scale,
                    "truncated segment differs"
                );
            }
        }
        // the new segment ends at rest on the target
        let end = new.eval(t_switch + 1.7);
        assert!((end[1][0] - 0.6).abs() < 1e-12);
        for n in 1..=k {
            assert!(end[0][n].abs() < 1e-8);
        }
        // the new segment's derivatives are exact too
        let seg = new.segments.last().unwrap().clone();
        for i in 1..10 {
            fd_check(|t| seg.eval(t), t_switch + 1.7 * i as f64 / 10.0, 8, 1e-5);
        }
        // the old path's time before the switch is kept unchanged
        let early = new.eval(0.3);
        let orig = path.eval(0.3);
        for axis in 0..3 {
            for n in 0..NDERIV {
                assert!(
                    (early[axis][n] - orig[axis][n]).abs() < 1e-9 * (1.0 + orig[axis][n].abs())
                );
            }
        }
    }
}

#[test]
fn paper_fit_is_continuous_but_not_at_rest_at_the_ends() {
    let c = paper_fit_coefficients();
    assert_eq!(c.len(), 7, "degree 6");
    let seg = Segment::paper_fit(0.0, 2.0, [0.0, 0.0, -0.82], [0.3, 0.0, -0.82]);
    let a = seg.eval(0.0);
    let b = seg.eval(2.0);
    assert!(a[0][0].abs() < 1e-15 && (b[0][0] - 0.3).abs() < 1e-12);
    assert!(
        a[0][1].abs() > 1e-4 || a[0][2].abs() > 1e-4,
        "not at rest: {:?}",
        &a[0][..3]
    );
    for i in 1..10 {
        fd_check(|t| seg.eval(t), 0.2 * i as f64, 6, 1e-5);
    }
}

#[test]
fn bad_smoothness_is_an_error() {
    assert!(rest_to_rest_coefficients(0).is_err());
    assert!(rest_to_rest_coefficients(8).is_err());
    assert!(Segment::rest_to_rest(0.0, 1.0, [0.0; 3], [1.0; 3], 9).is_err());
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    (-1.0f64..3.0, -1.0f64..3.0, -2.0f64..-0.3).prop_map(|(x, y, z)| [x, y, z])
}

proptest! {
    // Seeded, so CI runs the same cases every time.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(64),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Random waypoints and durations: joins continuous to order k, derivatives exact.
    #[test]
    fn random_paths_are_ck_at_joins(
        pts in proptest::collection::vec(point(), 2..6),
        durs in proptest::collection::vec(0.3f64..4.0, 5),
        k in 2usize..=7,
    ) {
        let mut path = Path::new();
        let mut t0 = 0.0;
        for (i, w) in pts.windows(2).enumerate() {
            path.push(Segment::rest_to_rest(t0, durs[i], w[0], w[1], k).unwrap());
            t0 += durs[i];
        }
        // Size of each derivative order over the whole path, for relative tolerances.
        let mut size = [[0.0f64; NDERIV]; 3];
        for i in 0..=200 {
            let d = path.eval(path.duration_s() * i as f64 / 200.0);
            for axis in 0..3 {
                for n in 0..NDERIV {
                    size[axis][n] = size[axis][n].max(d[axis][n].abs());
                }
            }
        }
        for j in 0..path.segments.len() - 1 {
            let (a, b) = path.eval_at_join(j);
            for axis in 0..3 {
                prop_assert!((a[axis][0] - b[axis][0]).abs() < 1e-9);
                for n in 1..=k.min(NDERIV - 1) {
                    let tol = 1e-9 * (1.0 + size[axis][n]);
                    prop_assert!(a[axis][n].abs() < tol && b[axis][n].abs() < tol,
                        "order {} at join {}: {} / {}", n, j, a[axis][n], b[axis][n]);
                }
            }
        }
        let mid = 0.5 * path.segments[0].duration_s;
        let seg = path.segments[0].clone();
        fd_check(|t| seg.eval(t), mid, 6, 1e-4);
    }
}
