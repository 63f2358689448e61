//! The viewer's state: a composition of parts, each with its own type.
//!
//! [`ViewerModel`] holds the [`ViewerContext`] (the [`Session`], the gizmo
//! and its preview, the clock's controls: what every part reads) and the
//! parts that keep their own state: the 3D view ([`View3d`]: camera, layers,
//! drag), the plots ([`PlotSettings`]), the Program panel
//! ([`ProgramEditor`]), the link panel ([`Live`]), the log replay
//! ([`LogReplay`]) and the recorder ([`Recorder`]). Each part's drawing gets
//! the context passed in. The actions that reach several parts are in
//! `controller.rs`, the pointer and keyboard in `input.rs`, the panels in
//! `panels/`, the plots in `plots.rs`.

use super::context::ViewerContext;
use super::live::Live;
use super::log_replay::LogReplay;
use super::panels::{ProgramEditor, View3d};
use super::plots::PlotSettings;
use super::recorder::Recorder;
use crate::draw::CameraPreset;
use crate::inputs::MoveProgram;
use crate::plant::{Session, SessionEvent};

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

/// The viewer: the shared context and the parts that draw from it. See the
/// module notes.
pub struct ViewerModel {
    /// What every part reads: the session, the gizmo and its preview, the
    /// clock's controls, the frame's counters.
    pub ctx: ViewerContext,
    /// The 3D view: camera, layers, the drag under way.
    pub view: View3d,
    /// Which plots are shown and over how long.
    pub plots: PlotSettings,
    /// The Program panel and the program's replay.
    pub editor: ProgramEditor,
    /// Live mode: the robot link and its panel (None: the viewer drives only
    /// its simulation).
    pub live: Option<Live>,
    /// A recorded log being replayed (None: the session is shown).
    pub log: Option<LogReplay>,
    /// The Record toggle and the recording it makes.
    pub recorder: Recorder,
    /// The gust the disturbance panel sends.
    pub gust: GustSettings,
    /// Why the scene edited in the scene panel was not applied (None: it was).
    pub(crate) scene_error: Option<String>,
    /// A gamepad has jogged the target since the last move was carried out.
    pub(crate) pad_jogged: bool,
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
        let mut m = ViewerModel {
            ctx: ViewerContext::new(session),
            view: View3d::default(),
            plots: PlotSettings::default(),
            editor: ProgramEditor::default(),
            live: None,
            log: None,
            recorder: Recorder::default(),
            gust: GustSettings::default(),
            scene_error: None,
            pad_jogged: false,
        };
        m.fit_camera(CameraPreset::Iso);
        m
    }

    /// The moves executed so far.
    pub fn moves_executed(&self) -> usize {
        self.ctx.moves_executed()
    }
}
