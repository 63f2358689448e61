//! The viewer's state: what the operator has set up and what the window
//! shows, without the egui code that changes it.
//!
//! [`ViewerModel`] owns the [`Session`] and everything the operator changes:
//! the camera, the target gizmo, the previewed plan, the pending model and
//! plant, the scene being edited, the simulation speed, the timeline's cursor.
//! Settings that belong together live in small structs: the gust
//! ([`GustSettings`]), the plots ([`PlotSettings`]), the program file
//! ([`ProgramFile`]) and the frame counters ([`FrameStats`]). The actions on
//! the model are in `controller.rs`, the pointer and keyboard in `input.rs`,
//! the panels in `panels/`, the plots in `plots.rs`.

use super::plots::PlotSettings;
use crate::draw::{Camera, CameraPreset, Layers};
use crate::inputs::{MoveProgram, Scene};
use crate::planning::Plan;
use crate::plant::{Session, SessionConfig, SessionEvent, SimSample};
use egui::Rect;

/// What a drag in the 3D view is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drag {
    /// No drag.
    None,
    /// Turning the camera about its target (left button).
    Orbit,
    /// Moving the camera's target in the view plane (middle or right button).
    Pan,
    /// Moving the target; `offset` from the plane hit to the target at the press.
    Target {
        /// Target minus the point hit on its horizontal plane at the press, x and y, m.
        offset: [f64; 2],
        /// Grabbed by the height handle: the drag moves it up and down only.
        height: bool,
    },
    /// Ctrl+drag on the SU: a spring from the SU to `to_m`.
    Pull {
        /// Where the cursor holds the spring's end, world frame, m.
        to_m: [f64; 3],
    },
}

/// A pointer press on the 3D view, from its raw events.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Press {
    /// The button.
    pub button: egui::PointerButton,
    /// Where it was pressed, window points.
    pub at: egui::Pos2,
    /// Where the pointer was last, window points.
    pub last: egui::Pos2,
    /// How far it has been from the press, at most, points.
    pub travel_pt: f32,
}

/// Spring constant of the Ctrl+drag pull, N/m.
pub const PULL_STIFFNESS_N_PER_M: f64 = 40.0;
/// The Ctrl+drag pull's largest force, N.
pub const PULL_FORCE_MAX_N: f64 = 15.0;
/// How close (points) a press must be to the target or the SU to grab it.
pub const GRAB_RADIUS_PT: f32 = 18.0;

/// The viewer's state. See the module notes.
pub struct ViewerModel {
    /// The running session: plant, plans, history, events.
    pub session: Session,
    /// The scene as edited in the parameters panel (applied live when valid).
    pub scene_edit: Scene,
    /// Why the edited scene was not applied (None: it was).
    pub scene_error: Option<String>,
    /// Model and plant chosen in the panel; applied by restarting the session.
    pub pending: SessionConfig,
    /// The 3D view's camera.
    pub camera: Camera,
    /// New framings are orthographic (the Ortho toggle).
    pub orthographic: bool,
    /// The camera preset chosen last (what a refit uses).
    pub camera_preset: CameraPreset,
    /// A preset to frame once the view's size is known (the first frame).
    pub(crate) refit: Option<CameraPreset>,
    /// Which groups of parts the 3D view shows.
    pub layers: Layers,
    /// The gizmo: where the next move goes, world frame, m.
    pub target_m: [f64; 3],
    /// The plan previewed while dragging or jogging (None: nothing pending).
    pub preview: Option<Plan>,
    /// The thread that plans previews (the window's; None: plan on the spot).
    pub(crate) planner: Option<super::preview::PreviewPlanner>,
    /// Why the preview could not be planned (None: it could, or nothing pending).
    pub preview_error: Option<String>,
    /// What a drag in the 3D view is doing.
    pub drag: Drag,
    /// The press under way on the 3D view (None: no button held there).
    pub(crate) press: Option<Press>,
    /// The simulation is paused (the window keeps drawing).
    pub paused: bool,
    /// Simulated seconds per wall second (0.1 … 10).
    pub speed: f64,
    /// How far one arrow or Page key moves the target, m.
    pub jog_step_m: f64,
    /// The gust the disturbance panel sends.
    pub gust: GustSettings,
    /// The timeline's cursor when inspecting the past (None: live).
    pub scrub_t_s: Option<f64>,
    /// Which plots are shown and over how long.
    pub plots: PlotSettings,
    /// The 3D view's rectangle last frame, points.
    pub view_rect: Rect,
    /// Physical pixels per point of the window last frame.
    pub pixels_per_point: f32,
    /// Show the 3D view (off in panel tests without a GPU).
    pub show_3d: bool,
    /// The pointer is over the target gizmo.
    pub(crate) hover_target: bool,
    /// Frame and planning counters.
    pub stats: FrameStats,
    /// The last action's error (a move refused, a restart failed, …).
    pub last_error: Option<String>,
    /// The loaded program (its moves editable in the list).
    pub program: Option<MoveProgram>,
    /// The move-program file the Program panel saves to and loads from.
    pub program_file: ProgramFile,
    /// Each move's feasibility, planned for the program as last checked.
    pub program_checks: ProgramChecks,
    /// The program editor's window is open.
    pub program_editor_open: bool,
    /// A program being replayed: its events on the session clock and the next one.
    pub replay: Option<Replay>,
    /// Live mode: the robot link (None: the viewer drives only its simulation).
    pub live: Option<super::live::Live>,
    /// The Stop button's rectangle last frame, points (live mode).
    pub(crate) stop_button_rect: Option<Rect>,
    /// The Enable button's rectangle last frame, points (live mode).
    pub(crate) enable_button_rect: Option<Rect>,
    /// The Reset button's rectangle last frame, points (live mode).
    pub(crate) reset_button_rect: Option<Rect>,
    /// A gamepad has jogged the target since the last move was carried out.
    pub(crate) pad_jogged: bool,
    /// A recorded log being replayed (None: the session is shown).
    pub log: Option<super::log_replay::LogReplay>,
    /// The Record toggle and the recording it makes.
    pub recorder: super::recorder::Recorder,
    /// The Record toggle's rectangle last frame, points.
    pub(crate) record_button_rect: Option<Rect>,
}

