//! The reference plants' equations of motion, in minimal coordinates.
//!
//! How it works: every cable direction is two angles, `u(α, β) = (sin β,
//! −sin α cos β, −cos α cos β)` (singular only when the cable is horizontal).
//! Projecting Newton's law on `∂u/∂α` and `∂u/∂β` (both ⟂ u) removes the
//! tensions (Kane's method); the tensions then follow from the motion. The
//! `single` plant has one cable of length `l(t)` from the winch point, the
//! `double` plant the MC to the CC and the link to the SU (four angles, a 4×4
//! mass matrix solved by blocks).

use crate::{dot, ActuatorCommand};

/// Direction `u(α, β)` and its partial derivatives up to second order.
struct Dir {
    u: [f64; 3],
    ua: [f64; 3],
    ub: [f64; 3],
    uaa: [f64; 3],
    uab: [f64; 3],
    ubb: [f64; 3],
}

/// `(sin x, cos x)`: for |x| ≤ π/4 (a cable within 45° of hanging straight,
/// the plants' usual case) from the minimax polynomials of fdlibm's kernels
/// (`__kernel_sin`, `__kernel_cos`, as musl has them), which are under one
/// ulp from the true values; otherwise (and for NaN) the library's.
/// Inlined plain arithmetic, the same bits on every machine (the double
/// plant makes 16 a step).
fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > std::f64::consts::FRAC_PI_4 {
        return x.sin_cos();
    }
    const S1: f64 = -0.16666666666666632;
    const S2: f64 = 0.00833333333332249;
    const S3: f64 = -0.0001984126982985795;
    const S4: f64 = 2.7557313707070068e-06;
    const S5: f64 = -2.5050760253406863e-08;
    const S6: f64 = 1.58969099521155e-10;
    const C1: f64 = 0.0416666666666666;
    const C2: f64 = -0.001388888888887411;
    const C3: f64 = 2.480158728947673e-05;
    const C4: f64 = -2.7557314351390663e-07;
    const C5: f64 = 2.087572321298175e-09;
    const C6: f64 = -1.1359647557788195e-11;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let sin = x + z * x * (S1 + z * r);
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let cos = one_minus + (((1.0 - one_minus) - hz) + z * r);
    (sin, cos)
}

/// [`dir_of`] the sines and cosines of [`sin_cos`] (the double plant's two
/// directions: four independent calls, which the polynomial's plain
/// arithmetic overlaps).
fn dir(a: f64, b: f64) -> Dir {
    dir_of(sin_cos(a), sin_cos(b))
}

/// [`dir_of`] the library's sines and cosines (the single plant's one
/// direction: its two calls in a row measured faster than the polynomial's
/// longer chain of dependent steps).
fn dir_lib(a: f64, b: f64) -> Dir {
    dir_of(a.sin_cos(), b.sin_cos())
}

/// The direction from `(sin α, cos α)` and `(sin β, cos β)`.
fn dir_of((sa, ca): (f64, f64), (sb, cb): (f64, f64)) -> Dir {
    Dir {
        u: [sb, -sa * cb, -ca * cb],
        ua: [0.0, -ca * cb, sa * cb],
        ub: [cb, sa * sb, ca * sb],
        uaa: [0.0, sa * cb, ca * cb],
        uab: [0.0, ca * sb, -sa * sb],
        ubb: [-sb, sa * cb, ca * cb],
    }
}

/// Angles of a unit direction `u` (inverse of [`dir`]).
pub(super) fn angles_of(u: [f64; 3]) -> (f64, f64) {
    let b = u[0].clamp(-1.0, 1.0).asin();
    let a = (-u[1]).atan2(-u[2]);
    (a, b)
}

impl Dir {
    /// `u̇` and the velocity-product part of `ü` for angle rates `(ad, bd)`.
    fn rates(&self, ad: f64, bd: f64) -> ([f64; 3], [f64; 3]) {
        let mut ud = [0.0; 3];
        let mut h = [0.0; 3];
        for k in 0..3 {
            ud[k] = self.ua[k] * ad + self.ub[k] * bd;
            h[k] = self.uaa[k] * ad * ad + 2.0 * self.uab[k] * ad * bd + self.ubb[k] * bd * bd;
        }
        (ud, h)
    }
}

/// The reference plants' state: angles then rates. Single uses the first 2 + 2.
pub(super) type State = [f64; 8];

/// The two reference plants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Reference {
    Single,
    Double,
}

