//! The wgpu renderer: long-lived pipelines and meshes, per-frame draw data.
//!
//! [`Renderer`] knows nothing of plans or simulations: it draws a
//! [`DrawScene`] (mesh instances and thick line segments in the world frame)
//! seen by a [`Camera`] into [`TargetViews`] (a 4× multisampled colour and depth
//! attachment, resolved into the caller's sRGB texture). The window and the
//! headless export share [`Renderer::render`]; [`Headless`] adds an off-screen
//! target and the read-back (rows padded to 256 bytes).
//!
//! Meshes are procedural (unit cube, cylinder, sphere, fan duct), uploaded once;
//! each frame uploads only the instance and segment arrays and one uniform block
//! (`clip_from_world`, the light direction, the ambient term, the viewport).

use crate::draw::{Camera, DrawScene, Shape};
use glam::Vec3;

/// Errors of the renderer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter to render with (found: {found}). On a machine without a GPU install Mesa's software Vulkan: `apt-get install -y mesa-vulkan-drivers`"
    )]
    NoAdapter { found: String },
    #[error("the GPU device could not be opened on {adapter}: {message}")]
    Device { adapter: String, message: String },
    #[error("reading the frame back failed: {0}")]
    Readback(String),
    #[error("size {width}×{height}: {rule}")]
    Size {
        width: u32,
        height: u32,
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
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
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
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn push_tri(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, c: Vec3, n: Vec3) {
    for p in [a, b, c] {
        out.push(Vertex {
            position: p.into(),
            normal: n.into(),
        });
    }
}

fn push_quad(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, c: Vec3, d: Vec3, n: Vec3) {
    push_tri(out, a, b, c, n);
    push_tri(out, a, c, d, n);
}

/// Triangles of a procedural mesh.
fn mesh_vertices(shape: Shape) -> Vec<Vertex> {
    let mut v = Vec::new();
    const SEG: usize = 32;
    let ring = |r: f32, z: f32, k: usize| {
        let a = k as f32 * std::f32::consts::TAU / SEG as f32;
        Vec3::new(r * a.cos(), r * a.sin(), z)
    };
    match shape {
        Shape::Box => {
            for axis in 0..3 {
                for sign in [-1.0f32, 1.0] {
                    let mut n = Vec3::ZERO;
                    n[axis] = sign;
                    let (u, w) = (
                        Vec3::from(match axis {
                            0 => [0.0, 1.0, 0.0],
                            1 => [0.0, 0.0, 1.0],
                            _ => [1.0, 0.0, 0.0],
                        }),
                        Vec3::from(match axis {
                            0 => [0.0, 0.0, 1.0],
                            1 => [1.0, 0.0, 0.0],
                            _ => [0.0, 1.0, 0.0],
                        }),
                    );
                    let c = n * 0.5;
                    push_quad(
                        &mut v,
                        c - u * 0.5 - w * 0.5,
                        c + u * 0.5 - w * 0.5,
                        c + u * 0.5 + w * 0.5,
                        c - u * 0.5 + w * 0.5,
                        n,
                    );
                }
            }
        }
        Shape::Cylinder => {
            for k in 0..SEG {
                let (a0, a1) = (ring(1.0, -0.5, k), ring(1.0, -0.5, k + 1));
                let (b0, b1) = (ring(1.0, 0.5, k), ring(1.0, 0.5, k + 1));
                let n = (ring(1.0, 0.0, k) + ring(1.0, 0.0, k + 1)).normalize();
                push_quad(&mut v, a0, a1, b1, b0, n);
                push_tri(&mut v, Vec3::new(0.0, 0.0, 0.5), b0, b1, Vec3::Z);
                push_tri(&mut v, Vec3::new(0.0, 0.0, -0.5), a1, a0, -Vec3::Z);
            }
        }
        Shape::Ring => {
            for k in 0..SEG {
                let n = (ring(1.0, 0.0, k) + ring(1.0, 0.0, k + 1)).normalize();
                push_quad(
                    &mut v,
                    ring(1.0, -0.5, k),
                    ring(1.0, -0.5, k + 1),
                    ring(1.0, 0.5, k + 1),
                    ring(1.0, 0.5, k),
                    n,
                );
                push_quad(
                    &mut v,
                    ring(0.8, 0.5, k),
                    ring(0.8, 0.5, k + 1),
                    ring(0.8, -0.5, k + 1),
                    ring(0.8, -0.5, k),
                    -n,
                );
                push_quad(
                    &mut v,
                    ring(0.8, 0.5, k),
                    ring(1.0, 0.5, k),
                    ring(1.0, 0.5, k + 1),
                    ring(0.8, 0.5, k + 1),
                    Vec3::Z,
                );
                push_quad(
                    &mut v,
                    ring(0.8, -0.5, k + 1),
                    ring(1.0, -0.5, k + 1),
                    ring(1.0, -0.5, k),
                    ring(0.8, -0.5, k),
                    -Vec3::Z,
                );
            }
        }
        Shape::Sphere => {
            const LAT: usize = 8;
            // Spheres are small here (anchors, the CC, the target): 8 × 16 facets.
            const LON: usize = 16;
            let p = |i: usize, k: usize| {
                let th = i as f32 * std::f32::consts::PI / LAT as f32;
                let ph = k as f32 * std::f32::consts::TAU / LON as f32;
                Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())
            };
            for i in 0..LAT {
                for k in 0..LON {
                    let (a, b, c, d) = (p(i, k), p(i + 1, k), p(i + 1, k + 1), p(i, k + 1));
                    for (x, y, z) in [(a, b, c), (a, c, d)] {
                        for q in [x, y, z] {
                            v.push(Vertex {
                                position: q.into(),
                                normal: q.into(),
                            });
                        }
                    }
                }
            }
        }
    }
    v
}

