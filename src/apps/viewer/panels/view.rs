//! The 3D view: the frame's [`DrawScene`] (the platform live or at the
//! timeline's cursor, the trail, the gizmo, the preview, the pull, the
//! forces and failed fans at that instant, only the layers the Show menu
//! keeps) handed to the renderer as a paint callback, the pointer's input,
//! the scene's labels painted at their projections, and the target's
//! coordinates beside the gizmo while it is hovered or dragged.

use crate::apps::viewer::context::ViewerContext;
use crate::apps::viewer::state::{Drag, Press};
use crate::apps::viewer::view3d::ViewCallback;
use crate::apps::viewer::{Live, LogReplay};
use crate::draw::{palette, Camera, CameraPreset, DrawScene, GizmoLook, Layers};
use crate::inputs::MoveProgram;
use eframe::egui_wgpu;
use egui::{Color32, Rect};

/// The 3D view's own state: the camera and how it is framed, the layers
/// shown, the drag or press under way, the view's rectangle and scale.
/// The gizmo's position is the context's (`ViewerContext::target_m`): the
/// panels edit it too.
pub struct View3d {
    /// The camera.
    pub(crate) camera: Camera,
    /// New framings are orthographic (the Ortho toggle).
    pub(crate) orthographic: bool,
    /// The camera preset chosen last (what a refit uses).
    camera_preset: CameraPreset,
    /// A preset to frame once the view's size is known (the first frame).
    pub(crate) refit: Option<CameraPreset>,
    /// Which groups of parts the view shows.
    pub(crate) layers: Layers,
    /// What a drag in the view is doing.
    pub(crate) drag: Drag,
    /// The press under way on the view (None: no button held there).
    pub(in crate::apps::viewer) press: Option<Press>,
    /// The pointer is over the target gizmo.
    pub(in crate::apps::viewer) hover_target: bool,
    /// The view's rectangle last frame, points.
    pub(crate) view_rect: Rect,
    /// Physical pixels per point of the window last frame.
    pub(crate) pixels_per_point: f32,
    /// Draw the scene (off in panel tests without a GPU).
    show_3d: bool,
}

/// What the scene is drawn from besides the session: a log replayed, the
/// robot on the link, a program loaded (its targets framed).
#[derive(Clone, Copy, Default)]
pub(crate) struct SceneSources<'a> {
    /// The log replayed (it is the robot then).
    pub log: Option<&'a LogReplay>,
    /// The link (the measured robot is the robot, the session its ghost).
    pub live: Option<&'a Live>,
    /// The loaded program: its start and targets are framed.
    pub program: Option<&'a MoveProgram>,
}

impl Default for View3d {
    fn default() -> View3d {
        View3d {
            camera: Camera::preset(CameraPreset::Iso, ([-1.0; 3], [1.0; 3]), [0.0; 3]),
            orthographic: false,
            camera_preset: CameraPreset::Iso,
            refit: Some(CameraPreset::Iso),
            layers: Layers::default(),
            drag: Drag::None,
            press: None,
            hover_target: false,
            view_rect: Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(1.0, 1.0)),
            pixels_per_point: 1.0,
            show_3d: true,
        }
    }
}

impl View3d {
    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The camera, to turn or move it.
    pub fn camera_mut(&mut self) -> &mut Camera {
        &mut self.camera
    }

    /// What a drag in the view is doing.
    pub fn drag(&self) -> Drag {
        self.drag
    }

    /// Physical pixels per point of the window last frame.
    pub fn pixels_per_point(&self) -> f32 {
        self.pixels_per_point
    }

    /// Draw the scene (true) or only the view's background (panel tests
    /// without a GPU); the input is handled either way.
    pub fn set_show_3d(&mut self, on: bool) {
        self.show_3d = on;
    }

    /// Frame again with the preset chosen last, once the view's size is known.
    pub(crate) fn refit_later(&mut self) {
        self.refit = Some(self.camera_preset);
    }

