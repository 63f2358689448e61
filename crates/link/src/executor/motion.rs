//! What a trajectory's motion is made of and how it is checked: the refusal
//! kinds, a joint's track of Hermite pieces, each piece's extremes (bounded
//! by its Bernstein hull first, sampled and refined only near a limit) and
//! the saturated step.

use super::LIMIT_SLACK;
use crate::JointSpec;

/// Why a trajectory was refused: its kind (as the diagnostics count them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RefusalKind {
    /// Not well formed (names, lengths, numbers, times).
    Malformed,
    /// Every point is due before now.
    InThePast,
    /// A point due at the start lies away from the commanded position.
    Jump,
    /// It ends moving.
    FinalVelocity,
    /// The motion leaves a joint's position range.
    PositionLimit,
    /// The motion exceeds a joint's speed limit.
    SpeedLimit,
    /// The motion exceeds a joint's acceleration limit.
    AccelLimit,
    /// The robot is not enabled (idle, or enable not held).
    NotEnabled,
    /// The robot is stopped (latched until reset).
    Stopped,
    /// The watchdog tripped.
    Tripped,
    /// The robot is in fault.
    Fault,
}

impl RefusalKind {
    /// Every kind.
    pub const ALL: [RefusalKind; 11] = [
        RefusalKind::Malformed,
        RefusalKind::InThePast,
        RefusalKind::Jump,
        RefusalKind::FinalVelocity,
        RefusalKind::PositionLimit,
        RefusalKind::SpeedLimit,
        RefusalKind::AccelLimit,
        RefusalKind::NotEnabled,
        RefusalKind::Stopped,
        RefusalKind::Tripped,
        RefusalKind::Fault,
    ];

    /// The kind in words, as the diagnostics' keys end (`refused_<name>`).
    pub fn name(self) -> &'static str {
        match self {
            RefusalKind::Malformed => "malformed",
            RefusalKind::InThePast => "in_the_past",
            RefusalKind::Jump => "jump",
            RefusalKind::FinalVelocity => "final_velocity",
            RefusalKind::PositionLimit => "position_limit",
            RefusalKind::SpeedLimit => "speed_limit",
            RefusalKind::AccelLimit => "accel_limit",
            RefusalKind::NotEnabled => "not_enabled",
            RefusalKind::Stopped => "stopped",
            RefusalKind::Tripped => "tripped",
            RefusalKind::Fault => "fault",
        }
    }
}

/// A trajectory refused: its kind and the reason in words.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    /// The kind.
    pub kind: RefusalKind,
    /// The reason (joint, time, value, limit where they apply).
    pub text: String,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

pub(super) fn refuse(kind: RefusalKind, text: String) -> Refusal {
    Refusal { kind, text }
}

pub(super) fn malformed(text: impl Into<String>) -> Refusal {
    refuse(RefusalKind::Malformed, text.into())
}
/// One joint's knots, joined by Hermite polynomials.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Track {
    /// (t s, position, velocity, acceleration), t strictly increasing.
    pub(super) knots: Vec<[f64; 4]>,
    /// Whether accelerations are given (quintic) or not (cubic).
    pub(super) quintic: bool,
}

impl Track {
    pub(super) fn hold(p: f64) -> Track {
        Track {
            knots: vec![[0.0, p, 0.0, 0.0]],
            quintic: false,
        }
    }

    pub(super) fn end_s(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k[0])
    }

    /// Position, velocity, acceleration at `t`.
    pub(super) fn eval(&self, t: f64) -> [f64; 3] {
        let k = &self.knots;
        let Some(last) = k.last() else {
            return [0.0; 3];
        };
        if t >= last[0] {
            return [last[1], 0.0, 0.0];
        }
        if t <= k[0][0] {
            return [k[0][1], k[0][2], k[0][3]];
        }
        let i = k.partition_point(|q| q[0] <= t).saturating_sub(1);
        let (a, b) = (k[i], k[i + 1]);
        hermite(a, b, t, self.quintic)
    }
}

