//! The wgpu renderer: long-lived pipelines and meshes, per-frame draw data.
//!
//! [`Renderer`] knows nothing of plans or simulations: it draws a
//! [`DrawScene`] (mesh instances and thick line segments in the world frame)
//! seen by a [`Camera`] into [`TargetViews`] (a 4× multisampled colour and depth
//! attachment, resolved into the caller's sRGB texture). The window and the
//! headless export share [`Renderer::render`]; [`super::Headless`] adds an
//! off-screen target and the read-back.
//!
//! Meshes are procedural (`meshes.rs`), uploaded once; each frame uploads
//! only the instance and segment arrays and one uniform block
//! (`clip_from_world`, the light's matrix and direction, the hemisphere's sky
//! and ground, the shadow parameters, the viewport). Before the main pass the
//! key light's shadow map is drawn (`shadow.rs`) when the scene's
//! [`acroboter_draw::Layers::shadows`] is on; the mesh shader reads it with
//! percentage-closer filtering, and a hemisphere term (sky above, ground
//! below) lights what the key light does not reach.

use super::gpu_data::{
    buffer, instances_by_shape, pipeline, upload_vertices, FrameUniform, Segment, VertexLayouts,
};
use super::meshes::{mesh_vertices, Vertex, SHAPES};
use super::shadow::{light_block, light_fit, sample_layout, shadow_params, ShadowMap};
use acroboter_draw::{Camera, DrawScene};
use std::ops::Range;

/// Errors of the renderer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// wgpu offered no adapter; `found` lists those it enumerated.
    #[error(
        "no GPU adapter to render with (found: {found}). On a machine without a GPU install Mesa's software Vulkan: `apt-get install -y mesa-vulkan-drivers`"
    )]
    NoAdapter {
        /// The adapters seen, `name (backend)`, comma-separated, or `none`.
        found: String,
    },
    /// The adapter refused to open a device.
    #[error("the GPU device could not be opened on {adapter}: {message}")]
    Device {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        message: String,
    },
    /// Copying the frame back to the CPU failed.
    #[error("reading the frame back failed: {0}")]
    Readback(String),
    /// The frames' text could not be drawn (the bundled font).
    #[error("the frames' text: {0}")]
    Text(String),
    /// A frame size outside what the caller allows.
    #[error("size {width}×{height}: {rule}")]
    Size {
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
        /// The allowed sizes, in words.
        rule: String,
    },
}

/// The hemisphere light's colour from above (linear RGB, the share of the
/// surface's colour it lights).
const SKY: [f32; 4] = [0.43, 0.45, 0.50, 0.0];
/// The key light's strength (the share of the surface's colour it lights,
/// facing it).
const KEY_STRENGTH: f32 = 0.6;
/// The hemisphere light's colour from below (the floor's bounce).
const GROUND: [f32; 4] = [0.30, 0.28, 0.26, 0.0];

/// The samples per pixel of the colour and depth attachments.
pub const MSAA_SAMPLES: u32 = 4;
pub use super::gpu_data::COLOR_FORMAT;
pub(crate) use super::gpu_data::DEPTH_FORMAT;

/// The views a frame is drawn into.
pub struct TargetViews<'a> {
    /// Multisampled colour attachment ([`MSAA_SAMPLES`], [`COLOR_FORMAT`]).
    pub msaa: &'a wgpu::TextureView,
    /// Multisampled depth attachment.
    pub depth: &'a wgpu::TextureView,
    /// Where the frame is resolved to ([`COLOR_FORMAT`], one sample).
    pub resolve: &'a wgpu::TextureView,
    /// The attachments' width, pixels.
    pub width: u32,
    /// The attachments' height, pixels.
    pub height: u32,
}

/// Long-lived GPU objects: pipelines, meshes, the uniform block, growable buffers.
pub struct Renderer {
    /// Samples per pixel of the attachments the pipelines draw into (1 or 4).
    samples: u32,
    device: wgpu::Device,
    queue: wgpu::Queue,
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    /// The same two, in front of everything (the scene's overlay lists).
    mesh_on_top: wgpu::RenderPipeline,
    /// The mesh pipeline that samples the shadow map (when the frame has one).
    mesh_shadowed: wgpu::RenderPipeline,
    line_on_top: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<(wgpu::Buffer, u32)>,
    instances: wgpu::Buffer,
    segments: wgpu::Buffer,
    /// The key light's shadow map.
    shadow: ShadowMap,
    /// Shadow passes drawn so far (a frame whose casters and light did not
    /// change keeps the map and draws none).
    shadow_passes: u64,
}

