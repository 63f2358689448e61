//! The rehearsal drawn to PNG frames (and a video): the 3D view alone,
//! from the recorded session, with the headless renderer. The viewer's
//! `render_rehearsal_ui_frames` draws its whole window through the same
//! [`write_frames`].

use super::RehearseError;
use crate::draw::{Camera, CameraPreset, DrawScene};
use crate::inputs::Staged;
use crate::plant::{Session, SimSample};
use crate::render::{self, Headless, RenderError};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How to render a rehearsal.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameOptions {
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Frames per second of the animation (session seconds).
    pub fps: f64,
    /// Where the camera looks from (framing the robot and every move, fixed for the run).
    pub camera: CameraPreset,
    /// An orthographic projection (axis-aligned Front, Side and Top).
    pub orthographic: bool,
    /// The labels, legend, title and axes drawn on each frame.
    pub overlays: render::Overlays,
    /// Encode the frames with ffmpeg to this file.
    pub video: Option<PathBuf>,
    /// The run's budget (its cap on frames).
    pub budget: crate::inputs::Budget,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions {
            width: 1280,
            height: 720,
            fps: 30.0,
            camera: CameraPreset::Iso,
            orthographic: false,
            overlays: render::Overlays::default(),
            video: None,
            budget: crate::inputs::Budget::DEFAULT,
        }
    }
}

/// What [`render_rehearsal_frames`] did.
#[derive(Clone, Debug, Serialize)]
pub struct FramesInfo {
    /// Frames written.
    pub frames: usize,
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Frames per second of session time.
    pub fps: f64,
    /// The camera preset.
    pub camera: CameraPreset,
    /// Whether the projection was orthographic.
    pub orthographic: bool,
    /// The GPU adapter that drew them.
    pub adapter: render::AdapterDescription,
    /// Wall time to draw and write them, s.
    pub wall_s: f64,
    /// Frames drawn and written per wall second.
    pub frames_per_second: f64,
    /// The video, when one was encoded.
    pub video: Option<PathBuf>,
}

/// The recorded sample in force at `t` (the last at or before it).
pub fn sample_at(history: &std::collections::VecDeque<SimSample>, t_s: f64) -> Option<&SimSample> {
    let k = history.partition_point(|s| s.t_s <= t_s);
    history.get(k.saturating_sub(1))
}

/// Render `session`'s run, from 0 to its clock, to `dir/frame_00000.png` …
/// (one per `1/fps` s of session time) with the headless renderer, the 3D view
/// only: at each frame the plan in force then (its path, crawler and cables),
/// the simulated SU from the history and its trail. With `opts.video`, ffmpeg
/// encodes them. The viewer's `render_rehearsal_ui_frames` draws its whole window instead.
pub fn render_rehearsal_frames(
    session: &Session,
    opts: &FrameOptions,
    dir: &Path,
    outputs: &mut Staged,
) -> Result<FramesInfo, RehearseError> {
    let mut gpu = Headless::new(opts.width, opts.height)?;
    let adapter = gpu.adapter.clone();
    let layers = crate::draw::Layers {
        axes: opts.overlays.axes,
        shadows: opts.overlays.shadows,
        ..Default::default()
    };
    let build = |t: f64, trail: &[[f64; 3]]| {
        let active = session.active_at(t);
        DrawScene::build_with(
            &layers,
            session.scene(),
            &active.plan,
            active.plan_time_s(t),
            sample_at(session.history(), t),
            trail,
            None,
        )
    };
    let painter = render::TextPainter::new()?;
    let text_at = |t: f64| render::FrameText {
        title: opts.overlays.title.then(|| {
            let name = session
                .moves()
                .iter()
                .rev()
                .find(|m| m.t0_s <= t + 1e-9)
                .map_or("at rest", |m| m.name.as_str());
            format!("{name} · t = {t:.2} s")
        }),
        legend: if opts.overlays.legend {
            render::path_legend()
        } else {
            Vec::new()
        },
        labels: opts.overlays.labels,
    };
    // One camera for the whole rehearsal: the robot and every move, at 64
    // instants, so the shot does not wander from frame to frame.
    let end_s = session.time_s();
    let subject = (0..=64)
        .map(|k| build(end_s * k as f64 / 64.0, &[]).subject_bounds_m)
        .reduce(crate::draw::union_bounds)
        .unwrap_or(([-1.0; 3], [1.0; 3]));
    let aspect = opts.width as f32 / opts.height.max(1) as f32;
    let cam = Camera::for_shot(
        crate::draw::CameraShot::Preset(opts.camera),
        subject,
        aspect,
        opts.orthographic,
    );
    let mut trail: Vec<[f64; 3]> = Vec::new();
    write_frames(end_s, opts, (dir, outputs), adapter, |t| {
        if let Some(s) = sample_at(session.history(), t) {
            trail.push(s.su_m);
        }
        let ds = build(t, &trail);
        let mut rgba = gpu.render_rgba(&ds, &cam)?;
        painter.draw(&mut rgba, (opts.width, opts.height), &ds, &cam, &text_at(t));
        Ok(rgba)
    })
}

/// Frames `0 … end_s·fps` drawn by `draw(t)` (session time), written by
/// [`render::write_png_frames`] into `outputs`' staging folder for `dir`, then
/// `render.json` and, with `opts.video`, the video; all in place when the
/// caller commits `outputs`. More frames than the range of `flag.frames`
/// allow are refused before any is drawn.
pub fn write_frames(
    end_s: f64,
    opts: &FrameOptions,
    (dir, outputs): (&Path, &mut Staged),
    adapter: render::AdapterDescription,
    mut draw: impl FnMut(f64) -> Result<Vec<u8>, RenderError>,
) -> Result<FramesInfo, RehearseError> {
    let fps = render::check_fps(opts.fps)?;
    let count = (end_s * fps + 1e-9).floor() + 1.0;
    let frames = opts.budget.check_frames(
        "rehearse --frames",
        count,
        "lower --fps or shorten the program",
    )?;
    if let Some(video) = &opts.video {
        render::find_ffmpeg(video, dir)?;
    }
    let staging = outputs.folder(dir)?;
    let wall_s =
        render::write_png_frames(&staging, frames, fps, (opts.width, opts.height), |_, t| {
            draw(t)
        })?;
    let info = FramesInfo {
        frames,
        width: opts.width,
        height: opts.height,
        fps,
        camera: opts.camera,
        orthographic: opts.orthographic,
        adapter,
        wall_s,
        frames_per_second: frames as f64 / wall_s.max(1e-9),
        video: opts.video.clone(),
    };
    outputs.json(&dir.join("render.json"), &info)?;
    if let Some(video) = &opts.video {
        let tmp = outputs.reserve(video)?;
        render::encode_video(&staging, fps, &tmp)?;
    }
    Ok(info)
}
