//! The key light's shadow map: a depth pass from the light, sampled with
//! percentage-closer filtering by the mesh shader.
//!
//! How it works: each frame [`light_fit`] fits an orthographic box, seen along
//! the key light, round the scene's shadow casters (the robot and the
//! obstacles, [`acroboter_draw::MeshInstance::casts_shadow`]) and where their
//! shadows fall on the floor, so the map's [`SHADOW_MAP_PX`] texels cover
//! only what can be shadowed (a few millimetres a texel for the default
//! scene). [`ShadowMap::pass`] draws the casters' depth into the map (meshes
//! and the cables, the cables at least [`CABLE_SHADOW_M`] wide); the main
//! pass reads it through a comparison sampler in bind group 1, one filtered
//! comparison of 2×2 texels a fragment (soft edges about a texel wide; on
//! lavapipe nine such taps cost 20 ms a 1280×720 frame, four 10 ms, one
//! nothing measurable), in its own pipeline (`fs_shadowed`: a software
//! rasteriser pays for the filter's code wherever it is compiled in, taken
//! or not). Outside the
//! box a fragment is lit. The same scene gives the same map, texel for texel:
//! nothing here depends on time or on the previous frame. So a frame whose
//! casters and light are the previous frame's (the viewer at rest while the
//! camera orbits) keeps the map and skips the pass.

use super::gpu_data::pipeline;
use super::meshes::SHAPES;
use acroboter_draw::{DrawScene, MeshInstance};
use glam::{Mat4, Vec3, Vec4};
use std::ops::Range;

/// The shadow map's side, texels.
pub const SHADOW_MAP_PX: u32 = 1024;
/// The key light's direction, towards the light, world frame (unit after
/// normalising): high above, in front and to the left of the front view, so
/// shadows fall near what casts them and, from the iso view, beside it.
pub const KEY_LIGHT_DIR: [f32; 3] = [-0.17, -0.36, 0.92];
/// The width a cable's shadow has at least, m.
pub const CABLE_SHADOW_M: f32 = 0.008;
/// A margin round the light's box (room for the filter's reach at its edge), m.
pub const PENUMBRA_M: f32 = 0.012;

/// How the light sees the casters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightFit {
    /// The light's clip space from the world frame (orthographic, depth 0…1).
    pub clip_from_world: Mat4,
    /// The box's width and height across the light, m.
    pub extent_m: [f32; 2],
    /// The box's depth along the light, m.
    pub depth_m: f32,
}

/// Where `p` lands on the plane `z = floor_z` along the light `l` (towards
/// the light, `l.z > 0`).
fn on_floor(p: Vec3, l: Vec3, floor_z: f32) -> Vec3 {
    p - l * ((p.z - floor_z) / l.z)
}

/// The eight corners of a mesh instance's local box (every shape fits in
/// ±1), world frame.
fn corners(m: &MeshInstance) -> impl Iterator<Item = Vec3> + '_ {
    (0..8).map(move |k| {
        let c = Vec3::new(
            if k & 1 == 0 { -1.0 } else { 1.0 },
            if k & 2 == 0 { -1.0 } else { 1.0 },
            if k & 4 == 0 { -1.0 } else { 1.0 },
        );
        m.world_from_local.transform_point3(c)
    })
}

