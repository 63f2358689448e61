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
//! (`clip_from_world`, the light direction, the ambient term, the viewport).

use super::meshes::{mesh_vertices, Vertex, SHAPES};
use crate::draw::{Camera, DrawScene, MeshInstance};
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

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    light_dir: [f32; 4],
    ambient: [f32; 4],
    viewport: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Instance {
    world_from_local: [[f32; 4]; 4],
    color: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Segment {
    a: [f32; 4],
    b: [f32; 4],
    color: [f32; 4],
}

/// The samples per pixel of the colour and depth attachments.
pub const MSAA_SAMPLES: u32 = 4;
/// The colour format the renderer draws into (sRGB output).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// The depth attachment's format.
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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
    line_on_top: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<(wgpu::Buffer, u32)>,
    instances: wgpu::Buffer,
    segments: wgpu::Buffer,
}

fn buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage,
        mapped_at_creation: false,
    })
}

/// A vertex buffer of at least `need` bytes: `buf` itself, or a new one of the
/// next power of two.
fn grow(device: &wgpu::Device, buf: &mut wgpu::Buffer, need: u64, label: &str) {
    if buf.size() < need {
        *buf = buffer(
            device,
            label,
            need.next_power_of_two(),
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
    }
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

/// One pipeline shape for meshes and lines: the shader's `vs_entry` and
/// fs_main, depth-tested, `samples` per pixel, into the sRGB target; only the
/// vertex buffers differ.
fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    (label, source, vs_entry): (&str, &str, &str),
    buffers: &[Option<wgpu::VertexBufferLayout>],
    samples: u32,
) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let target = [Some(wgpu::ColorTargetState {
        format: COLOR_FORMAT,
        blend: Some(wgpu::BlendState::REPLACE),
        write_mask: wgpu::ColorWrites::ALL,
    })];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some(vs_entry),
            compilation_options: Default::default(),
            buffers,
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &target,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The mesh pipeline (per-vertex position and normal, per-instance transform
/// and colour) and the line pipeline (one instance per segment), each with
/// `vs_entry` (`vs_main`, or `vs_on_top` for the overlays).
fn pipelines(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    samples: u32,
    vs_entry: &str,
) -> (wgpu::RenderPipeline, wgpu::RenderPipeline) {
    let vertex_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    let instance_attrs = wgpu::vertex_attr_array![2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4];
    let mesh = pipeline(
        device,
        layout,
        (
            "mesh.wgsl",
            include_str!("../../shaders/mesh.wgsl"),
            vs_entry,
        ),
        &[
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &vertex_attrs,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Instance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &instance_attrs,
            }),
        ],
        samples,
    );
    let segment_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
    let line = pipeline(
        device,
        layout,
        (
            "line.wgsl",
            include_str!("../../shaders/line.wgsl"),
            vs_entry,
        ),
        &[Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Segment>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &segment_attrs,
        })],
        samples,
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

/// `meshes` grouped by shape (in [`SHAPES`] order) appended to `instances`,
/// with each shape's range of instances.
fn instances_by_shape(
    meshes: &[MeshInstance],
    instances: &mut Vec<Instance>,
) -> Vec<(usize, Range<u32>)> {
    let mut ranges = Vec::new();
    for (si, &shape) in SHAPES.iter().enumerate() {
        let start = instances.len() as u32;
        instances.extend(
            meshes
                .iter()
                .filter(|m| m.shape == shape)
                .map(|m| Instance {
                    world_from_local: m.world_from_local.to_cols_array_2d(),
                    color: m.color,
                }),
        );
        ranges.push((si, start..instances.len() as u32));
    }
    ranges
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
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("frame"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let (mesh_pipeline, line_pipeline) =
            pipelines(&device, &pipeline_layout, samples, "vs_main");
        let (mesh_on_top, line_on_top) = pipelines(&device, &pipeline_layout, samples, "vs_on_top");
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
            uniform,
            bind_group,
            meshes,
            instances,
            segments,
        }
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

    /// Draw `scene` seen by `camera` into `target`, and submit.
    pub fn render(&mut self, scene: &DrawScene, camera: &Camera, target: &TargetViews) {
        let aspect = target.width as f32 / target.height.max(1) as f32;
        let u = FrameUniform {
            clip_from_world: camera.clip_from_world(aspect).to_cols_array_2d(),
            light_dir: [0.35, -0.45, 0.82, 0.0],
            ambient: [0.35, 0.0, 0.0, 0.0],
            viewport: [target.width as f32, target.height as f32, 0.0, 0.0],
        };
        self.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        let ranges = self.upload(scene);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.draw(&mut encoder, scene.background, target, ranges);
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
            .map(|l| Segment {
                a: [l.a[0], l.a[1], l.a[2], l.width_px],
                b: [l.b[0], l.b[1], l.b[2], l.width_px],
                color: l.color,
            })
            .collect();
        let n_lines = scene.lines.len() as u32;
        let ranges = FrameRanges {
            meshes,
            lines: 0..n_lines,
            overlay_meshes,
            overlay_lines: n_lines..segments.len() as u32,
        };
        grow(
            &self.device,
            &mut self.instances,
            (instances.len() * std::mem::size_of::<Instance>()) as u64,
            "instances",
        );
        grow(
            &self.device,
            &mut self.segments,
            (segments.len() * std::mem::size_of::<Segment>()) as u64,
            "segments",
        );
        if !instances.is_empty() {
            self.queue
                .write_buffer(&self.instances, 0, bytemuck::cast_slice(&instances));
        }
        if !segments.is_empty() {
            self.queue
                .write_buffer(&self.segments, 0, bytemuck::cast_slice(&segments));
        }
        ranges
    }

    /// The frame's render pass: clear to `background`, the meshes by shape,
    /// the lines, then the overlays' meshes and lines in front.
    fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        background: [f32; 4],
        target: &TargetViews,
        ranges: FrameRanges,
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
        pass.set_vertex_buffer(1, self.instances.slice(..));
        for (meshes, lines, mesh_pipeline, line_pipeline) in [
            (
                &ranges.meshes,
                &ranges.lines,
                &self.mesh_pipeline,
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