/// A reference plant's dynamics: which pendulum and its physical parameters.
pub(super) struct Dyn {
    pub(super) kind: Reference,
    /// SU mass, kg.
    pub(super) m_su: f64,
    /// CC mass, kg (`double` only).
    pub(super) m_cc: f64,
    /// Gravity, world frame, m/s².
    pub(super) g: [f64; 3],
}

/// What a state shows (world frame): SU position m and velocity m/s, the CC
/// (`None` for `single`), the MC and link tensions N (link `None` for `single`).
pub(super) struct Out {
    pub(super) su: [f64; 3],
    pub(super) su_vel: [f64; 3],
    pub(super) cc: Option<[f64; 3]>,
    pub(super) mc_tension: f64,
    pub(super) link_tension: Option<f64>,
}

impl Dyn {
    /// State derivative for commands `c` and external force on the SU `f_su`.
    pub(super) fn deriv(&self, c: &ActuatorCommand, x: &State, f_su: [f64; 3]) -> State {
        match self.kind {
            Reference::Single => self.deriv_single(c, x, f_su),
            Reference::Double => self.deriv_double(c, x, f_su),
        }
    }

    /// [`Dyn::deriv`] and [`Dyn::output`] at one state, the same values, the
    /// cables' directions worked out once (a plant's output at a step's start
    /// is followed by that step, whose first stage is this derivative).
    pub(super) fn deriv_and_output(
        &self,
        c: &ActuatorCommand,
        x: &State,
        f_su: [f64; 3],
    ) -> (State, Out) {
        match self.kind {
            Reference::Single => {
                let d = dir_lib(x[0], x[1]);
                let dx = self.deriv_single_along(c, x, f_su, &d);
                let out = self.output_single_along(c, x, f_su, &dx, &d);
                (dx, out)
            }
            Reference::Double => {
                let (d1, d2) = (dir(x[0], x[1]), dir(x[2], x[3]));
                let dx = self.deriv_double_along(c, x, f_su, &d1, &d2);
                let out = self.output_double_along(c, x, f_su, &dx, &d1, &d2);
                (dx, out)
            }
        }
    }

    /// [`Dyn::deriv`] of the single pendulum: one cable from the winch point.
    fn deriv_single(&self, c: &ActuatorCommand, x: &State, f_su: [f64; 3]) -> State {
        self.deriv_single_along(c, x, f_su, &dir_lib(x[0], x[1]))
    }

    /// [`Dyn::deriv_single`] with the cable's direction `d` at `x` given.
    fn deriv_single_along(&self, c: &ActuatorCommand, x: &State, f_su: [f64; 3], d: &Dir) -> State {
        let mut dx = [0.0; 8];
        let (ad, bd) = (x[2], x[3]);
        let (ud, h) = d.rates(ad, bd);
        let [l, lr, la] = c.l1;
        let mut rhs = [0.0; 3];
        for k in 0..3 {
            rhs[k] = self.g[k] + f_su[k] / self.m_su
                - c.s_acc[k]
                - la * d.u[k]
                - 2.0 * lr * ud[k]
                - l * h[k];
        }
        let cb2 = d.ub[0] * d.ub[0]; // cos²β
        dx[0] = ad;
        dx[1] = bd;
        dx[2] = dot(rhs, d.ua) / (l * cb2);
        dx[3] = dot(rhs, d.ub) / l;
        dx
    }

    /// [`Dyn::deriv`] of the double pendulum: the MC to the CC, the link to the SU.
    fn deriv_double(&self, c: &ActuatorCommand, x: &State, f_su: [f64; 3]) -> State {
        self.deriv_double_along(c, x, f_su, &dir(x[0], x[1]), &dir(x[2], x[3]))
    }

