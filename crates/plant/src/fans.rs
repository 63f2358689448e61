//! The fan array on the SU plate and its allocation.
//!
//! How it works: each fan pushes along the plate's tangent at radius R, so a
//! thrust vector `f` gives the horizontal force and yaw moment `A f` with
//! `A = [t_x; t_y; R]` (3 × n, a failed fan's column zero). With fans failed,
//! a force can come with a moment the law did not ask for (one fan left, two
//! neighbours) and a moment with a force, and clipping each fan at its limit
//! on its own turns a wanted wrench into another one. So
//! [`FanArray::allocate_staged`] does neither: it realises, in priority
//! order, each wanted force (then the moment) *scaled down as a whole* until
//! no fan passes its limit, over the thrusts that give that force with no
//! moment (that moment with no force): of a force the fans cannot give, the
//! orthogonal projection onto what they can. The directions where force and
//! moment come only together are dropped, and a wanted moment with them:
//! fewer than three fans (bar two opposite ones) give no yaw moment. The
//! realised wrench is therefore, stage by stage, a fraction in [0, 1] of (a
//! projection of) what was asked: a failed fan costs authority, never the
//! sign or the balance of the wrench.

use acroboter_inputs::Scene;
use nalgebra::{DMatrix, Matrix2};

/// Singular values below this (the matrices are O(1)) count as zero.
const RANK_TOL: f64 = 1e-9;

/// Components below this are no demand.
const TINY: f64 = 1e-12;

/// The fan array on the SU plate: tangential unit thrust directions (SU frame
/// = world at the plan's yaw), the lever arm, the limit, and the allocation.
#[derive(Clone, Debug)]
pub struct FanArray {
    dirs: Vec<[f64; 2]>,
    radius_m: f64,
    thrust_max_n: f64,
    active: Vec<bool>,
    /// Thrusts that give a force with no moment: `thrust_i = force_rows[i] · F`
    /// (least norm; the force realised is `force_proj F`).
    force_rows: Vec<[f64; 2]>,
    /// Orthogonal projector onto the forces the fans give with no moment.
    force_proj: Matrix2<f64>,
    /// Thrusts that give a moment with no force: `thrust_i = moment_rows[i] · M / R`.
    moment_rows: Vec<f64>,
    /// Whether the fans give a moment with no force.
    moment_free: bool,
}

/// The pseudo-inverse of `m`, singular values under [`RANK_TOL`] dropped.
fn pinv(m: &DMatrix<f64>) -> DMatrix<f64> {
    m.clone()
        .svd(true, true)
        .pseudo_inverse(RANK_TOL)
        .unwrap_or_else(|_| DMatrix::zeros(m.ncols(), m.nrows()))
}