    /// Point the camera at `framed` with a preset (orthographic and
    /// axis-aligned when the Ortho toggle is on).
    pub(crate) fn fit_camera(&mut self, preset: CameraPreset, framed: &DrawScene) {
        self.camera_preset = preset;
        self.camera = Camera::framing_with(preset, framed, self.view_aspect(), self.orthographic);
    }

    /// Frame `framed` at the camera's own angles: the toolbar's Fit.
    pub(crate) fn fit(&mut self, framed: &DrawScene) {
        let c = self.camera;
        self.camera = Camera::fit(
            framed.subject_bounds_m,
            c.yaw_rad,
            c.pitch_rad,
            c.orthographic,
            self.view_aspect(),
        );
    }

    /// Switch the projection, keeping the camera where it is.
    pub fn set_orthographic(&mut self, on: bool) {
        self.orthographic = on;
        self.camera.orthographic = on;
    }

    /// The view's width over its height.
    fn view_aspect(&self) -> f32 {
        self.view_rect.width().max(1.0) / self.view_rect.height().max(1.0)
    }

    /// The frame's scene, its framing also holding a loaded program's start
    /// and targets (where the robot will go).
    pub(crate) fn framed_scene(&self, ctx: &ViewerContext, src: &SceneSources) -> DrawScene {
        let mut ds = self.draw_scene(ctx, src);
        if let Some(p) = src.program {
            ds.include_in_framing(p.start_m);
            for m in &p.moves {
                ds.include_in_framing(m.target_m);
            }
        }
        ds
    }

    /// The frame's scene: the platform (live or at the timeline's cursor), the
    /// trail, the gizmo, the preview and the pull.
    pub(crate) fn draw_scene(&self, ctx: &ViewerContext, src: &SceneSources) -> DrawScene {
        let s = ctx.shown_sample();
        let active = ctx.session.active_at(s.t_s);
        let h = ctx.session.history();
        let from = h.partition_point(|x| x.t_s < s.t_s - 10.0);
        let to = h.partition_point(|x| x.t_s <= s.t_s);
        let trail: Vec<[f64; 3]> = h.range(from..to).map(|x| x.su_m).collect();
        if let Some(log) = src.log {
            if let Some(m) = log.at_cursor() {
                let from = log.samples.partition_point(|x| x.t_s < m.t_s - 10.0);
                let to = log.samples.partition_point(|x| x.t_s <= m.t_s);
                let trail: Vec<[f64; 3]> = log.samples.range(from..to).map(|x| x.su_m).collect();
                let mut ds = DrawScene::build_with(
                    &self.layers,
                    ctx.session.scene(),
                    &active.plan,
                    active.plan_time_s(s.t_s),
                    Some(m),
                    &trail,
                    Some(m.cu_m),
                );
                if log.has_plan && m.su_des_m.iter().all(|x| x.is_finite()) {
                    ds.add_ghost(
                        ctx.session.scene(),
                        m.su_des_m,
                        [0.0, 0.0, 0.0, 1.0],
                        m.cu_m,
                    );
                }
                return ds;
            }
        }
        let measured = src
            .live
            .and_then(|l| l.measured_sample(s.t_s, &s).map(|m| (l, m)));
        let mut ds = match measured {
            // Live: the measured robot is the robot, the plan its ghost.
            Some((live, m)) => {
                let h = &live.history;
                let from = h.partition_point(|x| x.t_s < s.t_s - 10.0);
                let trail: Vec<[f64; 3]> = h.range(from..).map(|x| x.su_m).collect();
                let mut ds = DrawScene::build_with(
                    &self.layers,
                    ctx.session.scene(),
                    &active.plan,
                    active.plan_time_s(s.t_s),
                    Some(&m),
                    &trail,
                    Some(m.cu_m),
                );
                ds.add_ghost(ctx.session.scene(), s.su_m, s.su_attitude_xyzw, s.cu_m);
                ds
            }
            None => {
                let mut ds = DrawScene::build_with(
                    &self.layers,
                    ctx.session.scene(),
                    &active.plan,
                    active.plan_time_s(s.t_s),
                    Some(&s),
                    &trail,
                    None,
                );
                // What acted on the simulated SU then: failed fans, the pull, gusts.
                let d = ctx.session.disturbances_at(s.t_s);
                ds.mark_failed_fans(&d.failed_fans);
                ds.add_force(s.su_m, d.steady_n, palette::PULL);
                ds.add_force(s.su_m, d.gust_n, palette::GUST);
                ds
            }
        };
        let look =
            if ctx.preview.as_ref().is_some_and(|p| !p.feasible()) || ctx.preview_error.is_some() {
                GizmoLook::Unreachable
            } else if self.hover_target || matches!(self.drag, Drag::Target { .. }) {
                GizmoLook::Hot
            } else {
                GizmoLook::Idle
            };
        ds.add_target_gizmo(ctx.target_m, ctx.session.scene().floor_z_m(), look);
        if let Some(p) = &ctx.preview {
            ds.add_preview(p);
        }
        if let Drag::Pull { to_m } = self.drag {
            ds.add_pull(s.su_m, to_m);
        }
        ds
    }

