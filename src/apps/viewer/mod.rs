//! The interactive viewer: an eframe (wgpu) window around a [`ViewerModel`].
//!
//! [`run`] opens the window, puts the renderer's long-lived objects
//! (`view3d::ViewResources`) into egui_wgpu's callback resources, and each
//! frame lets the model lay out the panels and the 3D view. The automation
//! options make it scriptable and testable: `--exit-after` closes it after that
//! many seconds of wall time, `--screenshot` saves the whole window (UI included)
//! as PNG just before, `--dump-state` writes a JSON snapshot every second and on
//! exit (the target in the world and in window pixels, the SU, counts, warnings),
//! and `--bench-drag` drags the target in a circle for that many frames and
//! writes the frame times and the share spent planning.

//!
//! `app.rs` is the eframe app around the model (the automation options);
//! the model is split by concern: `state.rs` (the composition of parts),
//! `context.rs` (the [`ViewerContext`] every part is handed),
//! `controller.rs` (the operator's actions), `input.rs` (pointer and
//! keyboard), `panels/` (one file per panel, and the window's layout),
//! `plots.rs` (the plots as a table of curves), `preview.rs` (the thread that
//! plans the previews); `view3d.rs` draws the 3D view
//! inside egui, `offscreen.rs` the whole window without one, `orbit.rs` is the
//! camera's math.

mod app;
mod context;
mod controller;
mod input;
mod live;
mod log_replay;
mod offscreen;
mod orbit;
mod pad;
mod panels;
mod plots;
mod preview;
mod recorder;
mod state;
mod view3d;

pub use context::ViewerContext;
pub use live::{Live, LiveOptions, LIVE_SPEED_DEFAULT_MPS, LIVE_SPEED_MAX_MPS, SYNC_DISTANCE_M};
pub use log_replay::{LogReplay, ACTUAL_JOINT_TOPICS, ACTUAL_POSE_TOPICS, PLANNED_POSE_TOPIC};
pub use offscreen::{render_rehearsal_ui_frames, OffscreenViewer};
pub use panels::{ProgramEditor, View3d};
pub use plots::PlotSettings;
pub use recorder::{Recorder, RECORD_DIR_DEFAULT};
pub use state::{
    Drag, FrameStats, GustSettings, ProgramChecks, ProgramFile, Replay, ViewerModel,
    GRAB_RADIUS_PT, PULL_FORCE_MAX_N, PULL_STIFFNESS_N_PER_M,
};

use crate::plant::{Session, SessionConfig};
use serde::Serialize;
use std::path::PathBuf;

/// Errors of the viewer.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// The session could not start (a bad scene, start or configuration).
    #[error(transparent)]
    Session(#[from] crate::plant::SessionError),
    /// eframe could not open the window (with its reason).
    #[error(
        "the window could not be opened: {0}. Is there a display? (`xvfb-run acroboter view` runs it on a virtual one; for pictures without a window use `acroboter render`)"
    )]
    Window(String),
    /// An output that cannot be written (checked before the window opens,
    /// or failed while it was open).
    #[error("{0}")]
    Output(String),
    /// A log that cannot be replayed.
    #[error("--log {0}")]
    Log(String),
    /// An automation option out of its range.
    #[error("{option} = {value}: {rule}")]
    Option {
        /// The option as typed on the command line (`--size`, …).
        option: &'static str,
        /// The value given.
        value: String,
        /// What it must be.
        rule: &'static str,
    },
}

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// The room, the robot and its limits.
    pub scene: crate::inputs::Scene,
    /// Where the SU starts, at rest, world frame, m.
    pub start_m: [f64; 3],
    /// Plan model, plant, stabiliser, smoothness, rate.
    pub config: SessionConfig,
    /// A move file to carry out from the start (its waypoints in order, as a
    /// program the Program panel shows and can replay).
    pub initial_path: Option<crate::inputs::MovePath>,
    /// A move program to load into the Program panel and replay from its
    /// start (`--program`; instead of `initial_path`).
    pub initial_program: Option<crate::inputs::MoveProgram>,
    /// The window's inner width, points.
    pub width_pt: f32,
    /// The window's inner height, points.
    pub height_pt: f32,
    /// Samples per pixel of the 3D view (1 or 4; 0: 4, or 1 on a software adapter).
    pub msaa: u32,
    /// Close the window after this many seconds of wall time.
    pub exit_after_s: Option<f64>,
    /// The camera preset at start.
    pub camera: crate::draw::CameraPreset,
    /// Start with the orthographic camera.
    pub orthographic: bool,
    /// Save the whole window as PNG here just before closing (with `exit_after_s`).
    pub screenshot: Option<PathBuf>,
    /// Write a [`StateDump`] here every second and on exit.
    pub dump_state: Option<PathBuf>,
    /// Drag the target in a circle for this many frames, then write `bench_out`.
    pub bench_drag_frames: Option<u32>,
    /// Where the [`DragBench`] goes (None: standard output).
    pub bench_out: Option<PathBuf>,
    /// Live mode: drive the robot on this link.
    pub live: Option<LiveOptions>,
    /// Replay this recorded log (MCAP) instead of simulating.
    pub log: Option<PathBuf>,
    /// Read a gamepad with this mapping (builds with the `gamepad` feature;
    /// None: no pad).
    pub gamepad: Option<crate::inputs::GamepadConfig>,
    /// Record from the start (None: in live mode only).
    pub record: Option<bool>,
    /// Where recordings go.
    pub record_dir: PathBuf,
}

