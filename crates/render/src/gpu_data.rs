//! What the renderer's passes share with the GPU: the pipeline shape, the frame's uniform
//! block, the instance and segment layouts, and the growable vertex buffers
//! (used by the main pass in `renderer.rs` and the shadow pass in
//! `shadow.rs`).

use super::meshes::{Vertex, SHAPES};
use acroboter_draw::{LineSegment, MeshInstance};
use std::ops::Range;

/// The colour format the renderer draws into (sRGB output).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The depth attachments' format (the frame's and the shadow map's).
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct FrameUniform {
    pub(super) clip_from_world: [[f32; 4]; 4],
    /// The shadow map's clip space from the world frame.
    pub(super) light_clip_from_world: [[f32; 4]; 4],
    /// Towards the key light, world frame; w: its strength (the share of the
    /// surface's colour it lights, facing it).
    pub(super) light_dir: [f32; 4],
    /// The hemisphere's colour from above (rgb, linear).
    pub(super) sky: [f32; 4],
    /// The hemisphere's colour from below (rgb, linear).
    pub(super) ground: [f32; 4],
    /// The filter's reach (u, v), the depth bias, shadows on (1) or off (0).
    pub(super) shadow: [f32; 4],
    /// Width, height (px), the lines' width scale, unused.
    pub(super) viewport: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Instance {
    world_from_local: [[f32; 4]; 4],
    color: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Segment {
    a: [f32; 4],
    b: [f32; 4],
    color: [f32; 4],
}

impl From<&LineSegment> for Segment {
    fn from(l: &LineSegment) -> Segment {
        Segment {
            a: [l.a[0], l.a[1], l.a[2], l.width_px],
            b: [l.b[0], l.b[1], l.b[2], l.width_px],
            color: l.color,
        }
    }
}

/// The vertex buffers' layouts of the two shaders (kept, so the pipelines of
/// every pass borrow the same attribute lists).
pub(super) struct VertexLayouts {
    vertex: [wgpu::VertexAttribute; 2],
    instance: [wgpu::VertexAttribute; 5],
    segment: [wgpu::VertexAttribute; 3],
}

impl VertexLayouts {
    pub(super) fn new() -> VertexLayouts {
        VertexLayouts {
            vertex: wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            instance: wgpu::vertex_attr_array![2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4],
            segment: wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4],
        }
    }

    /// The mesh shader's: per-vertex position and normal, per-instance
    /// transform and colour.
    pub(super) fn mesh(&self) -> [Option<wgpu::VertexBufferLayout<'_>>; 2] {
        [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &self.vertex,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Instance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &self.instance,
            }),
        ]
    }

    /// The line shader's: one instance per segment.
    pub(super) fn line(&self) -> [Option<wgpu::VertexBufferLayout<'_>>; 1] {
        [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Segment>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &self.segment,
        })]
    }
}

pub(super) fn buffer(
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

/// `data` written at the start of `buf`, grown first if too small.
pub(super) fn upload_vertices<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buf: &mut wgpu::Buffer,
    data: &[T],
    label: &str,
) {
    grow(device, buf, std::mem::size_of_val(data) as u64, label);
    if !data.is_empty() {
        queue.write_buffer(buf, 0, bytemuck::cast_slice(data));
    }
}

/// `meshes` grouped by shape (in [`SHAPES`] order) appended to `instances`,
/// with each shape's range of instances.
pub(super) fn instances_by_shape(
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
                .map(|m: &MeshInstance| Instance {
                    world_from_local: m.world_from_local.to_cols_array_2d(),
                    color: m.color,
                }),
        );
        ranges.push((si, start..instances.len() as u32));
    }
    ranges
}

/// One pipeline shape for meshes, lines and their shadows: the shader's
/// `vs_entry`, depth-tested with `bias`, `samples` per pixel; with `fs_entry`,
/// colour into the sRGB target, without, depth only (the shadow pass). Only
/// the vertex buffers differ.
pub(super) fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    (label, source, vs_entry, fs_entry): (&str, &str, &str, Option<&str>),
    buffers: &[Option<wgpu::VertexBufferLayout>],
    (samples, bias): (u32, wgpu::DepthBiasState),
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
            bias,
        }),
        multisample: wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        },
        fragment: fs_entry.map(|fs_entry| wgpu::FragmentState {
            module: &module,
            entry_point: Some(fs_entry),
            compilation_options: Default::default(),
            targets: &target,
        }),
        multiview_mask: None,
        cache: None,
    })
}
