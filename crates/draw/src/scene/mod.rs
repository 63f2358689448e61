//! What a frame shows, as plain data: no GPU types, no simulation types.
//!
//! [`DrawScene::build`] turns the scene, a plan (with its gait) and, optionally,
//! a simulated state into mesh instances (boxes, cylinders, spheres, fan ducts)
//! and thick line segments, all in the world frame (m, z up). The renderer draws
//! whatever is here; the window and the headless export build it the same way.
//!
//! The parts are built by phase: `room.rs` (floor, ceiling grid and anchors,
//! obstacles, the axes triad and the scale bar), `robot.rs` (crawler, winch,
//! cables, SU, fans and their thrusts), `overlays.rs` (paths, the target
//! gizmo, a preview, the ghost, forces as arrows, the drop line). Each part
//! belongs to a [`Layer`] that [`Layers`] can hide. What must never be hidden
//! by the robot (the gizmo) goes to the `overlay_*` lists, which the renderer
//! draws in front of everything else. Text is [`Label`]s: a world point and a
//! string that the viewer (or a text pass) draws at the point's projection.

mod overlays;
mod robot;
mod room;

pub use overlays::{FORCE_M_PER_N, GIZMO_HEIGHT_HANDLE_M, GIZMO_RING_M};
pub use robot::THRUST_M_PER_N;
pub use room::AXES_LEN_M;

use acroboter_inputs::Scene;
use acroboter_planning::{Plan, Sample};
use acroboter_plant::SimSample;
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
    /// Whether it casts a shadow from the key light (the robot and the
    /// obstacles do; the floor, the ceiling's anchors and overlays do not).
    pub casts_shadow: bool,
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
    /// Whether it casts a shadow from the key light (the cables do).
    pub casts_shadow: bool,
}

/// A text label at a world point (drawn at the point's projection, offset
/// up and right by a few pixels).
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Where, world frame, m.
    pub at_m: [f32; 3],
    /// What it says.
    pub text: String,
    /// Linear RGBA.
    pub color: [f32; 4],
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

/// The groups of parts a frame can show or hide.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Layer {
    /// The floor, the room's edges, the obstacles, the crawler, the SU: always shown.
    #[default]
    Always,
    /// The floor grid, the ceiling's grid between the anchors.
    Grid,
    /// The main and orienting cables.
    Cables,
    /// Planned SU and CU paths, the plan's end, a preview.
    Paths,
    /// The SU's past positions.
    Trail,
    /// Fan thrusts, the pull and gusts as arrows.
    Forces,
    /// Names of the parts and fan numbers.
    Labels,
    /// Anchors' grid indices (off by default: many).
    AnchorLabels,
    /// The axes triad and the scale bar.
    Axes,
    /// The drop line and the footprint under the SU.
    DepthCues,
}

/// Which [`Layer`]s a frame shows (all but anchor labels by default).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    /// Floor and ceiling grids.
    pub grid: bool,
    /// Cables.
    pub cables: bool,
    /// Paths and previews.
    pub paths: bool,
    /// The SU's trail.
    pub trail: bool,
    /// Force arrows.
    pub forces: bool,
    /// Part names and fan numbers.
    pub labels: bool,
    /// Anchors' indices.
    pub anchor_labels: bool,
    /// Axes triad and scale bar.
    pub axes: bool,
    /// Drop line and footprint.
    pub depth_cues: bool,
    /// Shadows cast by the key light (a shadow map, drawn by the renderer).
    pub shadows: bool,
}

impl Default for Layers {
    fn default() -> Layers {
        Layers {
            grid: true,
            cables: true,
            paths: true,
            trail: true,
            forces: true,
            labels: true,
            anchor_labels: false,
            axes: true,
            depth_cues: true,
            shadows: true,
        }
    }
}

impl Layers {
    /// Whether `layer` is shown.
    pub fn shows(&self, layer: Layer) -> bool {
        match layer {
            Layer::Always => true,
            Layer::Grid => self.grid,
            Layer::Cables => self.cables,
            Layer::Paths => self.paths,
            Layer::Trail => self.trail,
            Layer::Forces => self.forces,
            Layer::Labels => self.labels,
            Layer::AnchorLabels => self.anchor_labels,
            Layer::Axes => self.axes,
            Layer::DepthCues => self.depth_cues,
        }
    }

