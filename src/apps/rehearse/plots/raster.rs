//! A [`Drawing`] rasterised to PNG: shapes with tiny-skia (anti-aliased),
//! text from the glyph outlines of the font egui ships (Ubuntu Light, as the
//! frames' text, [`crate::render`]), filled as paths, so text turns with its
//! shape and the image needs no system font. Encoded with the `png` crate as
//! 8-bit RGB; the same drawing gives the same bytes.

use super::draw::{Anchor, Drawing, Rgb, Shape};
use ab_glyph::{Font, FontRef, OutlineCurve, PxScale, ScaleFont};
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash,
    Transform,
};

/// The font (loaded once per call of [`png_bytes`]: parsing it is cheap).
fn font() -> Result<FontRef<'static>, String> {
    FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT)
        .map_err(|e| format!("the bundled font does not load: {e}"))
}

fn paint(c: Rgb, alpha: f64) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(
        c[0],
        c[1],
        c[2],
        (alpha.clamp(0.0, 1.0) * 255.0).round() as u8,
    ));
    p.anti_alias = true;
    p
}

/// Width of `text` at `size_px`, px.
fn measure(font: &FontRef, text: &str, size_px: f32) -> f32 {
    let scaled = font.as_scaled(PxScale::from(size_px));
    let mut x = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            x += scaled.kern(p, id);
        }
        x += scaled.h_advance(id);
        prev = Some(id);
    }
    x
}

/// `text`'s outline as one path, its baseline on y = 0 and its start at x = 0.
fn text_path(font: &FontRef, text: &str, size_px: f32) -> Option<tiny_skia::Path> {
    let scaled = font.as_scaled(PxScale::from(size_px));
    let (sx, sy) = (scaled.h_scale_factor(), scaled.v_scale_factor());
    let mut pb = PathBuilder::new();
    let mut pen = 0.0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        prev = Some(id);
        if let Some(outline) = font.outline(id) {
            let at = |p: ab_glyph::Point| (pen + p.x * sx, -p.y * sy);
            let mut last: Option<ab_glyph::Point> = None;
            for curve in &outline.curves {
                let start = match curve {
                    OutlineCurve::Line(a, _)
                    | OutlineCurve::Quad(a, _, _)
                    | OutlineCurve::Cubic(a, _, _, _) => *a,
                };
                if last != Some(start) {
                    if last.is_some() {
                        pb.close();
                    }
                    let (x, y) = at(start);
                    pb.move_to(x, y);
                }
                let end = match curve {
                    OutlineCurve::Line(_, b) => {
                        let (x, y) = at(*b);
                        pb.line_to(x, y);
                        *b
                    }
                    OutlineCurve::Quad(_, b, c) => {
                        let ((bx, by), (cx, cy)) = (at(*b), at(*c));
                        pb.quad_to(bx, by, cx, cy);
                        *c
                    }
                    OutlineCurve::Cubic(_, b, c, d) => {
                        let ((bx, by), (cx, cy), (dx, dy)) = (at(*b), at(*c), at(*d));
                        pb.cubic_to(bx, by, cx, cy, dx, dy);
                        *d
                    }
                };
                last = Some(end);
            }
            if last.is_some() {
                pb.close();
            }
        }
        pen += scaled.h_advance(id);
    }
    pb.finish()
}

fn draw(pm: &mut Pixmap, font: &FontRef, shape: &Shape) {
    match shape {
        Shape::Begin { .. } | Shape::End => {}
        Shape::Rect {
            xywh_px: [x, y, w, h],
            fill,
            stroke,
            ..
        } => {
            let Some(rect) = Rect::from_xywh(*x as f32, *y as f32, *w as f32, *h as f32) else {
                return;
            };
            if let Some((c, a)) = fill {
                pm.fill_rect(rect, &paint(*c, *a), Transform::identity(), None);
            }
            if let Some((c, width)) = stroke {
                let path = PathBuilder::from_rect(rect);
                let st = Stroke {
                    width: *width as f32,
                    ..Stroke::default()
                };
                pm.stroke_path(&path, &paint(*c, 1.0), &st, Transform::identity(), None);
            }
        }
        Shape::Path {
            runs,
            color,
            width_px,
            dash_px,
            ..
        } => {
            let p = paint(*color, 1.0);
            let mut pb = PathBuilder::new();
            for run in runs {
                match run.as_slice() {
                    [] => {}
                    [d] => {
                        let r = (width_px.max(1.0) * 1.25) as f32;
                        if let Some(dot) = PathBuilder::from_circle(d[0] as f32, d[1] as f32, r) {
                            pm.fill_path(&dot, &p, FillRule::Winding, Transform::identity(), None);
                        }
                    }
                    [first, rest @ ..] => {
                        pb.move_to(first[0] as f32, first[1] as f32);
                        for q in rest {
                            pb.line_to(q[0] as f32, q[1] as f32);
                        }
                    }
                }
            }
            let Some(path) = pb.finish() else { return };
            let st = Stroke {
                width: *width_px as f32,
                line_cap: LineCap::Round,
                line_join: LineJoin::Round,
                dash: dash_px.and_then(|l| StrokeDash::new(vec![l as f32, (l * 0.7) as f32], 0.0)),
                ..Stroke::default()
            };
            pm.stroke_path(&path, &p, &st, Transform::identity(), None);
        }
        Shape::Text {
            at_px: [x, y],
            text,
            size_px,
            color,
            anchor,
            vertical,
            ..
        } => {
            let size = *size_px as f32;
            let width = measure(font, text, size);
            let shift = match anchor {
                Anchor::Start => 0.0,
                Anchor::Middle => -width / 2.0,
                Anchor::End => -width,
            };
            let Some(path) = text_path(font, text, size) else {
                return;
            };
            let at = Transform::from_translate(shift, 0.0);
            let turn = if *vertical {
                Transform::from_rotate(-90.0)
            } else {
                Transform::identity()
            };
            let t = at.post_concat(turn).post_translate(*x as f32, *y as f32);
            pm.fill_path(&path, &paint(*color, 1.0), FillRule::Winding, t, None);
        }
    }
}

/// `d` as PNG bytes (8-bit RGB).
pub fn png_bytes(d: &Drawing) -> Result<Vec<u8>, String> {
    let font = font()?;
    let mut pm = Pixmap::new(d.width_px, d.height_px)
        .ok_or_else(|| format!("no {}×{} image", d.width_px, d.height_px))?;
    let b = d.background;
    pm.fill(Color::from_rgba8(b[0], b[1], b[2], 255));
    for s in &d.shapes {
        draw(&mut pm, &font, s);
    }
    // The background is opaque, so the premultiplied pixels are the colours.
    let rgb: Vec<u8> = pm
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, d.width_px, d.height_px);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Default);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(&rgb).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}