/// The light's box round `scene`'s casters and their shadows on the floor,
/// or `None` when nothing casts.
pub fn light_fit(scene: &DrawScene) -> Option<LightFit> {
    let l = Vec3::from(KEY_LIGHT_DIR).normalize();
    let floor_z = scene.bounds_m.0[2];
    let mut pts: Vec<Vec3> = scene
        .meshes
        .iter()
        .filter(|m| m.casts_shadow)
        .flat_map(corners)
        .chain(
            scene
                .lines
                .iter()
                .filter(|s| s.casts_shadow)
                .flat_map(|s| [Vec3::from(s.a), Vec3::from(s.b)]),
        )
        .filter(|p| p.is_finite())
        .collect();
    if pts.is_empty() {
        return None;
    }
    let shadows: Vec<Vec3> = pts.iter().map(|&p| on_floor(p, l, floor_z)).collect();
    pts.extend(shadows);
    let centre = pts.iter().fold(Vec3::ZERO, |a, &p| a + p) / pts.len() as f32;
    let radius = pts
        .iter()
        .map(|p| (*p - centre).length())
        .fold(0.0, f32::max);
    let eye = centre + l * (radius + 1.0);
    let view = glam::camera::rh::view::look_at_mat4(eye, centre, Vec3::Y);
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in &pts {
        let v = view.transform_point3(*p);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    // A margin of the filter's reach and a cable's width round the box.
    let m = PENUMBRA_M * 2.0 + CABLE_SHADOW_M;
    let proj = glam::camera::rh::proj::directx::orthographic(
        lo.x - m,
        hi.x + m,
        lo.y - m,
        hi.y + m,
        -hi.z - 0.05,
        -lo.z + 0.05,
    );
    Some(LightFit {
        clip_from_world: proj * view,
        extent_m: [hi.x - lo.x + 2.0 * m, hi.y - lo.y + 2.0 * m],
        depth_m: hi.z - lo.z + 0.1,
    })
}

/// The shadow pass's depth bias, against acne.
const SHADOW_BIAS: wgpu::DepthBiasState = wgpu::DepthBiasState {
    constant: 0,
    slope_scale: 1.5,
    clamp: 0.0,
};

/// The shadow map and what draws it and reads it.
pub(super) struct ShadowMap {
    view: wgpu::TextureView,
    /// Group 1 of the main pass: the map and its comparison sampler.
    pub(super) sample_group: wgpu::BindGroup,
    /// Group 0 of the shadow pass: the light's uniform block.
    light_group: wgpu::BindGroup,
    /// The light's uniform block (the frame's layout, the light's matrix).
    light_uniform: wgpu::Buffer,
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    instances: wgpu::Buffer,
    segments: wgpu::Buffer,
    /// What the map holds: the light's block, the casters' instances (and
    /// each shape's range of them) and segments, as bytes (`None`: not drawn
    /// yet). The same again draws the
    /// same depth, so the pass is skipped (the viewer at rest, orbiting).
    drawn: Option<Vec<u8>>,
}

/// The layout of group 1 (the map and its sampler, seen by fragments).
pub(super) fn sample_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shadow map"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
        ],
    })
}

impl ShadowMap {
    /// The map, its pipelines (with `frame_layout` for the light's block) and
    /// the group the main pass samples it through (`sample_layout`).
    pub(super) fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        sample_layout: &wgpu::BindGroupLayout,
        vertex_layouts: &super::gpu_data::VertexLayouts,
    ) -> ShadowMap {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: SHADOW_MAP_PX,
                height: SHADOW_MAP_PX,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: super::gpu_data::DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow map"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let sample_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow map"),
            layout: sample_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        let light_uniform = super::gpu_data::buffer(
            device,
            "light uniform",
            std::mem::size_of::<super::gpu_data::FrameUniform>() as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let light_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("light"),
            layout: frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: light_uniform.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(frame_layout)],
            immediate_size: 0,
        });
        let mesh_pipeline = pipeline(
            device,
            &layout,
            (
                "mesh.wgsl shadow",
                include_str!("../../../shaders/mesh.wgsl"),
                "vs_main",
                None,
            ),
            &vertex_layouts.mesh(),
            (1, SHADOW_BIAS),
        );
        let line_pipeline = pipeline(
            device,
            &layout,
            (
                "line.wgsl shadow",
                include_str!("../../../shaders/line.wgsl"),
                "vs_main",
                None,
            ),
            &vertex_layouts.line(),
            (1, SHADOW_BIAS),
        );
        let vertex = wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST;
        ShadowMap {
            view,
            sample_group,
            light_group,
            light_uniform,
            mesh_pipeline,
            line_pipeline,
            instances: super::gpu_data::buffer(device, "shadow instances", 1 << 14, vertex),
            segments: super::gpu_data::buffer(device, "shadow segments", 1 << 12, vertex),
            drawn: None,
        }
    }

    /// Draw `scene`'s casters' depth from the light whose uniform block is
    /// `light` (cleared to far first; with no casters the map is only
    /// cleared), unless the map already holds exactly that: returns whether
    /// it drew. `meshes` are the renderer's vertex buffers by shape.
    pub(super) fn pass(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        (scene, light): (&DrawScene, super::gpu_data::FrameUniform),
        meshes: &[(wgpu::Buffer, u32)],
    ) -> bool {
        let Casters(instances, ranges, segments) = casters(scene);
        let mut key = bytemuck::bytes_of(&light).to_vec();
        key.extend_from_slice(bytemuck::cast_slice(&instances));
        key.extend_from_slice(bytemuck::cast_slice(&segments));
        // Which shape each instance is drawn as.
        for (shape, range) in &ranges {
            for v in [*shape as u64, range.start.into(), range.end.into()] {
                key.extend_from_slice(&v.to_le_bytes());
            }
        }
        if self.drawn.as_ref() == Some(&key) {
            return false;
        }
        self.drawn = Some(key);
        queue.write_buffer(&self.light_uniform, 0, bytemuck::bytes_of(&light));
        let lines = self.upload(device, queue, &instances, &segments);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.light_group, &[]);
        pass.set_pipeline(&self.mesh_pipeline);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        for (si, range) in ranges {
            if range.is_empty() {
                continue;
            }
            let (vb, n) = &meshes[si];
            pass.set_vertex_buffer(0, vb.slice(..));
            pass.draw(0..*n, range);
        }
        if !lines.is_empty() {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, self.segments.slice(..));
            pass.draw(0..6, lines);
        }
        true
    }

    /// Upload the casters' instances and segments; the segments' range.
    fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        instances: &[super::gpu_data::Instance],
        segments: &[super::gpu_data::Segment],
    ) -> Range<u32> {
        super::gpu_data::upload_vertices(
            device,
            queue,
            &mut self.instances,
            instances,
            "shadow instances",
        );
        super::gpu_data::upload_vertices(
            device,
            queue,
            &mut self.segments,
            segments,
            "shadow segments",
        );
        0..segments.len() as u32
    }
}

