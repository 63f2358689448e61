//! The 3D view inside egui: the scene renderer behind an egui_wgpu paint callback.
//!
//! Long-lived GPU objects live in egui_wgpu's `CallbackResources` as
//! [`ViewResources`]: the [`Renderer`] (the same one the headless export uses),
//! the view's own colour/depth attachments ([`RenderTargets`], re-made when the
//! view's size in pixels changes) and a blit pipeline. Each frame's callback carries only values:
//! the [`DrawScene`], the [`Camera`] and the size in pixels. `prepare` draws the
//! scene into the view's attachments with [`Renderer::render`]; `paint` copies the
//! resolved image into egui's render pass (one triangle over the viewport egui
//! sets to the view's rectangle), so the 3D view composes with egui's widgets.

use crate::draw::Camera;
use crate::draw::DrawScene;
use crate::render::{RenderTargets, Renderer, COLOR_FORMAT};
use eframe::egui_wgpu;

/// The view's attachments at one size, and the blit's bind group that samples
/// the resolved image.
struct Targets {
    targets: RenderTargets,
    bind_group: wgpu::BindGroup,
}

/// GPU objects kept for the life of the window.
pub(crate) struct ViewResources {
    renderer: Renderer,
    blit: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    /// Sample the resolved image through an sRGB view (the target re-encodes)
    /// or a plain one (the target takes sRGB-encoded values as they are).
    sample_srgb: bool,
    targets: Option<Targets>,
    /// Frames drawn (for the status line and the tests).
    pub frames: u64,
}

impl ViewResources {
    /// Build the pipelines for a window whose egui pass draws into `target_format`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target_format: wgpu::TextureFormat,
        samples: u32,
    ) -> ViewResources {
        let renderer = Renderer::with_samples(device.clone(), queue.clone(), samples);
        let (blit, blit_layout) = blit_pipeline(device, target_format);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        ViewResources {
            renderer,
            blit,
            blit_layout,
            sampler,
            sample_srgb: target_format.is_srgb(),
            targets: None,
            frames: 0,
        }
    }

    /// Make the attachments for `width × height` pixels unless they are that size.
    fn ensure_targets(&mut self, width: u32, height: u32) {
        if self
            .targets
            .as_ref()
            .is_some_and(|t| t.targets.size() == [width, height])
        {
            return;
        }
        let plain = wgpu::TextureFormat::Rgba8Unorm;
        let targets = RenderTargets::new(
            &self.renderer,
            "view",
            [width, height],
            wgpu::TextureUsages::TEXTURE_BINDING,
            &[plain],
        );
        let sampled = targets
            .resolve_texture()
            .create_view(&wgpu::TextureViewDescriptor {
                format: Some(if self.sample_srgb {
                    COLOR_FORMAT
                } else {
                    plain
                }),
                ..Default::default()
            });
        let bind_group = self
            .renderer
            .device()
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit"),
                layout: &self.blit_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&sampled),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                ],
            });
        self.targets = Some(Targets {
            targets,
            bind_group,
        });
    }
}

/// The blit: one triangle over the viewport sampling the resolved image
/// (texture at binding 0, sampler at 1) into egui's `target_format`.
fn blit_pipeline(
    device: &wgpu::Device,
    target_format: wgpu::TextureFormat,
) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout) {
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("blit"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/blit.wgsl").into()),
    });
    let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("blit"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("blit"),
        bind_group_layouts: &[Some(&blit_layout)],
        immediate_size: 0,
    });
    let blit = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("blit"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: target_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    });
    (blit, blit_layout)
}

/// One frame of the 3D view: values only.
pub(crate) struct ViewCallback {
    /// What the view shows (line widths already in physical pixels).
    pub scene: DrawScene,
    /// Where it is seen from.
    pub camera: Camera,
    /// The view's size in physical pixels.
    pub size_px: [u32; 2],
}

impl egui_wgpu::CallbackTrait for ViewCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<ViewResources>() else {
            return Vec::new();
        };
        let [w, h] = self.size_px;
        if w == 0 || h == 0 || w > 8192 || h > 8192 {
            return Vec::new();
        }
        res.ensure_targets(w, h);
        let Some(t) = res.targets.as_ref() else {
            return Vec::new();
        };
        res.renderer
            .render(&self.scene, &self.camera, &t.targets.views());
        res.frames += 1;
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = resources.get::<ViewResources>() else {
            return;
        };
        let Some(t) = res.targets.as_ref() else {
            return;
        };
        if t.targets.size() != self.size_px {
            return;
        }
        pass.set_pipeline(&res.blit);
        pass.set_bind_group(0, &t.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
