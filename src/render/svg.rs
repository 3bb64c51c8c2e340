//! A plot as SVG, drawn as the GPU pipeline draws it (background, bands, grid, series with
//! their dashes, markers) plus what a UI writes around it: the frame, ticks and their labels,
//! the axis titles and any placed texts and legend swatches. Pure: no GPU, no files.
//!
//! Each polyline series is one `<path class="series">` (a break in the data starts a new subpath
//! of the same path), so a reader can count and restyle the curves.

use std::fmt::Write;

use super::{Plot, Rgba};
use crate::render::LineStyle;

/// How a text is anchored at its point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// A text placed in the picture's pixels (its baseline at `y`).
#[derive(Clone, Debug, PartialEq)]
pub struct Text {
    pub x: f64,
    pub y: f64,
    pub text: String,
    pub color: Rgba,
    pub anchor: Anchor,
    pub size: f64,
}

/// A short line, as a legend's swatch, in the picture's pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Swatch {
    pub from: [f64; 2],
    pub to: [f64; 2],
    pub color: Rgba,
    pub width: f64,
}

/// A plot and what is written around it.
#[derive(Clone, Debug)]
pub struct Figure<'a> {
    pub plot: &'a Plot,
    /// The whole picture in pixels.
    pub width: f64,
    pub height: f64,
    /// Where the plot's data area (its pixel (0, 0)) sits in the picture.
    pub origin: [f64; 2],
    pub background: Rgba,
    pub text_color: Rgba,
    pub frame_color: Rgba,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub font_size: f64,
    pub texts: Vec<Text>,
    pub swatches: Vec<Swatch>,
}

/// `#rrggbb` and the opacity of a colour.
fn paint(c: Rgba) -> (String, f32) {
    let [r, g, b, a] = c.0.map(|v| v.clamp(0.0, 1.0));
    let u = |v: f32| (v * 255.0).round() as u8;
    (format!("#{:02x}{:02x}{:02x}", u(r), u(g), u(b)), a)
}

fn fill(c: Rgba) -> String {
    let (hex, a) = paint(c);
    if a < 1.0 {
        format!("fill=\"{hex}\" fill-opacity=\"{a:.3}\"")
    } else {
        format!("fill=\"{hex}\"")
    }
}

fn stroke(c: Rgba, width: f64) -> String {
    let (hex, a) = paint(c);
    let mut s = format!("stroke=\"{hex}\" stroke-width=\"{width:.2}\"");
    if a < 1.0 {
        let _ = write!(s, " stroke-opacity=\"{a:.3}\"");
    }
    s
}

/// Text made safe for XML.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => {}
            c => out.push(c),
        }
    }
    out
}

fn text(out: &mut String, t: &Text) {
    let anchor = match t.anchor {
        Anchor::Start => "start",
        Anchor::Middle => "middle",
        Anchor::End => "end",
    };
    let _ = writeln!(
        out,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{:.1}\" text-anchor=\"{anchor}\" {}>{}</text>",
        t.x,
        t.y,
        t.size,
        fill(t.color),
        escape(&t.text)
    );
}