    /// Every switchable layer with its name, for a menu.
    pub fn entries(&mut self) -> [(&'static str, &mut bool); 10] {
        [
            ("grids", &mut self.grid),
            ("cables", &mut self.cables),
            ("paths", &mut self.paths),
            ("trail", &mut self.trail),
            ("forces", &mut self.forces),
            ("labels", &mut self.labels),
            ("anchor indices", &mut self.anchor_labels),
            ("axes and scale", &mut self.axes),
            ("drop line and footprint", &mut self.depth_cues),
            ("shadows", &mut self.shadows),
        ]
    }
}

/// Where a fan was drawn (for marking failed fans and numbering them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FanMark {
    /// The duct's centre, world frame, m.
    pub centre_m: [f32; 3],
    /// The duct's axis (its thrust direction), world frame, unit.
    pub axis: [f32; 3],
    /// The duct's index in [`DrawScene::meshes`].
    pub mesh: usize,
}

/// Everything one frame shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawScene {
    /// The mesh instances, in the order they were added.
    pub meshes: Vec<MeshInstance>,
    /// The line segments, drawn after the meshes in this order.
    pub lines: Vec<LineSegment>,
    /// Meshes drawn in front of everything else (the gizmo).
    pub overlay_meshes: Vec<MeshInstance>,
    /// Lines drawn in front of everything else.
    pub overlay_lines: Vec<LineSegment>,
    /// Text at world points.
    pub labels: Vec<Label>,
    /// The fans as drawn, in the scene's order.
    pub fans: Vec<FanMark>,
    /// The clear colour, linear RGBA.
    pub background: [f32; 4],
    /// Where the SU's centre is (for cameras and tests).
    pub su_centre_m: [f32; 3],
    /// The room's bounds (for fitting cameras).
    pub bounds_m: ([f32; 3], [f32; 3]),
    /// What a camera should frame: the robot (crawler, cables, SU) and the
    /// plan's paths and target, world frame, m (min, max corners).
    pub subject_bounds_m: ([f32; 3], [f32; 3]),
    /// Which layers are drawn.
    pub layers: Layers,
    /// The layer parts are added to now.
    layer: Layer,
    /// Whether parts go to the overlay lists now.
    on_top: bool,
    /// Whether parts added now cast shadows (the robot's and the obstacles').
    casting: bool,
}