/// The frame's bind group: one uniform block seen by both shader stages.
fn frame_bind_group(
    device: &wgpu::Device,
    uniform: &wgpu::Buffer,
) -> (wgpu::BindGroupLayout, wgpu::BindGroup) {
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("frame"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("frame"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    (layout, bind_group)
}

/// The mesh pipeline (per-vertex position and normal, per-instance transform
/// and colour) and the line pipeline (one instance per segment), each with
/// `vs_entry` (`vs_main`, or `vs_on_top` for the overlays) and the mesh
/// shader's `mesh_fs` (`fs_main`, or `fs_shadowed` that samples the shadow
/// map: a separate entry, since a software rasteriser pays for the filter's
/// code wherever it is compiled in, taken or not).
fn pipelines(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    samples: u32,
    (vs_entry, mesh_fs): (&str, &str),
) -> (wgpu::RenderPipeline, wgpu::RenderPipeline) {
    let layouts = VertexLayouts::new();
    let mesh = pipeline(
        device,
        layout,
        (
            "mesh.wgsl",
            include_str!("../../../shaders/mesh.wgsl"),
            vs_entry,
            Some(mesh_fs),
        ),
        &layouts.mesh(),
        (samples, wgpu::DepthBiasState::default()),
    );
    let line = pipeline(
        device,
        layout,
        (
            "line.wgsl",
            include_str!("../../../shaders/line.wgsl"),
            vs_entry,
            Some("fs_main"),
        ),
        &layouts.line(),
        (samples, wgpu::DepthBiasState::default()),
    );
    (mesh, line)
}

/// Every shape's mesh in a vertex buffer, in [`SHAPES`] order, with its vertex count.
fn upload_meshes(device: &wgpu::Device, queue: &wgpu::Queue) -> Vec<(wgpu::Buffer, u32)> {
    SHAPES
        .iter()
        .map(|&s| {
            let v = mesh_vertices(s);
            let b = buffer(
                device,
                "mesh",
                (v.len() * std::mem::size_of::<Vertex>()) as u64,
                wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            );
            queue.write_buffer(&b, 0, bytemuck::cast_slice(&v));
            (b, v.len() as u32)
        })
        .collect()
}

/// What one frame draws: each shape's range of instances and the range of
/// segments, for the scene and for its overlays.
struct FrameRanges {
    meshes: Vec<(usize, Range<u32>)>,
    lines: Range<u32>,
    overlay_meshes: Vec<(usize, Range<u32>)>,
    overlay_lines: Range<u32>,
}

impl Renderer {
    /// A renderer drawing [`MSAA_SAMPLES`] samples per pixel.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue) -> Renderer {
        Renderer::with_samples(device, queue, MSAA_SAMPLES)
    }

    /// A renderer drawing `samples` per pixel (1: no multisampling; then
    /// [`TargetViews::msaa`] is not used and the frame is drawn straight into
    /// `resolve`). Samples other than 1 are rounded to [`MSAA_SAMPLES`].
    pub fn with_samples(device: wgpu::Device, queue: wgpu::Queue, samples: u32) -> Renderer {
        let samples = if samples <= 1 { 1 } else { MSAA_SAMPLES };
        let uniform = buffer(
            &device,
            "frame uniform",
            std::mem::size_of::<FrameUniform>() as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let (layout, bind_group) = frame_bind_group(&device, &uniform);
        let shadow_layout = sample_layout(&device);
        let shadow = ShadowMap::new(&device, &layout, &shadow_layout, &VertexLayouts::new());
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("frame"),
            bind_group_layouts: &[Some(&layout), Some(&shadow_layout)],
            immediate_size: 0,
        });
        let (mesh_pipeline, line_pipeline) =
            pipelines(&device, &pipeline_layout, samples, ("vs_main", "fs_main"));
        let (mesh_on_top, line_on_top) =
            pipelines(&device, &pipeline_layout, samples, ("vs_on_top", "fs_main"));
        let (mesh_shadowed, _) = pipelines(
            &device,
            &pipeline_layout,
            samples,
            ("vs_main", "fs_shadowed"),
        );
        let meshes = upload_meshes(&device, &queue);
        let vertex = wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST;
        let instances = buffer(&device, "instances", 1 << 16, vertex);
        let segments = buffer(&device, "segments", 1 << 16, vertex);
        Renderer {
            samples,
            device,
            queue,
            mesh_pipeline,
            line_pipeline,
            mesh_on_top,
            line_on_top,
            mesh_shadowed,
            uniform,
            bind_group,
            meshes,
            instances,
            segments,
            shadow,
            shadow_passes: 0,
        }
    }

    /// How many times the shadow map has been drawn: once per frame whose
    /// casters or light differ from the map's (for tests and statistics).
    pub fn shadow_passes(&self) -> u64 {
        self.shadow_passes
    }

    /// The device the renderer's objects live on.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// Samples per pixel the attachments must have (1 or [`MSAA_SAMPLES`]).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The queue the renderer submits to.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Draw `scene` seen by `camera` into `target`, and submit: the key
    /// light's shadow map first (when the scene's layers show shadows, and
    /// the map does not already hold these casters under this light), then
    /// the frame.
    pub fn render(&mut self, scene: &DrawScene, camera: &Camera, target: &TargetViews) {
        let aspect = target.width as f32 / target.height.max(1) as f32;
        let fit = if scene.layers.shadows {
            light_fit(scene)
        } else {
            None
        };
        let l = super::shadow::KEY_LIGHT_DIR;
        let u = FrameUniform {
            clip_from_world: camera.clip_from_world(aspect).to_cols_array_2d(),
            light_clip_from_world: fit
                .map_or(glam::Mat4::IDENTITY, |f| f.clip_from_world)
                .to_cols_array_2d(),
            light_dir: [l[0], l[1], l[2], KEY_STRENGTH],
            sky: SKY,
            ground: GROUND,
            shadow: shadow_params(fit.as_ref()),
            viewport: [target.width as f32, target.height as f32, 1.0, 0.0],
        };
        self.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        let ranges = self.upload(scene);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        if let Some(f) = &fit {
            let drew = self.shadow.pass(
                &self.device,
                &self.queue,
                &mut encoder,
                (scene, light_block(f, u)),
                &self.meshes,
            );
            self.shadow_passes += u64::from(drew);
        }
        self.draw(
            &mut encoder,
            scene.background,
            target,
            ranges,
            fit.is_some(),
        );
        self.queue.submit([encoder.finish()]);
    }

    /// Upload the frame's instances and segments, the scene's then its
    /// overlays' (growing the buffers as needed).
    fn upload(&mut self, scene: &DrawScene) -> FrameRanges {
        let mut instances = Vec::with_capacity(scene.meshes.len() + scene.overlay_meshes.len());
        let meshes = instances_by_shape(&scene.meshes, &mut instances);
        let overlay_meshes = instances_by_shape(&scene.overlay_meshes, &mut instances);
        let segments: Vec<Segment> = scene
            .lines
            .iter()
            .chain(&scene.overlay_lines)
            .map(Segment::from)
            .collect();
        let n_lines = scene.lines.len() as u32;
        let ranges = FrameRanges {
            meshes,
            lines: 0..n_lines,
            overlay_meshes,
            overlay_lines: n_lines..segments.len() as u32,
        };
        upload_vertices(
            &self.device,
            &self.queue,
            &mut self.instances,
            &instances,
            "instances",
        );
        upload_vertices(
            &self.device,
            &self.queue,
            &mut self.segments,
            &segments,
            "segments",
        );
        ranges
    }

    /// The frame's render pass: clear to `background`, the meshes by shape
    /// (sampling the shadow map when `shadowed`), the lines, then the
    /// overlays' meshes and lines in front.
    fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        background: [f32; 4],
        target: &TargetViews,
        ranges: FrameRanges,
        shadowed: bool,
    ) {
        let multisampled = self.samples > 1;
        let bg = background;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: if multisampled {
                    target.msaa
                } else {
                    target.resolve
                },
                depth_slice: None,
                resolve_target: multisampled.then_some(target.resolve),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: bg[0] as f64,
                        g: bg[1] as f64,
                        b: bg[2] as f64,
                        // 0 for a transparent still: alpha 0 where nothing is drawn.
                        a: bg[3].clamp(0.0, 1.0) as f64,
                    }),
                    store: if multisampled {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_bind_group(1, &self.shadow.sample_group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        for (meshes, lines, mesh_pipeline, line_pipeline) in [
            (
                &ranges.meshes,
                &ranges.lines,
                if shadowed {
                    &self.mesh_shadowed
                } else {
                    &self.mesh_pipeline
                },
                &self.line_pipeline,
            ),
            (
                &ranges.overlay_meshes,
                &ranges.overlay_lines,
                &self.mesh_on_top,
                &self.line_on_top,
            ),
        ] {
            pass.set_pipeline(mesh_pipeline);
            for (si, range) in meshes {
                if range.is_empty() {
                    continue;
                }
                let (vb, n) = &self.meshes[*si];
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw(0..*n, range.clone());
            }
            if !lines.is_empty() {
                pass.set_pipeline(line_pipeline);
                pass.set_vertex_buffer(0, self.segments.slice(..));
                pass.draw(0..6, lines.clone());
            }
        }
    }
}
