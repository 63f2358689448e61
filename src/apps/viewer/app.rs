//! The eframe app around the [`ViewerModel`]: each frame it measures the
//! frame time, lets the drag benchmark move the target, lets the model lay
//! the window out, writes `--dump-state` every second and carries out
//! `--exit-after` (with `--screenshot`).
//!
//! The screenshot is asked of egui at the limit and arrives a frame or more
//! later through a shared slot; the window closes when it has been saved, or
//! 10 s after the limit if none came.

use super::view3d;
use super::{save_color_image, DragBench, StateDump, ViewerOptions};
use super::{Drag, View3d, ViewerModel};
use crate::inputs::percentile;
use crate::plant::Session;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// [`percentile`] of `sorted`, NaN when empty.
fn percentile_or_nan(sorted: &[f64], p: f64) -> f64 {
    percentile(sorted, p).unwrap_or(f64::NAN)
}

/// The eframe app: the model and the automation's bookkeeping.
pub(crate) struct App {
    model: ViewerModel,
    opts: ViewerOptions,
    started: Instant,
    last_frame: Option<Instant>,
    frame_ms: Vec<f64>,
    plan_ms: Vec<f64>,
    app_ms: Vec<f64>,
    /// The same on the window thread's CPU clock (time the thread ran, not
    /// time it waited for a core), ms.
    app_cpu_ms: Vec<f64>,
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
    /// The first output that could not be written (the run then exits 1).
    failure: Arc<Mutex<Option<String>>>,
    /// The gamepad, its mapper and mapping (with the `gamepad` feature).
    #[cfg(feature = "gamepad")]
    pad: Option<(
        crate::apps::gamepad::GilrsPad,
        crate::apps::gamepad::PadMapper,
        crate::inputs::GamepadConfig,
    )>,
}

