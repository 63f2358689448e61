//! The viewer's whole window drawn off-screen: the same [`ViewerModel::ui`],
//! panels, plots and 3D view, rendered by egui_wgpu into a texture and read
//! back, with no display and no window (lavapipe where there is no GPU).
//!
//! Each [`OffscreenViewer::render`] runs one egui pass at the frame's size,
//! tessellates it, uploads egui's textures, lets the 3D view's paint callback
//! draw the scene ([`super::view3d::ViewResources`], as in the window), renders
//! egui's primitives into an `Rgba8Unorm` target (egui blends in gamma space, so
//! the bytes are sRGB as they stand) and copies the rows back with the
//! renderer's [`ReadBack`].

use super::view3d::ViewResources;
use super::ViewerModel;
use crate::apps::rehearse::{write_frames, FrameOptions, FramesInfo, RehearseError};
use crate::plant::Session;
use crate::render::{open_device, target_texture, AdapterDescription, ReadBack, RenderError};
use eframe::egui_wgpu;
use std::path::Path;

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// An off-screen window for a [`ViewerModel`].
pub struct OffscreenViewer {
    ctx: egui::Context,
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: egui_wgpu::Renderer,
    target: wgpu::Texture,
    view: wgpu::TextureView,
    readback: ReadBack,
    width: u32,
    height: u32,
    time_s: f64,
    /// The adapter it draws on.
    pub adapter: AdapterDescription,
}

impl OffscreenViewer {
    /// A `width × height` pixel window (one pixel per point).
    pub fn new(width: u32, height: u32) -> Result<OffscreenViewer, RenderError> {
        if !(200..=8192).contains(&width) || !(150..=8192).contains(&height) {
            return Err(RenderError::Size {
                width,
                height,
                rule: "the viewer needs 200 … 8192 pixels across and 150 … 8192 down".into(),
            });
        }
        let (device, queue, adapter) = open_device()?;
        let mut renderer = egui_wgpu::Renderer::new(&device, FORMAT, Default::default());
        let samples = if adapter.device_type == "Cpu" { 1 } else { 4 };
        renderer
            .callback_resources
            .insert(ViewResources::new(&device, &queue, FORMAT, samples));
        let target = target_texture(
            &device,
            "offscreen window",
            [width, height],
            FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            &[],
        );
        let view = target.create_view(&Default::default());
        let readback = ReadBack::new(&device, width, height);
        let ctx = egui::Context::default();
        ctx.set_visuals(egui::Visuals::dark());
        Ok(OffscreenViewer {
            ctx,
            device,
            queue,
            renderer,
            target,
            view,
            readback,
            width,
            height,
            time_s: 0.0,
            adapter,
        })
    }

    fn upload_textures(&mut self, delta: &egui::TexturesDelta) {
        for (id, deltas) in &delta.set {
            for d in deltas {
                self.renderer
                    .update_texture(&self.device, &self.queue, *id, d);
            }
        }
    }

    fn pass(&mut self, model: &mut ViewerModel, dt_s: f64) -> egui::FullOutput {
        self.time_s += dt_s;
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(self.width as f32, self.height as f32),
            )),
            time: Some(self.time_s),
            predicted_dt: dt_s as f32,
            ..Default::default()
        };
        self.ctx.run_ui(input, |ui| model.ui(ui))
    }

    /// Lay out and draw one frame of `model` (advancing it by `dt_s` unless it
    /// is paused or inspecting the past); RGBA8 sRGB pixels, rows top to bottom.
    pub fn render(&mut self, model: &mut ViewerModel, dt_s: f64) -> Result<Vec<u8>, RenderError> {
        if self.time_s == 0.0 {
            // egui lays panels out from the previous pass: settle them first.
            for _ in 0..2 {
                let mut o = self.pass(model, 0.0);
                self.upload_textures(&o.textures_delta);
                for id in &o.textures_delta.free {
                    self.renderer.free_texture(id);
                }
                o.textures_delta.clear();
            }
        }
        let mut out = self.pass(model, dt_s);
        let ppp = out.pixels_per_point;
        let jobs = self.ctx.tessellate(std::mem::take(&mut out.shapes), ppp);
        self.upload_textures(&out.textures_delta);
        self.draw(&jobs, ppp);
        for id in &out.textures_delta.free {
            self.renderer.free_texture(id);
        }
        out.textures_delta.clear();
        let mut rgba = self
            .readback
            .read_back_rgba(&self.device, &self.queue, &self.target)?;
        for px in rgba.chunks_mut(4) {
            px[3] = 255;
        }
        Ok(rgba)
    }

    /// Render egui's tessellated `jobs` (with the 3D view's paint callback)
    /// into the target, and submit.
    fn draw(&mut self, jobs: &[egui::ClippedPrimitive], pixels_per_point: f32) {
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.width, self.height],
            pixels_per_point,
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("offscreen window"),
            });
        let mut buffers =
            self.renderer
                .update_buffers(&self.device, &self.queue, &mut encoder, jobs, &screen);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("offscreen egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.renderer
                .render(&mut pass.forget_lifetime(), jobs, &screen);
        }
        buffers.push(encoder.finish());
        self.queue.submit(buffers);
    }
}

/// [`crate::apps::rehearse::render_rehearsal_frames`] with the viewer's whole window at each frame:
/// its panels, plots, timeline and 3D view as the operator sees them, paused
/// at the frame's instant of the recorded run (drawn off-screen by
/// [`OffscreenViewer`]).
pub fn render_rehearsal_ui_frames(
    session: Session,
    opts: &FrameOptions,
    dir: &Path,
    outputs: &mut crate::inputs::Staged,
) -> Result<FramesInfo, RehearseError> {
    let mut window = OffscreenViewer::new(opts.width, opts.height)?;
    let adapter = window.adapter.clone();
    let end_s = session.time_s();
    let mut model = super::ViewerModel::new(session);
    model.ctx.paused = true;
    model.ctx.scrub_t_s = Some(0.0);
    model.fit_camera(opts.camera);
    write_frames(end_s, opts, (dir, outputs), adapter, |t| {
        model.ctx.scrub_t_s = Some(t);
        model.ctx.target_m = model
            .ctx
            .session
            .active_at(t)
            .plan
            .path
            .segments
            .last()
            .map_or(model.ctx.target_m, |s| s.end_m);
        window.render(&mut model, 1.0 / opts.fps)
    })
}