/// What `--dump-state` writes.
#[derive(Clone, Debug, Serialize)]
pub struct StateDump {
    /// Wall time since the window opened, s.
    pub wall_s: f64,
    /// The session's clock, s.
    pub sim_t_s: f64,
    /// Frames the model has laid out.
    pub frames: u64,
    /// Frames the 3D view has drawn.
    pub frames_3d: u64,
    /// Frame rate over the last 60 frames, Hz.
    pub fps: f64,
    /// The window's inner size, physical pixels.
    pub window_size_px: [f32; 2],
    /// Physical pixels per point.
    pub pixels_per_point: f32,
    /// The 3D view: left, top, width, height, physical pixels.
    pub view_rect_px: [f32; 4],
    /// The target gizmo, world frame, m.
    pub target_m: [f64; 3],
    /// The gizmo in window pixels (physical, from the window's top-left).
    pub target_window_px: Option<[f32; 2]>,
    /// The SU's centre, world frame, m.
    pub su_m: [f64; 3],
    /// The SU in window pixels (physical, from the window's top-left).
    pub su_window_px: Option<[f32; 2]>,
    /// The SU's distance from the plan, m.
    pub tracking_error_m: f64,
    /// Plans made so far (previews included).
    pub plans_made: u64,
    /// Moves executed so far.
    pub moves_executed: usize,
    /// A move is under way.
    pub moving: bool,
    /// The simulation is paused.
    pub paused: bool,
    /// Simulated seconds per wall second.
    pub speed: f64,
    /// The session's warnings, `[kind] text`, oldest first.
    pub warnings: Vec<String>,
    /// The plan model's name.
    pub model: String,
    /// The smoothness order moves are planned with.
    pub smoothness: usize,
    /// The plan in force's warnings (CU jumps at its joins).
    pub plan_warnings: Vec<String>,
    /// The plant, lower case (`single`, `double`, `rapier`).
    pub plant: String,
    /// The GPU adapter: name (device type, backend).
    pub adapter: String,
    /// The camera: target (m), distance (m), yaw and pitch (rad).
    pub camera: [f32; 6],
    /// What a drag in the 3D view is doing (`None`, `Orbit`, `Target { … }`, …).
    pub drag: String,
    /// Live mode: the link (None when not live).
    pub link: Option<LinkDump>,
    /// Log replay: where it is (None when not replaying).
    pub log: Option<LogDump>,
    /// The recording under way, or the last one (None: none yet).
    pub recording: Option<RecordDump>,
    /// The Record toggle's centre in window pixels.
    pub record_button_px: Option<[f32; 2]>,
    /// The gizmo's height handle (its knob) in window pixels.
    pub height_handle_window_px: Option<[f32; 2]>,
    /// The camera is orthographic.
    pub orthographic: bool,
    /// Pulls the session recorded (steady forces set to other than zero).
    pub pulls: usize,
}

/// A recording in a [`StateDump`].
#[derive(Clone, Debug, Serialize)]
pub struct RecordDump {
    /// The toggle is on.
    pub on: bool,
    /// The file (`FILE.part` while it is written).
    pub path: String,
    /// Messages written.
    pub messages: u64,
    /// Still being written.
    pub active: bool,
    /// Why it stopped, if it failed.
    pub error: Option<String>,
}