    /// [`Dyn::deriv_double`] with the MC's direction `d1` and the link's `d2` at `x` given.
    fn deriv_double_along(
        &self,
        c: &ActuatorCommand,
        x: &State,
        f_su: [f64; 3],
        d1: &Dir,
        d2: &Dir,
    ) -> State {
        let mut dx = [0.0; 8];
        let (q1d, q2d) = ([x[4], x[5]], [x[6], x[7]]);
        let (u1d, h1) = d1.rates(q1d[0], q1d[1]);
        let (u2d, h2) = d2.rates(q2d[0], q2d[1]);
        let [l1, l1r, l1a] = c.l1;
        let [l2, l2r, l2a] = link_of(c);
        let mt = self.m_su + self.m_cc;
        let mut a_cc0 = [0.0; 3];
        let mut a2 = [0.0; 3];
        for k in 0..3 {
            a_cc0[k] = c.s_acc[k] + l1a * d1.u[k] + 2.0 * l1r * u1d[k] + l1 * h1[k];
            a2[k] = l2a * d2.u[k] + 2.0 * l2r * u2d[k] + l2 * h2[k];
        }
        let j1 = [d1.ua, d1.ub];
        let j2 = [d2.ua, d2.ub];
        let mut r1 = [0.0; 3];
        let mut r2 = [0.0; 3];
        for k in 0..3 {
            r1[k] = mt * self.g[k] + f_su[k] - mt * a_cc0[k] - self.m_su * a2[k];
            r2[k] = self.m_su * self.g[k] + f_su[k] - self.m_su * (a_cc0[k] + a2[k]);
        }
        // [A B; C D] [q̈₁; q̈₂] = [b₁; b₂] with 2×2 blocks. The columns of each
        // J are orthogonal (|u_α|² = cos²β, |u_β|² = 1), so A and D are
        // diagonal: eliminate q̈₁, solve the 2×2 Schur complement for q̈₂.
        let a = [mt * l1 * dot(j1[0], j1[0]), mt * l1 * dot(j1[1], j1[1])];
        let d = [
            self.m_su * l2 * dot(j2[0], j2[0]),
            self.m_su * l2 * dot(j2[1], j2[1]),
        ];
        let bm = [
            [
                self.m_su * l2 * dot(j1[0], j2[0]),
                self.m_su * l2 * dot(j1[0], j2[1]),
            ],
            [
                self.m_su * l2 * dot(j1[1], j2[0]),
                self.m_su * l2 * dot(j1[1], j2[1]),
            ],
        ];
        let cm = [
            [
                self.m_su * l1 * dot(j2[0], j1[0]),
                self.m_su * l1 * dot(j2[0], j1[1]),
            ],
            [
                self.m_su * l1 * dot(j2[1], j1[0]),
                self.m_su * l1 * dot(j2[1], j1[1]),
            ],
        ];
        let b1 = [dot(j1[0], r1), dot(j1[1], r1)];
        let b2 = [dot(j2[0], r2), dot(j2[1], r2)];
        let (q1dd, q2dd) = solve_blocks(a, d, bm, cm, b1, b2);
        let qdd = [q1dd[0], q1dd[1], q2dd[0], q2dd[1]];
        dx[0] = q1d[0];
        dx[1] = q1d[1];
        dx[2] = q2d[0];
        dx[3] = q2d[1];
        dx[4..8].copy_from_slice(&qdd);
        dx
    }

    /// [`Dyn::deriv_and_output`]'s output of the single pendulum: position,
    /// velocity and tension of state `x` under `c`, with `dx` its state
    /// derivative and `d` its cable's direction.
    fn output_single_along(
        &self,
        c: &ActuatorCommand,
        x: &State,
        f_su: [f64; 3],
        dx: &State,
        d: &Dir,
    ) -> Out {
        let (ud, h) = d.rates(x[2], x[3]);
        let [l, lr, la] = c.l1;
        let mut su = [0.0; 3];
        let mut v = [0.0; 3];
        let mut acc = [0.0; 3];
        for k in 0..3 {
            su[k] = c.s[k] + l * d.u[k];
            v[k] = c.s_vel[k] + lr * d.u[k] + l * ud[k];
            acc[k] = c.s_acc[k]
                + la * d.u[k]
                + 2.0 * lr * ud[k]
                + l * (h[k] + d.ua[k] * dx[2] + d.ub[k] * dx[3]);
        }
        // The cable pulls the SU along −u with tension T: m r̈ = m g + F − T u.
        let t = dot(
            [
                self.m_su * (self.g[0] - acc[0]) + f_su[0],
                self.m_su * (self.g[1] - acc[1]) + f_su[1],
                self.m_su * (self.g[2] - acc[2]) + f_su[2],
            ],
            d.u,
        );
        Out {
            su,
            su_vel: v,
            cc: None,
            mc_tension: t,
            link_tension: None,
        }
    }

