//! The viewer's state and its egui panels (no window, no GPU objects).
//!
//! [`ViewerModel`] owns the [`Session`] and everything the operator changes:
//! the camera, the target gizmo, the previewed plan, the pending model and plant,
//! the scene being edited, the simulation speed, the timeline's cursor. Each
//! frame [`ViewerModel::ui`] advances the session by the frame's time × speed,
//! lays out the panels, handles the 3D view's input (orbit, pan, zoom, target
//! drag, Ctrl+drag pull, keyboard jog) and hands the renderer a
//! [`ViewCallback`](super::view3d::ViewCallback) with the frame's [`DrawScene`].
//! The panels are separate `_ui` functions so the tests drive them one by one.

use super::orbit::{self, Ray};
use super::view3d::ViewCallback;
use crate::draw::{Camera, CameraPreset};
use crate::draw::{DrawScene, GizmoLook};
use crate::inputs::Duration;
use crate::inputs::Model;
use crate::inputs::MoveProgram;
use crate::inputs::Scene;
use crate::planning::Plan;
use crate::plant::{PlantKind, SimSample};
use crate::plant::{Session, SessionConfig};
use eframe::egui_wgpu;
use egui::{Color32, PointerButton, Rect, Sense, Vec2};
use glam::Vec3;
use std::time::Instant;

/// What a drag in the 3D view is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drag {
    None,
    Orbit,
    Pan,
    /// Moving the target; `offset` from the plane hit to the target at the press.
    Target {
        offset: [f64; 2],
    },
    /// Ctrl+drag on the SU: a spring from the SU to `to_m`.
    Pull {
        to_m: [f64; 3],
    },
}

/// Spring constant of the Ctrl+drag pull, N/m, and its largest force, N.
pub const PULL_STIFFNESS_N_PER_M: f64 = 40.0;
pub const PULL_FORCE_MAX_N: f64 = 15.0;
/// How close (points) a press must be to the target or the SU to grab it.
pub const GRAB_RADIUS_PT: f32 = 18.0;

/// The viewer's state. See the module notes.
pub struct ViewerModel {
    pub session: Session,
    /// The scene as edited in the parameters panel (applied live when valid).
    pub scene_edit: Scene,
    pub scene_error: Option<String>,
    /// Model and plant chosen in the panel; applied by restarting the session.
    pub pending: SessionConfig,
    pub camera: Camera,
    /// The gizmo: where the next move goes, world frame, m.
    pub target_m: [f64; 3],
    /// The plan previewed while dragging or jogging (None: nothing pending).
    pub preview: Option<Plan>,
    pub preview_error: Option<String>,
    pub drag: Drag,
    pub paused: bool,
    /// Simulated seconds per wall second (0.1 … 10).
    pub speed: f64,
    pub jog_step_m: f64,
    pub gust_force_n: f64,
    pub gust_heading_deg: f64,
    pub gust_duration_s: f64,
    /// The timeline's cursor when inspecting the past (None: live).
    pub scrub_t_s: Option<f64>,
    /// Seconds of history the plots show.
    pub plot_window_s: f64,
    pub plots: PlotSelection,
    /// The 3D view's rectangle last frame, points.
    pub view_rect: Rect,
    pub pixels_per_point: f32,
    /// Wall time of the last preview plan, ms, and of each frame's planning.
    pub last_plan_ms: f64,
    pub plan_ms_this_frame: f64,
    pub last_error: Option<String>,
    /// Frames the model has laid out, and their rate (smoothed), Hz.
    pub frames: u64,
    pub fps: f64,
    /// Show the 3D view (off in panel tests without a GPU).
    pub show_3d: bool,
    hover_target: bool,
    /// The move-program file the Program panel saves to and loads from.
    pub program_path: String,
    /// The loaded program (its moves editable in the list).
    pub program: Option<MoveProgram>,
    pub program_status: Option<String>,
    /// A program being replayed: its events on the session clock and the next one.
    pub replay: Option<Replay>,
}

/// A program replaying in the viewer: events are applied at their steps as the
/// clock passes them (so the result does not depend on the frame times).
#[derive(Clone, Debug)]
pub struct Replay {
    pub events: Vec<crate::plant::SessionEvent>,
    pub next: usize,
    pub end_s: f64,
}

/// Which plots are shown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotSelection {
    pub su: bool,
    pub error: bool,
    pub cu: bool,
    pub cable: bool,
    pub tension: bool,
    pub swing: bool,
    pub fans: bool,
}

impl Default for PlotSelection {
    fn default() -> Self {
        PlotSelection {
            su: true,
            error: true,
            cu: false,
            cable: false,
            tension: false,
            swing: true,
            fans: true,
        }
    }
}

fn f3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

fn v2(p: egui::Pos2) -> glam::Vec2 {
    glam::Vec2::new(p.x, p.y)
}

