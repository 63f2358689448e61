//! The reference plants' integrators over the state vector.
//!
//! How it works: [`rk4`] takes one classical Runge–Kutta step; [`dopri5`]
//! crosses a span with the adaptive Dormand–Prince 5(4) pair, carrying its own
//! step size from call to call and accepting a step when the mixed
//! absolute/relative error estimate is within the tolerance.

use super::dynamics::State;

/// One fixed RK4 step of `h` from `t`; `k1`, when given, is `f(t, x)`
/// already known (the plant's output at the step's start worked it out).
pub(super) fn rk4(
    f: &impl Fn(f64, &State) -> State,
    t: f64,
    x: &State,
    h: f64,
    k1: Option<State>,
) -> State {
    let add = |x: &State, k: &State, s: f64| -> State { std::array::from_fn(|i| x[i] + s * k[i]) };
    let k1 = k1.unwrap_or_else(|| f(t, x));
    let k2 = f(t + 0.5 * h, &add(x, &k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, &add(x, &k2, 0.5 * h));
    let k4 = f(t + h, &add(x, &k3, h));
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Dormand–Prince nodes.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Dormand–Prince stage coefficients (row s: the weights of stages 0 … s−1).
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights (the solution carried on).
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// Fourth-order weights (for the error estimate).
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Dormand–Prince 5(4) from `t` to `t + span`, adapting its own steps to `tol`
/// (mixed absolute/relative); `h` carries the step size between calls.
pub(super) fn dopri5(
    f: &impl Fn(f64, &State) -> State,
    t: f64,
    x: &State,
    span: f64,
    h: &mut f64,
    tol: f64,
) -> State {
    let mut x = *x;
    let mut tc = t;
    let t_end = t + span;
    let mut guard = 0;
    while tc < t_end - 1e-15 && guard < 10_000 {
        guard += 1;
        let step = h.min(t_end - tc);
        let mut k = [[0.0; 8]; 7];
        for s in 0..7 {
            let xs: State = std::array::from_fn(|i| {
                x[i] + step * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>()
            });
            k[s] = f(tc + C[s] * step, &xs);
        }
        let x5: State =
            std::array::from_fn(|i| x[i] + step * (0..7).map(|s| B5[s] * k[s][i]).sum::<f64>());
        let x4: State =
            std::array::from_fn(|i| x[i] + step * (0..7).map(|s| B4[s] * k[s][i]).sum::<f64>());
        let err = (0..8)
            .map(|i| ((x5[i] - x4[i]) / (tol * (1.0 + x[i].abs().max(x5[i].abs())))).powi(2))
            .sum::<f64>()
            .sqrt()
            / (8f64).sqrt();
        if err <= 1.0 {
            tc += step;
            x = x5;
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        *h = (step * factor).max(1e-9);
    }
    x
}
