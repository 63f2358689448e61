//! `acroboter render`: plan a move (and simulate it), draw it off-screen to
//! PNG frames, `render.json` and, optionally, a video; or one still
//! (`--still T`, any size up to 8192 px a side, `--transparent` for alpha 0
//! where nothing is drawn, the scene, move and time in the PNG's text).
//!
//! The camera is fixed for the whole run: a preset frames the robot and its
//! move over every frame (the union of each instant's subject), so the shot
//! does not wander; `--camera eye=…;target=…;fov=…` gives the same shot
//! across runs.

use super::args::{kind, ranged, ranged_count, smoothness, BudgetArgs, SceneSource};
use super::MoveSource;
use crate::draw::{union_bounds, Camera, CameraShot, DrawScene};
use crate::inputs::{Model, PlantKind, Staged};
use crate::planning::{self, DurationOverride, PlanOptions};
use crate::plant::{self, Disturbance, SimOptions};
use crate::render::{self, Headless};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `--camera`: a preset or a fixed shot.
fn camera_shot(text: &str) -> Result<CameraShot, String> {
    text.parse()
}

/// The simulated state at `t` (the sample at or after it, the last after the end).
fn state_at(run: Option<&plant::SimRun>, t: f64) -> Option<plant::SimSample> {
    run.and_then(|r| {
        let k = r.samples.partition_point(|s| s.t_s < t);
        r.samples
            .get(k.min(r.samples.len().saturating_sub(1)))
            .copied()
    })
}

/// `acroboter render`'s arguments.
#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    source: SceneSource,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    moves: MoveSource,
    /// Every segment this long, s.
    #[arg(long, value_name = "S", value_parser = ranged("move.duration_s"), allow_negative_numbers = true)]
    segment_duration: Option<f64>,
    /// Smoothness order k of the plan.
    #[arg(long, value_name = "K", value_parser = smoothness)]
    smoothness: Option<usize>,
    /// The model the plan is made with (default: the plant's own, else spatial).
    #[arg(long, value_parser = kind::<Model>())]
    plan_model: Option<Model>,
    /// Draw the simulated response of this plant (default: the plan itself).
    #[arg(long, value_parser = kind::<PlantKind>())]
    plant: Option<PlantKind>,
    /// Run the fan stabiliser in the simulation.
    #[arg(long)]
    stabilise: bool,
    /// A push on the SU, as for `simulate` (repeatable).
    #[arg(long, value_name = "SPEC")]
    disturb: Vec<String>,
    /// Folder for frame_00000.png … and render.json (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = crate::render::parse_size)]
    size: (u32, u32),
    /// Frames per second of the animation.
    #[arg(long, default_value_t = 30.0, value_parser = ranged("flag.fps"), allow_negative_numbers = true)]
    fps: f64,
    /// Camera: a preset (iso, top, front, side), framing the robot and the
    /// move, or a fixed shot `eye=X,Y,Z;target=X,Y,Z[;fov=DEG]` (m, degrees).
    #[arg(long, value_parser = camera_shot, default_value = "iso")]
    camera: CameraShot,
    /// An orthographic projection, the presets axis-aligned.
    #[arg(long)]
    ortho: bool,
    /// Draw one still at this time of the move, s, into --out FILE.png.
    #[arg(long, value_name = "T", value_parser = ranged("flag.duration_s"), allow_negative_numbers = true, conflicts_with_all = ["frames", "duration", "video"])]
    still: Option<f64>,
    /// A transparent background: alpha 0 where nothing is drawn (RGBA PNG).
    #[arg(long)]
    transparent: bool,
    /// Overlays to leave out, comma-separated: labels, legend, title, axes,
    /// shadows.
    #[arg(long, value_name = "LIST", value_parser = render::hidden_overlays, default_value = "")]
    hide: render::Overlays,
    /// Number of frames (default: the whole move at --fps).
    #[arg(long, value_name = "N", conflicts_with = "duration", value_parser = ranged_count("flag.frames"), allow_negative_numbers = true)]
    frames: Option<usize>,
    /// Seconds of the move to render (default: the whole move).
    #[arg(long, value_name = "S", value_parser = ranged("flag.duration_s"), allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Also encode the frames as a video with ffmpeg (when it is on the PATH).
    #[arg(long, value_name = "FILE.mp4")]
    video: Option<PathBuf>,
}

