//! The sweet spot: the best value of one key for the Design view's objective, as a marker under
//! that key's slider (its tooltip gives the value, the objective and every other local optimum)
//! and as the curve of the objective against the key.

use egui::{Rect, Shape, Stroke, Ui, pos2, vec2};

use super::Explorer;
use super::design::{plus_minus, show_value};
use super::panel::Sliders;
use crate::format::units::XUnit;
use crate::model::Key;
use crate::model::params::UiScale;
use crate::render::{
    Axis, Band as PlotBand, GridStyle, Plot, PlotArea, PlotTransform, Rgba, Series,
};
use crate::study::objective::Band;
use crate::study::optimize::{Bound, Optimization};

/// The sweet spot's colour, on the slider and on the curve.
pub const MARKER: [u8; 4] = [44, 160, 44, 255];

/// Where along egui's slider rail (0 to 1) the handle of value `v` (engineering units) sits:
/// egui's own mapping, logarithmic from the smallest positive value where the range starts at 0.
pub fn slider_fraction(sc: &UiScale, v: f64) -> f64 {
    let (min, max) = (sc.min, sc.max);
    if v <= min {
        return 0.0;
    }
    if v >= max {
        return 1.0;
    }
    if sc.log && min >= 0.0 {
        // as the panel tells egui: the smallest positive value is the range's start, or 1e-3
        let lo = if min > 0.0 { min } else { 1e-3 };
        let (a, b) = (lo.log10(), max.log10());
        ((v.log10() - a) / (b - a)).clamp(0.0, 1.0)
    } else {
        (v - min) / (max - min)
    }
}

/// The x of the handle of value `v` on a rail (points): egui keeps the handle's centre a handle
/// radius (a 2.5th of the rail's height) inside each end.
pub fn rail_x(sc: &UiScale, rail: Rect, v: f64) -> f32 {
    let radius = rail.height() / 2.5;
    let (a, b) = (rail.left() + radius, rail.right() - radius);
    a + (b - a) * slider_fraction(sc, v) as f32
}

/// What the marker's tooltip says.
/// Frequencies in `unit` (engine `order`), by the ω0 of the design each belongs to.
pub fn marker_text(o: &Optimization, unit: XUnit, order: f64) -> String {
    let spec = &o.spec;
    let key = spec.key;
    let info = spec.study.objective.info();
    let w0 = |p: Result<crate::model::DamperParams, _>| {
        p.ok().and_then(|p| p.derived().ok()).map(|d| d.omega0)
    };
    let base = w0(Ok::<_, crate::model::ModelError>(spec.base));
    let band = match spec.study.band {
        Band::Range { min, max } => format!("over {}", unit.band(min, max, base, order)),
        Band::At(g) => format!("at {}", unit.at(g, base, order)),
    };
    let mut s = format!(
        "sweet spot of {} for {} ({}) {band}, {}",
        key.info().symbol,
        info.name,
        info.direction.name(),
        spec.study.solver.resolve(&spec.base).legend()
    );
    if !spec.study.limits.is_empty() {
        s.push_str(&format!(
            ", subject to {}",
            spec.study.limits.texts().join(", ")
        ));
    }
    for (k, opt) in o.optima.iter().enumerate() {
        let value = opt
            .evaluation
            .value
            .map_or("–".into(), |v| show_value(info.objective, v));
        let gamma = opt.evaluation.gamma.map_or(String::new(), |g| {
            format!(" at {}", unit.at(g, w0(spec.base.with(key, opt.x)), order))
        });
        let line = format!(
            "{} = {}: {} = {value}{}{gamma}",
            key.info().symbol,
            key.ui().sig(opt.x, 3),
            info.name,
            plus_minus(opt.evaluation.error_estimate)
        );
        if k == 0 {
            s.push_str(&format!("\n{line}"));
            if let Some(b) = opt.at_bound {
                s.push_str(&format!(
                    "\nthe {} end of the range searched ({} to {}): the objective still \
                     improves beyond it",
                    match b {
                        Bound::Lower => "lower",
                        Bound::Upper => "upper",
                    },
                    key.ui().sig(spec.min, 3),
                    key.ui().sig(spec.max, 3)
                ));
            }
            if let Some(l) = opt.on_limit {
                s.push_str(&format!(
                    "\non the edge of the limit {}: the objective improves beyond it",
                    l.text()
                ));
            }
            let flags = opt.evaluation.flags.names();
            if !flags.is_empty() {
                s.push_str(&format!("\nflagged: {}", flags.join(", ")));
            }
        } else {
            if k == 1 {
                s.push_str("\nother local optima:");
            }
            s.push_str(&format!("\n  {line}"));
        }
    }
    s
}

