//! Live mode: the viewer driving a robot on the link (`view --robot`).
//!
//! How it works: [`Live`] holds the app's end of the link
//! ([`crate::apps::live::RobotClient`], on its own thread, so the window never
//! waits on the robot) and what the window needs of it. The session keeps
//! running, now as the plan's ghost: it starts where the robot is measured
//! (and is moved there again whenever both are at rest more than
//! [`SYNC_DISTANCE_M`] apart), and each move the operator sends runs in it at
//! the same time as on the robot. The 3D view draws the measured robot as
//! the robot and the session's as a ghost; the plots show the measured SU
//! against the plan.
//!
//! A move (release of a target drag, Enter, the Execute button) is sent only
//! if: the plan to the target is feasible; the move rehearsed from where the
//! SU rests on the robot's plant kind passes (plans and simulated outcome,
//! as `teleop` checks a program); its SU peak speed is within the
//! live speed limit (default [`LIVE_SPEED_DEFAULT_MPS`], as teach pendants
//! reduce speed; the move is slowed down to it, and the operator may raise the
//! limit in the link panel); the robot is on the link with fresh state; no
//! stop is latched; and enable is held (Space, the held Enable button, or a
//! gamepad's enable). Otherwise nothing is sent and the reason is shown.
//! Releasing enable stops the robot (one `enable = false`; the robot's
//! watchdog also trips if the link goes quiet). Stop latches until Reset;
//! Reset is sent only while every enable control is released, and enable
//! after it needs a fresh press (see [`RobotClient::set_enable`]). The
//! messages that say a stop is latched go when the robot reports it is no
//! longer stopped.

use super::context::ViewerContext;
use crate::apps::live::{
    check_for_teleop, su_peak_speed_mps, Interface, LinkState, LinkStatus, RobotClient,
    TeleopOptions,
};
use crate::inputs::{Duration, MoveProgram, PlantKind, ProgramMove};
use crate::link::{trajectory_from_plan, LinkConfig};
use crate::plant::{Session, SimSample};
use std::collections::VecDeque;

/// The live speed limit of the SU unless the operator raises it, m/s.
pub const LIVE_SPEED_DEFAULT_MPS: f64 = 0.25;
/// The highest live speed limit the panel offers, m/s.
pub const LIVE_SPEED_MAX_MPS: f64 = 2.0;
/// Robot and ghost at rest further apart than this: the ghost is moved to
/// the robot, m.
pub const SYNC_DISTANCE_M: f64 = 0.01;
/// Samples of measured history kept for the plots (20 min at 100 Hz).
const HISTORY_KEPT: usize = 120_000;

/// The text of the operator messages that say a stop is latched.
pub const STOP_LATCHED_TEXT: &str = "stop is latched";

/// Whether `m` is one of the messages that say a stop is latched.
fn is_latched_message(m: &str) -> bool {
    m.contains(STOP_LATCHED_TEXT) || m.starts_with("stop sent")
}

/// How the viewer joins a robot.
#[derive(Clone, Debug)]
pub struct LiveOptions {
    /// The link (the app's node).
    pub config: LinkConfig,
    /// The SU's live speed limit at start, m/s.
    pub speed_max_mps: f64,
    /// The robot's interface (the acroboter topics, or a stock ros2_control
    /// controller).
    pub interface: Interface,
}

/// The viewer's live state. See the module notes.
pub struct Live {
    /// The link.
    pub client: RobotClient,
    /// The link as of this frame.
    pub status: LinkStatus,
    /// The SU's live speed limit, m/s.
    pub speed_max_mps: f64,
    /// Space is held.
    pub key_held: bool,
    /// The on-screen Enable button is held.
    pub button_held: bool,
    /// A gamepad's enable is held.
    pub pad_held: bool,
    /// The measured robot on the session clock, with the plan's desired
    /// position (`su_des_m`), for the plots.
    pub history: VecDeque<SimSample>,
    /// The last thing the link said to the operator (a move sent or refused).
    pub message: Option<String>,
    /// Moves sent to the robot.
    pub moves_sent: usize,
    /// Times the ghost was moved to the robot.
    pub syncs: usize,
    /// The Stop button's rectangle last frame, points.
    pub(crate) stop_button_rect: Option<egui::Rect>,
    /// The Enable button's rectangle last frame, points.
    pub(crate) enable_button_rect: Option<egui::Rect>,
    /// The Reset button's rectangle last frame, points.
    pub(crate) reset_button_rect: Option<egui::Rect>,
}

impl Live {
    /// Start the link.
    pub fn new(opts: LiveOptions) -> Live {
        let client = RobotClient::start_with(opts.config, opts.interface);
        let status = client.status();
        Live {
            client,
            status,
            speed_max_mps: opts.speed_max_mps,
            key_held: false,
            button_held: false,
            pad_held: false,
            history: VecDeque::new(),
            message: None,
            moves_sent: 0,
            syncs: 0,
            stop_button_rect: None,
            enable_button_rect: None,
            reset_button_rect: None,
        }
    }