pub(super) fn f3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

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
        let cc = match state.and_then(|s| s.cc_m).filter(|c| c[0].is_finite()) {
            Some(c) => f3(c),
            None if planned.cc_m[0].is_finite() => f3(planned.cc_m),
            None => centre,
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

/// The list a drawn thing goes into: `overlay` when it is drawn on top of
/// everything, else `scene` (depth-tested).
fn on_layer<'a, T>(on_top: bool, overlay: &'a mut Vec<T>, scene: &'a mut Vec<T>) -> &'a mut Vec<T> {
    if on_top {
        overlay
    } else {
        scene
    }
}

impl DrawScene {
    fn shown(&self) -> bool {
        self.layers.shows(self.layer)
    }

    /// Whether what is drawn now casts a shadow (overlays never do).
    fn casts_shadow(&self) -> bool {
        self.casting && !self.on_top
    }

    fn mesh(&mut self, shape: Shape, world_from_local: Mat4, color: [f32; 4]) {
        if !self.shown() {
            return;
        }
        let m = MeshInstance {
            shape,
            world_from_local,
            color,
            casts_shadow: self.casts_shadow(),
        };
        on_layer(self.on_top, &mut self.overlay_meshes, &mut self.meshes).push(m);
    }

    fn line(&mut self, a: Vec3, b: Vec3, color: [f32; 4], width_px: f32) {
        if !self.shown() {
            return;
        }
        let l = LineSegment {
            a: a.into(),
            b: b.into(),
            color,
            width_px,
            casts_shadow: self.casts_shadow(),
        };
        on_layer(self.on_top, &mut self.overlay_lines, &mut self.lines).push(l);
    }

    fn strip(&mut self, pts: &[Vec3], color: [f32; 4], width_px: f32) {
        for w in pts.windows(2) {
            self.line(w[0], w[1], color, width_px);
        }
    }

    fn label(&mut self, at: Vec3, text: impl Into<String>, color: [f32; 4]) {
        if self.shown() {
            self.labels.push(Label {
                at_m: at.into(),
                text: text.into(),
                color,
            });
        }
    }

    /// An arrow from `from` along `v` (m): a shaft and a four-line head.
    fn arrow(&mut self, from: Vec3, v: Vec3, color: [f32; 4], width_px: f32) {
        let len = v.length();
        if len.is_nan() || len <= 1e-4 {
            return;
        }
        let dir = v / len;
        let tip = from + v;
        self.line(from, tip, color, width_px);
        let side = dir.any_orthonormal_pair();
        let head = (0.25 * len).min(0.06);
        for s in [side.0, -side.0, side.1, -side.1] {
            self.line(tip, tip - dir * head + s * (0.45 * head), color, width_px);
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

    /// Make a camera's framing hold `p` too (world frame, m): a program's
    /// later targets, say.
    pub fn include_in_framing(&mut self, p: [f64; 3]) {
        self.frame_point(f3(p));
    }

    /// Grow the subject's bounds to hold `p`.
    fn frame_point(&mut self, p: Vec3) {
        if !p.is_finite() {
            return;
        }
        let (lo, hi) = self.subject_bounds_m;
        self.subject_bounds_m = (Vec3::from(lo).min(p).into(), Vec3::from(hi).max(p).into());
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
        DrawScene::build_with(&Layers::default(), scene, plan, t_s, state, trail, None)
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
        DrawScene::build_with(&Layers::default(), scene, plan, t_s, state, trail, cu_m)
    }

    /// As [`DrawScene::build_at`], showing only `layers`.
    pub fn build_with(
        layers: &Layers,
        scene: &Scene,
        plan: &Plan,
        t_s: f64,
        state: Option<&SimSample>,
        trail: &[[f64; 3]],
        cu_m: Option<[f64; 2]>,
    ) -> DrawScene {
        let mut ds = DrawScene {
            background: super::palette::BACKGROUND,
            layers: *layers,
            layer: Layer::Always,
            subject_bounds_m: ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            ..Default::default()
        };
        let (lo, hi) = scene.room_bounds_m();
        ds.bounds_m = (f3(lo).into(), f3(hi).into());
        ds.add_room(scene);
        // The plan at t and the crawler.
        let params = acroboter_planning::ModelParams::from_scene(scene);
        let tc = t_s.clamp(0.0, plan.path.duration_s());
        let mut planned = acroboter_planning::solve(plan.model, &params, tc, &plan.path.eval(tc));
        if let Some(cu) = cu_m.filter(|c| c[0].is_finite() && c[1].is_finite()) {
            planned.cu_m = cu;
        }
        let joints = plan
            .gait
            .joints_at(tc, planned.cu_m, planned.cu_vel_mps, planned.cu_acc_mps2);
        ds.add_anchors(scene, joints.anchor);
        // The robot casts shadows; the room (but its obstacles) does not.
        ds.casting = true;
        let winch = ds.add_crawler(scene, &joints, &planned);
        let su = SuPose::new(scene, &planned, state);
        ds.su_centre_m = su.centre.into();
        ds.add_cables(scene, &planned, winch, &su);
        ds.add_su(scene, &su, state, f3(lo).z);
        ds.casting = false;
        ds.add_paths(plan, trail);
        ds.add_axes(scene);
        if !ds.subject_bounds_m.0[0].is_finite() {
            ds.subject_bounds_m = ds.bounds_m;
        }
        ds
    }

    /// Scale every line's width (screen pixels) by `pixels_per_point`.
    pub fn scale_line_widths(&mut self, pixels_per_point: f32) {
        for l in self.lines.iter_mut().chain(self.overlay_lines.iter_mut()) {
            l.width_px *= pixels_per_point;
        }
    }
}