    /// [`Dyn::deriv_and_output`]'s output of the double pendulum: positions,
    /// velocities and tensions of state `x` under `c`, with `dx` its state
    /// derivative and `d1`, `d2` its cables' directions.
    fn output_double_along(
        &self,
        c: &ActuatorCommand,
        x: &State,
        f_su: [f64; 3],
        dx: &State,
        d1: &Dir,
        d2: &Dir,
    ) -> Out {
        let (u1d, h1) = d1.rates(x[4], x[5]);
        let (u2d, h2) = d2.rates(x[6], x[7]);
        let [l1, l1r, l1a] = c.l1;
        let [l2, l2r, l2a] = link_of(c);
        let mut cc = [0.0; 3];
        let mut su = [0.0; 3];
        let mut v = [0.0; 3];
        let mut a_cc = [0.0; 3];
        let mut a_su = [0.0; 3];
        for k in 0..3 {
            cc[k] = c.s[k] + l1 * d1.u[k];
            su[k] = cc[k] + l2 * d2.u[k];
            let v_cc = c.s_vel[k] + l1r * d1.u[k] + l1 * u1d[k];
            v[k] = v_cc + l2r * d2.u[k] + l2 * u2d[k];
            a_cc[k] = c.s_acc[k]
                + l1a * d1.u[k]
                + 2.0 * l1r * u1d[k]
                + l1 * (h1[k] + d1.ua[k] * dx[4] + d1.ub[k] * dx[5]);
            a_su[k] = a_cc[k]
                + l2a * d2.u[k]
                + 2.0 * l2r * u2d[k]
                + l2 * (h2[k] + d2.ua[k] * dx[6] + d2.ub[k] * dx[7]);
        }
        let f_link: [f64; 3] = std::array::from_fn(|k| self.m_su * (self.g[k] - a_su[k]) + f_su[k]);
        let link_t = dot(f_link, d2.u);
        // The MC carries the CC and what the link pulls on it.
        let f_mc: [f64; 3] = std::array::from_fn(|k| self.m_cc * (self.g[k] - a_cc[k]) + f_link[k]);
        Out {
            su,
            su_vel: v,
            cc: Some(cc),
            mc_tension: dot(f_mc, d1.u),
            link_tension: Some(link_t),
        }
    }
}

/// The link's length, rate and acceleration in `c`: commands without a link
/// hang the SU at the main cable's end (a link of length 0).
fn link_of(c: &ActuatorCommand) -> [f64; 3] {
    c.l2.unwrap_or([0.0; 3])
}

/// Solve `[A B; C D] [q̈₁; q̈₂] = [b₁; b₂]` for 2×2 blocks with `A`, `D` diagonal
/// (given as their diagonals): eliminate q̈₁, solve the Schur complement for q̈₂.
fn solve_blocks(
    a: [f64; 2],
    d: [f64; 2],
    bm: [[f64; 2]; 2],
    cm: [[f64; 2]; 2],
    b1: [f64; 2],
    b2: [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    // S = D − C A⁻¹ B, t = b₂ − C A⁻¹ b₁
    let mut sm = [[0.0; 2]; 2];
    let mut t = [0.0; 2];
    for i in 0..2 {
        for j in 0..2 {
            sm[i][j] = if i == j { d[i] } else { 0.0 }
                - (cm[i][0] * bm[0][j] / a[0] + cm[i][1] * bm[1][j] / a[1]);
        }
        t[i] = b2[i] - (cm[i][0] * b1[0] / a[0] + cm[i][1] * b1[1] / a[1]);
    }
    let det = sm[0][0] * sm[1][1] - sm[0][1] * sm[1][0];
    let q2dd = [
        (t[0] * sm[1][1] - sm[0][1] * t[1]) / det,
        (sm[0][0] * t[1] - sm[1][0] * t[0]) / det,
    ];
    let q1dd = [
        (b1[0] - bm[0][0] * q2dd[0] - bm[0][1] * q2dd[1]) / a[0],
        (b1[1] - bm[1][0] * q2dd[0] - bm[1][1] * q2dd[1]) / a[1],
    ];
    (q1dd, q2dd)
}

#[cfg(test)]
mod sin_cos_tests {
    use super::sin_cos;

    /// How many representable doubles apart `a` and `b` are (same sign).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Within one ulp of the library's over a million seeded angles across
    /// ±π/4 (and the ends, tiny angles and zeros); the library's own answer
    /// beyond, for infinities and for NaN.
    #[test]
    fn sin_cos_is_the_librarys_within_one_ulp() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let q = std::f64::consts::FRAC_PI_4;
        let mut xs: Vec<f64> = (0..1_000_000).map(|_| (2.0 * next() - 1.0) * q).collect();
        xs.extend([0.0, -0.0, q, -q, 1e-300, -1e-300, 1e-8, 0.1, -0.5]);
        let (mut worst_sin, mut worst_cos) = (0, 0);
        for &x in &xs {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            worst_sin = worst_sin.max(ulps(s, ls));
            worst_cos = worst_cos.max(ulps(c, lc));
        }
        assert!(
            worst_sin <= 1 && worst_cos <= 1,
            "sin {worst_sin} ulp, cos {worst_cos} ulp"
        );
        for x in [q * (1.0 + 1e-15), -1.0, 2.5, -100.0, 1e10, f64::INFINITY] {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (ls.to_bits(), lc.to_bits()),
                "{x}"
            );
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