impl App {
    fn dump(&self) -> StateDump {
        let m = &self.model;
        let ppp = m.view.pixels_per_point;
        let px = |p: egui::Pos2| [p.x * ppp, p.y * ppp];
        let recent: Vec<f64> = self.frame_ms.iter().rev().take(60).copied().collect();
        let fps = if recent.is_empty() {
            0.0
        } else {
            1e3 * recent.len() as f64 / recent.iter().sum::<f64>().max(1e-9)
        };
        let s = m.ctx.session.state();
        StateDump {
            wall_s: self.started.elapsed().as_secs_f64(),
            sim_t_s: m.ctx.session.time_s(),
            frames: m.ctx.stats.frames,
            frames_3d: self.frames_3d,
            fps,
            window_size_px: self.window_size_px,
            pixels_per_point: ppp,
            view_rect_px: [
                m.view.view_rect.min.x * ppp,
                m.view.view_rect.min.y * ppp,
                m.view.view_rect.width() * ppp,
                m.view.view_rect.height() * ppp,
            ],
            target_m: m.ctx.target_m,
            target_window_px: m.view.to_window_pt(m.ctx.target_m).map(px),
            height_handle_window_px: m
                .view
                .to_window_pt(View3d::height_handle_m(m.ctx.target_m))
                .map(px),
            orthographic: m.view.camera.orthographic,
            pulls: m
                .ctx
                .session
                .events()
                .iter()
                .filter(|e| {
                    matches!(e.kind, crate::plant::EventKind::Force { force_n } if force_n != [0.0; 3])
                })
                .count(),
            su_m: s.su_m,
            su_window_px: m.view.to_window_pt(s.su_m).map(px),
            tracking_error_m: s.err_m,
            plans_made: m.ctx.session.plans_made(),
            moves_executed: m.moves_executed(),
            moving: m.ctx.session.moving(),
            paused: m.ctx.paused,
            speed: m.ctx.speed,
            warnings: m
                .ctx
                .session
                .warnings()
                .iter()
                .map(|w| format!("[{}] {}", w.kind, w.summary()))
                .collect(),
            model: m.ctx.session.config().model.name().to_string(),
            smoothness: m.ctx.session.config().k(),
            plan_warnings: m
                .ctx
                .session
                .plans()
                .last()
                .map(|a| a.plan.warnings())
                .unwrap_or_default(),
            plant: format!("{:?}", m.ctx.session.config().plant).to_lowercase(),
            adapter: self.adapter.clone(),
            camera: [
                m.view.camera.target.x,
                m.view.camera.target.y,
                m.view.camera.target.z,
                m.view.camera.distance,
                m.view.camera.yaw_rad,
                m.view.camera.pitch_rad,
            ],
            drag: format!("{:?}", m.view.drag),
            link: m.live.as_ref().map(|l| {
                let st = &l.status;
                let centre = |r: Option<egui::Rect>| r.map(|r| px(r.center()));
                super::LinkDump {
                    state: st.state.name().into(),
                    robot_state: st.robot_state.clone(),
                    rtt_last_ms: st.rtt_last_s.map(|s| s * 1e3),
                    rtt_p50_ms: st.rtt_p50_s.map(|s| s * 1e3),
                    loss: st.loss,
                    watchdog_trips: st.watchdog_trips,
                    enable_held: st.enable_held,
                    stop_latched: l.client.stop_latched(),
                    moves_sent: l.moves_sent,
                    su_measured_m: st.measured.as_ref().and_then(|m| m.su_m),
                    joints: st.measured.as_ref().map_or(Vec::new(), |m| {
                        m.names
                            .iter()
                            .cloned()
                            .zip(m.position.iter().copied())
                            .collect()
                    }),
                    syncs: l.syncs,
                    message: l.message.clone(),
                    error: m.ctx.last_error.clone(),
                    ros2_control_stops: st.ros2_control.as_ref().map(|r| r.stops_sent),
                    ros2_control_last_stop: st
                        .ros2_control
                        .as_ref()
                        .and_then(|r| r.last_stop.as_ref())
                        .map(|(why, after_s, _)| (why.clone(), after_s * 1e3)),
                    stop_button_px: centre(l.stop_button_rect),
                    enable_button_px: centre(l.enable_button_rect),
                    reset_button_px: centre(l.reset_button_rect),
                }
            }),
            recording: m.recording_status().map(|r| super::RecordDump {
                on: m.recorder.on,
                path: r.path.display().to_string(),
                messages: r.messages,
                active: r.active,
                error: r.error,
            }),
            record_button_px: m.recorder.button_rect.map(|r| px(r.center())),
            log: m.log.as_ref().map(|l| {
                let at = l.at_cursor();
                super::LogDump {
                    path: l.path.clone(),
                    cursor_s: l.cursor_s,
                    sample_t_s: at.map_or(f64::NAN, |s| s.t_s),
                    duration_s: l.duration_s,
                    playing: l.playing,
                    su_m: at.map_or([f64::NAN; 3], |s| s.su_m),
                    su_des_m: at.map_or([f64::NAN; 3], |s| s.su_des_m),
                    actual_topic: l.actual_topic.clone(),
                    missing: l.missing.clone(),
                    broken: l.broken.clone(),
                }
            }),
        }
    }

    /// Note the first output that failed; the run exits 1 with it.
    fn fail(&self, message: String) {
        let mut slot = self.failure.lock().unwrap_or_else(|e| e.into_inner());
        if slot.is_none() {
            eprintln!("error: {message}");
            *slot = Some(message);
        }
    }