/// The objective against the key over the range searched (the scan), the optima marked and
/// a line at the key's current value `current` (SI); `size` in physical pixels.
pub fn objective_plot(o: &Optimization, current: f64, size: [f64; 2], dark: bool) -> Plot {
    let spec = &o.spec;
    let f = spec.key.ui().factor;
    let x = Axis::spaced(spec.min * f, spec.max * f, spec.log);
    let values: Vec<f64> = o
        .scan
        .iter()
        .filter_map(|(_, e)| e.value)
        .chain(o.optima.iter().filter_map(|p| p.evaluation.value))
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let y = if !(lo.is_finite() && hi.is_finite()) {
        Axis::linear(0.0, 1.0)
    } else if lo > 0.0 && hi / lo > 20.0 {
        Axis::log10(lo / 1.2, hi * 1.2)
    } else {
        let pad = 0.06 * (hi - lo).max(hi.abs() * 1e-3).max(1e-12);
        Axis::linear(lo - pad, hi + pad)
    };
    let t = PlotTransform::new(x, y, PlotArea::new(0.0, 0.0, size[0], size[1]));
    let mut plot = Plot::new(t);
    plot.background = Some(if dark {
        Rgba::from_srgba_u8([20, 22, 26, 255])
    } else {
        Rgba::WHITE
    });
    plot.grid = Some(GridStyle::default());
    // the stretches of the key where the design breaks a limit, shaded: from half-way to the
    // scan's feasible neighbours (in the scan's own spacing)
    let mid = |a: f64, b: f64| {
        if spec.log {
            (a * b).sqrt()
        } else {
            0.5 * (a + b)
        }
    };
    let n = o.scan.len();
    for (i, (k, e)) in o.scan.iter().enumerate() {
        if e.feasible() {
            continue;
        }
        let x0 = if i == 0 { *k } else { mid(o.scan[i - 1].0, *k) };
        let x1 = if i + 1 == n {
            *k
        } else {
            mid(*k, o.scan[i + 1].0)
        };
        let shade = if dark {
            Rgba::new(0.6, 0.6, 0.6, 0.22)
        } else {
            Rgba::new(0.3, 0.3, 0.3, 0.18)
        };
        match plot.bands.last_mut() {
            Some(b) if b.x1 == x0 * f => b.x1 = x1 * f,
            _ => plot.bands.push(PlotBand {
                x0: x0 * f,
                x1: x1 * f,
                color: shade,
            }),
        }
    }
    let line = super::views::color(0);
    let pts: Vec<[f64; 2]> = o
        .scan
        .iter()
        .map(|(k, e)| [k * f, e.value.unwrap_or(f64::NAN)])
        .collect();
    plot.series.push(Series::line(pts, line, 2.0));
    let flagged: Vec<[f64; 2]> = o
        .scan
        .iter()
        .filter(|(_, e)| !e.flags.is_empty())
        .filter_map(|(k, e)| e.value.map(|v| [k * f, v]))
        .collect();
    if !flagged.is_empty() {
        plot.series
            .push(Series::markers(flagged, line.with_alpha(0.55), 2.0));
    }
    let grey = if dark {
        Rgba::new(0.85, 0.85, 0.85, 0.7)
    } else {
        Rgba::new(0.2, 0.2, 0.2, 0.7)
    };
    plot.series.push(Series::line(
        vec![[current * f, y.min], [current * f, y.max]],
        grey,
        1.0,
    ));
    let marker = Rgba::from_srgba_u8(MARKER);
    for (k, opt) in o.optima.iter().enumerate().rev() {
        if let Some(v) = opt.evaluation.value {
            let r = if k == 0 { 5.0 } else { 3.5 };
            plot.series
                .push(Series::markers(vec![[opt.x * f, v]], marker, r));
        }
    }
    plot
}

impl Explorer {
    /// The sweet spot as it stands: its optimisation and whether it is of the current
    /// parameters (else it is being sought again).
    fn sweet_spot(&self) -> Option<(&Optimization, bool)> {
        let (spec, r) = self.design.optimum()?;
        let o = r.as_ref().ok().filter(|o| !o.optima.is_empty())?;
        let current = self
            .design
            .settings
            .optimize_spec(&self.state.params, &self.state.solver.spec());
        let current = current.ok() == Some(*spec);
        Some((o, current))
    }

    /// The sweet spot's note for its slider's tooltip (the marker under the rail is too small a
    /// target of its own).
    pub(super) fn sweet_spot_notes(&self) -> Vec<(crate::model::Key, String)> {
        let Some((o, current)) = self.sweet_spot() else {
            return Vec::new();
        };
        let mut text = format!(
            "{}\n(the green mark under the rail)",
            marker_text(o, self.state.x_unit, self.state.order)
        );
        if !current {
            text.push_str("\n(the parameters changed: being sought again)");
        }
        vec![(o.spec.key, text)]
    }

