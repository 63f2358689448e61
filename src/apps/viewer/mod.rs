//! The interactive viewer: an eframe (wgpu) window around a [`ViewerModel`].
//!
//! [`run`] opens the window, puts the renderer's long-lived objects
//! ([`view3d::ViewResources`]) into egui_wgpu's callback resources, and each
//! frame lets the model lay out the panels and the 3D view. The automation
//! options make it scriptable and testable: `--exit-after` closes it after that
//! many seconds of wall time, `--screenshot` saves the whole window (UI included)
//! as PNG just before, `--dump-state` writes a JSON snapshot every second and on
//! exit (the target in the world and in window pixels, the SU, counts, warnings),
//! and `--bench-drag` drags the target in a circle for that many frames and
//! writes the frame times and the share spent planning.

pub mod model;
pub mod offscreen;
pub mod orbit;
pub mod view3d;

pub use model::ViewerModel;
pub use offscreen::render_rehearsal_ui_frames;

use crate::plant::{Session, SessionConfig};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Errors of the viewer.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error(transparent)]
    Session(#[from] crate::plant::SessionError),
    #[error(
        "the window could not be opened: {0}. Is there a display? (`xvfb-run acroboter view` runs it on a virtual one; for pictures without a window use `acroboter render`)"
    )]
    Window(String),
    #[error("{option} = {value}: {rule}")]
    Option {
        option: &'static str,
        value: String,
        rule: &'static str,
    },
}

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    pub scene: crate::inputs::Scene,
    pub start_m: [f64; 3],
    pub config: SessionConfig,
    /// A move file to carry out from the start (its waypoints in order, as a
    /// program the Program panel shows and can replay).
    pub initial_path: Option<crate::inputs::MovePath>,
    pub width_pt: f32,
    pub height_pt: f32,
    /// Samples per pixel of the 3D view (1 or 4; 0: 4, or 1 on a software adapter).
    pub msaa: u32,
    pub exit_after_s: Option<f64>,
    pub screenshot: Option<PathBuf>,
    pub dump_state: Option<PathBuf>,
    /// Drag the target in a circle for this many frames, then write `bench_out`.
    pub bench_drag_frames: Option<u32>,
    pub bench_out: Option<PathBuf>,
}

/// What `--dump-state` writes.
#[derive(Clone, Debug, Serialize)]
pub struct StateDump {
    pub wall_s: f64,
    pub sim_t_s: f64,
    pub frames: u64,
    pub frames_3d: u64,
    pub fps: f64,
    pub window_size_px: [f32; 2],
    pub pixels_per_point: f32,
    pub view_rect_px: [f32; 4],
    pub target_m: [f64; 3],
    /// The gizmo in window pixels (physical, from the window's top-left).
    pub target_window_px: Option<[f32; 2]>,
    pub su_m: [f64; 3],
    pub su_window_px: Option<[f32; 2]>,
    pub tracking_error_m: f64,
    pub plans_made: u64,
    pub moves_executed: usize,
    pub moving: bool,
    pub paused: bool,
    pub speed: f64,
    pub warnings: Vec<String>,
    pub model: String,
    pub plant: String,
    pub adapter: String,
    /// The camera: target (m), distance (m), yaw and pitch (rad).
    pub camera: [f32; 6],
    /// What a drag in the 3D view is doing (`None`, `Orbit`, `Target { … }`, …).
    pub drag: String,
}

/// What `--bench-drag` writes.
#[derive(Clone, Debug, Serialize)]
pub struct DragBench {
    pub frames: usize,
    pub window_size_px: [f32; 2],
    pub adapter: String,
    pub frame_ms_median: f64,
    pub frame_ms_p99: f64,
    pub frame_ms_max: f64,
    pub plan_ms_median: f64,
    pub plan_ms_p99: f64,
    /// Time in the app's own code each frame (simulation, planning, layout of
    /// the panels and plots, building the 3D scene), ms; the rest of a frame is
    /// egui's tessellation, the GPU work and presenting.
    pub app_ms_median: f64,
    pub app_ms_p99: f64,
    /// Planning time / frame time, summed over the frames.
    pub plan_share: f64,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

struct App {
    model: ViewerModel,
    opts: ViewerOptions,
    started: Instant,
    last_frame: Option<Instant>,
    frame_ms: Vec<f64>,
    plan_ms: Vec<f64>,
    app_ms: Vec<f64>,
    last_dump_s: f64,
    screenshot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    screenshot_requested: bool,
    closing: bool,
    adapter: String,
    bench_frame: u32,
    bench_centre: [f64; 3],
    window_size_px: [f32; 2],
    /// Frames the 3D view has drawn (read from the renderer's resources).
    frames_3d: u64,
}

impl App {
    fn dump(&self) -> StateDump {
        let m = &self.model;
        let ppp = m.pixels_per_point;
        let px = |p: egui::Pos2| [p.x * ppp, p.y * ppp];
        let recent: Vec<f64> = self.frame_ms.iter().rev().take(60).copied().collect();
        let fps = if recent.is_empty() {
            0.0
        } else {
            1e3 * recent.len() as f64 / recent.iter().sum::<f64>().max(1e-9)
        };
        let s = m.session.state();
        StateDump {
            wall_s: self.started.elapsed().as_secs_f64(),
            sim_t_s: m.session.time_s(),
            frames: m.frames,
            frames_3d: self.frames_3d,
            fps,
            window_size_px: self.window_size_px,
            pixels_per_point: ppp,
            view_rect_px: [
                m.view_rect.min.x * ppp,
                m.view_rect.min.y * ppp,
                m.view_rect.width() * ppp,
                m.view_rect.height() * ppp,
            ],
            target_m: m.target_m,
            target_window_px: m.to_window_pt(m.target_m).map(px),
            su_m: s.su_m,
            su_window_px: m.to_window_pt(s.su_m).map(px),
            tracking_error_m: s.err_m,
            plans_made: m.session.plans_made(),
            moves_executed: m.moves_executed(),
            moving: m.session.moving(),
            paused: m.paused,
            speed: m.speed,
            warnings: m
                .session
                .warnings()
                .iter()
                .map(|w| format!("[{}] {}", w.kind, w.text))
                .collect(),
            model: m.session.config().model.name().to_string(),
            plant: format!("{:?}", m.session.config().plant).to_lowercase(),
            adapter: self.adapter.clone(),
            camera: [
                m.camera.target.x,
                m.camera.target.y,
                m.camera.target.z,
                m.camera.distance,
                m.camera.yaw_rad,
                m.camera.pitch_rad,
            ],
            drag: format!("{:?}", m.drag),
        }
    }

