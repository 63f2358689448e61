//! The operator's actions that reach more than one part of the
//! [`ViewerModel`]: frame the camera on the scene, execute or cancel the
//! move to the gizmo (live: on the robot), gust, advance the clock (the
//! spring pull, a program's replay), load and replay programs. The panels
//! and the input call these; so do the tests, without egui. The actions on
//! the context alone (preview, jog, restart) are in `context.rs`.
//!
//! Each frame's planning time is summed in `stats.plan_ms_this_frame` (the
//! drag benchmark reports its share of the frame).

use super::context::ViewerContext;
use super::live::Live;
use super::panels::SceneSources;
use super::state::{Drag, ViewerModel, PULL_FORCE_MAX_N, PULL_STIFFNESS_N_PER_M};
use crate::draw::CameraPreset;
use crate::inputs::Duration;
use std::time::Instant;

/// Carry out the move to the gizmo (release of a drag, or Enter): on the
/// robot when `live` (sent only if the rules allow, `live.rs`), else in the
/// session.
pub(crate) fn execute_target(ctx: &mut ViewerContext, live: Option<&mut Live>, jog: bool) {
    if let Some(live) = live {
        live.execute(ctx);
        return;
    }
    let name = format!("move {}", ctx.session.moves().len() + 1);
    let t0 = Instant::now();
    match ctx
        .session
        .execute(&name, ctx.target_m, Duration::Auto, jog)
    {
        Ok(_) => ctx.last_error = None,
        Err(e) => ctx.last_error = Some(e.to_string()),
    }
    ctx.stats.plan_ms_this_frame += t0.elapsed().as_secs_f64() * 1e3;
    ctx.clear_preview();
    ctx.scrub_t_s = None;
}

impl ViewerModel {
    /// What the 3D view draws besides the session: the log, the link, the program.
    pub(crate) fn scene_sources(&self) -> SceneSources<'_> {
        SceneSources {
            log: self.log.as_ref(),
            live: self.live.as_ref(),
            program: self.editor.program.as_ref(),
        }
    }

    /// Point the camera at the robot and its plan with a preset (orthographic
    /// and axis-aligned when the Ortho toggle is on).
    pub fn fit_camera(&mut self, preset: CameraPreset) {
        let framed = self.view.framed_scene(&self.ctx, &self.scene_sources());
        self.view.fit_camera(preset, &framed);
    }

    /// Frame the robot and the plan in force (and a preview) at the camera's
    /// own angles: the toolbar's Fit.
    pub fn fit_robot(&mut self) {
        let framed = self.view.framed_scene(&self.ctx, &self.scene_sources());
        self.view.fit(&framed);
    }

    /// Step the gizmo by `d` (world frame, m) and preview the move.
    pub fn jog(&mut self, d: [f64; 3]) {
        self.ctx.jog(d);
    }

    /// Carry out the move to the gizmo (release of a drag, or Enter).
    pub fn execute_target(&mut self, jog: bool) {
        execute_target(&mut self.ctx, self.live.as_mut(), jog);
    }

    /// Drop the pending target (Escape): the gizmo goes back to the active move's target.
    pub fn cancel_target(&mut self) {
        self.ctx.target_m = self.ctx.session.target_m();
        self.ctx.clear_preview();
        if matches!(self.view.drag, Drag::Target { .. }) {
            self.view.drag = Drag::None;
        }
    }

    /// A gust as set in the disturbance panel.
    pub fn gust(&mut self) {
        let g = self.gust;
        let a = g.heading_deg.to_radians();
        self.ctx.session.gust(
            [g.force_n * a.cos(), g.force_n * a.sin(), 0.0],
            g.duration_s,
        );
    }

    /// Advance the simulation by a frame of `dt_s` wall seconds.
    pub fn tick(&mut self, dt_s: f64) {
        if dt_s > 0.0 {
            // Frame rate, smoothed over about half a second.
            let fps = 1.0 / dt_s.max(1e-4);
            let old = self.ctx.stats.fps;
            self.ctx.stats.fps = if old > 0.0 {
                old + (fps - old) * 0.1
            } else {
                fps
            };
        }
        if self.ctx.paused || self.ctx.scrub_t_s.is_some() {
            return;
        }
        // A slow frame advances at most 0.1 s (the window never races); live,
        // the ghost keeps to the wall clock as the robot does (0.5 s at most).
        let max_s = if self.live.is_some() { 0.5 } else { 0.1 };
        self.advance_by(dt_s.clamp(0.0, max_s) * self.ctx.speed);
    }

    /// Advance the simulation by `dt` simulated seconds: the spring pull, the
    /// replayed program's events at their steps, the plant.
    pub fn advance_by(&mut self, dt: f64) {
        if let Drag::Pull { to_m } = self.view.drag {
            let su = self.ctx.session.state().su_m;
            let mut f: [f64; 3] =
                std::array::from_fn(|k| PULL_STIFFNESS_N_PER_M * (to_m[k] - su[k]));
            let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            if n > PULL_FORCE_MAX_N {
                f = f.map(|x| x * PULL_FORCE_MAX_N / n);
            }
            self.ctx.session.set_force(f);
        }
        self.editor.advance(&mut self.ctx, dt);
    }

    /// Save what was done so far (moves, jogs, disturbances) as a move program;
    /// the number of moves saved.
    pub fn save_recording(&mut self, path: &std::path::Path) -> Result<usize, String> {
        super::panels::save_recording(&self.ctx.session, path)
    }

    /// Load a move program into the list (not yet replayed).
    pub fn load_program(&mut self, path: &std::path::Path) -> Result<(), String> {
        self.editor.load_program(path)
    }

    /// Restart at the loaded program's start and replay it (as edited in the
    /// list), the camera framing the robot there.
    pub fn start_replay(&mut self) -> Result<(), String> {
        self.editor.start_replay(&mut self.ctx)?;
        // The program starts where it says: frame the robot there.
        self.view.refit_later();
        Ok(())
    }

    /// Whether a replay has applied all its events and reached its end.
    pub fn replay_done(&self) -> bool {
        self.editor.replay_done(&self.ctx.session)
    }
}
