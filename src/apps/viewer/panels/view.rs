//! The 3D view: the frame's [`DrawScene`] (the platform live or at the
//! timeline's cursor, the trail, the gizmo, the preview, the pull, the
//! forces and failed fans at that instant, only the layers the Show menu
//! keeps) handed to the renderer as a paint callback, the pointer's input,
//! the scene's labels painted at their projections, and the target's
//! coordinates beside the gizmo while it is hovered or dragged.

use crate::apps::viewer::view3d::ViewCallback;
use crate::apps::viewer::{Drag, ViewerModel};
use crate::draw::{palette, DrawScene, GizmoLook};
use eframe::egui_wgpu;
use egui::{Color32, Sense};

impl ViewerModel {
    /// The frame's scene: the platform (live or at the timeline's cursor), the
    /// trail, the gizmo, the preview and the pull.
    pub fn draw_scene(&self) -> DrawScene {
        let s = self.shown_sample();
        let active = self.session.active_at(s.t_s);
        let h = self.session.history();
        let from = h.partition_point(|x| x.t_s < s.t_s - 10.0);
        let to = h.partition_point(|x| x.t_s <= s.t_s);
        let trail: Vec<[f64; 3]> = h.range(from..to).map(|x| x.su_m).collect();
        if let Some(log) = &self.log {
            if let Some(m) = log.at_cursor() {
                let from = log.samples.partition_point(|x| x.t_s < m.t_s - 10.0);
                let to = log.samples.partition_point(|x| x.t_s <= m.t_s);
                let trail: Vec<[f64; 3]> = log.samples.range(from..to).map(|x| x.su_m).collect();
                let mut ds = DrawScene::build_with(
                    &self.layers,
                    self.session.scene(),
                    &active.plan,
                    active.plan_time_s(s.t_s),
                    Some(m),
                    &trail,
                    Some(m.cu_m),
                );
                if log.has_plan && m.su_des_m.iter().all(|x| x.is_finite()) {
                    ds.add_ghost(
                        self.session.scene(),
                        m.su_des_m,
                        [0.0, 0.0, 0.0, 1.0],
                        m.cu_m,
                    );
                }
                return ds;
            }
        }
        let measured = self
            .live
            .as_ref()
            .and_then(|l| l.measured_sample(s.t_s, &s).map(|m| (l, m)));
        let mut ds = match measured {
            // Live: the measured robot is the robot, the plan its ghost.
            Some((live, m)) => {
                let h = &live.history;
                let from = h.partition_point(|x| x.t_s < s.t_s - 10.0);
                let trail: Vec<[f64; 3]> = h.range(from..).map(|x| x.su_m).collect();
                let mut ds = DrawScene::build_with(
                    &self.layers,
                    self.session.scene(),
                    &active.plan,
                    active.plan_time_s(s.t_s),
                    Some(&m),
                    &trail,
                    Some(m.cu_m),
                );
                ds.add_ghost(self.session.scene(), s.su_m, s.su_attitude_xyzw, s.cu_m);
                ds
            }
            None => {
                let mut ds = DrawScene::build_with(
                    &self.layers,
                    self.session.scene(),
                    &active.plan,
                    active.plan_time_s(s.t_s),
                    Some(&s),
                    &trail,
                    None,
                );
                // What acted on the simulated SU then: failed fans, the pull, gusts.
                let d = self.session.disturbances_at(s.t_s);
                ds.mark_failed_fans(&d.failed_fans);
                ds.add_force(s.su_m, d.steady_n, palette::PULL);
                ds.add_force(s.su_m, d.gust_n, palette::GUST);
                ds
            }
        };
        let look = if self.preview.as_ref().is_some_and(|p| !p.feasible())
            || self.preview_error.is_some()
        {
            GizmoLook::Unreachable
        } else if self.hover_target || matches!(self.drag, Drag::Target { .. }) {
            GizmoLook::Hot
        } else {
            GizmoLook::Idle
        };
        ds.add_target_gizmo(self.target_m, self.session.scene().floor_z_m(), look);
        if let Some(p) = &self.preview {
            ds.add_preview(p);
        }
        if let Drag::Pull { to_m } = self.drag {
            ds.add_pull(s.su_m, to_m);
        }
        ds
    }

    /// The 3D view and its input.
    pub fn view_ui(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let resp = ui.allocate_rect(rect, Sense::click_and_drag());
        self.view_rect = rect;
        self.view_input(ui, &resp);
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
            self.fit_camera(preset);
        }
        let mut scene = self.draw_scene();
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
        if let Some(p) = self.to_window_pt(self.target_m) {
            if self.hover_target || matches!(self.drag, Drag::Target { .. }) {
                ui.painter().text(
                    p + egui::vec2(12.0, -12.0),
                    egui::Align2::LEFT_BOTTOM,
                    format!(
                        "{:.3}, {:.3}, {:.3} m",
                        self.target_m[0], self.target_m[1], self.target_m[2]
                    ),
                    egui::FontId::proportional(13.0),
                    Color32::BLACK,
                );
            }
        }
    }
}
