//! The fan array on the SU plate and its allocation.
//!
//! How it works: each fan pushes along the plate's tangent at radius R, so a
//! thrust vector `f` gives the horizontal force and yaw moment `A f` with
//! `A = [t_x; t_y; R]` (3 × n). [`FanArray::allocate`] inverts that by the
//! least-norm pseudo-inverse `Aᵀ (A Aᵀ)⁻¹` over the working fans and clips
//! each fan at its limit; a failed fan is left out of the allocation.

use crate::inputs::Scene;

/// The fan array on the SU plate: tangential unit thrust directions (SU frame
/// = world at the plan's yaw), the lever arm, the limit, and the allocation.
#[derive(Clone, Debug)]
pub struct FanArray {
    dirs: Vec<[f64; 2]>,
    radius_m: f64,
    thrust_max_n: f64,
    active: Vec<bool>,
    /// Pseudo-inverse rows: thrust_i = pinv[i] · (Fx, Fy, Mz).
    pinv: Vec<[f64; 3]>,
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
        // A = [t_x; t_y; R] (3 × n) over active fans; pinv = Aᵀ (A Aᵀ)⁻¹.
        let mut aat = nalgebra::Matrix3::<f64>::zeros();
        let col = |i: usize| nalgebra::Vector3::new(dirs[i][0], dirs[i][1], f.radius_m);
        for i in (0..n).filter(|&i| active[i]) {
            aat += col(i) * col(i).transpose();
        }
        // With fewer than three independent fans left, A Aᵀ is singular: the
        // least-squares pseudo-inverse then gives what the remaining fans can.
        let inv = aat.try_inverse().unwrap_or_else(|| {
            aat.svd(true, true)
                .pseudo_inverse(1e-12)
                .unwrap_or_else(|_| nalgebra::Matrix3::zeros())
        });
        let pinv = (0..n)
            .map(|i| {
                if active[i] {
                    let r = inv * col(i);
                    [r[0], r[1], r[2]]
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        FanArray {
            dirs,
            radius_m: f.radius_m,
            thrust_max_n: f.thrust_max_n,
            active,
            pinv,
        }
    }

    /// Thrusts (N) for the wanted horizontal force (N, world) and yaw moment
    /// (N m), each clipped at the limit; whether any clipped.
    pub fn allocate(&self, force_n: [f64; 2], moment_nm: f64) -> ([f64; 6], bool) {
        let mut out = [0.0; 6];
        let mut saturated = false;
        for (i, row) in self.pinv.iter().enumerate().take(6) {
            let f = row[0] * force_n[0] + row[1] * force_n[1] + row[2] * moment_nm;
            let c = f.clamp(-self.thrust_max_n, self.thrust_max_n);
            saturated |= (c - f).abs() > 1e-12;
            out[i] = if self.active[i] { c } else { 0.0 };
        }
        (out, saturated)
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
