//! The resonance plot as a vector picture: the same plot as the window's, laid out the same
//! way (the plot's margins, its labels, the legend below), for papers and slides.

use super::resonance::{self, Behind};
use super::state::AppState;
use super::{Explorer, views};
use crate::model::grid::Curve;
use crate::model::time_domain::SimResult;
use crate::render::Rgba;
use crate::render::svg::{self, Anchor, Swatch, Text};

const FONT: f64 = 11.0;

/// One item of the legend: a swatch (colour, width) or none, its text and the text's colour.
type Item = (Option<(Rgba, f64)>, String, Rgba);

/// A rough width of `text` at `size` (the reader's font decides the real one).
fn text_width(text: &str, size: f64) -> f64 {
    0.56 * size * text.chars().count() as f64
}

/// The resonance plot of `curves` (and those `behind` them) as SVG, `width`×`height` pixels.
pub fn resonance_svg(
    curves: &[Curve],
    behind: Behind,
    state: &AppState,
    validation: Option<&[SimResult]>,
    width: u32,
    height: u32,
) -> String {
    let (w, h) = (f64::from(width.max(64)), f64::from(height.max(64)));
    let dark = state.dark;
    let (page, text_color, frame) = if dark {
        (
            Rgba::from_srgba_u8([27, 27, 27, 255]),
            Rgba::from_srgba_u8([210, 210, 210, 255]),
            Rgba::from_srgba_u8([120, 120, 120, 255]),
        )
    } else {
        (
            Rgba::from_srgba_u8([248, 248, 248, 255]),
            Rgba::from_srgba_u8([30, 30, 30, 255]),
            Rgba::from_srgba_u8([140, 140, 140, 255]),
        )
    };
    // the legend's rows first, so the plot gets what they leave
    let entries = resonance::legend_entries(curves, behind, dark);
    let row_h = FONT + 6.0;
    let mut texts = Vec::new();
    let mut swatches = Vec::new();
    let mut items: Vec<Item> = Vec::new();
    for e in &entries {
        items.push((
            Some((e.a2, if e.pinned { 2.0 } else { 2.5 })),
            e.names[0].into(),
            text_color,
        ));
        items.push((Some((e.a1, 1.5)), e.names[1].into(), text_color));
        items.push((None, format!("{}   ", e.text), text_color));
    }
    items.push((
        None,
        resonance::legend_note(validation.is_some()).into(),
        frame,
    ));
    items.push((None, resonance::annotation(state), frame));
    let mut rows: Vec<Vec<(f64, usize)>> = vec![Vec::new()];
    let mut x = 8.0;
    for (i, (sw, t, _)) in items.iter().enumerate() {
        let iw = sw.map_or(0.0, |_| 22.0) + text_width(t, FONT) + 6.0;
        if x + iw > w - 8.0 && x > 8.0 {
            rows.push(Vec::new());
            x = 8.0;
        }
        if let Some(r) = rows.last_mut() {
            r.push((x, i));
        }
        x += iw;
    }
    let legend_h = rows.len() as f64 * row_h + 6.0;
    let m = views::MARGIN;
    let area = [
        (w - f64::from(m.left) - f64::from(m.right)).max(10.0),
        (h - legend_h - f64::from(m.top) - f64::from(m.bottom)).max(10.0),
    ];
    let origin = [f64::from(m.left), f64::from(m.top)];
    for (k, row) in rows.iter().enumerate() {
        let y = h - legend_h + 4.0 + (k as f64 + 0.75) * row_h;
        for &(x, i) in row {
            let (sw, t, c) = &items[i];
            let mut tx = x;
            if let Some((color, width)) = sw {
                swatches.push(Swatch {
                    from: [x, y - 0.35 * FONT],
                    to: [x + 18.0, y - 0.35 * FONT],
                    color: *color,
                    width: *width,
                });
                tx += 22.0;
            }
            texts.push(Text {
                x: tx,
                y,
                text: t.trim_end().to_string(),
                color: *c,
                anchor: Anchor::Start,
                size: FONT,
            });
        }
    }
    let t = resonance::transform(curves, behind, state, area);
    let r = resonance::build(curves, behind, state, t, validation, dark, 1.0, false);
    for l in &r.labels {
        texts.push(Text {
            x: origin[0] + l.px[0] - 3.0,
            y: origin[1] + l.px[1] - 4.0,
            text: l.text.clone(),
            color: l.color,
            anchor: Anchor::End,
            size: 12.0,
        });
    }
    for m in &r.peaks {
        texts.push(Text {
            x: origin[0] + m.label_px[0],
            y: origin[1] + m.label_px[1] - 3.0,
            text: m.text.clone(),
            color: m.color,
            anchor: Anchor::Middle,
            size: 12.0,
        });
    }
    let x_label = resonance::x_label(curves, state);
    svg::svg(&svg::Figure {
        plot: &r.plot,
        width: w,
        height: h,
        origin,
        background: page,
        text_color,
        frame_color: frame,
        x_label: &x_label,
        y_label: state.amp_unit.axis_label(),
        font_size: FONT,
        texts,
        swatches,
    })
}

impl Explorer {
    /// The resonance plot shown, as SVG of `size` pixels.
    pub fn svg(&self, size: [u32; 2]) -> String {
        resonance_svg(
            self.solves.curves(),
            self.behind(),
            &self.state,
            self.validator.shown(self.solves.curves()),
            size[0],
            size[1],
        )
    }

    /// The curves as the CLI's CSV, with a column of the frequency unit shown where it is not γ.
    pub fn csv(&self) -> String {
        let unit = self.state.x_unit;
        let order = self.state.order;
        let factor = |c: &Curve| unit.factor(c.derived.omega0, order);
        let x = unit
            .csv_column()
            .map(|name| (name, &factor as &dyn Fn(&Curve) -> f64));
        crate::io::report::curves_csv_with_x(self.solves.curves(), x)
    }
}