/// A log replay in a [`StateDump`].
#[derive(Clone, Debug, Serialize)]
pub struct LogDump {
    /// The file.
    pub path: String,
    /// The cursor, s of log time.
    pub cursor_s: f64,
    /// The sample shown: its time, s.
    pub sample_t_s: f64,
    /// The log's length, s.
    pub duration_s: f64,
    /// Playing.
    pub playing: bool,
    /// The actual SU at the cursor, m.
    pub su_m: [f64; 3],
    /// The plan's SU at the cursor, m (NaN without the plan).
    pub su_des_m: [f64; 3],
    /// The channel of the actual SU.
    pub actual_topic: String,
    /// Channels looked for and not found.
    pub missing: Vec<String>,
    /// Where the file broke, if it did.
    pub broken: Option<String>,
}

/// The link in a [`StateDump`] (live mode).
#[derive(Clone, Debug, Serialize)]
pub struct LinkDump {
    /// The link's state (`disconnected`, `connected`, `enabled`, `stale`,
    /// `stopped`, `fault`).
    pub state: String,
    /// The robot's own state, if heard.
    pub robot_state: Option<String>,
    /// The newest round trip, ms.
    pub rtt_last_ms: Option<f64>,
    /// The median round trip, ms.
    pub rtt_p50_ms: Option<f64>,
    /// Share of pings lost.
    pub loss: f64,
    /// Watchdog trips the robot reports.
    pub watchdog_trips: u64,
    /// Enable is held.
    pub enable_held: bool,
    /// Stop is latched here.
    pub stop_latched: bool,
    /// Moves sent.
    pub moves_sent: usize,
    /// The measured SU, m.
    pub su_measured_m: Option<[f64; 3]>,
    /// The measured joints, by name (m).
    pub joints: Vec<(String, f64)>,
    /// Times the ghost was moved to the robot.
    pub syncs: usize,
    /// The last message to the operator.
    pub message: Option<String>,
    /// The error the controls panel shows in red, if any.
    pub error: Option<String>,
    /// With a stock ros2_control robot: stop trajectories sent.
    pub ros2_control_stops: Option<u64>,
    /// With a stock ros2_control robot: the last stop trajectory's cause and
    /// the time from it to the send, ms.
    pub ros2_control_last_stop: Option<(String, f64)>,
    /// The Stop button's centre in window pixels.
    pub stop_button_px: Option<[f32; 2]>,
    /// The Enable button's centre in window pixels.
    pub enable_button_px: Option<[f32; 2]>,
    /// The Reset button's centre in window pixels.
    pub reset_button_px: Option<[f32; 2]>,
}

/// What `--bench-drag` writes.
#[derive(Clone, Debug, Serialize)]
pub struct DragBench {
    /// Frames measured (the first ones skipped).
    pub frames: usize,
    /// The window's inner size, physical pixels.
    pub window_size_px: [f32; 2],
    /// The GPU adapter: name (device type, backend).
    pub adapter: String,
    /// Frame time (start to start), median, ms.
    pub frame_ms_median: f64,
    /// Frame time, 99th percentile, ms.
    pub frame_ms_p99: f64,
    /// Frame time, longest, ms.
    pub frame_ms_max: f64,
    /// Planning time per frame on the window's thread (handing the request
    /// to the preview thread), median, ms.
    pub plan_ms_median: f64,
    /// Planning time per frame on the window's thread, 99th percentile, ms.
    pub plan_ms_p99: f64,
    /// Previews planned on the preview thread while dragging.
    pub previews: usize,
    /// A preview's planning time on its thread, median, ms.
    pub preview_ms_median: f64,
    /// A preview's planning time on its thread, 99th percentile, ms.
    pub preview_ms_p99: f64,
    /// Time in the app's own code each frame (simulation, planning, layout of
    /// the panels and plots, building the 3D scene), ms; the rest of a frame is
    /// egui's tessellation, the GPU work and presenting.
    pub app_ms_median: f64,
    /// Time in the app's own code per frame, 99th percentile, ms.
    pub app_ms_p99: f64,
    /// The app's own code per frame on the window thread's CPU clock (the
    /// time it ran, without the waits for a core the GPU driver's threads
    /// hold on a software adapter), median, ms.
    pub app_cpu_ms_median: f64,
    /// The same, 99th percentile, ms.
    pub app_cpu_ms_p99: f64,
    /// Planning time / frame time, summed over the frames.
    pub plan_share: f64,
}

/// Save an egui screenshot as PNG.
pub fn save_color_image(img: &egui::ColorImage, path: &std::path::Path) -> std::io::Result<()> {
    let [w, h] = img.size;
    let mut rgba = Vec::with_capacity(w * h * 4);
    for c in &img.pixels {
        rgba.extend_from_slice(&[c.r(), c.g(), c.b(), 255]);
    }
    crate::inputs::write_atomic(path, |f| {
        crate::render::encode_png(&rgba, w as u32, h as u32, f).map_err(std::io::Error::other)
    })
    .map_err(|e| e.cause)
}