    /// Enable is held by one of its controls.
    pub fn enable_wanted(&self) -> bool {
        self.key_held || self.button_held || self.pad_held
    }

    /// The robot's joint set, from the names it publishes.
    pub fn robot_kind(&self) -> Option<PlantKind> {
        let m = self.status.measured.as_ref()?;
        let has = |n: &str| m.names.iter().any(|x| x == n);
        Some(if has("oc1") {
            PlantKind::Rapier
        } else if has("link") {
            PlantKind::Double
        } else {
            PlantKind::Single
        })
    }

    /// The measured robot as a sample (at `t_s`, with `planned`'s desired
    /// position), if its SU has been measured.
    pub fn measured_sample(&self, t_s: f64, planned: &SimSample) -> Option<SimSample> {
        let m = self.status.measured.as_ref()?;
        let su = m.su_m?;
        let mut s = *planned;
        s.t_s = t_s;
        s.su_m = su;
        s.su_attitude_xyzw = m.su_attitude_xyzw;
        s.cc_m = None;
        s.err_m = ((su[0] - s.su_des_m[0]).powi(2)
            + (su[1] - s.su_des_m[1]).powi(2)
            + (su[2] - s.su_des_m[2]).powi(2))
        .sqrt();
        s.su_vel_mps = [f64::NAN; 3];
        s.fan_thrust_n = [0.0; 6];
        s.fans_saturated = false;
        if let (Some(x), Some(y)) = (m.joint("cu_x"), m.joint("cu_y")) {
            s.cu_m = [x, y];
        }
        if let Some(l) = m.joint("mc") {
            s.mc_length_m = l;
        }
        let effort = |n: &str| {
            m.names
                .iter()
                .position(|x| x == n)
                .and_then(|i| m.effort.get(i).copied())
                .unwrap_or(f64::NAN)
        };
        s.mc_tension_n = effort("mc");
        // A JointState's effort is NaN where the tension is unknown (as ROS has it).
        let link = effort("link");
        s.link_tension_n = (!link.is_nan()).then_some(link);
        Some(s)
    }

    /// Whether the measured robot is at rest (every joint slower than 1 mm/s).
    fn robot_at_rest(&self) -> bool {
        self.status
            .measured
            .as_ref()
            .is_some_and(|m| m.velocity.iter().all(|v| !v.is_finite() || v.abs() < 1e-3))
    }
}