    /// The view's picture over `rect`: the scene through the renderer's
    /// paint callback (after a pending refit), its labels, and the target's
    /// coordinates beside the gizmo while it is hovered or dragged.
    pub(crate) fn paint(
        &mut self,
        ui: &mut egui::Ui,
        rect: Rect,
        ctx: &ViewerContext,
        src: &SceneSources,
    ) {
        if !self.show_3d {
            ui.painter()
                .rect_filled(rect, 0.0, Color32::from_rgb(237, 240, 245));
            return;
        }
        let ppp = self.pixels_per_point;
        let size_px = [
            (rect.width() * ppp).round().max(0.0) as u32,
            (rect.height() * ppp).round().max(0.0) as u32,
        ];
        if size_px[0] == 0 || size_px[1] == 0 {
            return;
        }
        if let Some(preset) = self.refit.take() {
            let framed = self.framed_scene(ctx, src);
            self.fit_camera(preset, &framed);
        }
        let mut scene = self.draw_scene(ctx, src);
        scene.scale_line_widths(ppp);
        let labels = std::mem::take(&mut scene.labels);
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            ViewCallback {
                scene,
                camera: self.camera,
                size_px,
            },
        ));
        let painter = ui.painter_at(rect);
        for l in &labels {
            if let Some(p) = self.to_window_pt(l.at_m.map(f64::from)) {
                let [r, g, b, _] = l.color;
                let galley = painter.layout_no_wrap(
                    l.text.clone(),
                    egui::FontId::proportional(12.0),
                    Color32::from(egui::Rgba::from_rgb(r, g, b)),
                );
                let at = p + egui::vec2(5.0, -5.0 - galley.size().y);
                let bg = egui::Rect::from_min_size(at, galley.size()).expand(1.5);
                painter.rect_filled(bg, 2.0, Color32::from_rgba_unmultiplied(255, 255, 255, 170));
                painter.galley(at, galley, Color32::BLACK);
            }
        }
        if let Some(p) = self.to_window_pt(ctx.target_m) {
            if self.hover_target || matches!(self.drag, Drag::Target { .. }) {
                ui.painter().text(
                    p + egui::vec2(12.0, -12.0),
                    egui::Align2::LEFT_BOTTOM,
                    format!(
                        "{:.3}, {:.3}, {:.3} m",
                        ctx.target_m[0], ctx.target_m[1], ctx.target_m[2]
                    ),
                    egui::FontId::proportional(13.0),
                    Color32::BLACK,
                );
            }
        }
    }
}