/// The Hermite polynomial from knot `a` to knot `b` at `t` (quintic with
/// accelerations, cubic without): position, velocity, acceleration.
pub(super) fn hermite(a: [f64; 4], b: [f64; 4], t: f64, quintic: bool) -> [f64; 3] {
    let h = b[0] - a[0];
    let s = ((t - a[0]) / h).clamp(0.0, 1.0);
    let c = poly(a, b, quintic);
    let (p, dp, ddp) = if quintic {
        (
            c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5])))),
            c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5]))),
            2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5])),
        )
    } else {
        (
            c[0] + s * (c[1] + s * (c[2] + s * c[3])),
            c[1] + s * (2.0 * c[2] + s * 3.0 * c[3]),
            2.0 * c[2] + s * 6.0 * c[3],
        )
    };
    [p, dp / h, ddp / (h * h)]
}

/// The largest values of one polynomial piece: position range, largest |speed|
/// and |acceleration| with the instants they occur at.
#[derive(Clone, Copy, Debug)]
pub(super) struct Extremes {
    pub(super) p_min: (f64, f64),
    pub(super) p_max: (f64, f64),
    pub(super) v_abs: (f64, f64),
    pub(super) a_abs: (f64, f64),
}

/// The extremes of the Hermite piece from knot `a` to knot `b`: sampled at
/// 32 intervals, then each largest value that comes above its entry in
/// `refine_above` (largest position, negated smallest position, |speed|,
/// |acceleration|: the values near a limit) refined by a golden-section
/// search over the two intervals about its sample.
pub(super) fn extremes(
    a: [f64; 4],
    b: [f64; 4],
    quintic: bool,
    refine_above: [f64; 4],
) -> Extremes {
    const N: usize = 32;
    let h = b[0] - a[0];
    let at = |s: f64| hermite(a, b, a[0] + s * h, quintic);
    let samples: Vec<[f64; 3]> = (0..=N).map(|k| at(k as f64 / N as f64)).collect();
    // The sample index maximising `f`, refined about it: (value, s).
    let best = |f: &dyn Fn(&[f64; 3]) -> f64, above: f64| -> (f64, f64) {
        let (k, top) = samples
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |acc, (k, x)| {
                if f(x) > acc.1 {
                    (k, f(x))
                } else {
                    acc
                }
            });
        if top <= above {
            return (top, a[0] + k as f64 / N as f64 * h);
        }
        let (mut lo, mut hi) = (
            k.saturating_sub(1) as f64 / N as f64,
            ((k + 1).min(N)) as f64 / N as f64,
        );
        let g = |s: f64| f(&at(s));
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        let (mut f1, mut f2) = (g(x1), g(x2));
        for _ in 0..24 {
            if f1 < f2 {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + r * (hi - lo);
                f2 = g(x2);
            } else {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - r * (hi - lo);
                f1 = g(x1);
            }
        }
        let (v, s) = [(f1, x1), (f2, x2), (f(&samples[k]), k as f64 / N as f64)]
            .into_iter()
            .fold(
                (f64::NEG_INFINITY, 0.0),
                |m, c| if c.0 > m.0 { c } else { m },
            );
        (v, a[0] + s * h)
    };
    let p_max = best(&|x| x[0], refine_above[0]);
    let p_min = best(&|x| -x[0], refine_above[1]);
    Extremes {
        p_min: (-p_min.0, p_min.1),
        p_max,
        v_abs: best(&|x| x[1].abs(), refine_above[2]),
        a_abs: best(&|x| x[2].abs(), refine_above[3]),
    }
}

/// The Hermite piece from knot `a` to knot `b` as a polynomial in s = (t -
/// t_a) / h, power basis (degree 5; a cubic's top two are zero): p(s) = c0 +
/// c1 s + … + c5 s⁵ matching p, p' (and p'' for a quintic) at both ends.
pub(super) fn poly(a: [f64; 4], b: [f64; 4], quintic: bool) -> [f64; 6] {
    let h = b[0] - a[0];
    let (p0, v0, p1, v1) = (a[1], a[2] * h, b[1], b[2] * h);
    let d = p1 - p0;
    if quintic {
        let (a0, a1) = (a[3] * h * h, b[3] * h * h);
        [
            p0,
            v0,
            0.5 * a0,
            10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1,
            -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1,
            6.0 * d - 3.0 * (v0 + v1) - 0.5 * a0 + 0.5 * a1,
        ]
    } else {
        [
            p0,
            v0,
            3.0 * d - 2.0 * v0 - v1,
            -2.0 * d + v0 + v1,
            0.0,
            0.0,
        ]
    }
}

