//! What a frame shows, as plain data: no GPU types, no simulation types.
//!
//! [`DrawScene::build`] turns the scene, a plan (with its gait) and, optionally,
//! a simulated state into mesh instances (boxes, cylinders, spheres, fan ducts)
//! and thick line segments, all in the world frame (m, z up). The renderer draws
//! whatever is here; the window and the headless export build it the same way.

use super::palette;
use crate::inputs::Scene;
use crate::planning::{Anchor, JointState, Plan, Sample};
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
    /// Which mesh.
    pub shape: Shape,
    /// The mesh's local frame to the world frame (scale, rotation, translation in m).
    pub world_from_local: Mat4,
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// A thick line segment, `width_px` wide on screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineSegment {
    /// One end, world frame, m.
    pub a: [f32; 3],
    /// The other end, world frame, m.
    pub b: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
    /// Width on screen, physical pixels.
    pub width_px: f32,
}

/// How the viewer's target gizmo looks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GizmoLook {
    /// The target is reachable and left alone.
    Idle,
    /// Hovered or being dragged.
    Hot,
    /// The move there is infeasible or could not be planned.
    Unreachable,
}

/// Everything one frame shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawScene {
    /// The mesh instances, in the order they were added.
    pub meshes: Vec<MeshInstance>,
    /// The line segments, drawn after the meshes in this order.
    pub lines: Vec<LineSegment>,
    /// The clear colour, linear RGBA.
    pub background: [f32; 4],
    /// Where the SU's centre is (for cameras and tests).
    pub su_centre_m: [f32; 3],
    /// The room's bounds (for fitting cameras).
    pub bounds_m: ([f32; 3], [f32; 3]),
}

fn f3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// The room's twelve edges, as pairs of corner numbers (bit 0: x, 1: y, 2: z high).
const ROOM_EDGES: [(usize, usize); 12] = [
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
];

/// Where the SU and the CC are drawn: simulated, else planned.
struct SuPose {
    /// The SU's centre, world frame, m.
    centre: Vec3,
    /// The CC (the SU's centre when the model has none), world frame, m.
    cc: Vec3,
    /// The plate's attitude: simulated, else level at the scene's yaw.
    attitude: Quat,
    /// The orienting cables' attachment points from the centre, world axes, m.
    attach: Vec<Vec3>,
}

