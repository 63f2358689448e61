//! Off-screen targets and the read-back, shared by every caller that draws
//! without a window: [`Headless`] (the `render` command, the rehearsal's
//! frames, the golden tests), the viewer's 3D view and its off-screen window.
//!
//! [`open_device`] opens the first adapter wgpu offers (lavapipe where there is
//! no GPU). [`target_texture`] makes one 2D attachment; [`RenderTargets`] makes
//! the renderer's set (multisampled colour and depth, and the one-sample
//! resolve texture) at one size. [`ReadBack`] copies a one-sample RGBA8 texture
//! into a mappable buffer whose rows are padded to 256 bytes, as wgpu requires,
//! waits for it and returns the pixels unpadded, rows top to bottom;
//! [`encode_png`] writes them as a PNG file.

use super::renderer::{RenderError, Renderer, TargetViews, COLOR_FORMAT, DEPTH_FORMAT};
use acroboter_draw::{Camera, DrawScene};

/// The adapter a frame was drawn on.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AdapterDescription {
    /// The adapter's name as the driver gives it (e.g. `llvmpipe (LLVM 15.0.7, 256 bits)`).
    pub name: String,
    /// wgpu's device type, as `Debug` prints it (`DiscreteGpu`, `Cpu`, …).
    pub device_type: String,
    /// The graphics API, as `Debug` prints it (`Vulkan`, `Gl`, …).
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

/// A `width × height` 2D texture of `format` with `samples` per pixel, one mip
/// level, for `usage`; `view_formats` are the other formats its views may take.
pub fn target_texture(
    device: &wgpu::Device,
    label: &str,
    [width, height]: [u32; 2],
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
    view_formats: &[wgpu::TextureFormat],
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats,
    })
}

/// The attachments a [`Renderer`] draws a frame into, at one size: colour and
/// depth with the renderer's samples per pixel, and the resolve texture.
pub struct RenderTargets {
    width: u32,
    height: u32,
    msaa: wgpu::TextureView,
    depth: wgpu::TextureView,
    resolve_texture: wgpu::Texture,
    resolve: wgpu::TextureView,
}

impl RenderTargets {
    /// Attachments for `renderer` at `width × height` pixels; the resolve
    /// texture ([`COLOR_FORMAT`]) gets `resolve_usage` besides being a render
    /// attachment, and may be viewed as `resolve_view_formats` too.
    pub fn new(
        renderer: &Renderer,
        label: &str,
        [width, height]: [u32; 2],
        resolve_usage: wgpu::TextureUsages,
        resolve_view_formats: &[wgpu::TextureFormat],
    ) -> RenderTargets {
        let device = renderer.device();
        let samples = renderer.samples();
        let size = [width, height];
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let msaa = target_texture(
            device,
            &format!("{label} msaa"),
            size,
            COLOR_FORMAT,
            samples,
            attachment,
            &[],
        )
        .create_view(&Default::default());
        let depth = target_texture(
            device,
            &format!("{label} depth"),
            size,
            DEPTH_FORMAT,
            samples,
            attachment,
            &[],
        )
        .create_view(&Default::default());
        let resolve_texture = target_texture(
            device,
            &format!("{label} resolve"),
            size,
            COLOR_FORMAT,
            1,
            attachment | resolve_usage,
            resolve_view_formats,
        );
        let resolve = resolve_texture.create_view(&Default::default());
        RenderTargets {
            width,
            height,
            msaa,
            depth,
            resolve_texture,
            resolve,
        }
    }

    /// The size in pixels, `[width, height]`.
    pub fn size(&self) -> [u32; 2] {
        [self.width, self.height]
    }

    /// The texture the frame is resolved into (one sample, [`COLOR_FORMAT`]).
    pub fn resolve_texture(&self) -> &wgpu::Texture {
        &self.resolve_texture
    }

    /// The views [`Renderer::render`] draws into.
    pub fn views(&self) -> TargetViews<'_> {
        TargetViews {
            msaa: &self.msaa,
            depth: &self.depth,
            resolve: &self.resolve,
            width: self.width,
            height: self.height,
        }
    }
}

/// A mappable buffer that receives a `width × height` RGBA8 texture, rows
/// padded to a multiple of 256 bytes.
pub struct ReadBack {
    buffer: wgpu::Buffer,
    padded_row: u32,
}

impl ReadBack {
    /// A buffer for textures of `width × height` pixels, 4 bytes each.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> ReadBack {
        let padded_row = (width * 4).div_ceil(256) * 256;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        ReadBack { buffer, padded_row }
    }

    /// Copy `texture` (RGBA8, one sample, the size this buffer was made for)
    /// into the buffer, wait for it and return the pixels unpadded, rows top to bottom.
    pub fn read_back_rgba(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        texture: &wgpu::Texture,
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
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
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
        let slice = self.buffer.slice(..);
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
                let start = row * self.padded_row as usize;
                out.extend_from_slice(&data[start..start + width as usize * 4]);
            }
        }
        self.buffer.unmap();
        Ok(out)
    }
}

/// Off-screen rendering with read-back to RGBA8 (sRGB) pixels.
pub struct Headless {
    /// The renderer, drawing [`super::MSAA_SAMPLES`] samples per pixel.
    pub renderer: Renderer,
    /// The adapter it runs on.
    pub adapter: AdapterDescription,
    targets: RenderTargets,
    readback: ReadBack,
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
        let (device, queue, adapter) = open_device()?;
        let renderer = Renderer::new(device, queue);
        let targets = RenderTargets::new(
            &renderer,
            "headless",
            [width, height],
            wgpu::TextureUsages::COPY_SRC,
            &[],
        );
        let readback = ReadBack::new(renderer.device(), width, height);
        Ok(Headless {
            renderer,
            adapter,
            targets,
            readback,
        })
    }

    /// The frame's size in pixels, `(width, height)`.
    pub fn size(&self) -> (u32, u32) {
        let [w, h] = self.targets.size();
        (w, h)
    }

    /// Render and read back: `width × height` RGBA8 pixels (sRGB), rows top to bottom.
    pub fn render_rgba(
        &mut self,
        scene: &DrawScene,
        camera: &Camera,
    ) -> Result<Vec<u8>, RenderError> {
        self.renderer.render(scene, camera, &self.targets.views());
        self.readback.read_back_rgba(
            self.renderer.device(),
            self.renderer.queue(),
            self.targets.resolve_texture(),
        )
    }
}

/// Encode RGBA8 pixels as a PNG.
pub fn encode_png(
    rgba: &[u8],
    width: u32,
    height: u32,
    w: impl std::io::Write,
) -> Result<(), png::EncodingError> {
    encode_png_with_text(rgba, width, height, &[], w)
}

/// Encode RGBA8 pixels as a PNG with `text` as iTXt chunks (keyword, UTF-8
/// text): what a still shows, for whoever finds the file later.
pub fn encode_png_with_text(
    rgba: &[u8],
    width: u32,
    height: u32,
    text: &[(&str, String)],
    w: impl std::io::Write,
) -> Result<(), png::EncodingError> {
    let mut enc = png::Encoder::new(w, width, height);
    for (k, v) in text {
        enc.add_itxt_chunk(k.to_string(), v.clone())?;
    }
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
