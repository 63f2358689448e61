//! What a frame shows, as plain data: no GPU types, no simulation types.
//!
//! [`DrawScene::build`] turns the scene, a plan (with its gait) and, optionally,
//! a simulated state into mesh instances (boxes, cylinders, spheres, fan ducts)
//! and thick line segments, all in the world frame (m, z up). The renderer draws
//! whatever is here; the window and the headless export build it the same way.

use crate::inputs::Scene;
use crate::planning::Plan;
use crate::plant::SimSample;
use glam::{Mat4, Quat, Vec3};

/// The procedural meshes the renderer keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    /// Unit cube centred on the origin.
    Box,
    /// Radius 1, height 1 along z, centred.
    Cylinder,
    /// Radius 1.
    Sphere,
    /// A fan duct: a tube of outer radius 1, inner 0.8, height 1 along z.
    Ring,
}

/// One mesh drawn with a transform and a colour (linear RGB, alpha 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshInstance {
    pub shape: Shape,
    pub world_from_local: Mat4,
    pub color: [f32; 4],
}

/// A thick line segment, `width_px` wide on screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineSegment {
    pub a: [f32; 3],
    pub b: [f32; 3],
    pub color: [f32; 4],
    pub width_px: f32,
}

/// Colours of the parts (linear RGB).
pub mod palette {
    pub const BACKGROUND: [f32; 4] = [0.93, 0.94, 0.96, 1.0];
    pub const FLOOR: [f32; 4] = [0.62, 0.63, 0.65, 1.0];
    pub const GRID: [f32; 4] = [0.45, 0.46, 0.48, 1.0];
    pub const ROOM_EDGE: [f32; 4] = [0.55, 0.56, 0.60, 1.0];
    pub const ANCHOR: [f32; 4] = [0.20, 0.20, 0.22, 1.0];
    pub const ANCHOR_GRIPPED: [f32; 4] = [0.95, 0.45, 0.05, 1.0];
    pub const CRAWLER: [f32; 4] = [0.85, 0.55, 0.10, 1.0];
    pub const ARM: [f32; 4] = [0.70, 0.40, 0.05, 1.0];
    pub const WINCH: [f32; 4] = [0.25, 0.25, 0.28, 1.0];
    pub const CABLE: [f32; 4] = [0.10, 0.10, 0.10, 1.0];
    pub const CABLE_SLACK: [f32; 4] = [0.70, 0.70, 0.70, 1.0];
    pub const CABLE_NOMINAL: [f32; 4] = [0.05, 0.55, 0.15, 1.0];
    pub const CABLE_NEAR_LIMIT: [f32; 4] = [0.95, 0.55, 0.05, 1.0];
    pub const CC: [f32; 4] = [0.15, 0.15, 0.15, 1.0];
    /// The SU plate: a saturated blue no other part uses (the tests look for it).
    pub const SU: [f32; 4] = [0.08, 0.25, 0.90, 1.0];
    pub const FAN: [f32; 4] = [0.12, 0.12, 0.14, 1.0];
    pub const THRUST: [f32; 4] = [0.90, 0.05, 0.05, 1.0];
    pub const SU_PATH: [f32; 4] = [0.00, 0.65, 0.75, 1.0];
    pub const CU_PATH: [f32; 4] = [0.75, 0.10, 0.65, 1.0];
    pub const TRAIL: [f32; 4] = [0.95, 0.80, 0.05, 1.0];
    pub const TARGET: [f32; 4] = [0.10, 0.75, 0.20, 1.0];
    pub const OBSTACLE: [f32; 4] = [0.55, 0.38, 0.22, 1.0];
    pub const SHADOW: [f32; 4] = [0.30, 0.30, 0.32, 1.0];
    /// The viewer's target gizmo: reachable, being dragged or hovered, unreachable.
    pub const GIZMO: [f32; 4] = [0.10, 0.80, 0.25, 1.0];
    pub const GIZMO_HOT: [f32; 4] = [0.55, 1.00, 0.35, 1.0];
    pub const GIZMO_BAD: [f32; 4] = [0.95, 0.10, 0.10, 1.0];
    /// A previewed plan's SU path where it is feasible, and where a rule is broken.
    pub const PREVIEW: [f32; 4] = [0.15, 0.45, 1.00, 1.0];
    pub const PREVIEW_BAD: [f32; 4] = [1.00, 0.10, 0.10, 1.0];
    /// The spring pull (Ctrl+drag on the SU).
    pub const PULL: [f32; 4] = [0.95, 0.10, 0.75, 1.0];
}