impl SuPose {
    fn new(scene: &Scene, planned: &Sample, state: Option<&SimSample>) -> SuPose {
        let centre = state.map_or(f3(planned.su_m), |s| f3(s.su_m));
        let cc = match state {
            Some(s) if s.cc_m[0].is_finite() => f3(s.cc_m),
            _ if planned.cc_m[0].is_finite() => f3(planned.cc_m),
            _ => centre,
        };
        let attitude = state.map_or(Quat::from_rotation_z(scene.su.yaw_rad as f32), |s| {
            let q = s.su_attitude_xyzw;
            Quat::from_xyzw(q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32).normalize()
        });
        let attach = scene
            .attachments_in_su_m()
            .iter()
            .map(|p| attitude * f3(*p))
            .collect();
        SuPose {
            centre,
            cc,
            attitude,
            attach,
        }
    }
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
        DrawScene::build_at(scene, plan, t_s, state, trail, None)
    }

    /// As [`DrawScene::build`], with the winch at `cu_m` (x, y; world, m)
    /// instead of where the plan has it: a measured robot, whose crawler
    /// then reaches for the measured winch.
    pub fn build_at(
        scene: &Scene,
        plan: &Plan,
        t_s: f64,
        state: Option<&SimSample>,
        trail: &[[f64; 3]],
        cu_m: Option<[f64; 2]>,
    ) -> DrawScene {
        let mut ds = DrawScene {
            background: palette::BACKGROUND,
            ..Default::default()
        };
        let (lo, hi) = scene.room_bounds_m();
        ds.bounds_m = (f3(lo).into(), f3(hi).into());
        ds.add_room(scene);
        // The plan at t and the crawler.
        let params = crate::planning::ModelParams::from_scene(scene);
        let tc = t_s.clamp(0.0, plan.path.duration_s());
        let mut planned = crate::planning::solve(plan.model, &params, tc, &plan.path.eval(tc));
        if let Some(cu) = cu_m.filter(|c| c[0].is_finite() && c[1].is_finite()) {
            planned.cu_m = cu;
        }
        let joints = plan
            .gait
            .joints_at(tc, planned.cu_m, planned.cu_vel_mps, planned.cu_acc_mps2);
        ds.add_anchors(scene, joints.anchor);
        let winch = ds.add_crawler(scene, &joints, &planned);
        let su = SuPose::new(scene, &planned, state);
        ds.su_centre_m = su.centre.into();
        ds.add_cables(scene, &planned, winch, &su);
        ds.add_su(scene, &su, state, f3(lo).z);
        ds.add_paths(plan, trail);
        ds
    }

    /// The floor, its grid, the room's edges (lines, so walls never hide the
    /// robot) and the obstacles.
    fn add_room(&mut self, scene: &Scene) {
        let (lo, hi) = scene.room_bounds_m();
        let (lo, hi) = (f3(lo), f3(hi));
        self.mesh(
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
            self.line(
                Vec3::new(x, lo.y, z_grid),
                Vec3::new(x, hi.y, z_grid),
                palette::GRID,
                1.0,
            );
            x += d;
        }
        let mut y = (lo.y / d).ceil() * d;
        while y <= hi.y + 1e-4 {
            self.line(
                Vec3::new(lo.x, y, z_grid),
                Vec3::new(hi.x, y, z_grid),
                palette::GRID,
                1.0,
            );
            y += d;
        }
        let corner = |k: usize| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        };
        for (a, b) in ROOM_EDGES {
            self.line(corner(a), corner(b), palette::ROOM_EDGE, 1.5);
        }
        for o in &scene.obstacles {
            let (a, b) = (f3(o.min_m), f3(o.max_m));
            self.mesh(
                Shape::Box,
                Mat4::from_scale_rotation_translation(b - a, Quat::IDENTITY, (a + b) * 0.5),
                palette::OBSTACLE,
            );
        }
    }

    /// The ceiling's anchors, the `gripped` one larger and coloured.
    fn add_anchors(&mut self, scene: &Scene, gripped: Anchor) {
        for i in 0..scene.grid.count_x {
            for j in 0..scene.grid.count_y {
                if !scene.anchor_present(i, j) {
                    continue;
                }
                let held = (i, j) == gripped;
                let r = if held { 0.045 } else { 0.03 };
                self.mesh(
                    Shape::Sphere,
                    Mat4::from_scale_rotation_translation(
                        Vec3::splat(r),
                        Quat::IDENTITY,
                        f3(scene.anchor_m(i, j)),
                    ),
                    if held {
                        palette::ANCHOR_GRIPPED
                    } else {
                        palette::ANCHOR
                    },
                );
            }
        }
    }

    /// The crawler at its joints `j` (bar, grippers, telescopic arm) and the
    /// winch hanging to the CU's plane; returns where the main cable leaves the
    /// winch.
    fn add_crawler(&mut self, scene: &Scene, j: &JointState, planned: &Sample) -> Vec3 {
        let d = scene.grid.spacing_m as f32;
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
        self.bar(a, free, 0.06, 0.04, palette::CRAWLER);
        for g in [a, free] {
            self.mesh(
                Shape::Cylinder,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(0.04, 0.04, 0.08),
                    Quat::IDENTITY,
                    g - Vec3::Z * 0.02,
                ),
                palette::CRAWLER,
            );
        }
        self.bar(
            mid - Vec3::Z * 0.04,
            tip - Vec3::Z * 0.04,
            0.04,
            0.03,
            palette::ARM,
        );
        let ceiling = scene.room.ceiling_offset_m as f32;
        let winch = Vec3::new(planned.cu_m[0] as f32, planned.cu_m[1] as f32, 0.0);
        self.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(
                Vec3::new(0.05, 0.05, ceiling),
                Quat::IDENTITY,
                winch + Vec3::Z * (0.5 * ceiling - 0.02),
            ),
            palette::WINCH,
        );
        winch
    }

    /// The main cable from the winch to the CC, the CC, and the orienting
    /// cables coloured by the plan's tension against the scene's minimum.
    fn add_cables(&mut self, scene: &Scene, planned: &Sample, winch: Vec3, su: &SuPose) {
        self.line(winch, su.cc, palette::CABLE, 2.5);
        if su.cc == su.centre {
            return;
        }
        self.mesh(
            Shape::Sphere,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.03), Quat::IDENTITY, su.cc),
            palette::CC,
        );
        let t_min = scene.limits.cable_tension_min_n;
        for (k, p) in su.attach.iter().enumerate() {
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
            self.line(su.cc, su.centre + *p, color, 2.0);
        }
    }

    /// The SU's plate, the posts up to the cables' attachments, the fans (with
    /// their thrusts where `state` has them) and a blob shadow on the floor at
    /// `floor_z`.
    fn add_su(&mut self, scene: &Scene, su: &SuPose, state: Option<&SimSample>, floor_z: f32) {
        let (r, th) = (
            scene.su.plate_radius_m as f32,
            scene.su.plate_thickness_m as f32,
        );
        let (centre, attitude) = (su.centre, su.attitude);
        self.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(Vec3::new(r, r, th), attitude, centre),
            palette::SU,
        );
        // Posts from the plate up to the orienting cables' attachment points
        // (c above the centre of mass).
        let c = scene.su.attachment_height_m as f32;
        let post = (c - 0.5 * th).max(1e-3);
        for p in &su.attach {
            let top = centre + *p;
            let base = top - attitude * Vec3::Z * post;
            self.mesh(
                Shape::Cylinder,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(0.01, 0.01, post),
                    attitude,
                    (top + base) * 0.5,
                ),
                palette::FAN,
            );
        }
        self.add_fans(scene, su, state);
        // A blob shadow on the floor under the SU, for depth.
        self.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(
                Vec3::new(r * 1.1, r * 1.1, 0.004),
                Quat::IDENTITY,
                Vec3::new(centre.x, centre.y, floor_z + 0.003),
            ),
            palette::SHADOW,
        );
    }

    /// The fan ducts round the plate, each along its thrust (the tangent), and
    /// the thrust as a red line where `state` has one.
    fn add_fans(&mut self, scene: &Scene, su: &SuPose, state: Option<&SimSample>) {
        let th = scene.su.plate_thickness_m as f32;
        let n = scene.fans.count as usize;
        for i in 0..n {
            let ang =
                scene.fans.first_angle_rad as f32 + i as f32 * std::f32::consts::TAU / n as f32;
            let local = Vec3::new(ang.cos(), ang.sin(), 0.0) * scene.fans.radius_m as f32
                + Vec3::Z * (0.5 * th + 0.02);
            let c = su.centre + su.attitude * local;
            let tangent = su.attitude * Vec3::new(-ang.sin(), ang.cos(), 0.0);
            let rot = Quat::from_rotation_arc(Vec3::Z, tangent);
            self.mesh(
                Shape::Ring,
                Mat4::from_scale_rotation_translation(Vec3::new(0.035, 0.035, 0.04), rot, c),
                palette::FAN,
            );
            if let Some(s) = state {
                let f = s.fan_thrust_n[i.min(5)] as f32;
                if f.abs() > 1e-3 {
                    self.line(c, c + tangent * f * 0.06, palette::THRUST, 3.0);
                }
            }
        }
    }

    /// Paths: the SU's desired path, the CU's on its plane, the SU's `trail`,
    /// and the plan's target.
    fn add_paths(&mut self, plan: &Plan, trail: &[[f64; 3]]) {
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
        self.strip(&su_path, palette::SU_PATH, 2.0);
        self.strip(&cu_path, palette::CU_PATH, 2.0);
        let trail: Vec<Vec3> = trail.iter().map(|p| f3(*p)).collect();
        self.strip(&trail, palette::TRAIL, 2.0);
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