impl Live {
    /// Once a frame in live mode: the link's snapshot, enable from its
    /// controls, the ghost moved to the robot when both rest apart, the
    /// measured history; true when the ghost first moved to the robot (the
    /// view then frames it there).
    pub(crate) fn tick(&mut self, ctx: &mut ViewerContext) -> bool {
        let live = self;
        live.client.set_enable(live.enable_wanted());
        live.status = live.client.status();
        // The latched-stop messages stand until the stop is cleared here and
        // the robot reports it is no longer stopped.
        let cleared = !live.client.stop_latched()
            && live.status.robot_state.as_deref() != Some("stopped")
            && live.status.state != LinkState::Stopped;
        if cleared {
            if live.message.as_deref().is_some_and(is_latched_message) {
                live.message = None;
            }
            if ctx.last_error.as_deref().is_some_and(is_latched_message) {
                ctx.last_error = None;
            }
        }
        // The ghost runs in real time.
        ctx.speed = 1.0;
        ctx.paused = false;
        ctx.scrub_t_s = None;
        let t_s = ctx.session.time_s();
        let planned = *ctx.session.state();
        let Some(measured) = live.measured_sample(t_s, &planned) else {
            return false;
        };
        if live.history.back().is_none_or(|s| t_s >= s.t_s + 0.01) {
            if live.history.len() >= HISTORY_KEPT {
                live.history.pop_front();
            }
            live.history.push_back(measured);
        }
        let apart = (0..3)
            .map(|k| (measured.su_m[k] - planned.su_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let resting = live.robot_at_rest() && !ctx.session.moving();
        if resting && apart > SYNC_DISTANCE_M && measured.su_m.iter().all(|x| x.is_finite()) {
            match Session::new(ctx.scene_edit.clone(), measured.su_m, ctx.pending.clone()) {
                Ok(s) => {
                    ctx.session = s;
                    ctx.target_m = measured.su_m;
                    ctx.preview = None;
                    if let Some(p) = &mut ctx.planner {
                        p.invalidate();
                    }
                    live.syncs += 1;
                    live.history.clear();
                    // First seen: frame the robot where it is.
                    return live.syncs == 1;
                }
                Err(e) => live.message = Some(format!("the ghost cannot start at the robot: {e}")),
            }
        }
        false
    }

    /// Send the move to the gizmo to the robot (live mode's Execute): see the
    /// module notes for what must hold. Runs the same plan in the ghost.
    pub(crate) fn execute(&mut self, ctx: &mut ViewerContext) {
        let result = self.send(ctx);
        ctx.clear_preview();
        self.message = Some(match &result {
            Ok(text) => text.clone(),
            Err(e) => format!("not sent: {e}"),
        });
        if let Err(e) = result {
            ctx.last_error = Some(e);
        } else {
            ctx.last_error = None;
        }
    }

    fn send(&mut self, ctx: &mut ViewerContext) -> Result<String, String> {
        let live = &*self;
        let limit = live.speed_max_mps;
        let kind = live
            .robot_kind()
            .ok_or("no joint states from the robot yet")?;
        if live.client.stop_latched() {
            return Err(format!(
                "{STOP_LATCHED_TEXT}: press Reset (with enable released) first"
            ));
        }
        if !live.enable_wanted() {
            return Err("hold enable (Space, or the Enable button) to send a move".into());
        }
        if ctx.session.moving() {
            return Err("a move is under way: wait for it to end".into());
        }
        // The plan, slowed down to the live speed limit.
        let target = ctx.target_m;
        let mut duration = Duration::Auto;
        let mut plan = ctx
            .session
            .plan_move(target, duration)
            .map_err(|e| e.to_string())?;
        for _ in 0..6 {
            let v = su_peak_speed_mps(&plan);
            if v <= limit * (1.0 + 1e-6) {
                break;
            }
            let t = plan.path.duration_s() * (v / limit) * 1.02;
            duration = Duration::Seconds(t);
            plan = ctx
                .session
                .plan_move(target, duration)
                .map_err(|e| e.to_string())?;
        }
        if !plan.feasible() {
            return Err(format!(
                "the plan breaks {} rule(s) of the scene",
                plan.violations.len()
            ));
        }
        let v = su_peak_speed_mps(&plan);
        if v > limit * (1.0 + 1e-6) {
            return Err(format!(
                "the move reaches {v:.3} m/s, over the live limit of {limit} m/s"
            ));
        }
        // The simulated outcome decides too: the move rehearsed from where the
        // SU rests, on the robot's plant kind, must pass as `teleop` requires.
        let program = Self::program(ctx, target, duration, kind);
        let opts = TeleopOptions {
            plant: kind,
            speed_max_mps: limit * (1.0 + 1e-6),
            ..TeleopOptions::default()
        };
        check_for_teleop(ctx.session.scene(), &program, &opts).map_err(|e| e.to_string())?;
        let traj = trajectory_from_plan(ctx.session.scene(), &plan, kind, 100.0);
        let live = self;
        live.client
            .send(traj, Some(plan.path.clone()))
            .map_err(|e| e.to_string())?;
        live.moves_sent += 1;
        let name = format!("live move {}", live.moves_sent);
        ctx.session
            .execute(&name, target, duration, false)
            .map_err(|e| format!("sent, but the ghost could not follow: {e}"))?;
        Ok(format!(
            "sent {name}: {:.2} s, SU peak {v:.3} m/s (limit {limit} m/s)",
            plan.path.duration_s()
        ))
    }

    /// The move to `target_m` from where the SU rests now, as a one-move
    /// program for the rehearsal's check.
    fn program(
        ctx: &ViewerContext,
        target_m: [f64; 3],
        duration: Duration,
        kind: PlantKind,
    ) -> MoveProgram {
        let c = ctx.session.config();
        MoveProgram {
            source: Default::default(),
            name: "live move".into(),
            notes: String::new(),
            start_m: ctx.session.state().su_m,
            model: c.model,
            plant: Some(kind),
            stabilise: c.stabilise,
            smoothness: c.smoothness,
            rate_hz: c.rate_hz,
            moves: vec![ProgramMove {
                name: "live move".into(),
                target_m,
                duration,
                dwell_s: 0.0,
                model: None,
                at_s: None,
                jog: false,
                tolerances: None,
            }],
            disturbances: Vec::new(),
            tolerances: None,
            end_s: None,
            settle_s: 1.0,
        }
    }

    /// Stop: latched until Reset (here and on the robot).
    pub fn stop(&mut self) {
        self.client.stop();
        self.key_held = false;
        self.button_held = false;
        self.message = Some(format!(
            "stop sent: {STOP_LATCHED_TEXT} until Reset (release enable, then Reset)"
        ));
    }

    /// Reset a latched stop (enable must be released).
    pub fn reset(&mut self) {
        self.message = Some(match self.client.reset() {
            Ok(()) => "reset sent: release enable and press it again to move".into(),
            Err(e) => format!("reset refused: {e}; {STOP_LATCHED_TEXT}"),
        });
    }

    /// The link's state now.
    pub fn link_state(&self) -> LinkState {
        self.status.state
    }
}