/// The figure as an SVG document.
pub fn svg(fig: &Figure) -> String {
    let plot = fig.plot;
    let tr = &plot.transform;
    let a = tr.area;
    let [ox, oy] = fig.origin;
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" \
         viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\">",
        w = fig.width,
        h = fig.height
    );
    let _ = writeln!(
        out,
        "<rect x=\"0\" y=\"0\" width=\"{:.0}\" height=\"{:.0}\" {}/>",
        fig.width,
        fig.height,
        fill(fig.background)
    );
    let _ = writeln!(
        out,
        "<defs><clipPath id=\"data\"><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/></clipPath></defs>",
        a.left, a.top, a.width, a.height
    );
    let _ = writeln!(
        out,
        "<g transform=\"translate({ox:.2},{oy:.2})\">\n<g clip-path=\"url(#data)\">"
    );
    if let Some(bg) = plot.background {
        let _ = writeln!(
            out,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" {}/>",
            a.left,
            a.top,
            a.width,
            a.height,
            fill(bg)
        );
    }
    for b in &plot.bands {
        let (Some(x0), Some(x1)) = (tr.x_to_pixel(b.x0), tr.x_to_pixel(b.x1)) else {
            continue;
        };
        let (lo, hi) = (x0.min(x1).max(a.left), x0.max(x1).min(a.right()));
        if lo < hi {
            let _ = writeln!(
                out,
                "<rect class=\"band\" x=\"{lo:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" {}/>",
                a.top,
                hi - lo,
                a.height,
                fill(b.color)
            );
        }
    }
    for area in &plot.areas {
        // the upper edge left to right, the lower back: one polygon a run of mapped points
        let px: Vec<Option<[f64; 3]>> = area
            .points
            .iter()
            .map(|&[x, lo, hi]| Some([tr.x_to_pixel(x)?, tr.y_to_pixel(lo)?, tr.y_to_pixel(hi)?]))
            .collect();
        for run in px.split(Option::is_none) {
            let run: Vec<[f64; 3]> = run.iter().flatten().copied().collect();
            if run.len() < 2 {
                continue;
            }
            let mut d = String::new();
            for (i, p) in run.iter().enumerate() {
                let _ = write!(
                    d,
                    "{}{:.2},{:.2}",
                    if i == 0 { "M" } else { " L" },
                    p[0],
                    p[2]
                );
            }
            for p in run.iter().rev() {
                let _ = write!(d, " L{:.2},{:.2}", p[0], p[1]);
            }
            let _ = writeln!(
                out,
                "<path class=\"area\" d=\"{d} Z\" {}/>",
                fill(area.color)
            );
        }
    }
    if let Some(g) = plot.grid {
        let minor = g.color.with_alpha(g.color.0[3] * 0.5);
        let w = f64::from(g.width);
        for (t, px) in tr.x_ticks(g.target_ticks) {
            let c = if t.major { g.color } else { minor };
            let _ = writeln!(
                out,
                "<line x1=\"{px:.2}\" y1=\"{:.2}\" x2=\"{px:.2}\" y2=\"{:.2}\" {}/>",
                a.top,
                a.bottom(),
                stroke(c, w)
            );
        }
        for (t, py) in tr.y_ticks(g.target_ticks) {
            let c = if t.major { g.color } else { minor };
            let _ = writeln!(
                out,
                "<line x1=\"{:.2}\" y1=\"{py:.2}\" x2=\"{:.2}\" y2=\"{py:.2}\" {}/>",
                a.left,
                a.right(),
                stroke(c, w)
            );
        }
    }
    for s in &plot.series {
        if let Some(style) = s.line {
            let mut d = String::new();
            let mut pen_down = false;
            for p in &s.points {
                match tr.to_pixel(*p) {
                    Some([x, y]) => {
                        let _ = write!(d, "{}{x:.2} {y:.2}", if pen_down { " L" } else { " M" });
                        pen_down = true;
                    }
                    None => pen_down = false,
                }
            }
            if d.is_empty() {
                continue;
            }
            let (width, dash) = match style {
                LineStyle::Solid { width } => (width, String::new()),
                LineStyle::Dashed { width, dash, gap } => {
                    (width, format!(" stroke-dasharray=\"{dash:.2} {gap:.2}\""))
                }
            };
            let _ = writeln!(
                out,
                "<path class=\"series\" d=\"{}\" fill=\"none\" {}{dash} stroke-linecap=\"round\" stroke-linejoin=\"round\"/>",
                d.trim_start(),
                stroke(s.color, f64::from(width))
            );
        }
        if let Some(m) = s.markers {
            let _ = writeln!(out, "<g class=\"markers\" {}>", fill(m.color));
            for [x, y] in s.points.iter().filter_map(|&p| tr.to_pixel(p)) {
                let _ = writeln!(
                    out,
                    "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{:.2}\"/>",
                    m.radius
                );
            }
            let _ = writeln!(out, "</g>");
        }
    }
    let _ = writeln!(out, "</g>");
    // the frame, ticks and their labels, outside the clip
    let _ = writeln!(
        out,
        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"none\" {}/>",
        a.left,
        a.top,
        a.width,
        a.height,
        stroke(fig.frame_color, 1.0)
    );
    let fs = fig.font_size;
    for (t, px) in tr.x_ticks(7).into_iter().filter(|(t, _)| t.major) {
        let _ = writeln!(
            out,
            "<line x1=\"{px:.2}\" y1=\"{:.2}\" x2=\"{px:.2}\" y2=\"{:.2}\" {}/>",
            a.bottom(),
            a.bottom() + 4.0,
            stroke(fig.frame_color, 1.0)
        );
        let label = Text {
            x: px,
            y: a.bottom() + 5.0 + fs,
            text: t.label,
            color: fig.text_color,
            anchor: Anchor::Middle,
            size: fs,
        };
        text(&mut out, &label);
    }
    for (t, py) in tr.y_ticks(6).into_iter().filter(|(t, _)| t.major) {
        let _ = writeln!(
            out,
            "<line x1=\"{:.2}\" y1=\"{py:.2}\" x2=\"{:.2}\" y2=\"{py:.2}\" {}/>",
            a.left - 4.0,
            a.left,
            stroke(fig.frame_color, 1.0)
        );
        let label = Text {
            x: a.left - 6.0,
            y: py + 0.35 * fs,
            text: t.label,
            color: fig.text_color,
            anchor: Anchor::End,
            size: fs,
        };
        text(&mut out, &label);
    }
    let title = fs * 13.0 / 11.0;
    let _ = writeln!(out, "<g class=\"axis-labels\">");
    text(
        &mut out,
        &Text {
            x: a.left + 0.5 * a.width,
            y: a.bottom() + 20.0 + title,
            text: fig.x_label.to_string(),
            color: fig.text_color,
            anchor: Anchor::Middle,
            size: title,
        },
    );
    text(
        &mut out,
        &Text {
            x: a.left - 44.0,
            y: a.top - 4.0,
            text: fig.y_label.to_string(),
            color: fig.text_color,
            anchor: Anchor::Start,
            size: title,
        },
    );
    let _ = writeln!(out, "</g>\n</g>");
    for s in &fig.swatches {
        let _ = writeln!(
            out,
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" {}/>",
            s.from[0],
            s.from[1],
            s.to[0],
            s.to[1],
            stroke(s.color, s.width)
        );
    }
    for t in &fig.texts {
        text(&mut out, t);
    }
    let _ = writeln!(out, "</svg>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{Axis, PlotArea, PlotTransform, Series};

    #[test]
    fn an_area_is_a_closed_polygon_per_run_of_mapped_points() {
        use crate::render::Area;
        let t = PlotTransform::new(
            Axis::linear(0.0, 10.0),
            Axis::linear(0.0, 10.0),
            PlotArea::new(0.0, 0.0, 100.0, 100.0),
        );
        let mut plot = Plot::new(t);
        // a NaN point splits it into two polygons: the upper edge out, the lower back
        plot.areas.push(Area {
            points: vec![
                [0.0, 1.0, 2.0],
                [5.0, 1.0, 6.0],
                [f64::NAN; 3],
                [6.0, 0.0, 5.0],
                [10.0, 0.0, 5.0],
            ],
            color: Rgba::new(0.0, 0.0, 1.0, 0.25),
        });
        let fig = Figure {
            plot: &plot,
            width: 120.0,
            height: 120.0,
            origin: [10.0, 10.0],
            background: Rgba::WHITE,
            text_color: Rgba::BLACK,
            frame_color: Rgba::BLACK,
            x_label: "x",
            y_label: "y",
            font_size: 11.0,
            texts: Vec::new(),
            swatches: Vec::new(),
        };
        let s = svg(&fig);
        assert_eq!(s.matches("<path class=\"area\"").count(), 2, "{s}");
        assert!(
            s.contains("d=\"M0.00,80.00 L50.00,40.00 L50.00,90.00 L0.00,90.00 Z\""),
            "{s}"
        );
        assert!(s.contains("fill-opacity=\"0.250\""), "{s}");
    }

    #[test]
    fn a_break_in_the_data_starts_a_subpath_of_the_same_path() {
        let t = PlotTransform::new(
            Axis::log10(0.1, 10.0),
            Axis::linear(0.0, 1.0),
            PlotArea::new(0.0, 0.0, 100.0, 50.0),
        );
        let mut plot = Plot::new(t);
        // -1 cannot be shown on a log axis: the line breaks there
        plot.series.push(Series::dashed(
            vec![[0.1, 0.0], [1.0, 0.5], [-1.0, 0.5], [10.0, 1.0]],
            Rgba::new(1.0, 0.0, 0.0, 0.5),
            2.0,
            6.0,
            3.0,
        ));
        let fig = Figure {
            plot: &plot,
            width: 160.0,
            height: 100.0,
            origin: [50.0, 10.0],
            background: Rgba::WHITE,
            text_color: Rgba::BLACK,
            frame_color: Rgba::BLACK,
            x_label: "x <a & b>",
            y_label: "y",
            font_size: 11.0,
            texts: Vec::new(),
            swatches: Vec::new(),
        };
        let s = svg(&fig);
        assert_eq!(s.matches("<path class=\"series\"").count(), 1);
        assert!(
            s.contains("d=\"M0.00 50.00 L50.00 25.00 M100.00 0.00\""),
            "{s}"
        );
        assert!(s.contains("stroke-dasharray=\"6.00 3.00\""));
        assert!(s.contains("stroke=\"#ff0000\"") && s.contains("stroke-opacity=\"0.500\""));
        assert!(s.contains("x &lt;a &amp; b&gt;"));
    }
}