impl FanArray {
    /// The scene's fans with those in `failed` (0-based) giving no thrust.
    pub fn from_scene(scene: &Scene, failed: &[usize]) -> FanArray {
        let f = &scene.fans;
        let n = f.count as usize;
        let yaw = scene.su.yaw_rad;
        let dirs: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let a = f.first_angle_rad + yaw + i as f64 * 2.0 * std::f64::consts::PI / n as f64;
                [-a.sin(), a.cos()]
            })
            .collect();
        let active: Vec<bool> = (0..n).map(|i| !failed.contains(&i)).collect();
        // A over the wrench (Fx, Fy, M / R): column i is (t_x, t_y, 1), zero
        // for a failed fan, so every pseudo-inverse gives a failed fan nothing.
        let a = DMatrix::from_fn(3, n, |r, i| match (active[i], r) {
            (false, _) => 0.0,
            (true, 2) => 1.0,
            (true, r) => dirs[i][r],
        });
        let a_f = a.rows(0, 2).into_owned();
        let a_m = a.rows(2, 1).into_owned();
        let eye = DMatrix::<f64>::identity(n, n);
        // Thrusts with no moment: the projector onto ker A_M; the least-norm
        // thrusts in it for a force, and the forces they reach.
        let pi_m = &eye - pinv(&a_m) * &a_m;
        let af_pim = &a_f * &pi_m;
        let b_f = pinv(&af_pim);
        let p_f = &af_pim * &b_f;
        // Thrusts with no force: likewise on ker A_F.
        let pi_f = &eye - pinv(&a_f) * &a_f;
        let am_pif = &a_m * &pi_f;
        let b_m = pinv(&am_pif);
        let p_m = (&am_pif * &b_m)[(0, 0)];
        let moment_free = p_m > 0.5;
        let clean = |v: f64| if v.abs() < RANK_TOL { 0.0 } else { v };
        FanArray {
            radius_m: f.radius_m,
            thrust_max_n: f.thrust_max_n,
            force_rows: (0..n)
                .map(|i| [clean(b_f[(i, 0)]), clean(b_f[(i, 1)])])
                .collect(),
            force_proj: Matrix2::from_fn(|r, c| clean(p_f[(r, c)])),
            moment_rows: (0..n)
                .map(|i| if moment_free { clean(b_m[(i, 0)]) } else { 0.0 })
                .collect(),
            moment_free,
            dirs,
            active,
        }
    }

    /// Add `s g` to `thrust`, `s` in [0, 1] the largest the limits leave;
    /// whether they cut it (`s` < 1).
    fn add_scaled(&self, thrust: &mut [f64; 6], g: &[f64; 6]) -> bool {
        let t = self.thrust_max_n;
        let mut s: f64 = 1.0;
        for i in 0..6 {
            let room = if g[i] > TINY {
                (t - thrust[i]) / g[i]
            } else if g[i] < -TINY {
                (-t - thrust[i]) / g[i]
            } else {
                continue;
            };
            s = s.min(room.max(0.0));
        }
        for i in 0..6 {
            thrust[i] = (thrust[i] + s * g[i]).clamp(-t, t);
        }
        s < 1.0 - 1e-12
    }

    /// Thrusts (N) for the wanted horizontal force (N, world) and yaw moment
    /// (N m), force first (see [`FanArray::allocate_staged`]); whether the
    /// limits cut either.
    pub fn allocate(&self, force_n: [f64; 2], moment_nm: f64) -> ([f64; 6], bool) {
        self.allocate_staged(&[force_n], moment_nm)
    }

    /// Thrusts (N) for wanted horizontal forces (N, world), in priority order,
    /// then the yaw moment (N m); whether the fans' limits cut any of them.
    ///
    /// Each force is realised as `s_k P F_k`, with `P` the orthogonal
    /// projection onto the forces the working fans give with no moment and
    /// `s_k` in [0, 1] as large as the limits leave after the stages before;
    /// then the moment as `s_M M` by thrusts that give no force, where the
    /// fans can (three or more fans, or two opposite). What the fans give only
    /// as force and moment together (one fan; along the sum of two
    /// neighbours' directions) is never used: it would put in a moment with
    /// the force or a force with the moment, and even its yaw-damping pulses
    /// set the rapier plate spinning.
    pub fn allocate_staged(&self, forces: &[[f64; 2]], moment_nm: f64) -> ([f64; 6], bool) {
        let mut thrust = [0.0; 6];
        let mut saturated = false;
        let n = self.dirs.len().min(6);
        for f in forces {
            let mut g = [0.0; 6];
            for i in 0..n {
                g[i] = self.force_rows[i][0] * f[0] + self.force_rows[i][1] * f[1];
            }
            saturated |= self.add_scaled(&mut thrust, &g);
        }
        if self.moment_free {
            let mut g = [0.0; 6];
            for i in 0..n {
                g[i] = self.moment_rows[i] * moment_nm / self.radius_m;
            }
            saturated |= self.add_scaled(&mut thrust, &g);
        }
        for i in 0..n {
            if !self.active[i] {
                thrust[i] = 0.0;
            }
        }
        (thrust, saturated)
    }

    /// The orthogonal projector (2 × 2, row-major) onto the horizontal forces
    /// the working fans give with no yaw moment: the identity with three or
    /// more fans, a line with two, zero with one or none.
    pub fn force_projector(&self) -> [[f64; 2]; 2] {
        let p = &self.force_proj;
        [[p[(0, 0)], p[(0, 1)]], [p[(1, 0)], p[(1, 1)]]]
    }

    /// The largest thrust of one fan, N.
    pub fn thrust_max_n(&self) -> f64 {
        self.thrust_max_n
    }

    /// Net horizontal force (N, world) and yaw moment (N m) of the thrusts.
    pub fn wrench(&self, thrust: &[f64; 6]) -> ([f64; 2], f64) {
        let mut f = [0.0; 2];
        let mut m = 0.0;
        for (i, d) in self.dirs.iter().enumerate().take(6) {
            f[0] += thrust[i] * d[0];
            f[1] += thrust[i] * d[1];
            m += thrust[i] * self.radius_m;
        }
        (f, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every subset of failed fans short of all six.
    fn subsets() -> impl Iterator<Item = Vec<usize>> {
        (0u32..63).map(|mask| (0..6).filter(|i| mask & (1 << i) != 0).collect())
    }

    fn wanted() -> Vec<([f64; 2], f64)> {
        let mut w = Vec::new();
        for k in 0..12 {
            let a = k as f64 * 0.55;
            for mag in [0.3, 1.5, 6.0, 40.0] {
                for m in [0.0, 0.05, -0.4] {
                    w.push(([mag * a.cos(), mag * a.sin()], m));
                }
            }
        }
        w
    }

    #[test]
    fn the_realised_wrench_is_a_fraction_of_what_is_asked() {
        let scene = Scene::prototype();
        for failed in subsets() {
            let fans = FanArray::from_scene(&scene, &failed);
            let p = fans.force_projector();
            for (f, m) in wanted() {
                let (t, sat) = fans.allocate(f, m);
                for i in 0..6 {
                    assert!(
                        t[i].abs() <= fans.thrust_max_n() + 1e-12,
                        "{failed:?} {t:?}"
                    );
                    if failed.contains(&i) {
                        assert_eq!(t[i], 0.0);
                    }
                }
                let (got, got_m) = fans.wrench(&t);
                let pf = [
                    p[0][0] * f[0] + p[0][1] * f[1],
                    p[1][0] * f[0] + p[1][1] * f[1],
                ];
                let pf2 = pf[0] * pf[0] + pf[1] * pf[1];
                // Never against the force asked, never more of it.
                assert!(
                    got[0] * f[0] + got[1] * f[1] >= -1e-9,
                    "{failed:?} {f:?} {got:?}"
                );
                if m == 0.0 {
                    // No moment asked: none given, and the force is s P F.
                    assert!(got_m.abs() < 1e-9, "{failed:?} {f:?}: moment {got_m}");
                    let s = (got[0] * pf[0] + got[1] * pf[1]) / pf2.max(1e-300);
                    assert!((-1e-9..=1.0 + 1e-9).contains(&s), "{failed:?} {f:?} s {s}");
                    let off = [got[0] - s * pf[0], got[1] - s * pf[1]];
                    assert!(
                        off[0].hypot(off[1]) < 1e-9,
                        "{failed:?} {f:?} {got:?} {pf:?}"
                    );
                    if !sat {
                        assert!(
                            (s - 1.0).abs() < 1e-9 || pf2 < 1e-18,
                            "{failed:?} {f:?} {s}"
                        );
                    }
                } else {
                    assert!(got_m * m >= -1e-12 && got_m.abs() <= m.abs() + 1e-9);
                }
            }
        }
    }

    #[test]
    fn three_or_more_fans_give_any_small_wrench_exactly() {
        let scene = Scene::prototype();
        for failed in subsets().filter(|s| s.len() <= 3) {
            let fans = FanArray::from_scene(&scene, &failed);
            let (t, sat) = fans.allocate([0.3, -0.2], 0.02);
            let (f, m) = fans.wrench(&t);
            assert!(!sat, "{failed:?}");
            assert!(
                (f[0] - 0.3).abs() < 1e-9 && (f[1] + 0.2).abs() < 1e-9,
                "{failed:?}"
            );
            assert!((m - 0.02).abs() < 1e-9, "{failed:?} {m}");
        }
    }

    #[test]
    fn one_fan_or_two_neighbours_give_no_moment_and_one_fan_nothing() {
        let scene = Scene::prototype();
        for k in 0..6 {
            let failed: Vec<usize> = (0..6).filter(|&i| i != k).collect();
            let fans = FanArray::from_scene(&scene, &failed);
            assert_eq!(fans.allocate([1.0, -0.5], 0.1).0, [0.0; 6], "fan {k} alone");
            let failed: Vec<usize> = (0..6).filter(|&i| i != k && i != (k + 1) % 6).collect();
            let fans = FanArray::from_scene(&scene, &failed);
            let (a, b) = (fans.dirs[k], fans.dirs[(k + 1) % 6]);
            let line = [a[0] - b[0], a[1] - b[1]];
            for f in [[1.0, -0.5], [-0.2, 3.0]] {
                let (t, _) = fans.allocate(f, 0.1);
                let (got, m) = fans.wrench(&t);
                assert!(m.abs() < 1e-12, "fans {k}, {}: moment {m}", (k + 1) % 6);
                assert!(
                    (got[0] * line[1] - got[1] * line[0]).abs() < 1e-12,
                    "along the line"
                );
                assert!(got[0] * f[0] + got[1] * f[1] > 0.0);
            }
        }
    }

    #[test]
    fn two_opposite_fans_keep_the_force_s_sign_and_balance() {
        // Fans 2 and 5 left (1-based): a pseudo-inverse of the singular A Aᵀ
        // would push against the wanted force.
        let scene = Scene::prototype();
        let fans = FanArray::from_scene(&scene, &[0, 2, 3, 5]);
        let d = fans.dirs[1];
        for f in [[1.0, 0.0], [0.0, 1.0], [-3.0, 5.0], [30.0, 1.0]] {
            let (t, _) = fans.allocate(f, 0.0);
            assert!((t[1] + t[4]).abs() < 1e-12, "balanced: {t:?}");
            let (got, m) = fans.wrench(&t);
            let along = f[0] * d[0] + f[1] * d[1];
            let g = got[0] * d[0] + got[1] * d[1];
            assert!(m.abs() < 1e-12);
            assert!(
                g * along > 0.0 && g.abs() <= along.abs() + 1e-12,
                "{f:?} {got:?}"
            );
            assert!(g.abs() <= 2.0 * fans.thrust_max_n() + 1e-12);
        }
        // The force first: a moment fits only in what the force leaves.
        let (t, sat) = fans.allocate([-5.0 * d[0], -5.0 * d[1]], 0.3);
        assert!(sat);
        let (_, m) = fans.wrench(&t);
        assert!(m.abs() < 1e-12, "no room left for the moment: {m}");
    }
}