    fn write_dump(&self) {
        if let Some(path) = &self.opts.dump_state {
            let text = serde_json::to_string_pretty(&self.dump()).unwrap_or_default();
            // Write then rename, so a reader never sees half a file.
            let tmp = path.with_extension("json.partial");
            if std::fs::write(&tmp, text).is_ok() {
                let _ = std::fs::rename(&tmp, path);
            }
        }
    }

    fn write_bench(&self) {
        let n = self.frame_ms.len();
        // Skip the first frames (window mapping, first pipelines).
        let skip = (n / 10).min(10);
        let mut f: Vec<f64> = self.frame_ms[skip..].to_vec();
        let mut p: Vec<f64> = self.plan_ms[skip.min(self.plan_ms.len())..].to_vec();
        let mut a: Vec<f64> = self.app_ms[skip.min(self.app_ms.len())..].to_vec();
        a.sort_by(f64::total_cmp);
        let share = p.iter().sum::<f64>() / f.iter().sum::<f64>().max(1e-9);
        f.sort_by(f64::total_cmp);
        p.sort_by(f64::total_cmp);
        let b = DragBench {
            frames: f.len(),
            window_size_px: self.window_size_px,
            adapter: self.adapter.clone(),
            frame_ms_median: percentile(&f, 0.5),
            frame_ms_p99: percentile(&f, 0.99),
            frame_ms_max: f.last().copied().unwrap_or(f64::NAN),
            plan_ms_median: percentile(&p, 0.5),
            plan_ms_p99: percentile(&p, 0.99),
            app_ms_median: percentile(&a, 0.5),
            app_ms_p99: percentile(&a, 0.99),
            plan_share: share,
        };
        let text = serde_json::to_string_pretty(&b).unwrap_or_default();
        match &self.opts.bench_out {
            Some(path) => {
                let _ = std::fs::write(path, &text);
            }
            None => println!("{text}"),
        }
    }
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let now = Instant::now();
        if let Some(rs) = frame.wgpu_render_state() {
            if let Some(r) = rs
                .renderer
                .read()
                .callback_resources
                .get::<view3d::ViewResources>()
            {
                self.frames_3d = r.frames;
            }
        }
        if let Some(last) = self.last_frame {
            self.frame_ms
                .push(now.duration_since(last).as_secs_f64() * 1e3);
            self.plan_ms.push(self.model.plan_ms_this_frame);
        }
        self.last_frame = Some(now);
        let ctx = ui.ctx().clone();
        self.window_size_px = ctx.input(|i| {
            let r = i.viewport().inner_rect.unwrap_or(i.content_rect());
            [
                r.width() * i.pixels_per_point,
                r.height() * i.pixels_per_point,
            ]
        });
        // The drag benchmark moves the target as a hand would, every frame.
        if let Some(n) = self.opts.bench_drag_frames {
            if self.bench_frame < n {
                let a = self.bench_frame as f64 * 0.05;
                let c = self.bench_centre;
                self.model.target_m = [c[0] + 0.3 * a.cos(), c[1] + 0.3 * a.sin(), c[2]];
                self.model.drag = model::Drag::Target { offset: [0.0; 2] };
                self.bench_frame += 1;
            } else if !self.closing {
                self.model.drag = model::Drag::None;
                self.write_bench();
                self.closing = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
        self.model.ui(ui);
        if self.opts.bench_drag_frames.is_some()
            && matches!(self.model.drag, model::Drag::Target { .. })
        {
            self.model.replan_preview();
        }
        self.app_ms.push(now.elapsed().as_secs_f64() * 1e3);
        let wall = self.started.elapsed().as_secs_f64();
        if wall - self.last_dump_s >= 1.0 {
            self.last_dump_s = wall;
            self.write_dump();
        }
        if let Some(limit) = self.opts.exit_after_s {
            if wall >= limit && !self.closing {
                if let Some(path) = self.opts.screenshot.clone() {
                    if !self.screenshot_requested {
                        self.screenshot_requested = true;
                        let slot = self.screenshot.clone();
                        let c2 = ctx.clone();
                        ctx.request_screenshot(move |img| {
                            *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(img);
                            c2.request_repaint();
                        });
                    }
                    let img = self
                        .screenshot
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .take();
                    if let Some(img) = img {
                        if let Err(e) = save_color_image(&img, &path) {
                            eprintln!("error: --screenshot {}: {e}", path.display());
                        }
                        self.closing = true;
                    } else if wall >= limit + 10.0 {
                        eprintln!("error: --screenshot: no screenshot arrived within 10 s");
                        self.closing = true;
                    }
                } else {
                    self.closing = true;
                }
                if self.closing {
                    self.write_dump();
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
        }
    }

    fn on_exit(&mut self) {
        self.write_dump();
    }
}

/// Save an egui screenshot as PNG.
pub fn save_color_image(img: &egui::ColorImage, path: &std::path::Path) -> std::io::Result<()> {
    let [w, h] = img.size;
    let mut rgba = Vec::with_capacity(w * h * 4);
    for c in &img.pixels {
        rgba.extend_from_slice(&[c.r(), c.g(), c.b(), 255]);
    }
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    crate::render::encode_png(&rgba, w as u32, h as u32, file).map_err(std::io::Error::other)
}

/// A move file as a program: its waypoints one after the other, at rest between.
pub fn program_of_path(
    m: &crate::inputs::MovePath,
    config: &SessionConfig,
) -> crate::inputs::MoveProgram {
    crate::inputs::MoveProgram {
        name: m.name.clone(),
        notes: m.notes.clone(),
        start_m: m.start,
        model: config.model,
        plant: Some(config.plant),
        stabilise: config.stabilise,
        smoothness: m.smoothness.map(|k| k as usize).or(config.smoothness),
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
            })
            .collect(),
        disturbances: Vec::new(),
        end_s: None,
        settle_s: 1.0,
    }
}

/// Open the viewer and run it until the window closes.
pub fn run(opts: ViewerOptions) -> Result<(), ViewerError> {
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
    if let Some(s) = opts.exit_after_s {
        if !(s.is_finite() && s >= 0.0) {
            return Err(ViewerError::Option {
                option: "--exit-after",
                value: s.to_string(),
                rule: "must be a number of seconds ≥ 0",
            });
        }
    }
    let session = Session::new(opts.scene.clone(), opts.start_m, opts.config.clone())?;
    let program = opts
        .initial_path
        .as_ref()
        .map(|m| program_of_path(m, &opts.config));
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("acroboter")
            .with_app_id("acroboter")
            .with_inner_size([opts.width_pt, opts.height_pt])
            .with_position([0.0, 0.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let mut native = native;
    if opts.bench_drag_frames.is_some() {
        // Measure the frame, not the display's refresh.
        native.wgpu_options.surface.present_mode = wgpu::PresentMode::AutoNoVsync;
    }
    let msaa = opts.msaa;
    let result = eframe::run_native(
        "acroboter",
        native,
        Box::new(move |cc| {
            let rs = cc
                .wgpu_render_state
                .as_ref()
                .ok_or("eframe started without its wgpu renderer")?;
            let info = rs.adapter.get_info();
            let adapter = format!("{} ({:?}, {:?})", info.name, info.device_type, info.backend);
            // 4× MSAA, except on a software adapter (lavapipe), where it costs
            // more than the frame budget allows; `--msaa` chooses.
            let samples = match msaa {
                0 if info.device_type == wgpu::DeviceType::Cpu => 1,
                0 => crate::render::MSAA_SAMPLES,
                n => n,
            };
            let res = view3d::ViewResources::new(&rs.device, &rs.queue, rs.target_format, samples);
            rs.renderer.write().callback_resources.insert(res);
            let mut model = ViewerModel::new(session);
            if let Some(p) = program {
                model.program = Some(p);
                if let Err(e) = model.start_replay() {
                    model.program_status = Some(e);
                }
            }
            model.fit_camera(crate::draw::CameraPreset::Iso);
            let bench_centre = model.session.target_m();
            Ok(Box::new(App {
                model,
                started: Instant::now(),
                last_frame: None,
                frame_ms: Vec::new(),
                plan_ms: Vec::new(),
                app_ms: Vec::new(),
                last_dump_s: f64::NEG_INFINITY,
                screenshot: Arc::new(Mutex::new(None)),
                screenshot_requested: false,
                closing: false,
                adapter,
                bench_frame: 0,
                bench_centre,
                window_size_px: [0.0; 2],
                opts,
                frames_3d: 0,
            }))
        }),
    );
    result.map_err(|e| ViewerError::Window(e.to_string()))
}
