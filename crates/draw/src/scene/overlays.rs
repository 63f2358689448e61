//! What is drawn over the robot: the plan's paths and end, the SU's trail,
//! the viewer's target gizmo (in front of everything, with its plane ring and
//! height handle), a previewed plan, the planned robot as a ghost, the pull
//! and external forces as arrows scaled by newtons.

use super::{f3, DrawScene, GizmoLook, Layer, Shape};
use crate::palette;
use acroboter_inputs::Scene;
use acroboter_planning::Plan;
use glam::{Mat4, Quat, Vec3};

/// Metres of arrow per newton of an external force (pull, gust).
pub const FORCE_M_PER_N: f32 = 0.08;
/// The gizmo's ring radius (round the SU's plate), m.
pub const GIZMO_RING_M: f32 = 0.32;
/// How far above the gizmo's centre its height handle's knob is, m.
pub const GIZMO_HEIGHT_HANDLE_M: f64 = 0.22;

impl DrawScene {
    /// Paths: the SU's desired path, the CU's on its plane, the SU's `trail`,
    /// and the plan's target.
    pub(super) fn add_paths(&mut self, plan: &Plan, trail: &[[f64; 3]]) {
        let stride = (plan.samples.len() / 400).max(1);
        let su_path: Vec<Vec3> = plan
            .samples
            .iter()
            .step_by(stride)
            .map(|s| f3(s.su_m))
            .collect();
        let cu_path: Vec<Vec3> = plan
            .samples
            .iter()
            .step_by(stride)
            .map(|s| Vec3::new(s.cu_m[0] as f32, s.cu_m[1] as f32, 0.0))
            .collect();
        for p in su_path.iter().chain(&cu_path) {
            self.frame_point(*p);
        }
        self.layer = Layer::Paths;
        self.strip(&su_path, palette::SU_PATH, 2.0);
        self.strip(&cu_path, palette::CU_PATH, 2.0);
        self.layer = Layer::Trail;
        let trail: Vec<Vec3> = trail.iter().map(|p| f3(*p)).collect();
        self.strip(&trail, palette::TRAIL, 2.0);
        self.layer = Layer::Paths;
        if let Some(last) = plan.samples.last() {
            self.mesh(
                Shape::Sphere,
                Mat4::from_scale_rotation_translation(
                    Vec3::splat(0.025),
                    Quat::IDENTITY,
                    f3(last.su_m) - Vec3::Z * 0.06,
                ),
                palette::TARGET,
            );
        }
        self.layer = Layer::Always;
    }

