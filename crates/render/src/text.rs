//! Text in headless frames: the parts' labels, a legend of the paths'
//! colours, and a title (the move and the time), rasterised on the CPU with
//! ab_glyph from a kept font (Ubuntu Light, as egui ships it in
//! `epaint_default_fonts`) and blended over the read-back frame, so frames
//! and stills have them without a window or egui.
//!
//! Deterministic: glyphs are placed at whole pixels and blended in a fixed
//! order, so the same frame gives the same bytes. Each text sits on a
//! translucent white box so it reads over any background. Sizes follow the
//! image's height (15 px at 720 px), so a 4K still is labelled as legibly.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use acroboter_draw::{Camera, DrawScene};

/// What text a frame gets.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameText {
    /// A line at the top left (the move and the time), if any.
    pub title: Option<String>,
    /// Legend entries (name, linear RGBA), at the bottom left; none: no legend.
    pub legend: Vec<(String, [f32; 4])>,
    /// Draw the scene's labels at their points.
    pub labels: bool,
}

/// The font and the rasteriser.
pub struct TextPainter {
    font: FontRef<'static>,
}

/// Linear to sRGB, 0 … 255.
fn srgb_u8(linear: f32) -> u8 {
    let c = linear.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// One RGBA8 image being written on.
struct Canvas<'a> {
    rgba: &'a mut [u8],
    width: u32,
    height: u32,
}

impl Canvas<'_> {
    /// Blend `color` (sRGB) over pixel (x, y) with coverage `a` (0 … 1).
    fn blend(&mut self, x: i32, y: i32, color: [u8; 3], a: f32) {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 || a <= 0.0 {
            return;
        }
        let i = ((y as u32 * self.width + x as u32) * 4) as usize;
        let a = a.min(1.0);
        for k in 0..3 {
            let d = self.rgba[i + k] as f32;
            self.rgba[i + k] = (d + (color[k] as f32 - d) * a).round() as u8;
        }
        let da = self.rgba[i + 3] as f32;
        self.rgba[i + 3] = (da + (255.0 - da) * a).round() as u8;
    }

    /// A filled box from (x0, y0) to (x1, y1), exclusive, at opacity `a`.
    fn fill(&mut self, (x0, y0): (i32, i32), (x1, y1): (i32, i32), color: [u8; 3], a: f32) {
        for y in y0.max(0)..y1.min(self.height as i32) {
            for x in x0.max(0)..x1.min(self.width as i32) {
                self.blend(x, y, color, a);
            }
        }
    }
}