/// What casts, as the GPU takes it: mesh instances, each shape's range of
/// them, and the casting segments.
struct Casters(
    Vec<super::gpu_data::Instance>,
    Vec<(usize, Range<u32>)>,
    Vec<super::gpu_data::Segment>,
);

/// `scene`'s casters (mesh instances by shape and the casting segments).
fn casters(scene: &DrawScene) -> Casters {
    let casters: Vec<MeshInstance> = scene
        .meshes
        .iter()
        .filter(|m| m.casts_shadow)
        .copied()
        .collect();
    let mut instances = Vec::with_capacity(casters.len());
    let ranges = super::gpu_data::instances_by_shape(&casters, &mut instances);
    debug_assert_eq!(ranges.len(), SHAPES.len());
    let segments = scene
        .lines
        .iter()
        .filter(|l| l.casts_shadow)
        .map(super::gpu_data::Segment::from)
        .collect();
    Casters(instances, ranges, segments)
}

/// The light's uniform block for `fit`: its matrix as the clip, the map's
/// size as the viewport, and the cables widened to [`CABLE_SHADOW_M`].
pub(super) fn light_block(
    fit: &LightFit,
    frame: super::gpu_data::FrameUniform,
) -> super::gpu_data::FrameUniform {
    let texel_m = fit.extent_m[0].max(fit.extent_m[1]) / SHADOW_MAP_PX as f32;
    // A 2 px cable drawn at least CABLE_SHADOW_M wide in the map.
    let line_scale = (CABLE_SHADOW_M / texel_m / 2.0).max(1.0);
    super::gpu_data::FrameUniform {
        clip_from_world: fit.clip_from_world.to_cols_array_2d(),
        viewport: [SHADOW_MAP_PX as f32, SHADOW_MAP_PX as f32, line_scale, 0.0],
        ..frame
    }
}

/// The shadow parameters the main pass's block carries: the filter's reach
/// in map coordinates (u, v), a depth bias in map depth, and whether to
/// sample at all.
pub(super) fn shadow_params(fit: Option<&LightFit>) -> [f32; 4] {
    match fit {
        Some(f) => [
            PENUMBRA_M / f.extent_m[0].max(1e-3),
            PENUMBRA_M / f.extent_m[1].max(1e-3),
            0.003 / f.depth_m.max(1e-3),
            1.0,
        ],
        None => [0.0, 0.0, 0.0, 0.0],
    }
}

/// Where the world point `p_m` lands in the light's normalised device
/// coordinates (x, y in −1…1 inside the map, depth 0…1), for tests and tools.
pub fn light_project(fit: &LightFit, p_m: [f32; 3]) -> [f32; 3] {
    let c = fit.clip_from_world * Vec4::new(p_m[0], p_m[1], p_m[2], 1.0);
    [c.x / c.w, c.y / c.w, c.z / c.w]
}