const SHAPES: [Shape; 4] = [Shape::Box, Shape::Cylinder, Shape::Sphere, Shape::Ring];

/// The views a frame is drawn into.
pub struct TargetViews<'a> {
    /// Multisampled colour attachment ([`MSAA_SAMPLES`], [`COLOR_FORMAT`]).
    pub msaa: &'a wgpu::TextureView,
    /// Multisampled depth attachment.
    pub depth: &'a wgpu::TextureView,
    /// Where the frame is resolved to ([`COLOR_FORMAT`], one sample).
    pub resolve: &'a wgpu::TextureView,
    pub width: u32,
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
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("frame"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let depth = |write: bool| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let target = [Some(wgpu::ColorTargetState {
            format: COLOR_FORMAT,
            blend: Some(wgpu::BlendState::REPLACE),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let mesh_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/mesh.wgsl").into()),
        });
        let line_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("line.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/line.wgsl").into()),
        });
        let vertex_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attrs = wgpu::vertex_attr_array![2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4];
        // One pipeline shape for both: the shader's vs_main/fs_main, depth-tested,
        // 4× multisampled, into the sRGB target; only the vertex buffers differ.
        let pipeline = |label: &str,
                        module: &wgpu::ShaderModule,
                        buffers: &[Option<wgpu::VertexBufferLayout>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(depth(true)),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &target,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let mesh_pipeline = pipeline(
            "mesh",
            &mesh_module,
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
        );
        let segment_attrs =
            wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
        let line_pipeline = pipeline(
            "line",
            &line_module,
            &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Segment>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &segment_attrs,
            })],
        );
        let meshes = SHAPES
            .iter()
            .map(|&s| {
                let v = mesh_vertices(s);
                let b = buffer(
                    &device,
                    "mesh",
                    (v.len() * std::mem::size_of::<Vertex>()) as u64,
                    wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                );
                queue.write_buffer(&b, 0, bytemuck::cast_slice(&v));
                (b, v.len() as u32)
            })
            .collect();
        let instances = buffer(
            &device,
            "instances",
            1 << 16,
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
        let segments = buffer(
            &device,
            "segments",
            1 << 16,
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
        Renderer {
            samples,
            device,
            queue,
            mesh_pipeline,
            line_pipeline,
            uniform,
            bind_group,
            meshes,
            instances,
            segments,
        }
    }

    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// Samples per pixel the attachments must have (1 or [`MSAA_SAMPLES`]).
    pub fn samples(&self) -> u32 {
        self.samples
    }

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
        // Instances grouped by shape.
        let mut instances = Vec::with_capacity(scene.meshes.len());
        let mut ranges = Vec::new();
        for (si, &shape) in SHAPES.iter().enumerate() {
            let start = instances.len() as u32;
            instances.extend(
                scene
                    .meshes
                    .iter()
                    .filter(|m| m.shape == shape)
                    .map(|m| Instance {
                        world_from_local: m.world_from_local.to_cols_array_2d(),
                        color: m.color,
                    }),
            );
            ranges.push((si, start..instances.len() as u32));
        }
        let segments: Vec<Segment> = scene
            .lines
            .iter()
            .map(|l| Segment {
                a: [l.a[0], l.a[1], l.a[2], l.width_px],
                b: [l.b[0], l.b[1], l.b[2], l.width_px],
                color: l.color,
            })
            .collect();
        let grow = |device: &wgpu::Device, buf: &mut wgpu::Buffer, need: u64, label: &str| {
            if buf.size() < need {
                *buf = buffer(
                    device,
                    label,
                    need.next_power_of_two(),
                    wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                );
            }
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
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        let multisampled = self.samples > 1;
        {
            let bg = scene.background;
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
                            a: 1.0,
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
            pass.set_pipeline(&self.mesh_pipeline);
            pass.set_vertex_buffer(1, self.instances.slice(..));
            for (si, range) in ranges {
                if range.is_empty() {
                    continue;
                }
                let (vb, n) = &self.meshes[si];
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw(0..*n, range);
            }
            if !segments.is_empty() {
                pass.set_pipeline(&self.line_pipeline);
                pass.set_vertex_buffer(0, self.segments.slice(..));
                pass.draw(0..6, 0..segments.len() as u32);
            }
        }
        self.queue.submit([encoder.finish()]);
    }
}