    /// The viewer's target gizmo at `at_m`, drawn in front of everything (the
    /// SU never hides it): a sphere, a horizontal ring round the plate (drag in
    /// the plane), x and y ticks, a height handle above it (a stalk and a knob
    /// [`GIZMO_HEIGHT_HANDLE_M`] up: drag it, or Shift+drag, for height), and a
    /// line down to the floor at `floor_z_m`.
    pub fn add_target_gizmo(&mut self, at_m: [f64; 3], floor_z_m: f64, look: GizmoLook) {
        let c = f3(at_m);
        let color = match look {
            GizmoLook::Idle => palette::GIZMO,
            GizmoLook::Hot => palette::GIZMO_HOT,
            GizmoLook::Unreachable => palette::GIZMO_BAD,
        };
        self.layer = Layer::Always;
        self.frame_point(c);
        self.line(c, Vec3::new(c.x, c.y, floor_z_m as f32), color, 1.5);
        self.on_top = true;
        self.mesh(
            Shape::Sphere,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.035), Quat::IDENTITY, c),
            color,
        );
        let ring: Vec<Vec3> = (0..=48)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 48.0;
                c + Vec3::new(a.cos(), a.sin(), 0.0) * GIZMO_RING_M
            })
            .collect();
        self.strip(&ring, color, 2.5);
        for (axis, col) in [(Vec3::X, palette::AXIS_X), (Vec3::Y, palette::AXIS_Y)] {
            self.line(
                c + axis * (GIZMO_RING_M - 0.06),
                c + axis * (GIZMO_RING_M + 0.06),
                col,
                3.0,
            );
        }
        let knob = c + Vec3::Z * GIZMO_HEIGHT_HANDLE_M as f32;
        self.line(c, knob, palette::AXIS_Z, 2.5);
        self.mesh(
            Shape::Box,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.04), Quat::IDENTITY, knob),
            palette::AXIS_Z,
        );
        self.on_top = false;
    }

    /// An external force `force_n` (N, world frame) on the SU at `at_m`, as
    /// an arrow [`FORCE_M_PER_N`] long per newton ending at the SU (drawn in
    /// front), labelled with its size.
    pub fn add_force(&mut self, at_m: [f64; 3], force_n: [f64; 3], color: [f32; 4]) {
        let f = f3(force_n);
        let n = f.length();
        if !(n.is_finite() && n > 1e-3) {
            return;
        }
        self.layer = Layer::Forces;
        let v = f * FORCE_M_PER_N;
        let tail = f3(at_m) - v;
        // In front: it ends inside the plate, which would hide it.
        self.on_top = true;
        self.arrow(tail, v, color, 5.0);
        self.on_top = false;
        self.layer = Layer::Labels;
        self.label(tail, format!("{n:.1} N"), color);
        self.layer = Layer::Always;
    }

    /// A previewed plan's SU and CU paths, the SU path red where any rule is broken.
    pub fn add_preview(&mut self, plan: &Plan) {
        self.layer = Layer::Paths;
        let bad = |t: f64| {
            plan.violations
                .iter()
                .any(|v| t >= v.first_t_s - 1e-9 && t <= v.last_t_s + 1e-9)
        };
        let stride = (plan.samples.len() / 300).max(1);
        let pts: Vec<&acroboter_planning::Sample> = plan.samples.iter().step_by(stride).collect();
        for w in pts.windows(2) {
            let color = if bad(w[0].t_s) || bad(w[1].t_s) {
                palette::PREVIEW_BAD
            } else {
                palette::PREVIEW
            };
            self.line(f3(w[0].su_m), f3(w[1].su_m), color, 3.0);
            self.line(
                Vec3::new(w[0].cu_m[0] as f32, w[0].cu_m[1] as f32, 0.0),
                Vec3::new(w[1].cu_m[0] as f32, w[1].cu_m[1] as f32, 0.0),
                palette::CU_PATH,
                1.5,
            );
        }
        for s in &pts {
            self.frame_point(f3(s.su_m));
        }
        self.layer = Layer::Always;
    }

    /// A ghost of the robot as planned (drawn over a measured one): the SU's
    /// plate as an outline at `su_m` and `attitude_xyzw` (world from SU), the
    /// main cable from the winch at `cu_m` (on the CU's plane, z = 0) to the
    /// SU, all in lines so the real robot stays visible through it.
    pub fn add_ghost(
        &mut self,
        scene: &Scene,
        su_m: [f64; 3],
        attitude_xyzw: [f64; 4],
        cu_m: [f64; 2],
    ) {
        let c = f3(su_m);
        let q = attitude_xyzw.map(|x| x as f32);
        let attitude = Quat::from_xyzw(q[0], q[1], q[2], q[3]);
        let attitude = if attitude.length_squared() > 1e-6 && attitude.is_finite() {
            attitude.normalize()
        } else {
            Quat::IDENTITY
        };
        let r = scene.su.plate_radius_m as f32;
        let half = 0.5 * scene.su.plate_thickness_m as f32;
        for dz in [-half, half] {
            let ring: Vec<Vec3> = (0..=40)
                .map(|k| {
                    let a = k as f32 * std::f32::consts::TAU / 40.0;
                    c + attitude * Vec3::new(a.cos() * r, a.sin() * r, dz)
                })
                .collect();
            self.strip(&ring, palette::GHOST, 2.0);
        }
        for k in 0..6 {
            let a = k as f32 * std::f32::consts::TAU / 6.0;
            self.line(
                c,
                c + attitude * Vec3::new(a.cos() * r, a.sin() * r, 0.0),
                palette::GHOST,
                1.5,
            );
        }
        let winch = Vec3::new(cu_m[0] as f32, cu_m[1] as f32, 0.0);
        self.line(winch, c, palette::GHOST, 1.5);
    }

    /// The spring pull from the SU to where the cursor holds it.
    pub fn add_pull(&mut self, su_m: [f64; 3], to_m: [f64; 3]) {
        self.layer = Layer::Always;
        self.line(f3(su_m), f3(to_m), palette::PULL, 2.5);
        self.mesh(
            Shape::Sphere,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.02), Quat::IDENTITY, f3(to_m)),
            palette::PULL,
        );
    }
}