/// A move file as a program: its waypoints one after the other, at rest between.
pub fn program_of_path(
    m: &crate::inputs::MovePath,
    config: &SessionConfig,
) -> crate::inputs::MoveProgram {
    crate::inputs::MoveProgram {
        source: Default::default(),
        name: m.name.clone(),
        notes: m.notes.clone(),
        start_m: m.start,
        model: config.model,
        plant: Some(config.plant),
        stabilise: config.stabilise,
        // The flag's, else the move file's but never below what the model
        // needs (a rougher path makes the CU jump at the joins).
        smoothness: config.smoothness.or_else(|| {
            m.smoothness
                .map(|k| (k as usize).max(config.model.required_smoothness()))
        }),
        rate_hz: config.rate_hz,
        moves: m
            .waypoints
            .iter()
            .map(|w| crate::inputs::ProgramMove {
                name: w.name.clone(),
                target_m: w.position_m,
                duration: w.duration,
                dwell_s: w.dwell_s,
                model: None,
                at_s: None,
                jog: false,
                tolerances: None,
            })
            .collect(),
        disturbances: Vec::new(),
        tolerances: None,
        end_s: None,
        settle_s: 1.0,
    }
}

/// The options' sizes and times, checked before a window opens.
fn check_options(opts: &ViewerOptions) -> Result<(), ViewerError> {
    if !(opts.width_pt >= 200.0
        && opts.height_pt >= 150.0
        && opts.width_pt <= 8192.0
        && opts.height_pt <= 8192.0)
    {
        return Err(ViewerError::Option {
            option: "--size",
            value: format!("{}x{}", opts.width_pt, opts.height_pt),
            rule: "each side must be 200 … 8192 points (height at least 150)",
        });
    }
    for (option, path) in [
        ("--screenshot", &opts.screenshot),
        ("--dump-state", &opts.dump_state),
        ("--bench-out", &opts.bench_out),
    ] {
        if let Some(path) = path {
            crate::inputs::check_writable(path)
                .map_err(|e| ViewerError::Output(format!("{option}: {e}")))?;
        }
    }
    if opts.record_dir.exists() && !opts.record_dir.is_dir() {
        return Err(ViewerError::Output(format!(
            "--record-dir {}: not a folder (recordings go into a folder, made if need be)",
            opts.record_dir.display()
        )));
    }
    if let Some(s) = opts.exit_after_s {
        if !(s.is_finite() && s >= 0.0) {
            return Err(ViewerError::Option {
                option: "--exit-after",
                value: s.to_string(),
                rule: "must be a number of seconds ≥ 0",
            });
        }
    }
    Ok(())
}

/// Open the viewer and run it until the window closes.
pub fn run(opts: ViewerOptions) -> Result<(), ViewerError> {
    check_options(&opts)?;
    let mut session = Session::new(opts.scene.clone(), opts.start_m, opts.config.clone())?;
    // A log is read before the window opens; the session then rests where
    // the log starts (if it can).
    let log = match &opts.log {
        Some(p) => {
            let r = LogReplay::open(p, session.state()).map_err(ViewerError::Log)?;
            if let Some(first) = r.samples.front() {
                if let Ok(s) = Session::new(opts.scene.clone(), first.su_m, opts.config.clone()) {
                    session = s;
                }
            }
            Some(r)
        }
        None => None,
    };
    let program = opts.initial_program.clone().or_else(|| {
        opts.initial_path
            .as_ref()
            .map(|m| program_of_path(m, &opts.config))
    });
    let mut native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("acroboter")
            .with_app_id("acroboter")
            .with_inner_size([opts.width_pt, opts.height_pt])
            .with_position([0.0, 0.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    if opts.bench_drag_frames.is_some() {
        // Measure the frame, not the display's refresh.
        native.wgpu_options.surface.present_mode = wgpu::PresentMode::AutoNoVsync;
    }
    let failure = std::sync::Arc::new(std::sync::Mutex::new(None));
    let app_failure = failure.clone();
    let result = eframe::run_native(
        "acroboter",
        native,
        Box::new(move |cc| {
            Ok(Box::new(app::App::new(
                cc,
                session,
                program,
                log,
                opts,
                app_failure,
            )?))
        }),
    );
    result.map_err(|e| ViewerError::Window(e.to_string()))?;
    let failed = failure.lock().unwrap_or_else(|e| e.into_inner()).take();
    match failed {
        Some(message) => Err(ViewerError::Output(message)),
        None => Ok(()),
    }
}
