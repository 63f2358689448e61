//! The operator's actions on the [`ViewerModel`]: plan a preview, execute or
//! cancel the move to the gizmo, restart, gust, advance the clock, record,
//! load and replay programs. The panels and the input call these; so do the
//! tests, without egui.
//!
//! Each frame's planning time is summed in `stats.plan_ms_this_frame` (the
//! drag benchmark reports its share of the frame).

use super::state::{Drag, Replay, ViewerModel, PULL_FORCE_MAX_N, PULL_STIFFNESS_N_PER_M};
use crate::draw::{Camera, CameraPreset};
use crate::inputs::{Duration, MoveProgram};
use crate::plant::ProgramSchedule;
use crate::plant::Session;
use std::time::Instant;

impl ViewerModel {
    /// Point the camera at the robot and its plan with a preset (orthographic
    /// and axis-aligned when the Ortho toggle is on).
    pub fn fit_camera(&mut self, preset: CameraPreset) {
        self.camera_preset = preset;
        let ds = self.framed_scene();
        self.camera = Camera::framing_with(preset, &ds, self.view_aspect(), self.orthographic);
    }

    /// Frame the robot and the plan in force (and a preview) at the camera's
    /// own angles: the toolbar's Fit.
    pub fn fit_robot(&mut self) {
        let ds = self.framed_scene();
        let c = self.camera;
        self.camera = Camera::fit(
            ds.subject_bounds_m,
            c.yaw_rad,
            c.pitch_rad,
            c.orthographic,
            self.view_aspect(),
        );
    }

    /// The frame's scene, its framing also holding a loaded program's start
    /// and targets (where the robot will go).
    fn framed_scene(&self) -> crate::draw::DrawScene {
        let mut ds = self.draw_scene();
        if let Some(p) = &self.program {
            ds.include_in_framing(p.start_m);
            for m in &p.moves {
                ds.include_in_framing(m.target_m);
            }
        }
        ds
    }

    /// Switch the projection, keeping the camera where it is.
    pub fn set_orthographic(&mut self, on: bool) {
        self.orthographic = on;
        self.camera.orthographic = on;
    }

    /// The 3D view's width over its height.
    pub(crate) fn view_aspect(&self) -> f32 {
        self.view_rect.width().max(1.0) / self.view_rect.height().max(1.0)
    }

    /// Plan a preview to the gizmo (what a drag or a jog shows): on the
    /// preview thread when there is one (the window), else here.
    pub fn replan_preview(&mut self) {
        let t0 = Instant::now();
        if let Some(planner) = &mut self.planner {
            match self.session.plan_request(self.target_m, Duration::Auto) {
                Ok(r) => planner.request(r),
                Err(e) => {
                    planner.invalidate();
                    self.preview = None;
                    self.preview_error = Some(e.to_string());
                }
            }
            self.stats.plan_ms_this_frame += t0.elapsed().as_secs_f64() * 1e3;
            return;
        }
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
        self.stats.last_plan_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.stats.plan_ms_this_frame += self.stats.last_plan_ms;
    }

    /// Take the preview thread's newest plan, if one has come (once a frame).
    pub(crate) fn poll_preview(&mut self) {
        let Some(reply) = self.planner.as_mut().and_then(|p| p.poll()) else {
            return;
        };
        self.stats.last_plan_ms = reply.plan_ms;
        match reply.result {
            Ok(p) => {
                self.preview = Some(p);
                self.preview_error = None;
            }
            Err(e) => {
                self.preview = None;
                self.preview_error = Some(e);
            }
        }
    }

    /// No preview, and none still coming from the preview thread.
    pub(crate) fn clear_preview(&mut self) {
        self.preview = None;
        self.preview_error = None;
        if let Some(p) = &mut self.planner {
            p.invalidate();
        }
    }

    /// Carry out the move to the gizmo (release of a drag, or Enter).
    pub fn execute_target(&mut self, jog: bool) {
        if self.live.is_some() {
            // Live: sent to the robot only if the rules allow (live.rs).
            self.live_execute();
            return;
        }
        let name = format!("move {}", self.session.moves().len() + 1);
        let t0 = Instant::now();
        match self
            .session
            .execute(&name, self.target_m, Duration::Auto, jog)
        {
            Ok(_) => self.last_error = None,
            Err(e) => self.last_error = Some(e.to_string()),
        }
        self.stats.plan_ms_this_frame += t0.elapsed().as_secs_f64() * 1e3;
        self.clear_preview();
        self.scrub_t_s = None;
    }

    /// Drop the pending target (Escape): the gizmo goes back to the active move's target.
    pub fn cancel_target(&mut self) {
        self.target_m = self.session.target_m();
        self.clear_preview();
        if matches!(self.drag, Drag::Target { .. }) {
            self.drag = Drag::None;
        }
    }

    /// Restart the session with the pending model and plant and the edited scene,
    /// the SU at rest at the session's start (`at_start`) or the active move's target.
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
                self.clear_preview();
                self.scrub_t_s = None;
            }
            Err(e) => self.last_error = Some(e.to_string()),
        }
    }

    /// A gust as set in the disturbance panel.
    pub fn gust(&mut self) {
        let g = self.gust;
        let a = g.heading_deg.to_radians();
        self.session.gust(
            [g.force_n * a.cos(), g.force_n * a.sin(), 0.0],
            g.duration_s,
        );
    }

    /// Advance the simulation by a frame of `dt_s` wall seconds.
    pub fn tick(&mut self, dt_s: f64) {
        if dt_s > 0.0 {
            // Frame rate, smoothed over about half a second.
            let fps = 1.0 / dt_s.max(1e-4);
            let old = self.stats.fps;
            self.stats.fps = if old > 0.0 {
                old + (fps - old) * 0.1
            } else {
                fps
            };
        }
        if self.paused || self.scrub_t_s.is_some() {
            return;
        }
        // A slow frame advances at most 0.1 s (the window never races); live,
        // the ghost keeps to the wall clock as the robot does (0.5 s at most).
        let max_s = if self.live.is_some() { 0.5 } else { 0.1 };
        self.advance_by(dt_s.clamp(0.0, max_s) * self.speed);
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
                    self.program_file.status = Some(format!("replay stopped: {e}"));
                    self.replay = None;
                }
            }
            None => {
                self.session.advance(dt);
            }
        }
    }

    /// Save what was done so far (moves, jogs, disturbances) as a move program;
    /// the number of moves saved.
    pub fn save_recording(&mut self, path: &std::path::Path) -> Result<usize, String> {
        let p = MoveProgram::from_session(&self.session).starting_at_first_action();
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
        self.clear_preview();
        // The program starts where it says: frame the robot there.
        self.refit = Some(self.camera_preset);
        self.scrub_t_s = None;
        self.paused = false;
        self.replay = Some(Replay {
            events: schedule.events,
            next: 0,
            end_s: schedule.end_s,
        });
        Ok(())
    }
}
