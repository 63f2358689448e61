//! A figure as a list of shapes in pixels (y down), and its SVG text: the one
//! drawing that both the SVG file and the PNG ([`super::raster`]) are made
//! from, so the two show the same thing.
//!
//! Coordinates are printed with a fixed number of decimals (paths 0.1 px,
//! the rest 0.01 px) and every non-finite number is left out before it gets
//! here ([`finite_runs`]), so the SVG never holds `NaN` and the same figure
//! gives the same bytes.

use std::fmt::Write;

/// An sRGB colour, 0 … 255 per channel (as egui's `Color32::from_rgb`).
pub type Rgb = [u8; 3];

/// Where a text's `at` is along it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// At its start.
    Start,
    /// At its middle.
    Middle,
    /// At its end.
    End,
}

/// One thing drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A group begins (SVG `<g class=… data-…>`); the PNG ignores it.
    Begin {
        /// Its class.
        class: &'static str,
        /// Its `data-` attributes (name without the prefix, value).
        data: Vec<(&'static str, String)>,
    },
    /// The last group ends.
    End,
    /// A box from its top left `(x, y)`, `w` × `h` px.
    Rect {
        /// Left, top, width, height, px.
        xywh_px: [f64; 4],
        /// Its fill and opacity (0 … 1), if filled.
        fill: Option<(Rgb, f64)>,
        /// Its outline and width in px, if outlined.
        stroke: Option<(Rgb, f64)>,
        /// Its class (what tests look for).
        class: &'static str,
        /// Its `data-` attributes.
        data: Vec<(&'static str, String)>,
    },
    /// Lines through the points of each run (a run of one point: a dot).
    Path {
        /// The runs, each of at least one point, px.
        runs: Vec<Vec<[f64; 2]>>,
        /// Its colour.
        color: Rgb,
        /// Its width, px.
        width_px: f64,
        /// Dash and gap length, px (`None`: solid).
        dash_px: Option<f64>,
        /// Its class.
        class: &'static str,
    },
    /// A line of text, its baseline through `at`.
    Text {
        /// The anchor point, px.
        at_px: [f64; 2],
        /// What it says.
        text: String,
        /// Its height (the font's size), px.
        size_px: f64,
        /// Its colour.
        color: Rgb,
        /// Where `at` is along it.
        anchor: Anchor,
        /// Turned a quarter anticlockwise (reads bottom to top).
        vertical: bool,
        /// Its class.
        class: &'static str,
    },
}

/// A whole figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawing {
    /// Width, px.
    pub width_px: u32,
    /// Height, px.
    pub height_px: u32,
    /// What is behind everything.
    pub background: Rgb,
    /// Its title (the SVG's `<title>`).
    pub title: String,
    /// Back to front.
    pub shapes: Vec<Shape>,
}

/// The points of `points` split at the gaps (`None` or a non-finite
/// coordinate): the runs a path draws.
pub fn finite_runs(points: impl IntoIterator<Item = Option<[f64; 2]>>) -> Vec<Vec<[f64; 2]>> {
    let mut runs: Vec<Vec<[f64; 2]>> = vec![Vec::new()];
    for p in points {
        match p {
            Some(p) if p[0].is_finite() && p[1].is_finite() => {
                if let Some(r) = runs.last_mut() {
                    r.push(p);
                }
            }
            _ => {
                if runs.last().is_some_and(|r| !r.is_empty()) {
                    runs.push(Vec::new());
                }
            }
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// `text` with `&`, `<`, `>` and `"` escaped for XML.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            c if (c as u32) < 0x20 && c != '\t' => s.push(' '),
            c => s.push(c),
        }
    }
    s
}