/// A program replaying in the viewer: events are applied at their steps as the
/// clock passes them (so the result does not depend on the frame times).
#[derive(Clone, Debug)]
pub struct Replay {
    /// The program's events, in time order, on the session clock.
    pub events: Vec<SessionEvent>,
    /// The first event not yet applied.
    pub next: usize,
    /// When the replay ends (the last move settled), s.
    pub end_s: f64,
}

/// The gust the disturbance panel sends: a horizontal force for a while.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GustSettings {
    /// Its size, N.
    pub force_n: f64,
    /// Its heading from +x about z, degrees.
    pub heading_deg: f64,
    /// How long it blows, s.
    pub duration_s: f64,
}

impl Default for GustSettings {
    fn default() -> Self {
        GustSettings {
            force_n: 6.0,
            heading_deg: 0.0,
            duration_s: 0.2,
        }
    }
}

/// Counters of the frames laid out and the time spent planning.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Frames the model has laid out.
    pub frames: u64,
    /// Their rate (smoothed over about half a second), Hz.
    pub fps: f64,
    /// Wall time of the last preview plan, ms.
    pub last_plan_ms: f64,
    /// Wall time spent planning in this frame, ms.
    pub plan_ms_this_frame: f64,
}

/// The program's moves as last planned for their badges.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProgramChecks {
    /// The program they were planned for (None: none yet).
    pub for_program: Option<MoveProgram>,
    /// One per move, in order.
    pub checks: Vec<crate::plant::MoveCheck>,
    /// Why the program could not be laid out at all (its start, its configuration).
    pub error: Option<String>,
}

/// The Program panel's file and what it last said.
#[derive(Clone, Debug, PartialEq)]
pub struct ProgramFile {
    /// The move-program file to save to and load from.
    pub path: String,
    /// The last save, load or replay message.
    pub status: Option<String>,
}

impl ViewerModel {
    /// A model around `session`: live, at speed 1, the gizmo at the session's
    /// target, the camera framing the robot and the room.
    pub fn new(session: Session) -> ViewerModel {
        let scene_edit = session.scene().clone();
        let target_m = session.target_m();
        let mut m = ViewerModel {
            pending: session.config().clone(),
            session,
            scene_edit,
            scene_error: None,
            camera: Camera::preset(CameraPreset::Iso, ([-1.0; 3], [1.0; 3]), [0.0; 3]),
            orthographic: false,
            camera_preset: CameraPreset::Iso,
            refit: Some(CameraPreset::Iso),
            layers: Layers::default(),
            target_m,
            preview: None,
            planner: None,
            preview_error: None,
            drag: Drag::None,
            paused: false,
            speed: 1.0,
            jog_step_m: 0.05,
            gust: GustSettings::default(),
            scrub_t_s: None,
            plots: PlotSettings::default(),
            view_rect: Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(1.0, 1.0)),
            pixels_per_point: 1.0,
            show_3d: true,
            hover_target: false,
            stats: FrameStats::default(),
            last_error: None,
            program: None,
            program_file: ProgramFile {
                path: "session.ron".into(),
                status: None,
            },
            program_checks: ProgramChecks::default(),
            program_editor_open: false,
            replay: None,
            live: None,
            stop_button_rect: None,
            enable_button_rect: None,
            reset_button_rect: None,
            pad_jogged: false,
            log: None,
            recorder: super::recorder::Recorder::default(),
            press: None,
            record_button_rect: None,
        };
        m.fit_camera(CameraPreset::Iso);
        m
    }

    /// The moves executed so far.
    pub fn moves_executed(&self) -> usize {
        self.session.moves().len()
    }

    /// Whether a replay has applied all its events and reached its end.
    pub fn replay_done(&self) -> bool {
        self.replay
            .as_ref()
            .is_none_or(|r| r.next >= r.events.len() && self.session.time_s() >= r.end_s - 1e-9)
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
}
