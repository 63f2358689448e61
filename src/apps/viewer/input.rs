//! The 3D view's pointer and the keyboard: orbit, pan, zoom, the target drag
//! (Shift: height), the Ctrl+drag pull on the SU, and the keyboard jog.
//!
//! A press picks what it grabs by its distance in window points to the
//! projections of the SU and the target ([`GRAB_RADIUS_PT`]); the drag then
//! moves the target on its horizontal plane (keeping the offset of the press),
//! along its vertical line with Shift, or the pull's end on the plane through
//! the SU facing the camera. Releasing the target executes the move; releasing
//! the pull drops the force. Arrows jog in the floor plane relative to the
//! camera (up is away from it), Page Up/Down in height, Enter executes, Escape cancels.

use super::orbit::{self, Ray};
use super::state::{Drag, ViewerModel, GRAB_RADIUS_PT};
use egui::PointerButton;
use glam::Vec3;

/// A world point (m) as the renderer's `f32` vector.
pub(crate) fn f3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

fn v2(p: egui::Pos2) -> glam::Vec2 {
    glam::Vec2::new(p.x, p.y)
}

impl ViewerModel {
    /// Step the gizmo by `d` (world frame, m) and preview the move.
    pub fn jog(&mut self, d: [f64; 3]) {
        for k in 0..3 {
            self.target_m[k] += d[k];
        }
        self.replan_preview();
    }

    /// Where a world point is in window points (None when behind the camera).
    pub fn to_window_pt(&self, world: [f64; 3]) -> Option<egui::Pos2> {
        let size = v2(self.view_rect.size().to_pos2());
        orbit::project(&self.camera, size, f3(world))
            .map(|p| self.view_rect.min + egui::vec2(p.x, p.y))
    }

    fn ray_at(&self, pos: egui::Pos2) -> Ray {
        let size = v2(self.view_rect.size().to_pos2());
        orbit::ray(&self.camera, size, v2((pos - self.view_rect.min).to_pos2()))
    }

    fn near(&self, world: [f64; 3], pos: egui::Pos2) -> bool {
        self.to_window_pt(world)
            .is_some_and(|p| p.distance(pos) <= GRAB_RADIUS_PT)
    }

    /// The keyboard: arrows and Page Up/Down jog, Enter executes, Escape cancels.
    pub(crate) fn keyboard(&mut self, ui: &mut egui::Ui) {
        use egui::Key;
        let yaw = self.camera.yaw_rad as f64;
        let fwd = [-yaw.cos(), -yaw.sin()];
        let right = [fwd[1], -fwd[0]];
        let s = self.jog_step_m;
        let mut d = [0.0; 3];
        let mut enter = false;
        let mut escape = false;
        ui.input(|i| {
            for (key, step) in [
                (Key::ArrowUp, [fwd[0] * s, fwd[1] * s, 0.0]),
                (Key::ArrowDown, [-fwd[0] * s, -fwd[1] * s, 0.0]),
                (Key::ArrowRight, [right[0] * s, right[1] * s, 0.0]),
                (Key::ArrowLeft, [-right[0] * s, -right[1] * s, 0.0]),
                (Key::PageUp, [0.0, 0.0, s]),
                (Key::PageDown, [0.0, 0.0, -s]),
            ] {
                if i.key_pressed(key) {
                    d = step;
                }
            }
            enter = i.key_pressed(Key::Enter);
            escape = i.key_pressed(Key::Escape);
        });
        if d != [0.0; 3] {
            self.jog(d);
        }
        if enter {
            self.execute_target(true);
        }
        if escape {
            self.cancel_target();
        }
    }

    /// The 3D view's pointer: what a press grabs, the drag, the release, the wheel.
    pub(crate) fn view_input(&mut self, ui: &mut egui::Ui, resp: &egui::Response) {
        let (shift, ctrl) =
            ui.input(|i| (i.modifiers.shift, i.modifiers.ctrl || i.modifiers.command));
        self.hover_target = resp
            .hover_pos()
            .is_some_and(|p| self.near(self.target_m, p));
        if resp.drag_started() {
            self.drag = self.grab(resp, ctrl);
        }
        if resp.dragged() {
            self.drag_to(resp, shift);
        }
        if resp.drag_stopped() {
            match self.drag {
                Drag::Target { .. } => self.execute_target(false),
                Drag::Pull { .. } => self.session.set_force([0.0; 3]),
                _ => {}
            }
            self.drag = Drag::None;
        }
        if resp.hovered() {
            self.wheel_zoom(ui, resp);
        }
    }

    /// What a press starts: pan (middle or right button), the pull (Ctrl on
    /// the SU), the target drag (on the gizmo), else orbit.
    fn grab(&self, resp: &egui::Response, ctrl: bool) -> Drag {
        let press = resp
            .interact_pointer_pos()
            .unwrap_or(self.view_rect.center());
        let su = self.session.state().su_m;
        if resp.dragged_by(PointerButton::Middle) || resp.dragged_by(PointerButton::Secondary) {
            Drag::Pan
        } else if ctrl && self.near(su, press) {
            Drag::Pull { to_m: su }
        } else if self.near(self.target_m, press) {
            let hit = self
                .ray_at(press)
                .hit_horizontal(self.target_m[2] as f32)
                .map_or([0.0; 2], |h| {
                    [self.target_m[0] - h.x as f64, self.target_m[1] - h.y as f64]
                });
            Drag::Target { offset: hit }
        } else {
            Drag::Orbit
        }
    }

    /// One frame of the drag: turn or pan the camera, move the target (and
    /// preview the move), or move the pull's end.
    fn drag_to(&mut self, resp: &egui::Response, shift: bool) {
        let size = v2(self.view_rect.size().to_pos2());
        let delta = resp.drag_delta();
        let pos = resp.interact_pointer_pos();
        match self.drag {
            Drag::Orbit => orbit::orbit(&mut self.camera, glam::Vec2::new(delta.x, delta.y)),
            Drag::Pan => orbit::pan(&mut self.camera, size, glam::Vec2::new(delta.x, delta.y)),
            Drag::Target { offset } => {
                if let Some(pos) = pos {
                    let r = self.ray_at(pos);
                    if shift {
                        let z = r.closest_z_on_vertical(f3(self.target_m));
                        self.target_m[2] = z as f64;
                    } else if let Some(h) = r.hit_horizontal(self.target_m[2] as f32) {
                        self.target_m[0] = h.x as f64 + offset[0];
                        self.target_m[1] = h.y as f64 + offset[1];
                    }
                    self.replan_preview();
                }
            }
            Drag::Pull { .. } => {
                if let Some(pos) = pos {
                    let su = f3(self.session.state().su_m);
                    let normal = (self.camera.eye() - su).normalize_or(Vec3::Z);
                    if let Some(h) = self.ray_at(pos).hit_plane(su, normal) {
                        self.drag = Drag::Pull {
                            to_m: [h.x as f64, h.y as f64, h.z as f64],
                        };
                    }
                }
            }
            Drag::None => {}
        }
    }

    /// The wheel zooms towards the point under the cursor; the cursor shows a
    /// hand over the gizmo.
    fn wheel_zoom(&mut self, ui: &mut egui::Ui, resp: &egui::Response) {
        let size = v2(self.view_rect.size().to_pos2());
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll.abs() > 0.0 {
            let at = resp.hover_pos().unwrap_or(self.view_rect.center()) - self.view_rect.min;
            orbit::zoom(
                &mut self.camera,
                size,
                glam::Vec2::new(at.x, at.y),
                scroll / 50.0,
            );
        }
        if self.hover_target {
            ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
        }
    }
}
