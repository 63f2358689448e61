//! What every part of the viewer reads: the session and the operator's
//! pending move, the clock's controls and the frame's counters.
//!
//! [`ViewerContext`] is handed to each part (the 3D view, the plots, the link
//! panel, the log replay, the program editor) with `&mut`, as rerun hands its
//! views a context: a part keeps its own state in its own type and changes
//! the session only through the context. The actions here are the ones that
//! need nothing but the context: plan a preview to the gizmo, drop it, jog
//! the gizmo, restart the session.

use super::preview::PreviewPlanner;
use super::state::FrameStats;
use crate::inputs::{Duration, Scene};
use crate::planning::Plan;
use crate::plant::{Session, SessionConfig, SimSample};
use std::time::Instant;

/// The state the viewer's parts share. See the module notes.
pub struct ViewerContext {
    /// The running session: plant, plans, history, events.
    pub session: Session,
    /// The scene as edited in the parameters panel (applied live when valid).
    pub scene_edit: Scene,
    /// Model and plant chosen in the panel; applied by restarting the session.
    pub pending: SessionConfig,
    /// The gizmo: where the next move goes, world frame, m.
    pub target_m: [f64; 3],
    /// How far one arrow or Page key moves the target, m.
    pub jog_step_m: f64,
    /// The plan previewed while dragging or jogging (None: nothing pending).
    pub preview: Option<Plan>,
    /// Why the preview could not be planned (None: it could, or nothing pending).
    pub preview_error: Option<String>,
    /// The thread that plans previews (the window's; None: plan on the spot).
    pub(crate) planner: Option<PreviewPlanner>,
    /// The simulation is paused (the window keeps drawing).
    pub paused: bool,
    /// Simulated seconds per wall second (0.1 … 10).
    pub speed: f64,
    /// The timeline's cursor when inspecting the past (None: live).
    pub scrub_t_s: Option<f64>,
    /// Frame and planning counters.
    pub stats: FrameStats,
    /// The last action's error (a move refused, a restart failed, …).
    pub last_error: Option<String>,
}

impl ViewerContext {
    /// A context around `session`: live, at speed 1, the gizmo at the
    /// session's target, the scene and configuration as the session has them.
    pub fn new(session: Session) -> ViewerContext {
        ViewerContext {
            scene_edit: session.scene().clone(),
            pending: session.config().clone(),
            target_m: session.target_m(),
            session,
            jog_step_m: 0.05,
            preview: None,
            preview_error: None,
            planner: None,
            paused: false,
            speed: 1.0,
            scrub_t_s: None,
            stats: FrameStats::default(),
            last_error: None,
        }
    }

    /// The moves executed so far.
    pub fn moves_executed(&self) -> usize {
        self.session.moves().len()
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

    /// Step the gizmo by `d` (world frame, m) and preview the move.
    pub fn jog(&mut self, d: [f64; 3]) {
        for k in 0..3 {
            self.target_m[k] += d[k];
        }
        self.replan_preview();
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
}