    fn write_dump(&self) {
        if let Some(path) = &self.opts.dump_state {
            // Written whole and renamed, so a reader never sees half a file.
            if let Err(e) = crate::inputs::write_json_atomic(path, &self.dump()) {
                self.fail(format!("--dump-state: {e}"));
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
        let mut c: Vec<f64> = self.app_cpu_ms[skip.min(self.app_cpu_ms.len())..].to_vec();
        c.sort_by(f64::total_cmp);
        let share = p.iter().sum::<f64>() / f.iter().sum::<f64>().max(1e-9);
        f.sort_by(f64::total_cmp);
        p.sort_by(f64::total_cmp);
        let mut previews = self
            .model
            .ctx
            .planner
            .as_ref()
            .map_or_else(Vec::new, |p| p.plan_ms.clone());
        previews.sort_by(f64::total_cmp);
        let b = DragBench {
            previews: previews.len(),
            preview_ms_median: percentile_or_nan(&previews, 0.5),
            preview_ms_p99: percentile_or_nan(&previews, 0.99),
            frames: f.len(),
            window_size_px: self.window_size_px,
            adapter: self.adapter.clone(),
            frame_ms_median: percentile_or_nan(&f, 0.5),
            frame_ms_p99: percentile_or_nan(&f, 0.99),
            frame_ms_max: f.last().copied().unwrap_or(f64::NAN),
            plan_ms_median: percentile_or_nan(&p, 0.5),
            plan_ms_p99: percentile_or_nan(&p, 0.99),
            app_ms_median: percentile_or_nan(&a, 0.5),
            app_ms_p99: percentile_or_nan(&a, 0.99),
            app_cpu_ms_median: percentile_or_nan(&c, 0.5),
            app_cpu_ms_p99: percentile_or_nan(&c, 0.99),
            plan_share: share,
        };
        match &self.opts.bench_out {
            Some(path) => {
                if let Err(e) = crate::inputs::write_json_atomic(path, &b) {
                    self.fail(format!("--bench-out: {e}"));
                }
            }
            None => crate::apps::stdout::say_text(
                &(serde_json::to_string_pretty(&b).unwrap_or_default() + "\n"),
            ),
        }
    }
}

impl App {
    /// Before the model's frame: the 3D view's frame count, the frame time,
    /// the window's size.
    fn measure(&mut self, ctx: &egui::Context, frame: &eframe::Frame, now: Instant) {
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
            self.plan_ms.push(self.model.ctx.stats.plan_ms_this_frame);
        }
        self.last_frame = Some(now);
        self.window_size_px = ctx.input(|i| {
            let r = i.viewport().inner_rect.unwrap_or(i.content_rect());
            [
                r.width() * i.pixels_per_point,
                r.height() * i.pixels_per_point,
            ]
        });
    }

    /// The drag benchmark moves the target as a hand would, every frame; after
    /// its frames it writes the result and closes the window.
    fn bench_step(&mut self, ctx: &egui::Context) {
        let Some(n) = self.opts.bench_drag_frames else {
            return;
        };
        if self.bench_frame < n {
            let a = self.bench_frame as f64 * 0.05;
            let c = self.bench_centre;
            self.model.ctx.target_m = [c[0] + 0.3 * a.cos(), c[1] + 0.3 * a.sin(), c[2]];
            self.model.view.drag = Drag::Target {
                offset: [0.0; 2],
                height: false,
            };
            self.bench_frame += 1;
        } else if !self.closing {
            self.model.view.drag = Drag::None;
            self.write_bench();
            self.closing = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// `--exit-after`: at the limit, take the screenshot if one is asked for
    /// (waiting up to 10 s for it), write the last dump and close.
    fn exit_when_due(&mut self, ctx: &egui::Context, wall: f64) {
        let Some(limit) = self.opts.exit_after_s else {
            return;
        };
        if wall < limit || self.closing {
            return;
        }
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
                    self.fail(format!("--screenshot {}: {e}", path.display()));
                }
                self.closing = true;
            } else if wall >= limit + 10.0 {
                self.fail("--screenshot: no screenshot arrived within 10 s".into());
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

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let now = Instant::now();
        let cpu = cpu_time::ThreadTime::now();
        let ctx = ui.ctx().clone();
        self.measure(&ctx, frame, now);
        self.bench_step(&ctx);
        #[cfg(feature = "gamepad")]
        if let Some((pad, mapper, cfg)) = &mut self.pad {
            let dt_s = ui.input(|i| i.unstable_dt) as f64;
            let state = pad.poll();
            let cmd = mapper.update(&state, cfg, self.model.view.camera.yaw_rad as f64, dt_s);
            self.model.apply_pad(&cmd);
        }
        self.model.ui(ui);
        if self.opts.bench_drag_frames.is_some()
            && matches!(self.model.view.drag, Drag::Target { .. })
        {
            self.model.ctx.replan_preview();
        }
        self.app_ms.push(now.elapsed().as_secs_f64() * 1e3);
        self.app_cpu_ms.push(cpu.elapsed().as_secs_f64() * 1e3);
        let wall = self.started.elapsed().as_secs_f64();
        if wall - self.last_dump_s >= 1.0 {
            self.last_dump_s = wall;
            self.write_dump();
        }
        self.exit_when_due(&ctx, wall);
    }

    fn on_exit(&mut self) {
        // The recording closed before the last dump, so the dump says where
        // the whole file is.
        self.model.finish_recording();
        if let Some(live) = &self.model.live {
            live.client.record(None);
            let asked = Instant::now();
            while live.client.status().recording.is_some_and(|r| r.active)
                && asked.elapsed().as_secs_f64() < 3.0
            {
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            self.model.live_tick();
        }
        self.write_dump();
    }
}

impl App {
    /// The app once eframe's wgpu renderer is up: the 3D view's resources in
    /// its callback resources, the model (replaying `program` if there is one).
    pub(crate) fn new(
        cc: &eframe::CreationContext,
        session: Session,
        program: Option<crate::inputs::MoveProgram>,
        log: Option<super::LogReplay>,
        opts: ViewerOptions,
        failure: Arc<Mutex<Option<String>>>,
    ) -> Result<App, &'static str> {
        let rs = cc
            .wgpu_render_state
            .as_ref()
            .ok_or("eframe started without its wgpu renderer")?;
        let info = rs.adapter.get_info();
        let adapter = format!("{} ({:?}, {:?})", info.name, info.device_type, info.backend);
        // 4× MSAA, except on a software adapter (lavapipe), where it costs
        // more than the frame budget allows; `--msaa` chooses.
        let samples = match opts.msaa {
            0 if info.device_type == wgpu::DeviceType::Cpu => 1,
            0 => crate::render::MSAA_SAMPLES,
            n => n,
        };
        let res = view3d::ViewResources::new(&rs.device, &rs.queue, rs.target_format, samples);
        rs.renderer.write().callback_resources.insert(res);
        let mut model = ViewerModel::new(session);
        // Previews are planned on their own thread: a slow plan never holds a frame.
        model.ctx.planner = super::preview::PreviewPlanner::spawn().ok();
        model.live = opts.live.clone().map(super::Live::new);
        model.log = log;
        model.recorder = super::Recorder::new(opts.record_dir.clone());
        if model.log.is_none() && opts.record.unwrap_or(model.live.is_some()) {
            model.set_recording(true);
        }
        if let Some(p) = program {
            model.editor.program = Some(p);
            if let Err(e) = model.start_replay() {
                model.editor.file.status = Some(e);
            }
        }
        model.view.orthographic = opts.orthographic;
        model.fit_camera(opts.camera);
        model.view.refit = Some(opts.camera);
        let bench_centre = model.ctx.session.target_m();
        #[cfg(feature = "gamepad")]
        let pad =
            opts.gamepad
                .clone()
                .and_then(|cfg| match crate::apps::gamepad::GilrsPad::new() {
                    Ok(p) => Some((p, crate::apps::gamepad::PadMapper::new(), cfg)),
                    Err(e) => {
                        eprintln!("gamepad: {e}; going on without it");
                        None
                    }
                });
        Ok(App {
            model,
            started: Instant::now(),
            last_frame: None,
            frame_ms: Vec::new(),
            plan_ms: Vec::new(),
            app_ms: Vec::new(),
            app_cpu_ms: Vec::new(),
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
            failure,
            #[cfg(feature = "gamepad")]
            pad,
        })
    }
}