/// The range of the polynomial `c` (power basis, degree `c.len() - 1`) over
/// s in 0 … 1, bounded by its Bernstein coefficients (a polynomial lies in
/// their hull): (lowest, highest), never narrower than the true range.
pub(super) fn hull<const N: usize>(c: [f64; N]) -> (f64, f64) {
    // Binomial coefficients C(n, k) for n ≤ 5.
    const BINOM: [[f64; 6]; 6] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
        [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
    ];
    let n = N - 1;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..=n {
        let mut b = 0.0;
        for i in 0..=k {
            b += BINOM[k][i] / BINOM[n][i] * c[i];
        }
        lo = lo.min(b);
        hi = hi.max(b);
    }
    (lo, hi)
}

/// Whether the piece from knot `a` to `b` keeps joint `j`'s limits by its
/// Bernstein hulls alone (a cheap, sufficient test).
pub(super) fn piece_surely_within(j: &JointSpec, a: [f64; 4], b: [f64; 4], quintic: bool) -> bool {
    let h = b[0] - a[0];
    let c = poly(a, b, quintic);
    let dv = [c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 5.0 * c[5]];
    let da = [2.0 * c[2], 6.0 * c[3], 12.0 * c[4], 20.0 * c[5]];
    let (p_lo, p_hi) = hull(c);
    let (v_lo, v_hi) = hull(dv);
    let (a_lo, a_hi) = hull(da);
    p_lo >= j.min_m
        && p_hi <= j.max_m
        && v_lo.abs().max(v_hi.abs()) / h <= j.speed_max_mps.abs()
        && a_lo.abs().max(a_hi.abs()) / (h * h) <= j.accel_max_mps2.abs()
}

/// The first limit the piece from knot `a` to `b` breaks on joint `j`, with
/// times given from `start_s` and the piece named by `what`.
pub(super) fn piece_within(
    j: &JointSpec,
    a: [f64; 4],
    b: [f64; 4],
    quintic: bool,
    start_s: f64,
    what: &dyn Fn() -> String,
) -> Result<(), Refusal> {
    if piece_surely_within(j, a, b, quintic) {
        return Ok(());
    }
    // Refined only near a limit: within 1 cm of the position range, above
    // half the speed or acceleration limit.
    let what = what();
    let e = extremes(
        a,
        b,
        quintic,
        [
            j.max_m - 0.01,
            -(j.min_m + 0.01),
            0.5 * j.speed_max_mps.abs(),
            0.5 * j.accel_max_mps2.abs(),
        ],
    );
    let slack = |lim: f64| lim.abs() * (1.0 + LIMIT_SLACK) + 1e-12;
    let name = j.name;
    let (lo, hi) = (
        j.min_m - slack(j.min_m) + j.min_m.abs(),
        j.max_m + slack(j.max_m) - j.max_m.abs(),
    );
    for (p, t) in [e.p_min, e.p_max] {
        if p < lo || p > hi {
            return Err(refuse(
                RefusalKind::PositionLimit,
                format!(
                    "joint `{name}`: position {p:.4} m at {:.4} s ({what}) outside its limits {:.4} … {:.4} m",
                    t - start_s,
                    j.min_m,
                    j.max_m
                ),
            ));
        }
    }
    for (kind, quantity, (peak, t), limit, unit) in [
        (
            RefusalKind::SpeedLimit,
            "speed",
            e.v_abs,
            j.speed_max_mps,
            "m/s",
        ),
        (
            RefusalKind::AccelLimit,
            "acceleration",
            e.a_abs,
            j.accel_max_mps2,
            "m/s²",
        ),
    ] {
        if peak > slack(limit) {
            return Err(refuse(
                kind,
                format!(
                    "joint `{name}`: {quantity} {peak:.4} {unit} at {:.4} s ({what}) over its limit {limit:.4} {unit}",
                    t - start_s
                ),
            ));
        }
    }
    Ok(())
}

/// One joint's saturated step: constant acceleration `a` from (`p0`, `v0`)
/// at `t0`, up to `t1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Saturated {
    pub(super) t0: f64,
    pub(super) t1: f64,
    pub(super) p0: f64,
    pub(super) v0: f64,
    pub(super) a: f64,
}

impl Saturated {
    pub(super) fn eval(&self, t: f64) -> [f64; 3] {
        let d = t - self.t0;
        [
            self.p0 + self.v0 * d + 0.5 * self.a * d * d,
            self.v0 + self.a * d,
            self.a,
        ]
    }
}