/// The swing angle of a sample: the SU's hanging line (from the CC, else the
/// winch) against the vertical, rad.
pub fn swing_rad(s: &SimSample) -> f64 {
    let top = if s.cc_m[0].is_finite() {
        s.cc_m
    } else {
        [s.cu_m[0], s.cu_m[1], 0.0]
    };
    let h = ((s.su_m[0] - top[0]).powi(2) + (s.su_m[1] - top[1]).powi(2)).sqrt();
    h.atan2(top[2] - s.su_m[2])
}

impl ViewerModel {
    pub fn new(session: Session) -> ViewerModel {
        let scene_edit = session.scene().clone();
        let target_m = session.target_m();
        let mut m = ViewerModel {
            pending: session.config().clone(),
            session,
            scene_edit,
            scene_error: None,
            camera: Camera::preset(CameraPreset::Iso, ([-1.0; 3], [1.0; 3]), [0.0; 3]),
            target_m,
            preview: None,
            preview_error: None,
            drag: Drag::None,
            paused: false,
            speed: 1.0,
            jog_step_m: 0.05,
            gust_force_n: 6.0,
            gust_heading_deg: 0.0,
            gust_duration_s: 0.2,
            scrub_t_s: None,
            plot_window_s: 20.0,
            plots: PlotSelection::default(),
            view_rect: Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(1.0, 1.0)),
            pixels_per_point: 1.0,
            last_plan_ms: 0.0,
            plan_ms_this_frame: 0.0,
            last_error: None,
            frames: 0,
            fps: 0.0,
            show_3d: true,
            hover_target: false,
            program_path: "session.ron".into(),
            program: None,
            program_status: None,
            replay: None,
        };
        m.fit_camera(CameraPreset::Iso);
        m
    }

    /// Point the camera at the robot and the room with a preset.
    pub fn fit_camera(&mut self, preset: CameraPreset) {
        let ds = self.draw_scene();
        self.camera = Camera::framing(preset, &ds);
    }

    /// The moves executed so far.
    pub fn moves_executed(&self) -> usize {
        self.session.moves().len()
    }

    /// Plan a preview to the gizmo (what a drag or a jog shows).
    pub fn replan_preview(&mut self) {
        let t0 = Instant::now();
        match self.session.plan_move(self.target_m, Duration::Auto) {
            Ok(p) => {
                self.preview = Some(p);
                self.preview_error = None;
            }
            Err(e) => {
                self.preview = None;
                self.preview_error = Some(e.to_string());
            }
        }
        self.last_plan_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.plan_ms_this_frame += self.last_plan_ms;
    }

    /// Carry out the move to the gizmo (release of a drag, or Enter).
    pub fn execute_target(&mut self, jog: bool) {
        let name = format!("move {}", self.session.moves().len() + 1);
        let t0 = Instant::now();
        match self
            .session
            .execute(&name, self.target_m, Duration::Auto, jog)
        {
            Ok(_) => self.last_error = None,
            Err(e) => self.last_error = Some(e.to_string()),
        }
        self.plan_ms_this_frame += t0.elapsed().as_secs_f64() * 1e3;
        self.preview = None;
        self.preview_error = None;
        self.scrub_t_s = None;
    }

    /// Drop the pending target (Escape): the gizmo goes back to the active move's target.
    pub fn cancel_target(&mut self) {
        self.target_m = self.session.target_m();
        self.preview = None;
        self.preview_error = None;
        if matches!(self.drag, Drag::Target { .. }) {
            self.drag = Drag::None;
        }
    }

    /// Step the gizmo by `d` (world frame, m) and preview the move.
    pub fn jog(&mut self, d: [f64; 3]) {
        for k in 0..3 {
            self.target_m[k] += d[k];
        }
        self.replan_preview();
    }

    /// Restart the session with the pending model and plant and the edited scene,
    /// the SU at rest at the active move's target.
    pub fn restart(&mut self, at_start: bool) {
        let at = if at_start {
            self.session.start_m()
        } else {
            self.session.target_m()
        };
        match Session::new(self.scene_edit.clone(), at, self.pending.clone()) {
            Ok(s) => {
                self.session = s;
                self.last_error = None;
                self.target_m = at;
                self.preview = None;
                self.scrub_t_s = None;
            }
            Err(e) => self.last_error = Some(e.to_string()),
        }
    }

    /// A gust as set in the disturbance panel.
    pub fn gust(&mut self) {
        let a = self.gust_heading_deg.to_radians();
        self.session.gust(
            [
                self.gust_force_n * a.cos(),
                self.gust_force_n * a.sin(),
                0.0,
            ],
            self.gust_duration_s,
        );
    }

    /// Advance the simulation by a frame of `dt_s` wall seconds.
    pub fn tick(&mut self, dt_s: f64) {
        if dt_s > 0.0 {
            // Frame rate, smoothed over about half a second.
            let fps = 1.0 / dt_s.max(1e-4);
            self.fps = if self.fps > 0.0 {
                self.fps + (fps - self.fps) * 0.1
            } else {
                fps
            };
        }
        if self.paused || self.scrub_t_s.is_some() {
            return;
        }
        self.advance_by(dt_s.clamp(0.0, 0.1) * self.speed);
    }

    /// Advance the simulation by `dt` simulated seconds: the spring pull, the
    /// replayed program's events at their steps, the plant.
    pub fn advance_by(&mut self, dt: f64) {
        if let Drag::Pull { to_m } = self.drag {
            let su = self.session.state().su_m;
            let mut f: [f64; 3] =
                std::array::from_fn(|k| PULL_STIFFNESS_N_PER_M * (to_m[k] - su[k]));
            let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            if n > PULL_FORCE_MAX_N {
                f = f.map(|x| x * PULL_FORCE_MAX_N / n);
            }
            self.session.set_force(f);
        }
        match &mut self.replay {
            Some(r) => {
                let until = self.session.time_s() + dt;
                let k = r.next
                    + r.events[r.next..]
                        .iter()
                        .take_while(|e| self.session.step_of(e.t_s) <= self.session.step_of(until))
                        .count();
                let batch = r.events[r.next..k].to_vec();
                r.next = k;
                if let Err(e) = self.session.replay_events(&batch, until) {
                    self.program_status = Some(format!("replay stopped: {e}"));
                    self.replay = None;
                }
            }
            None => {
                self.session.advance(dt);
            }
        }
    }

    /// Save what was done so far (moves, jogs, disturbances) as a move program.
    pub fn save_recording(&mut self, path: &std::path::Path) -> Result<usize, String> {
        let p = MoveProgram::from_session(&self.session);
        p.save(path).map_err(|e| e.to_string())?;
        Ok(p.moves.len())
    }

    /// Load a move program into the list (not yet replayed).
    pub fn load_program(&mut self, path: &std::path::Path) -> Result<(), String> {
        let p = MoveProgram::load(path).map_err(|e| e.to_string())?;
        self.program = Some(p);
        Ok(())
    }

    /// Restart at the loaded program's start and replay it (as edited in the list).
    pub fn start_replay(&mut self) -> Result<(), String> {
        let p = self.program.clone().ok_or("no program loaded")?;
        let session = p
            .start_session(self.scene_edit.clone(), None)
            .map_err(|e| e.to_string())?;
        let schedule = p.schedule(&session).map_err(|e| e.to_string())?;
        self.pending = session.config().clone();
        self.session = session;
        self.target_m = p.moves.last().map_or(p.start_m, |m| m.target_m);
        self.preview = None;
        self.scrub_t_s = None;
        self.paused = false;
        self.replay = Some(Replay {
            events: schedule.events,
            next: 0,
            end_s: schedule.end_s,
        });
        Ok(())
    }

    /// Whether a replay has applied all its events and reached its end.
    pub fn replay_done(&self) -> bool {
        self.replay
            .as_ref()
            .is_none_or(|r| r.next >= r.events.len() && self.session.time_s() >= r.end_s - 1e-9)
    }

    /// Record, save, load, edit and replay move programs.
    pub fn program_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Program");
        ui.horizontal(|ui| {
            ui.label("file");
            ui.text_edit_singleline(&mut self.program_path);
        });
        let path = std::path::PathBuf::from(&self.program_path);
        ui.horizontal(|ui| {
            if ui
                .button("Save recording")
                .on_hover_text("every move, jog and disturbance so far, as a move program")
                .clicked()
            {
                self.program_status = Some(match self.save_recording(&path) {
                    Ok(n) => format!("saved {n} moves to {}", path.display()),
                    Err(e) => e,
                });
            }
            if ui.button("Load").clicked() {
                self.program_status = Some(match self.load_program(&path) {
                    Ok(()) => format!("loaded {}", path.display()),
                    Err(e) => e,
                });
            }
        });
        let mut replay = false;
        if let Some(p) = &mut self.program {
            egui::Grid::new("program moves")
                .num_columns(2)
                .show(ui, |ui| {
                    for m in p.moves.iter_mut() {
                        ui.label(&m.name);
                        ui.horizontal(|ui| {
                            for k in 0..3 {
                                ui.add(egui::DragValue::new(&mut m.target_m[k]).speed(0.01));
                            }
                        });
                        ui.end_row();
                    }
                });
            replay = ui
                .button("Replay from the start")
                .on_hover_text("restart at the program's start and carry it out as listed")
                .clicked();
        }
        if replay {
            if let Err(e) = self.start_replay() {
                self.program_status = Some(e);
            }
        }
        if let Some(r) = &self.replay {
            ui.label(format!(
                "replay: {}/{} events, ends at {:.2} s",
                r.next,
                r.events.len(),
                r.end_s
            ));
        }
        if let Some(s) = &self.program_status {
            ui.label(s);
        }
    }

    /// The sample shown: the live state, or the history at the timeline's cursor.
    pub fn shown_sample(&self) -> SimSample {
        match self.scrub_t_s {
            None => *self.session.state(),
            Some(t) => {
                let h = self.session.history();
                let i = h
                    .partition_point(|s| s.t_s < t)
                    .min(h.len().saturating_sub(1));
                h.get(i).copied().unwrap_or(*self.session.state())
            }
        }
    }

    /// The frame's scene: the platform (live or at the timeline's cursor), the
    /// trail, the gizmo, the preview and the pull.
    pub fn draw_scene(&self) -> DrawScene {
        let s = self.shown_sample();
        let active = self.session.active_at(s.t_s);
        let h = self.session.history();
        let from = h.partition_point(|x| x.t_s < s.t_s - 10.0);
        let to = h.partition_point(|x| x.t_s <= s.t_s);
        let trail: Vec<[f64; 3]> = h.range(from..to).map(|x| x.su_m).collect();
        let mut ds = DrawScene::build(
            self.session.scene(),
            &active.plan,
            active.plan_time_s(s.t_s),
            Some(&s),
            &trail,
        );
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

    /// The whole window: toolbar, panels, plots, timeline, 3D view.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.frames += 1;
        self.plan_ms_this_frame = 0.0;
        self.pixels_per_point = ui.ctx().pixels_per_point();
        let dt = ui.input(|i| i.unstable_dt) as f64;
        self.tick(dt);
        if !ui.ctx().egui_wants_keyboard_input() {
            self.keyboard(ui);
        }
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar_ui(ui));
        // Panels in proportion to the window, so the 3D view keeps most of it.
        let screen = ui.max_rect();
        let (w, h) = (screen.width(), screen.height());
        egui::Panel::left("controls")
            .resizable(true)
            .default_size((0.21 * w).clamp(170.0, 290.0))
            .max_size((0.3 * w).max(170.0))
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.controls_ui(ui);
                    ui.separator();
                    self.program_ui(ui);
                    ui.separator();
                    self.scene_ui(ui);
                })
            });
        egui::Panel::right("status")
            .resizable(true)
            .default_size((0.19 * w).clamp(150.0, 270.0))
            .max_size((0.3 * w).max(150.0))
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.status_ui(ui))
            });
        egui::Panel::bottom("plots")
            .exact_size((0.32 * h).clamp(110.0, 340.0))
            .show(ui, |ui| {
                self.timeline_ui(ui);
                self.plots_ui(ui);
            });
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.view_ui(ui));
        ui.ctx().request_repaint();
    }

    fn keyboard(&mut self, ui: &mut egui::Ui) {
        use egui::Key;
        // Arrows jog in the floor plane relative to the camera: up is away from it.
        let yaw = self.camera.yaw_rad as f64;
        let fwd = [-yaw.cos(), -yaw.sin()];
        let right = [fwd[1], -fwd[0]];
        let s = self.jog_step_m;
        let mut d = [0.0; 3];
        let mut enter = false;
        let mut escape = false;
        ui.input(|i| {
            if i.key_pressed(Key::ArrowUp) {
                d = [fwd[0] * s, fwd[1] * s, 0.0];
            }
            if i.key_pressed(Key::ArrowDown) {
                d = [-fwd[0] * s, -fwd[1] * s, 0.0];
            }
            if i.key_pressed(Key::ArrowRight) {
                d = [right[0] * s, right[1] * s, 0.0];
            }
            if i.key_pressed(Key::ArrowLeft) {
                d = [-right[0] * s, -right[1] * s, 0.0];
            }
            if i.key_pressed(Key::PageUp) {
                d = [0.0, 0.0, s];
            }
            if i.key_pressed(Key::PageDown) {
                d = [0.0, 0.0, -s];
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

    /// The toolbar: camera presets, run controls, speed.
    pub fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("acroboter");
            ui.separator();
            for (p, name) in [
                (CameraPreset::Iso, "Iso"),
                (CameraPreset::Top, "Top"),
                (CameraPreset::Front, "Front"),
                (CameraPreset::Side, "Side"),
            ] {
                if ui.button(name).on_hover_text("camera preset").clicked() {
                    self.fit_camera(p);
                }
            }
            if ui
                .button("Fit")
                .on_hover_text("fit the robot and the room")
                .clicked()
            {
                let yaw = self.camera.yaw_rad;
                let pitch = self.camera.pitch_rad;
                self.fit_camera(CameraPreset::Iso);
                self.camera.yaw_rad = yaw;
                self.camera.pitch_rad = pitch;
            }
            ui.separator();
            let label = if self.paused { "Run" } else { "Pause" };
            if ui.button(label).clicked() {
                self.paused = !self.paused;
                if !self.paused {
                    self.scrub_t_s = None;
                }
            }
            if ui
                .button("Step")
                .on_hover_text("advance 10 ms (paused)")
                .clicked()
            {
                self.paused = true;
                self.scrub_t_s = None;
                self.session.advance(0.01);
            }
            if ui
                .button("Reset")
                .on_hover_text("restart at the start, at rest")
                .clicked()
            {
                self.restart(true);
            }
            ui.add(
                egui::Slider::new(&mut self.speed, 0.1..=10.0)
                    .logarithmic(true)
                    .text("× speed"),
            );
        });
    }

    /// Plan model, plant, stabiliser, disturbances, fans.
    pub fn controls_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Move");
        ui.horizontal(|ui| {
            ui.label("target");
            for k in 0..3 {
                if ui
                    .add(
                        egui::DragValue::new(&mut self.target_m[k])
                            .speed(0.01)
                            .suffix(" m"),
                    )
                    .changed()
                {
                    self.replan_preview();
                }
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Execute (Enter)").clicked() {
                self.execute_target(false);
            }
            if ui.button("Cancel (Esc)").clicked() {
                self.cancel_target();
            }
        });
        ui.add(
            egui::DragValue::new(&mut self.jog_step_m)
                .speed(0.005)
                .range(0.001..=1.0)
                .prefix("jog step ")
                .suffix(" m"),
        );
        ui.separator();
        ui.heading("Model and plant");
        egui::ComboBox::from_label("plan model")
            .selected_text(self.pending.model.name())
            .show_ui(ui, |ui| {
                for m in [Model::Single, Model::Double, Model::Planar, Model::Spatial] {
                    ui.selectable_value(&mut self.pending.model, m, m.name());
                }
            });
        egui::ComboBox::from_label("plant")
            .selected_text(format!("{:?}", self.pending.plant).to_lowercase())
            .show_ui(ui, |ui| {
                for p in [PlantKind::Single, PlantKind::Double, PlantKind::Rapier] {
                    ui.selectable_value(
                        &mut self.pending.plant,
                        p,
                        format!("{p:?}").to_lowercase(),
                    );
                }
            });
        let differs = self.pending.model != self.session.config().model
            || self.pending.plant != self.session.config().plant;
        if ui
            .add_enabled(differs, egui::Button::new("Apply (restarts at the target)"))
            .clicked()
        {
            self.restart(false);
        }
        let mut stab = self.session.config().stabilise;
        if ui.checkbox(&mut stab, "fan stabiliser").changed() {
            self.session.set_stabilise(stab);
            self.pending.stabilise = stab;
        }
        ui.separator();
        ui.heading("Disturbances");
        ui.label("Ctrl+drag the SU to pull it with a spring.");
        ui.horizontal(|ui| {
            ui.add(
                egui::DragValue::new(&mut self.gust_force_n)
                    .speed(0.1)
                    .range(0.0..=50.0)
                    .suffix(" N"),
            );
            ui.add(
                egui::DragValue::new(&mut self.gust_heading_deg)
                    .speed(1.0)
                    .range(-180.0..=180.0)
                    .suffix("°"),
            );
            ui.add(
                egui::DragValue::new(&mut self.gust_duration_s)
                    .speed(0.01)
                    .range(0.01..=5.0)
                    .suffix(" s"),
            );
        });
        if ui.button("Gust").clicked() {
            self.gust();
        }
        ui.label("failed fans:");
        ui.horizontal_wrapped(|ui| {
            let failed = self.session.failed_fans();
            for i in 0..self.session.scene().fans.count as usize {
                let mut f = failed.contains(&i);
                if ui.checkbox(&mut f, format!("{}", i + 1)).changed() {
                    if let Err(e) = self.session.set_fan_failed(i, f) {
                        self.last_error = Some(e.to_string());
                    }
                }
            }
        });
        if let Some(e) = &self.last_error {
            ui.colored_label(Color32::from_rgb(230, 60, 60), e);
        }
    }

    /// The scene's parameters, applied to planning and the stabiliser live.
    pub fn scene_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Scene");
        let mut changed = false;
        let s = &mut self.scene_edit;
        let mut row = |ui: &mut egui::Ui, label: &str, v: &mut f64, speed: f64, unit: &str| {
            ui.horizontal(|ui| {
                ui.label(label);
                changed |= ui
                    .add(egui::DragValue::new(v).speed(speed).suffix(unit))
                    .changed();
            });
        };
        egui::CollapsingHeader::new("masses and geometry")
            .default_open(true)
            .show(ui, |ui| {
                row(ui, "SU mass", &mut s.su.mass_kg, 0.01, " kg");
                row(ui, "CC mass", &mut s.cc.mass_kg, 0.01, " kg");
                row(ui, "h (CC above SU)", &mut s.cc.elevation_m, 0.005, " m");
                row(
                    ui,
                    "c (attachments)",
                    &mut s.su.attachment_height_m,
                    0.005,
                    " m",
                );
                row(ui, "gravity", &mut s.gravity_mps2, 0.01, " m/s²");
            });
        egui::CollapsingHeader::new("limits")
            .default_open(false)
            .show(ui, |ui| {
                row(ui, "CU speed", &mut s.limits.cu_speed_max_mps, 0.01, " m/s");
                row(
                    ui,
                    "CU accel",
                    &mut s.limits.cu_accel_max_mps2,
                    0.01,
                    " m/s²",
                );
                row(
                    ui,
                    "winch speed",
                    &mut s.limits.winch_speed_max_mps,
                    0.01,
                    " m/s",
                );
                row(
                    ui,
                    "cable tension min",
                    &mut s.limits.cable_tension_min_n,
                    0.05,
                    " N",
                );
                row(ui, "swing max", &mut s.limits.swing_max_rad, 0.005, " rad");
                row(ui, "MC min", &mut s.limits.mc_length_min_m, 0.005, " m");
                row(ui, "MC max", &mut s.limits.mc_length_max_m, 0.005, " m");
            });
        egui::CollapsingHeader::new("stabiliser gains")
            .default_open(true)
            .show(ui, |ui| {
                row(ui, "kp", &mut s.sim.kp_n_per_m, 1.0, " N/m");
                row(ui, "kd", &mut s.sim.kd_ns_per_m, 0.1, " N·s/m");
                row(
                    ui,
                    "kd yaw",
                    &mut s.sim.kd_yaw_nms_per_rad,
                    0.005,
                    " N·m·s/rad",
                );
                row(ui, "fan thrust max", &mut s.fans.thrust_max_n, 0.05, " N");
            });
        if changed {
            match self.session.set_scene(self.scene_edit.clone()) {
                Ok(()) => self.scene_error = None,
                Err(e) => self.scene_error = Some(e.to_string()),
            }
        }
        if let Some(e) = &self.scene_error {
            ui.colored_label(Color32::from_rgb(230, 60, 60), format!("not applied: {e}"));
        }
        if ui
            .button("Restart the plant with these parameters")
            .on_hover_text("the plant keeps its masses until restarted")
            .clicked()
        {
            self.restart(false);
        }
    }

    /// Frame rate, clock, tracking, counts, preview, warnings.
    pub fn status_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Status");
        let s = self.shown_sample();
        egui::Grid::new("status grid")
            .num_columns(2)
            .show(ui, |ui| {
                ui.label("frame rate");
                ui.label(format!("{:.0} Hz", self.fps));
                ui.end_row();
                ui.label("simulated time");
                ui.label(format!("{:.2} s", self.session.time_s()));
                ui.end_row();
                if let Some(t) = self.scrub_t_s {
                    ui.label("inspecting");
                    ui.label(format!("{t:.2} s"));
                    ui.end_row();
                }
                ui.label("state");
                ui.label(if self.paused {
                    "paused"
                } else if self.session.moving() {
                    "moving"
                } else {
                    "holding"
                });
                ui.end_row();
                ui.label("tracking error");
                ui.label(format!("{:.2} mm", s.err_m * 1e3));
                ui.end_row();
                ui.label("SU");
                ui.label(format!(
                    "{:.3}, {:.3}, {:.3} m",
                    s.su_m[0], s.su_m[1], s.su_m[2]
                ));
                ui.end_row();
                ui.label("swing");
                ui.label(format!("{:.2}°", swing_rad(&s).to_degrees()));
                ui.end_row();
                ui.label("MC");
                ui.label(format!("{:.3} m, {:.1} N", s.mc_length_m, s.mc_tension_n));
                ui.end_row();
                ui.label("plans / moves");
                ui.label(format!(
                    "{} / {}",
                    self.session.plans_made(),
                    self.moves_executed()
                ));
                ui.end_row();
                ui.label("last plan");
                ui.label(format!("{:.1} ms", self.last_plan_ms));
                ui.end_row();
            });
        ui.separator();
        if let Some(p) = &self.preview {
            ui.label(format!(
                "preview: {:.2} s to {:.2}, {:.2}, {:.2}",
                p.path.duration_s(),
                self.target_m[0],
                self.target_m[1],
                self.target_m[2]
            ));
            if p.feasible() {
                ui.colored_label(Color32::from_rgb(60, 170, 60), "feasible");
            } else {
                ui.colored_label(Color32::from_rgb(230, 60, 60), "not feasible:");
                for v in p.violations.iter().take(6) {
                    ui.colored_label(
                        Color32::from_rgb(230, 60, 60),
                        format!(
                            "{} {:.3} {} (limit {:.3}) at t = {:.2} s",
                            v.what, v.worst_value, v.unit, v.limit, v.worst_t_s
                        ),
                    );
                }
            }
        }
        if let Some(e) = &self.preview_error {
            ui.colored_label(Color32::from_rgb(230, 60, 60), e);
        }
        ui.separator();
        ui.heading("Warnings");
        let w = self.session.warnings();
        if w.is_empty() {
            ui.label("none");
        }
        for x in w.iter().rev().take(40) {
            let color = match x.kind {
                "feasibility" | "contact" => Color32::from_rgb(230, 60, 60),
                _ => Color32::from_rgb(220, 160, 30),
            };
            ui.colored_label(color, format!("[{}] {}", x.kind, x.text));
        }
    }

    /// The timeline: the recorded history with a marker per move; click or
    /// drag to inspect a past instant (pauses), "Live" to return.
    pub fn timeline_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let h = self.session.history();
            let (t0, t1) = (
                h.front().map_or(0.0, |s| s.t_s),
                h.back().map_or(0.0, |s| s.t_s).max(1e-3),
            );
            let live = self.scrub_t_s.is_none();
            if ui.selectable_label(live, "Live").clicked() {
                self.scrub_t_s = None;
                self.paused = false;
            }
            let width = (ui.available_width() - 8.0).max(50.0);
            let (rect, resp) =
                ui.allocate_exact_size(egui::vec2(width, 22.0), Sense::click_and_drag());
            let p = ui.painter_at(rect);
            p.rect_filled(rect, 3.0, ui.visuals().extreme_bg_color);
            let x_of = |t: f64| {
                rect.left() + ((t - t0) / (t1 - t0).max(1e-9)).clamp(0.0, 1.0) as f32 * rect.width()
            };
            for m in self.session.moves() {
                let x = x_of(m.t0_s);
                let color = if m.violations.is_empty() {
                    Color32::from_rgb(60, 170, 60)
                } else {
                    Color32::from_rgb(230, 60, 60)
                };
                p.line_segment(
                    [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                    egui::Stroke::new(2.0, color),
                );
            }
            let cursor = self.scrub_t_s.unwrap_or(t1);
            let x = x_of(cursor);
            p.line_segment(
                [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                egui::Stroke::new(2.5, ui.visuals().strong_text_color()),
            );
            p.text(
                rect.left_center() + egui::vec2(4.0, 0.0),
                egui::Align2::LEFT_CENTER,
                format!("{cursor:.2} s"),
                egui::FontId::monospace(11.0),
                ui.visuals().text_color(),
            );
            if let Some(pos) = resp.interact_pointer_pos() {
                if resp.clicked() || resp.dragged() {
                    let f = ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0) as f64;
                    self.scrub_t_s = Some(t0 + f * (t1 - t0));
                    self.paused = true;
                }
            }
        });
    }

    /// The plots of the last `plot_window_s` of history (desired against simulated).
    pub fn plots_ui(&mut self, ui: &mut egui::Ui) {
        use egui_plot::{Legend, Line, Plot, VLine};
        ui.horizontal_wrapped(|ui| {
            let p = &mut self.plots;
            ui.toggle_value(&mut p.su, "SU x y z");
            ui.toggle_value(&mut p.error, "tracking error");
            ui.toggle_value(&mut p.cu, "CU x y");
            ui.toggle_value(&mut p.cable, "MC length");
            ui.toggle_value(&mut p.tension, "tensions");
            ui.toggle_value(&mut p.swing, "swing");
            ui.toggle_value(&mut p.fans, "fan thrusts");
            ui.add(
                egui::DragValue::new(&mut self.plot_window_s)
                    .range(1.0..=600.0)
                    .prefix("window ")
                    .suffix(" s"),
            );
        });
        let h = self.session.history();
        let t_end = self
            .scrub_t_s
            .unwrap_or_else(|| h.back().map_or(0.0, |s| s.t_s));
        let t_start = t_end - self.plot_window_s;
        let i0 = h.partition_point(|s| s.t_s < t_start);
        let i1 = h.partition_point(|s| s.t_s <= t_end + self.plot_window_s * 0.0 + 1e-9);
        let n = i1.saturating_sub(i0);
        // About one point per pixel of a plot: more only costs tessellation.
        let stride = (n / 250).max(1);
        let pts: Vec<&SimSample> = h.range(i0..i1).step_by(stride).collect();
        let series = |f: &dyn Fn(&SimSample) -> f64| -> Vec<[f64; 2]> {
            pts.iter()
                .map(|s| [s.t_s, f(s)])
                .filter(|p| p[1].is_finite())
                .collect()
        };
        type Curve<'a> = (&'a str, Box<dyn Fn(&SimSample) -> f64>, Color32);
        let mut groups: Vec<(&str, &str, Vec<Curve>)> = Vec::new();
        let c = |r, g, b| Color32::from_rgb(r, g, b);
        if self.plots.su {
            groups.push((
                "su",
                "SU position, m",
                vec![
                    ("x", Box::new(|s: &SimSample| s.su_m[0]), c(230, 80, 80)),
                    (
                        "x desired",
                        Box::new(|s: &SimSample| s.su_des_m[0]),
                        c(255, 170, 170),
                    ),
                    ("y", Box::new(|s: &SimSample| s.su_m[1]), c(80, 180, 80)),
                    (
                        "y desired",
                        Box::new(|s: &SimSample| s.su_des_m[1]),
                        c(170, 240, 170),
                    ),
                    ("z", Box::new(|s: &SimSample| s.su_m[2]), c(80, 120, 240)),
                    (
                        "z desired",
                        Box::new(|s: &SimSample| s.su_des_m[2]),
                        c(170, 190, 255),
                    ),
                ],
            ));
        }
        if self.plots.error {
            groups.push((
                "err",
                "tracking error, mm",
                vec![(
                    "|SU − plan|",
                    Box::new(|s: &SimSample| s.err_m * 1e3),
                    c(240, 160, 40),
                )],
            ));
        }
        if self.plots.cu {
            groups.push((
                "cu",
                "CU position, m",
                vec![
                    ("x", Box::new(|s: &SimSample| s.cu_m[0]), c(230, 80, 80)),
                    ("y", Box::new(|s: &SimSample| s.cu_m[1]), c(80, 180, 80)),
                ],
            ));
        }
        if self.plots.cable {
            groups.push((
                "mc",
                "MC length, m",
                vec![(
                    "MC",
                    Box::new(|s: &SimSample| s.mc_length_m),
                    c(160, 120, 240),
                )],
            ));
        }
        if self.plots.tension {
            groups.push((
                "tension",
                "tension, N",
                vec![
                    (
                        "MC",
                        Box::new(|s: &SimSample| s.mc_tension_n),
                        c(160, 120, 240),
                    ),
                    (
                        "CC–SU",
                        Box::new(|s: &SimSample| s.link_tension_n),
                        c(60, 190, 190),
                    ),
                ],
            ));
        }
        if self.plots.swing {
            groups.push((
                "swing",
                "swing, °",
                vec![(
                    "swing",
                    Box::new(|s: &SimSample| swing_rad(s).to_degrees()),
                    c(220, 120, 200),
                )],
            ));
        }
        if self.plots.fans {
            let colors = [
                c(230, 80, 80),
                c(80, 180, 80),
                c(80, 120, 240),
                c(230, 180, 40),
                c(160, 80, 220),
                c(60, 190, 190),
            ];
            let n = (self.session.scene().fans.count as usize).min(6);
            let curves: Vec<Curve> = (0..n)
                .map(|i| {
                    let name: &'static str =
                        ["fan 1", "fan 2", "fan 3", "fan 4", "fan 5", "fan 6"][i];
                    let f: Box<dyn Fn(&SimSample) -> f64> =
                        Box::new(move |s: &SimSample| s.fan_thrust_n[i]);
                    (name, f, colors[i])
                })
                .collect();
            groups.push(("fans", "fan thrust, N", curves));
        }
        if groups.is_empty() {
            return;
        }
        // As many plots as fit at a readable size, the rest left out.
        let avail = ui.available_size();
        let cols = ((avail.x / 190.0).floor() as usize).clamp(1, groups.len().min(4));
        let rows_fit = ((avail.y / 90.0).floor() as usize).max(1);
        groups.truncate(cols * rows_fit);
        let rows = groups.len().div_ceil(cols);
        let w = (avail.x / cols as f32 - 8.0).max(60.0);
        let hgt = (avail.y / rows as f32 - 24.0).max(40.0);
        let link = ui.make_persistent_id("plots time");
        let cursor = self.scrub_t_s;
        egui::Grid::new("plots").num_columns(cols).show(ui, |ui| {
            for (k, (id, title, curves)) in groups.into_iter().enumerate() {
                ui.vertical(|ui| {
                    ui.small(title);
                    Plot::new(id)
                        .width(w)
                        .height(hgt)
                        .legend(
                            Legend::default()
                                .text_style(egui::TextStyle::Small)
                                .background_alpha(0.4)
                                .position(egui_plot::Corner::LeftTop),
                        )
                        .link_axis(link, [true, false])
                        .include_x(t_start.max(0.0))
                        .include_x(t_end)
                        .show(ui, |pu| {
                            for (name, f, color) in curves {
                                pu.line(Line::new(name, series(&*f)).color(color));
                            }
                            if let Some(t) = cursor {
                                pu.vline(VLine::new("", t).color(Color32::GRAY));
                            }
                        });
                });
                if (k + 1) % cols == 0 {
                    ui.end_row();
                }
            }
        });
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
        let mut scene = self.draw_scene();
        scene.scale_line_widths(ppp);
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            ViewCallback {
                scene,
                camera: self.camera,
                size_px,
            },
        ));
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

    fn view_input(&mut self, ui: &mut egui::Ui, resp: &egui::Response) {
        let (shift, ctrl) =
            ui.input(|i| (i.modifiers.shift, i.modifiers.ctrl || i.modifiers.command));
        let size = v2(self.view_rect.size().to_pos2());
        self.hover_target = resp
            .hover_pos()
            .is_some_and(|p| self.near(self.target_m, p));
        if resp.drag_started() {
            let press = resp
                .interact_pointer_pos()
                .unwrap_or(self.view_rect.center());
            let su = self.session.state().su_m;
            self.drag = if resp.dragged_by(PointerButton::Middle)
                || resp.dragged_by(PointerButton::Secondary)
            {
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
            };
        }
        if resp.dragged() {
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
        if resp.drag_stopped() {
            match self.drag {
                Drag::Target { .. } => self.execute_target(false),
                Drag::Pull { .. } => self.session.set_force([0.0; 3]),
                _ => {}
            }
            self.drag = Drag::None;
        }
        if resp.hovered() {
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
        let _ = Vec2::ZERO;
    }
}