/// The adapter a frame was drawn on.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AdapterDescription {
    pub name: String,
    pub device_type: String,
    pub backend: String,
}

/// Open the first adapter wgpu offers, with no window (lavapipe on a machine
/// without a GPU): its device, queue and description.
pub fn open_device() -> Result<(wgpu::Device, wgpu::Queue, AdapterDescription), RenderError> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = match pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        ..Default::default()
    })) {
        Ok(a) => a,
        Err(_) => {
            let all = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
            let found: Vec<String> = all
                .iter()
                .map(|a| format!("{} ({:?})", a.get_info().name, a.get_info().backend))
                .collect();
            return Err(RenderError::NoAdapter {
                found: if found.is_empty() {
                    "none".into()
                } else {
                    found.join(", ")
                },
            });
        }
    };
    let info = adapter.get_info();
    let desc = AdapterDescription {
        name: info.name.clone(),
        device_type: format!("{:?}", info.device_type),
        backend: format!("{:?}", info.backend),
    };
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("acroboter"),
        required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
        ..Default::default()
    }))
    .map_err(|e| RenderError::Device {
        adapter: info.name.clone(),
        message: e.to_string(),
    })?;
    Ok((device, queue, desc))
}

/// Off-screen rendering with read-back to RGBA8 (sRGB) pixels.
pub struct Headless {
    pub renderer: Renderer,
    pub adapter: AdapterDescription,
    width: u32,
    height: u32,
    msaa: wgpu::TextureView,
    depth: wgpu::TextureView,
    resolve_tex: wgpu::Texture,
    resolve: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

impl Headless {
    /// Open the first adapter wgpu offers (lavapipe on a machine without a GPU).
    pub fn new(width: u32, height: u32) -> Result<Headless, RenderError> {
        if width == 0 || height == 0 || width > 8192 || height > 8192 {
            return Err(RenderError::Size {
                width,
                height,
                rule: "each side must be 1 … 8192 pixels".into(),
            });
        }
        let (device, queue, desc) = open_device()?;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let tex = |label: &str, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let msaa = tex(
            "msaa",
            COLOR_FORMAT,
            MSAA_SAMPLES,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&Default::default());
        let depth = tex(
            "depth",
            DEPTH_FORMAT,
            MSAA_SAMPLES,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&Default::default());
        let resolve_tex = tex(
            "resolve",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let resolve = resolve_tex.create_view(&Default::default());
        let padded_row = (width * 4).div_ceil(256) * 256;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Headless {
            renderer: Renderer::new(device, queue),
            adapter: desc,
            width,
            height,
            msaa,
            depth,
            resolve_tex,
            resolve,
            readback,
            padded_row,
        })
    }

    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Render and read back: `width × height` RGBA8 pixels (sRGB), rows top to bottom.
    pub fn render_rgba(
        &mut self,
        scene: &DrawScene,
        camera: &Camera,
    ) -> Result<Vec<u8>, RenderError> {
        let views = TargetViews {
            msaa: &self.msaa,
            depth: &self.depth,
            resolve: &self.resolve,
            width: self.width,
            height: self.height,
        };
        self.renderer.render(scene, camera, &views);
        read_back_rgba(
            self.renderer.device(),
            self.renderer.queue(),
            &self.resolve_tex,
            &self.readback,
            self.padded_row,
        )
    }
}

/// Copy `texture` (RGBA8, one sample) into `readback` (rows padded to
/// `padded_row` bytes, a multiple of 256), wait for it and return the pixels
/// unpadded, rows top to bottom.
pub fn read_back_rgba(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    readback: &wgpu::Buffer,
    padded_row: u32,
) -> Result<Vec<u8>, RenderError> {
    let (width, height) = (texture.width(), texture.height());
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("readback"),
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut out = Vec::with_capacity((width * height * 4) as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(format!("{e:?}")))?;
        for row in 0..height as usize {
            let start = row * padded_row as usize;
            out.extend_from_slice(&data[start..start + width as usize * 4]);
        }
    }
    readback.unmap();
    Ok(out)
}

/// Encode RGBA8 pixels as a PNG.
pub fn encode_png(
    rgba: &[u8],
    width: u32,
    height: u32,
    w: impl std::io::Write,
) -> Result<(), png::EncodingError> {
    let mut enc = png::Encoder::new(w, width, height);
    // Fast deflate with the Sub filter: frames are exported by the hundred.
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(png::FilterType::Sub);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgba)?;
    Ok(())
}
