//! The 3D view's pointer and the keyboard: orbit, pan, zoom, the target drag
//! (Shift: height), the Ctrl+drag pull on the SU, and the keyboard jog.
//!
//! A press picks what it grabs by its distance in window points to the
//! projections of the SU and the target ([`GRAB_RADIUS_PT`]) at the press's
//! own position: the pointer is read from the frame's raw events in order,
//! so a flick whose press, moves and release all fall between two frames
//! grabs what was under the pointer at the press at any frame rate, and the
//! release carries the drag to where it was let go before the move is
//! executed (a press that travels under [`CLICK_TRAVEL_PT`] moves nothing). The drag then
//! moves the target on its horizontal plane (keeping the offset of the press),
//! along its vertical line with Shift, or the pull's end on the plane through
//! the SU facing the camera. Releasing the target executes the move; releasing
//! the pull drops the force. Arrows jog in the floor plane relative to the
//! camera (up is away from it), Page Up/Down in height, Enter executes, Escape cancels.

use super::context::ViewerContext;
use super::orbit::{self, Ray};
use super::panels::View3d;
use super::state::{Drag, Press, GRAB_RADIUS_PT};

/// A press that travels no further than this is a click, not a drag, points.
pub const CLICK_TRAVEL_PT: f32 = 3.0;
use egui::PointerButton;
use glam::Vec3;

/// A world point (m) as the renderer's `f32` vector.
pub(crate) fn f3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

fn v2(p: egui::Pos2) -> glam::Vec2 {
    glam::Vec2::new(p.x, p.y)
}

/// What the keyboard asked for this frame, in the order it is carried out.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct KeyAction {
    /// Jog the gizmo by this (world frame, m; zero: no jog).
    pub jog_m: [f64; 3],
    /// Enter: execute the move to the gizmo.
    pub execute: bool,
    /// Escape: cancel the pending target.
    pub cancel: bool,
}

impl View3d {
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

    /// Where the height handle (its knob) of the gizmo at `target_m` is, world frame, m.
    pub fn height_handle_m(target_m: [f64; 3]) -> [f64; 3] {
        let t = target_m;
        [t[0], t[1], t[2] + crate::draw::GIZMO_HEIGHT_HANDLE_M]
    }

    fn near(&self, world: [f64; 3], pos: egui::Pos2) -> bool {
        self.to_window_pt(world)
            .is_some_and(|p| p.distance(pos) <= GRAB_RADIUS_PT)
    }

    /// The keyboard: arrows and Page Up/Down jog (by `jog_step_m`, relative
    /// to the camera), Enter executes, Escape cancels.
    pub(crate) fn keyboard(&self, ui: &mut egui::Ui, jog_step_m: f64) -> KeyAction {
        use egui::Key;
        let yaw = self.camera.yaw_rad as f64;
        let fwd = [-yaw.cos(), -yaw.sin()];
        let right = [fwd[1], -fwd[0]];
        let s = jog_step_m;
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
        KeyAction {
            jog_m: d,
            execute: enter,
            cancel: escape,
        }
    }

    /// The 3D view's pointer: what a press grabs, the drag, the release, the
    /// wheel. Read from the frame's raw pointer events in their order, so a
    /// press, its moves and its release that all land between two frames
    /// (a flick on a slow GPU) are one drag, grabbed at the press. A target
    /// let go after a drag is executed with `execute`, at its event.
    pub(crate) fn input(
        &mut self,
        ui: &mut egui::Ui,
        resp: &egui::Response,
        ctx: &mut ViewerContext,
        execute: &mut dyn FnMut(&mut ViewerContext),
    ) {
        use egui::Event;
        let shift = ui.input(|i| i.modifiers.shift);
        self.hover_target = resp.hover_pos().is_some_and(|p| {
            self.near(ctx.target_m, p) || self.near(Self::height_handle_m(ctx.target_m), p)
        });
        let events = ui.input(|i| i.events.clone());
        let (rect, layer, egui_ctx) = (self.view_rect, ui.layer_id(), ui.ctx().clone());
        let ours = |pos: egui::Pos2| rect.contains(pos) && egui_ctx.layer_id_at(pos) == Some(layer);
        for e in events {
            match e {
                Event::PointerButton {
                    pos,
                    button,
                    pressed: true,
                    modifiers,
                } if self.press.is_none() && ours(pos) => {
                    self.press = Some(Press {
                        button,
                        at: pos,
                        last: pos,
                        travel_pt: 0.0,
                    });
                    self.drag = self.grab(ctx, button, pos, modifiers.ctrl || modifiers.command);
                }
                Event::PointerMoved(pos) => {
                    if let Some(p) = &mut self.press {
                        let delta = pos - p.last;
                        p.last = pos;
                        p.travel_pt = p.travel_pt.max(pos.distance(p.at));
                        self.drag_to(ctx, delta, Some(pos), shift);
                    }
                }
                Event::PointerButton {
                    pos,
                    button,
                    pressed: false,
                    ..
                } if self.press.is_some_and(|p| p.button == button) => {
                    if let Some(p) = &mut self.press {
                        p.last = pos;
                        p.travel_pt = p.travel_pt.max(pos.distance(p.at));
                    }
                    self.release(ctx, execute, pos, shift);
                }
                Event::PointerGone | Event::WindowFocused(false) => {
                    if let Some(p) = self.press {
                        self.release(ctx, execute, p.last, shift);
                    }
                }
                _ => {}
            }
        }
        if resp.hovered() {
            self.wheel_zoom(ui, resp);
        }
    }