/// `#rrggbb`.
fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// `v` with `decimals` decimals, never `-0`; 0 for a non-finite `v`.
fn num(v: f64, decimals: usize) -> String {
    let v = if v.is_finite() { v } else { 0.0 };
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

fn data_attrs(data: &[(&'static str, String)]) -> String {
    data.iter()
        .map(|(k, v)| format!(" data-{k}=\"{}\"", escape(v)))
        .collect()
}

/// The font the SVG asks for: the PNG's (Ubuntu Light), else the viewer's
/// system sans-serif.
pub const SVG_FONT: &str = "Ubuntu, 'Ubuntu Light', 'DejaVu Sans', Arial, sans-serif";

impl Drawing {
    /// The SVG text: a standalone file (`standalone`: with its namespace), or
    /// an `<svg>` element for inlining in HTML (no namespace: HTML knows it).
    pub fn svg(&self, standalone: bool) -> String {
        let (w, h) = (self.width_px, self.height_px);
        let mut s = String::with_capacity(64 * 1024);
        let ns = if standalone {
            " xmlns=\"http://www.w3.org/2000/svg\""
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "<svg{ns} width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"{SVG_FONT}\" font-weight=\"300\">"
        );
        let _ = writeln!(s, "<title>{}</title>", escape(&self.title));
        let _ = writeln!(
            s,
            "<rect class=\"background\" x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"{}\"/>",
            hex(self.background)
        );
        for shape in &self.shapes {
            shape_svg(&mut s, shape);
        }
        s.push_str("</svg>\n");
        s
    }
}

fn shape_svg(s: &mut String, shape: &Shape) {
    match shape {
        Shape::Begin { class, data } => {
            let _ = writeln!(s, "<g class=\"{class}\"{}>", data_attrs(data));
        }
        Shape::End => s.push_str("</g>\n"),
        Shape::Rect {
            xywh_px: [x, y, w, h],
            fill,
            stroke,
            class,
            data,
        } => {
            let fill = match fill {
                Some((c, a)) if *a >= 1.0 => format!(" fill=\"{}\"", hex(*c)),
                Some((c, a)) => format!(" fill=\"{}\" fill-opacity=\"{}\"", hex(*c), num(*a, 3)),
                None => " fill=\"none\"".to_string(),
            };
            let stroke = stroke.map_or(String::new(), |(c, wpx)| {
                format!(" stroke=\"{}\" stroke-width=\"{}\"", hex(c), num(wpx, 2))
            });
            let _ = writeln!(
                s,
                "<rect class=\"{class}\"{} x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"{fill}{stroke}/>",
                data_attrs(data),
                num(*x, 2),
                num(*y, 2),
                num(w.max(0.0), 2),
                num(h.max(0.0), 2)
            );
        }
        Shape::Path {
            runs,
            color,
            width_px,
            dash_px,
            class,
        } => {
            let mut d = String::new();
            let mut dots = Vec::new();
            for run in runs {
                match run.as_slice() {
                    [] => {}
                    [p] => dots.push(*p),
                    [first, rest @ ..] => {
                        let _ = write!(d, "M{},{}", num(first[0], 1), num(first[1], 1));
                        for p in rest {
                            let _ = write!(d, "L{},{}", num(p[0], 1), num(p[1], 1));
                        }
                    }
                }
            }
            let dash = dash_px.map_or(String::new(), |l| {
                format!(" stroke-dasharray=\"{} {}\"", num(l, 1), num(l * 0.7, 1))
            });
            if !d.is_empty() {
                let _ = writeln!(
                    s,
                    "<path class=\"{class}\" d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" stroke-linecap=\"round\"{dash}/>",
                    hex(*color),
                    num(*width_px, 2)
                );
            }
            for p in dots {
                let _ = writeln!(
                    s,
                    "<circle class=\"{class}\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>",
                    num(p[0], 1),
                    num(p[1], 1),
                    num(width_px.max(1.0) * 1.25, 2),
                    hex(*color)
                );
            }
        }
        Shape::Text {
            at_px: [x, y],
            text,
            size_px,
            color,
            anchor,
            vertical,
            class,
        } => {
            let anchor = match anchor {
                Anchor::Start => "",
                Anchor::Middle => " text-anchor=\"middle\"",
                Anchor::End => " text-anchor=\"end\"",
            };
            let (x, y) = (num(*x, 2), num(*y, 2));
            let turn = if *vertical {
                format!(" transform=\"rotate(-90 {x} {y})\"")
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "<text class=\"{class}\" x=\"{x}\" y=\"{y}\" font-size=\"{}\" fill=\"{}\"{anchor}{turn}>{}</text>",
                num(*size_px, 1),
                hex(*color),
                escape(text)
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_and_non_finite_points_split_the_runs() {
        let runs = finite_runs([
            Some([0.0, 1.0]),
            Some([1.0, f64::NAN]),
            Some([2.0, 2.0]),
            None,
            None,
            Some([3.0, 3.0]),
            Some([4.0, f64::INFINITY]),
        ]);
        assert_eq!(
            runs,
            vec![vec![[0.0, 1.0]], vec![[2.0, 2.0]], vec![[3.0, 3.0]]]
        );
        assert!(finite_runs([None, Some([f64::NAN, 0.0])]).is_empty());
    }

    #[test]
    fn numbers_never_print_nan_or_minus_zero() {
        assert_eq!(num(f64::NAN, 2), "0.00");
        assert_eq!(num(-0.001, 2), "0.00");
        assert_eq!(num(-1.256, 1), "-1.3");
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