    /// The sweet spot's marker under its key's slider (after the panel's sliders are laid out);
    /// grey while it is sought again for changed parameters.
    pub(super) fn sweet_spot_marker(&self, ui: &Ui, sliders: &Sliders) {
        let Some((o, current)) = self.sweet_spot() else {
            return;
        };
        let [r, g, b, _] = MARKER;
        let color = if current {
            egui::Color32::from_rgb(r, g, b)
        } else {
            ui.visuals().weak_text_color()
        };
        rail_marker(ui, sliders, o.spec.key, o.optima[0].x, color);
    }
}

/// A triangle under `key`'s slider rail at `value` (SI units), pointing up at it.
pub fn rail_marker(ui: &Ui, sliders: &Sliders, key: Key, value: f64, color: egui::Color32) {
    let Some(&(_, row)) = sliders.rails.iter().find(|(k, _)| *k == key) else {
        return;
    };
    let sc = key.ui();
    let thickness = ui
        .text_style_height(&egui::TextStyle::Body)
        .max(ui.spacing().interact_size.y);
    let rail = Rect::from_min_size(
        pos2(row.left(), row.center().y - 0.5 * thickness),
        vec2(ui.spacing().slider_width, thickness),
    );
    let x = rail_x(&sc, rail, value * sc.factor);
    let (tip, base) = (rail.center().y + 4.0, rail.bottom() + 2.0);
    let triangle = vec![pos2(x, tip), pos2(x + 5.0, base), pos2(x - 5.0, base)];
    ui.painter()
        .add(Shape::convex_polygon(triangle, color, Stroke::NONE));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Key;

    #[test]
    fn the_marker_follows_egui_s_mapping_of_each_slider() {
        let p = Key::P.ui();
        assert_eq!(slider_fraction(&p, 0.05), 0.0);
        assert_eq!(slider_fraction(&p, 10.0), 1.0);
        // a decade and a bit: log10(0.6/0.05) / log10(200)
        let t = slider_fraction(&p, 0.6);
        assert!((t - (12.0f64).log10() / 200f64.log10()).abs() < 1e-12);
        // C's rail is logarithmic from egui's smallest positive value 1e-3 up to 1000
        let c = Key::C.ui();
        assert!((slider_fraction(&c, 1.0) - 0.5).abs() < 1e-12);
        let mm = Key::Mm.ui();
        assert_eq!(slider_fraction(&mm, 0.0), 0.5);
        let rail = Rect::from_min_size(pos2(10.0, 0.0), vec2(100.0, 20.0));
        assert_eq!(rail_x(&p, rail, 10.0), 102.0);
        assert_eq!(rail_x(&p, rail, 0.01), 18.0);
    }

    #[test]
    fn the_stretch_of_the_key_that_breaks_the_limit_is_shaded_and_the_tooltip_names_the_edge() {
        use crate::model::solver::SolverSpec;
        use crate::model::{Backbone, DamperParams};
        use crate::study::limits::Limits;
        use crate::study::objective::{Objective, Study};
        use crate::study::optimize::{OptimizeSpec, optimize};
        let base = DamperParams {
            backbone: Backbone::Capped,
            ..Default::default()
        };
        let study = Study::new(
            Objective::WorkDiscs,
            Band::At(0.3),
            SolverSpec::first_harmonic(),
        )
        .unwrap()
        .with_limits(Limits::parse(&["peak-a1<=1.5"]).unwrap())
        .unwrap();
        let spec = OptimizeSpec::new(Key::P, (1e4, 1e6), None, 41, study, base).unwrap();
        let o = optimize(&spec).unwrap();
        let plot = objective_plot(&o, 6e4, [400.0, 200.0], true);
        let f = Key::P.ui().factor;
        for (k, e) in &o.scan {
            let shaded = plot.bands.iter().any(|b| b.x0 <= k * f && k * f <= b.x1);
            assert_eq!(shaded, !e.feasible(), "p = {k}");
        }
        // a1 falls with p here: one stretch, from the lower end up to the limit's edge
        assert_eq!(plot.bands.len(), 1);
        let best = &o.optima[0];
        assert!(best.on_limit.is_some());
        assert!(plot.bands[0].x1 >= best.x * f * 0.9 && plot.bands[0].x1 <= best.x * f * 1.1);
        assert!(
            marker_text(&o, XUnit::Gamma, 2.0).contains("on the edge of the limit peak-a1<=1.5")
        );
    }
}