/// How the viewer's target gizmo looks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GizmoLook {
    Idle,
    Hot,
    Unreachable,
}

/// Everything one frame shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawScene {
    pub meshes: Vec<MeshInstance>,
    pub lines: Vec<LineSegment>,
    pub background: [f32; 4],
    /// Where the SU's centre is (for cameras and tests).
    pub su_centre_m: [f32; 3],
    /// The room's bounds (for fitting cameras).
    pub bounds_m: ([f32; 3], [f32; 3]),
}

fn f3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

impl DrawScene {
    fn mesh(&mut self, shape: Shape, world_from_local: Mat4, color: [f32; 4]) {
        self.meshes.push(MeshInstance {
            shape,
            world_from_local,
            color,
        });
    }

    fn line(&mut self, a: Vec3, b: Vec3, color: [f32; 4], width_px: f32) {
        self.lines.push(LineSegment {
            a: a.into(),
            b: b.into(),
            color,
            width_px,
        });
    }

    fn strip(&mut self, pts: &[Vec3], color: [f32; 4], width_px: f32) {
        for w in pts.windows(2) {
            self.line(w[0], w[1], color, width_px);
        }
    }

    /// A box from `a` to `b` (its long axis), `w` wide and `h` high (horizontal bar).
    fn bar(&mut self, a: Vec3, b: Vec3, w: f32, h: f32, color: [f32; 4]) {
        let d = b - a;
        let yaw = d.y.atan2(d.x);
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(d.length().max(1e-4), w, h),
            Quat::from_rotation_z(yaw),
            (a + b) * 0.5,
        );
        self.mesh(Shape::Box, m, color);
    }

    /// The scene at time `t` of `plan`: the crawler from the plan's gait, the SU
    /// and CC where `state` has them (else where the plan wants them), `trail`
    /// the SU's past positions.
    pub fn build(
        scene: &Scene,
        plan: &Plan,
        t_s: f64,
        state: Option<&SimSample>,
        trail: &[[f64; 3]],
    ) -> DrawScene {
        let mut ds = DrawScene {
            background: palette::BACKGROUND,
            ..Default::default()
        };
        let (lo, hi) = scene.room_bounds_m();
        ds.bounds_m = (f3(lo).into(), f3(hi).into());
        let (lo, hi) = (f3(lo), f3(hi));
        let ceiling = scene.room.ceiling_offset_m as f32;

        // Floor, its grid, the room's edges (lines, so walls never hide the robot).
        ds.mesh(
            Shape::Box,
            Mat4::from_scale_rotation_translation(
                Vec3::new(hi.x - lo.x, hi.y - lo.y, 0.02),
                Quat::IDENTITY,
                Vec3::new((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5, lo.z - 0.01),
            ),
            palette::FLOOR,
        );
        let d = scene.grid.spacing_m as f32;
        let z_grid = lo.z + 0.002;
        let mut x = (lo.x / d).ceil() * d;
        while x <= hi.x + 1e-4 {
            ds.line(
                Vec3::new(x, lo.y, z_grid),
                Vec3::new(x, hi.y, z_grid),
                palette::GRID,
                1.0,
            );
            x += d;
        }
        let mut y = (lo.y / d).ceil() * d;
        while y <= hi.y + 1e-4 {
            ds.line(
                Vec3::new(lo.x, y, z_grid),
                Vec3::new(hi.x, y, z_grid),
                palette::GRID,
                1.0,
            );
            y += d;
        }
        let corners: Vec<Vec3> = (0..8)
            .map(|k| {
                Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        for (a, b) in [
            (0, 1),
            (2, 3),
            (4, 5),
            (6, 7),
            (0, 2),
            (1, 3),
            (4, 6),
            (5, 7),
            (0, 4),
            (1, 5),
            (2, 6),
            (3, 7),
        ] {
            ds.line(corners[a], corners[b], palette::ROOM_EDGE, 1.5);
        }
        for o in &scene.obstacles {
            let (a, b) = (f3(o.min_m), f3(o.max_m));
            ds.mesh(
                Shape::Box,
                Mat4::from_scale_rotation_translation(b - a, Quat::IDENTITY, (a + b) * 0.5),
                palette::OBSTACLE,
            );
        }

        // The plan at t and the crawler.
        let params = crate::planning::ModelParams::from_scene(scene);
        let end = plan.path.duration_s();
        let tc = t_s.clamp(0.0, end);
        let planned = crate::planning::solve(plan.model, &params, tc, &plan.path.eval(tc));
        let j = plan
            .gait
            .joints_at(tc, planned.cu_m, planned.cu_vel_mps, planned.cu_acc_mps2);
        for i in 0..scene.grid.count_x {
            for jj in 0..scene.grid.count_y {
                if !scene.anchor_present(i, jj) {
                    continue;
                }
                let gripped = (i, jj) == j.anchor;
                let r = if gripped { 0.045 } else { 0.03 };
                ds.mesh(
                    Shape::Sphere,
                    Mat4::from_scale_rotation_translation(
                        Vec3::splat(r),
                        Quat::IDENTITY,
                        f3(scene.anchor_m(i, jj)),
                    ),
                    if gripped {
                        palette::ANCHOR_GRIPPED
                    } else {
                        palette::ANCHOR
                    },
                );
            }
        }
        let a = f3(scene.anchor_m(j.anchor.0, j.anchor.1));
        let (s1, c1) = (j.q[0] as f32).sin_cos();
        let free = a + Vec3::new(c1, s1, 0.0) * d;
        let mid = a + Vec3::new(c1, s1, 0.0) * (0.5 * d);
        let arm_dir = Vec3::new(
            ((j.q[0] + j.q[1]) as f32).cos(),
            ((j.q[0] + j.q[1]) as f32).sin(),
            0.0,
        );
        let tip = mid + arm_dir * j.q[2] as f32;
        ds.bar(a, free, 0.06, 0.04, palette::CRAWLER);
        for g in [a, free] {
            ds.mesh(
                Shape::Cylinder,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(0.04, 0.04, 0.08),
                    Quat::IDENTITY,
                    g - Vec3::Z * 0.02,
                ),
                palette::CRAWLER,
            );
        }
        ds.bar(
            mid - Vec3::Z * 0.04,
            tip - Vec3::Z * 0.04,
            0.04,
            0.03,
            palette::ARM,
        );
        let winch = Vec3::new(planned.cu_m[0] as f32, planned.cu_m[1] as f32, 0.0);
        ds.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(
                Vec3::new(0.05, 0.05, ceiling),
                Quat::IDENTITY,
                winch + Vec3::Z * (0.5 * ceiling - 0.02),
            ),
            palette::WINCH,
        );

        // Where the SU and the CC are: simulated, else planned.
        let su = state.map_or(f3(planned.su_m), |s| f3(s.su_m));
        let cc = match state {
            Some(s) if s.cc_m[0].is_finite() => f3(s.cc_m),
            _ if planned.cc_m[0].is_finite() => f3(planned.cc_m),
            _ => su,
        };
        ds.su_centre_m = su.into();
        // The plate's attitude: simulated, else level at the scene's yaw.
        let attitude = state.map_or(Quat::from_rotation_z(scene.su.yaw_rad as f32), |s| {
            let q = s.su_attitude_xyzw;
            Quat::from_xyzw(q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32).normalize()
        });
        let attach: Vec<Vec3> = scene
            .attachments_in_su_m()
            .iter()
            .map(|p| attitude * f3(*p))
            .collect();
        ds.line(winch, cc, palette::CABLE, 2.5);
        if cc != su {
            ds.mesh(
                Shape::Sphere,
                Mat4::from_scale_rotation_translation(Vec3::splat(0.03), Quat::IDENTITY, cc),
                palette::CC,
            );
            let t_min = scene.limits.cable_tension_min_n;
            for (k, p) in attach.iter().enumerate() {
                let tension = planned.oc_tension_n[k];
                let color = if !tension.is_finite() {
                    palette::CABLE
                } else if tension < t_min {
                    palette::CABLE_SLACK
                } else if tension < 2.0 * t_min {
                    palette::CABLE_NEAR_LIMIT
                } else {
                    palette::CABLE_NOMINAL
                };
                ds.line(cc, su + *p, color, 2.0);
            }
        }
        let (r, th) = (
            scene.su.plate_radius_m as f32,
            scene.su.plate_thickness_m as f32,
        );
        ds.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(Vec3::new(r, r, th), attitude, su),
            palette::SU,
        );
        // Posts from the plate up to the orienting cables' attachment points
        // (c above the centre of mass).
        let c = scene.su.attachment_height_m as f32;
        let post = (c - 0.5 * th).max(1e-3);
        for p in &attach {
            let top = su + *p;
            let base = top - attitude * Vec3::Z * post;
            ds.mesh(
                Shape::Cylinder,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(0.01, 0.01, post),
                    attitude,
                    (top + base) * 0.5,
                ),
                palette::FAN,
            );
        }
        let n = scene.fans.count as usize;
        for i in 0..n {
            let ang =
                scene.fans.first_angle_rad as f32 + i as f32 * std::f32::consts::TAU / n as f32;
            let local = Vec3::new(ang.cos(), ang.sin(), 0.0) * scene.fans.radius_m as f32
                + Vec3::Z * (0.5 * th + 0.02);
            let c = su + attitude * local;
            // The duct's axis is along the thrust (the tangent).
            let tangent = attitude * Vec3::new(-ang.sin(), ang.cos(), 0.0);
            let rot = Quat::from_rotation_arc(Vec3::Z, tangent);
            ds.mesh(
                Shape::Ring,
                Mat4::from_scale_rotation_translation(Vec3::new(0.035, 0.035, 0.04), rot, c),
                palette::FAN,
            );
            if let Some(s) = state {
                let f = s.fan_thrust_n[i.min(5)] as f32;
                if f.abs() > 1e-3 {
                    ds.line(c, c + tangent * f * 0.06, palette::THRUST, 3.0);
                }
            }
        }
        // A blob shadow on the floor under the SU, for depth.
        ds.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(
                Vec3::new(r * 1.1, r * 1.1, 0.004),
                Quat::IDENTITY,
                Vec3::new(su.x, su.y, lo.z + 0.003),
            ),
            palette::SHADOW,
        );

        // Paths: the SU's desired path, the CU's on its plane, the SU's trail, the target.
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
        ds.strip(&su_path, palette::SU_PATH, 2.0);
        ds.strip(&cu_path, palette::CU_PATH, 2.0);
        let trail: Vec<Vec3> = trail.iter().map(|p| f3(*p)).collect();
        ds.strip(&trail, palette::TRAIL, 2.0);
        if let Some(last) = plan.samples.last() {
            ds.mesh(
                Shape::Sphere,
                Mat4::from_scale_rotation_translation(
                    Vec3::splat(0.025),
                    Quat::IDENTITY,
                    f3(last.su_m) - Vec3::Z * 0.06,
                ),
                palette::TARGET,
            );
        }
        ds
    }

    /// The viewer's target gizmo at `at_m`: a sphere, a horizontal ring (drag in
    /// the plane), a vertical stalk to the floor at `floor_z_m` (Shift+drag: height)
    /// and short axis ticks.
    pub fn add_target_gizmo(&mut self, at_m: [f64; 3], floor_z_m: f64, look: GizmoLook) {
        let c = f3(at_m);
        let color = match look {
            GizmoLook::Idle => palette::GIZMO,
            GizmoLook::Hot => palette::GIZMO_HOT,
            GizmoLook::Unreachable => palette::GIZMO_BAD,
        };
        self.mesh(
            Shape::Sphere,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.035), Quat::IDENTITY, c),
            color,
        );
        let ring: Vec<Vec3> = (0..=32)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 32.0;
                c + Vec3::new(a.cos(), a.sin(), 0.0) * 0.09
            })
            .collect();
        self.strip(&ring, color, 2.5);
        self.line(c, Vec3::new(c.x, c.y, floor_z_m as f32), color, 1.5);
        for (axis, col) in [
            (Vec3::X, [0.9, 0.1, 0.1, 1.0]),
            (Vec3::Y, [0.1, 0.7, 0.1, 1.0]),
            (Vec3::Z, [0.1, 0.2, 0.9, 1.0]),
        ] {
            self.line(c, c + axis * 0.14, col, 2.0);
        }
    }

    /// A previewed plan's SU and CU paths, the SU path red where any rule is broken.
    pub fn add_preview(&mut self, plan: &Plan) {
        let bad = |t: f64| {
            plan.violations
                .iter()
                .any(|v| t >= v.first_t_s - 1e-9 && t <= v.last_t_s + 1e-9)
        };
        let stride = (plan.samples.len() / 300).max(1);
        let pts: Vec<&crate::planning::Sample> = plan.samples.iter().step_by(stride).collect();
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
    }

    /// The spring pull from the SU to where the cursor holds it.
    pub fn add_pull(&mut self, su_m: [f64; 3], to_m: [f64; 3]) {
        self.line(f3(su_m), f3(to_m), palette::PULL, 2.5);
        self.mesh(
            Shape::Sphere,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.02), Quat::IDENTITY, f3(to_m)),
            palette::PULL,
        );
    }

    /// Scale every line's width (screen pixels) by `pixels_per_point`.
    pub fn scale_line_widths(&mut self, pixels_per_point: f32) {
        for l in &mut self.lines {
            l.width_px *= pixels_per_point;
        }
    }
}