    /// The end of a press: the target moved there is executed (unless the
    /// pointer never left the press: a click moves nothing), the pull's
    /// force dropped.
    fn release(
        &mut self,
        ctx: &mut ViewerContext,
        execute: &mut dyn FnMut(&mut ViewerContext),
        pos: egui::Pos2,
        shift: bool,
    ) {
        let moved = self.press.is_some_and(|p| p.travel_pt > CLICK_TRAVEL_PT);
        match self.drag {
            Drag::Target { .. } if moved => {
                self.drag_to(ctx, egui::Vec2::ZERO, Some(pos), shift);
                execute(ctx);
            }
            Drag::Target { .. } => {}
            Drag::Pull { .. } => ctx.session.set_force([0.0; 3]),
            _ => {}
        }
        self.drag = Drag::None;
        self.press = None;
    }

    /// What a press of `button` at `press` starts: pan (middle or right
    /// button), the pull (Ctrl on the SU), the target drag (on the gizmo),
    /// else orbit.
    fn grab(
        &self,
        ctx: &ViewerContext,
        button: PointerButton,
        press: egui::Pos2,
        ctrl: bool,
    ) -> Drag {
        let su = ctx.session.state().su_m;
        if matches!(button, PointerButton::Middle | PointerButton::Secondary) {
            Drag::Pan
        } else if ctrl && self.near(su, press) {
            Drag::Pull { to_m: su }
        } else if self.near(ctx.target_m, press) {
            let hit = self
                .ray_at(press)
                .hit_horizontal(ctx.target_m[2] as f32)
                .map_or([0.0; 2], |h| {
                    [ctx.target_m[0] - h.x as f64, ctx.target_m[1] - h.y as f64]
                });
            Drag::Target {
                offset: hit,
                height: false,
            }
        } else if self.near(Self::height_handle_m(ctx.target_m), press) {
            Drag::Target {
                offset: [0.0; 2],
                height: true,
            }
        } else {
            Drag::Orbit
        }
    }

    /// One frame of the drag: turn or pan the camera, move the target (and
    /// preview the move), or move the pull's end.
    fn drag_to(
        &mut self,
        ctx: &mut ViewerContext,
        delta: egui::Vec2,
        pos: Option<egui::Pos2>,
        shift: bool,
    ) {
        let size = v2(self.view_rect.size().to_pos2());
        match self.drag {
            Drag::Orbit => orbit::orbit(&mut self.camera, glam::Vec2::new(delta.x, delta.y)),
            Drag::Pan => orbit::pan(&mut self.camera, size, glam::Vec2::new(delta.x, delta.y)),
            Drag::Target { offset, height } => {
                if let Some(pos) = pos {
                    let r = self.ray_at(pos);
                    if shift || height {
                        let z = r.closest_z_on_vertical(f3(ctx.target_m));
                        ctx.target_m[2] = z as f64;
                    } else if let Some(h) = r.hit_horizontal(ctx.target_m[2] as f32) {
                        ctx.target_m[0] = h.x as f64 + offset[0];
                        ctx.target_m[1] = h.y as f64 + offset[1];
                    }
                    ctx.replan_preview();
                }
            }
            Drag::Pull { .. } => {
                if let Some(pos) = pos {
                    let su = f3(ctx.session.state().su_m);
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