/// Plan, simulate, draw every frame, write `render.json`, encode the video.
pub fn run(a: RenderArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let moves = a.moves.load()?;
    let (w, h) = a.size;
    let fps = render::check_fps(a.fps)?;
    let model = a
        .plan_model
        .unwrap_or(a.plant.map_or(Model::Spatial, PlantKind::own_model));
    let mut opts = PlanOptions::new(model);
    opts.smoothness = a.smoothness;
    opts.durations = a.segment_duration.map(DurationOverride::Seconds);
    let budget = a.budget.budget();
    opts.budget = budget;
    let plan = planning::plan(&scene, &moves, &opts)?;
    let run = match a.plant {
        Some(p) => {
            let mut so = SimOptions::new(&scene, p);
            so.budget = budget;
            so.stabilise = a.stabilise;
            so.disturbances = a
                .disturb
                .iter()
                .map(|d| Disturbance::parse(d))
                .collect::<Result<_, _>>()?;
            Some(plant::simulate(&scene, &plan, &so)?)
        }
        None => None,
    };
    let length_s = match a.duration {
        Some(d) => d,
        None => run
            .as_ref()
            .map_or(plan.stats.duration_s, |r| r.metrics.simulated_s),
    };
    let count = a
        .frames
        .map_or((length_s * fps).floor() + 1.0, |n| n as f64);
    let frames = budget
        .check_frames("render", count, "lower --duration, --frames or --fps")?
        .max(1);
    budget.check_frame_size("render", (w, h), "lower --size")?;
    if let Some(video) = &a.video {
        render::find_ffmpeg(video, &a.out)?;
    }
    if a.ortho && matches!(a.camera, CameraShot::Fixed { .. }) {
        anyhow::bail!(
            "--ortho with --camera {}: a fixed shot is perspective; --ortho applies to the presets",
            a.camera
        );
    }
    let mut gpu = Headless::new(w, h)?;
    // One camera for the whole run: the robot and the move at every instant.
    let instants = 48;
    let span_s = a.still.unwrap_or(length_s);
    let subject = (0..=instants)
        .map(|k| span_s * k as f64 / instants as f64)
        .map(|t| {
            DrawScene::build(&scene, &plan, t, state_at(run.as_ref(), t).as_ref(), &[])
                .subject_bounds_m
        })
        .reduce(union_bounds)
        .unwrap_or(([-1.0; 3], [1.0; 3]));
    let cam = Camera::for_shot(a.camera, subject, w as f32 / h.max(1) as f32, a.ortho);
    let layers = crate::draw::Layers {
        axes: a.hide.axes,
        shadows: a.hide.shadows,
        ..Default::default()
    };
    let draw = |t: f64, trail: &[[f64; 3]]| {
        let mut ds = DrawScene::build_with(
            &layers,
            &scene,
            &plan,
            t,
            state_at(run.as_ref(), t).as_ref(),
            trail,
            None,
        );
        if a.transparent {
            ds.background[3] = 0.0;
        }
        ds
    };
    let painter = render::TextPainter::new()?;
    let text_at = |t: f64| render::FrameText {
        title: a
            .hide
            .title
            .then(|| format!("{} · t = {t:.2} s", moves.name)),
        legend: if a.hide.legend {
            render::path_legend()
        } else {
            Vec::new()
        },
        labels: a.hide.labels,
    };
    let mut frame = |t: f64, trail: &[[f64; 3]]| {
        let ds = draw(t, trail);
        let mut rgba = gpu.render_rgba(&ds, &cam)?;
        painter.draw(&mut rgba, (w, h), &ds, &cam, &text_at(t));
        Ok::<_, render::RenderError>(rgba)
    };
    if let Some(t) = a.still {
        let trail: Vec<[f64; 3]> = run.as_ref().map_or_else(Vec::new, |r| {
            r.samples
                .iter()
                .take_while(|s| s.t_s <= t)
                .map(|s| s.su_m)
                .collect()
        });
        let rgba = frame(t, &trail)?;
        let text = [
            (
                "Software",
                format!("acroboter {}", env!("CARGO_PKG_VERSION")),
            ),
            ("Title", format!("{} at t = {t:.3} s", moves.name)),
            (
                "Description",
                format!(
                    "scene `{}`, plant {}, plan model {}, camera {}{}{}",
                    scene.name,
                    a.plant
                        .map_or("none (the plan)".to_string(), |p| p.to_string()),
                    model.name(),
                    a.camera,
                    if a.ortho { " (orthographic)" } else { "" },
                    match a.camera {
                        // The preset's shot as `--camera` takes it, to reuse or adjust.
                        CameraShot::Preset(_) if !a.ortho => {
                            let (e, c) = (cam.eye(), cam.target);
                            format!(
                                " (--camera \"eye={:.3},{:.3},{:.3};target={:.3},{:.3},{:.3};fov={:.1}\")",
                                e.x, e.y, e.z, c.x, c.y, c.z, cam.fov_y_rad.to_degrees()
                            )
                        }
                        _ => String::new(),
                    }
                ),
            ),
        ];
        crate::inputs::write_atomic(&a.out, |f| {
            render::encode_png_with_text(&rgba, w, h, &text, f).map_err(std::io::Error::other)
        })
        .map_err(|e| anyhow::anyhow!("--out {}: {e}", a.out.display()))?;
        sayln!(
            "render: a still {w}×{h} at t = {t:.3} s to {} on {} ({})",
            a.out.display(),
            gpu.adapter.name,
            gpu.adapter.device_type
        );
        return Ok(ExitCode::SUCCESS);
    }
    let mut trail: Vec<[f64; 3]> = Vec::new();
    // Frames, render.json and the video go in place together at the end.
    let mut outputs = Staged::new();
    let staging = outputs.folder(&a.out)?;
    let wall_s = render::write_png_frames(&staging, frames, fps, (w, h), |_, t| {
        if let Some(s) = state_at(run.as_ref(), t) {
            trail.push(s.su_m);
        }
        frame(t, &trail)
    })?;
    let info = serde_json::json!({
        "frames": frames,
        "width": w,
        "height": h,
        "fps_animation": fps,
        "camera": a.camera.to_string(),
        "orthographic": a.ortho,
        "transparent": a.transparent,
        "overlays": a.hide,
        "adapter": gpu.adapter,
        "msaa_samples": render::MSAA_SAMPLES,
        "wall_s": wall_s,
        "frames_per_second": frames as f64 / wall_s,
        "plant": a.plant,
        "plan_model": model.name(),
    });
    outputs.json(&a.out.join("render.json"), &info)?;
    if let Some(video) = &a.video {
        let tmp = outputs.reserve(video)?;
        render::encode_video(&staging, fps, &tmp)?;
    }
    outputs.commit()?;
    sayln!(
        "render: {frames} frames {w}×{h} to {} on {} ({}), {:.1} frames/s",
        a.out.display(),
        gpu.adapter.name,
        gpu.adapter.device_type,
        frames as f64 / wall_s
    );
    if let Some(video) = &a.video {
        sayln!("  video: {}", video.display());
    }
    Ok(ExitCode::SUCCESS)
}