impl TextPainter {
    /// The painter with the kept font.
    pub fn new() -> Result<TextPainter, super::RenderError> {
        FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT)
            .map(|font| TextPainter { font })
            .map_err(|e| super::RenderError::Text(format!("the bundled font does not load: {e}")))
    }

    /// Width and height of `text` at `size_px`, pixels.
    pub fn measure(&self, text: &str, size_px: f32) -> (f32, f32) {
        let scaled = self.font.as_scaled(PxScale::from(size_px));
        let mut x = 0.0;
        let mut prev = None;
        for c in text.chars() {
            let id = self.font.glyph_id(c);
            if let Some(p) = prev {
                x += scaled.kern(p, id);
            }
            x += scaled.h_advance(id);
            prev = Some(id);
        }
        (x, scaled.ascent() - scaled.descent())
    }

    /// `text` with its box's top left at `(x, y)`, `size_px` high, in `color`.
    fn text(&self, c: &mut Canvas, (x, y): (i32, i32), text: &str, size_px: f32, color: [u8; 3]) {
        let (w, h) = self.measure(text, size_px);
        let pad = (size_px * 0.2).round() as i32;
        c.fill(
            (x - pad, y - pad),
            (x + w.ceil() as i32 + pad, y + h.ceil() as i32 + pad),
            [255, 255, 255],
            0.72,
        );
        let scaled = self.font.as_scaled(PxScale::from(size_px));
        let baseline = y as f32 + scaled.ascent().round();
        let mut pen = x as f32;
        let mut prev = None;
        for ch in text.chars() {
            let id = self.font.glyph_id(ch);
            if let Some(p) = prev {
                pen += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(size_px, point(pen.round(), baseline));
            pen += scaled.h_advance(id);
            prev = Some(id);
            if let Some(o) = self.font.outline_glyph(glyph) {
                let b = o.px_bounds();
                let (bx, by) = (b.min.x as i32, b.min.y as i32);
                o.draw(|gx, gy, cov| c.blend(bx + gx as i32, by + gy as i32, color, cov));
            }
        }
    }

    /// Draw `what` over `rgba` (`width` × `height`, the frame `scene` seen by
    /// `camera`).
    pub fn draw(
        &self,
        rgba: &mut [u8],
        (width, height): (u32, u32),
        scene: &DrawScene,
        camera: &Camera,
        what: &FrameText,
    ) {
        if rgba.len() != (width as usize) * (height as usize) * 4 || width == 0 || height == 0 {
            return;
        }
        let mut c = Canvas {
            rgba,
            width,
            height,
        };
        let size = (height as f32 / 720.0 * 15.0).clamp(9.0, 96.0);
        let color = |l: [f32; 4]| [srgb_u8(l[0]), srgb_u8(l[1]), srgb_u8(l[2])];
        if what.labels {
            let m = camera.clip_from_world(width as f32 / height as f32);
            for l in &scene.labels {
                let p = m * glam::Vec3::from(l.at_m).extend(1.0);
                if p.w <= 1e-6 {
                    continue;
                }
                let (x, y) = (
                    ((p.x / p.w + 1.0) * 0.5 * width as f32) as i32,
                    ((1.0 - p.y / p.w) * 0.5 * height as f32) as i32,
                );
                let h = size.round() as i32;
                self.text(
                    &mut c,
                    (x + h / 3, y - h - h / 3),
                    &l.text,
                    size,
                    color(l.color),
                );
            }
        }
        let margin = (size * 0.8).round() as i32;
        if let Some(t) = &what.title {
            self.text(&mut c, (margin, margin), t, size * 1.1, [10, 10, 12]);
        }
        if !what.legend.is_empty() {
            let row = (size * 1.5).round() as i32;
            let swatch = (size * 1.6).round() as i32;
            let top = height as i32 - margin - row * what.legend.len() as i32;
            for (k, (name, col)) in what.legend.iter().enumerate() {
                let y = top + row * k as i32;
                let mid = y + (size * 0.55) as i32;
                let thick = (size / 6.0).ceil().max(2.0) as i32;
                c.fill(
                    (margin - 3, y - 3),
                    (margin + swatch + 3, y + size as i32 + 3),
                    [255, 255, 255],
                    0.72,
                );
                c.fill(
                    (margin, mid - thick / 2),
                    (margin + swatch, mid - thick / 2 + thick),
                    color(*col),
                    1.0,
                );
                self.text(
                    &mut c,
                    (margin + swatch + margin / 2, y),
                    name,
                    size,
                    [10, 10, 12],
                );
            }
        }
    }
}

/// Which overlays a frame gets (`--hide` turns them off).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Overlays {
    /// The parts' names and the fans' numbers.
    pub labels: bool,
    /// The paths' colours.
    pub legend: bool,
    /// The move and the time.
    pub title: bool,
    /// The axes triad and the scale bar.
    pub axes: bool,
    /// The key light's shadows.
    pub shadows: bool,
}

impl Default for Overlays {
    fn default() -> Overlays {
        Overlays {
            labels: true,
            legend: true,
            title: true,
            axes: true,
            shadows: true,
        }
    }
}

/// `labels,legend,title,axes,shadows` (any of them, comma-separated): the
/// overlays left out (`--hide`).
pub fn hidden_overlays(text: &str) -> Result<Overlays, String> {
    let mut o = Overlays::default();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        match part {
            "labels" => o.labels = false,
            "legend" => o.legend = false,
            "title" => o.title = false,
            "axes" => o.axes = false,
            "shadows" => o.shadows = false,
            other => {
                return Err(format!(
                    "`{other}`: expected a comma-separated list of labels, legend, title, axes, shadows"
                ))
            }
        }
    }
    Ok(o)
}

/// The legend of the paths' colours, as the frames draw them.
pub fn path_legend() -> Vec<(String, [f32; 4])> {
    use acroboter_draw::palette;
    vec![
        ("planned SU path".into(), palette::SU_PATH),
        ("CU path (on the ceiling)".into(), palette::CU_PATH),
        ("simulated SU trail".into(), palette::TRAIL),
        ("target".into(), palette::TARGET),
    ]
}
