//! The resonance plot as a component (`ResonanceView`): it keeps the plot it last built, by the
//! key of what it shows (the curves and what is drawn behind them, the view's settings, the
//! selected γ and the size, not the animation), draws it with its axes, end labels and peak
//! marks, reads the curve under the pointer, and says which γ a click or drag selects.

use egui::{Align2, FontId, Pos2, RichText, Stroke, Ui, Vec2};
use std::sync::Arc;

use super::hover;
use super::resonance::{self, Behind, LegendEntry, Resonance};
use super::state::AppState;
use super::views::{self, color32};
use crate::model::grid::Curve;
use crate::model::time_domain::SimResult;
use crate::render::Plot;

/// The resonance plot and its last build.
#[derive(Default)]
pub struct ResonanceView {
    built: Option<(u64, Resonance)>,
}

/// What the plot shows beside the design's state.
#[derive(Clone, Copy)]
pub struct Shown<'a> {
    pub curves: &'a [Curve],
    pub behind: Behind<'a>,
    /// The simulated points of the first curve, where they are of the curves shown.
    pub validation: Option<&'a [SimResult]>,
    /// Changes whenever something drawn changes that the state does not hold (a solve, a
    /// validation, a pin, an overlay).
    pub generations: u64,
}

impl ResonanceView {
    /// The plot last drawn (its data in the units shown).
    pub fn plot(&self) -> Option<Arc<Plot>> {
        self.built.as_ref().map(|(_, r)| r.plot.clone())
    }

    /// The curves `height` points high across the available width, with their axes, labels,
    /// hover readout and (where `legend`) the legend below; the γ a click or drag selects.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        height: f32,
        legend: bool,
        state: &AppState,
        shown: Shown,
    ) -> Option<f64> {
        let dark = state.dark;
        let curves = shown.curves;
        // the line widths' scale: the display's pixels per point (larger presenting)
        let line_scale = ui.ctx().pixels_per_point();
        let (rect, resp) = views::allocate_plot(ui, Vec2::new(ui.available_width(), height));
        let size = views::area_px(ui, rect);
        let fraction = |x: f32| f64::from((x - rect.left()) / rect.width().max(1.0));
        let x_scale = curves
            .first()
            .map_or(1.0, |c| resonance::Scale::of(c, state).x);
        let mut selected = None;
        if (resp.clicked() || resp.dragged())
            && let Some(pos) = resp.interact_pointer_pos()
        {
            let axis = resonance::x_axis(curves, state);
            let g = resonance::value_at(&axis, fraction(pos.x)) / x_scale;
            if g.is_finite() {
                selected = Some(g.clamp(state.gamma_min, state.gamma_max));
            }
        }
        // the plot of this frame shows the γ just selected
        let reselected;
        let state = match selected {
            Some(g) => {
                reselected = AppState {
                    selected_gamma: g,
                    ..state.clone()
                };
                &reselected
            }
            None => state,
        };
        let validation = shown.validation;
        // what the resonance plot shows changes with a solve, a validation, a pin, a view
        // setting or its size, not with the animation: the plot (and its transform) is rebuilt,
        // and uploaded, only then
        let key = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            let st = state;
            (shown.generations, validation.map(<[_]>::len), dark).hash(&mut h);
            (st.show_a1, st.show_a2, st.log_amplitude, st.log_gamma).hash(&mut h);
            (st.x_unit, st.order.to_bits(), st.amp_unit).hash(&mut h);
            line_scale.to_bits().hash(&mut h);
            st.selected_gamma.to_bits().hash(&mut h);
            (size[0].to_bits(), size[1].to_bits()).hash(&mut h);
            h.finish()
        };
        if self.built.as_ref().is_none_or(|(k, _)| *k != key) {
            let t = resonance::transform(curves, shown.behind, state, size);
            let r: Resonance = resonance::build(
                curves,
                shown.behind,
                state,
                t,
                validation,
                dark,
                line_scale,
                true,
            );
            self.built = Some((key, r));
        }
        let Some((
            _,
            Resonance {
                plot,
                labels,
                peaks,
            },
        )) = &self.built
        else {
            return selected;
        };
        let t = plot.transform;
        let id = ui.scope_id().with("resonance");
        views::paint_plot(ui, id, rect, plot.clone(), Some(key));
        let x_label = resonance::x_label(curves, state);
        views::axes(ui, rect, &t, &x_label, state.amp_unit.axis_label());
        let ppp = f64::from(ui.ctx().pixels_per_point());
        let painter = ui.painter_at(rect);
        for l in labels {
            let at = Pos2::new(
                rect.left() + (l.px[0] / ppp) as f32 - 3.0,
                rect.top() + (l.px[1] / ppp) as f32 - 2.0,
            );
            painter.text(
                at,
                Align2::RIGHT_BOTTOM,
                &l.text,
                FontId::proportional(12.0),
                color32(l.color),
            );
        }
        for m in peaks {
            let at = Pos2::new(
                rect.left() + (m.label_px[0] / ppp) as f32,
                rect.top() + (m.label_px[1] / ppp) as f32,
            );
            let font = FontId::proportional(12.0);
            let galley = painter.layout_no_wrap(m.text.clone(), font, color32(m.color));
            let text_rect = Align2::CENTER_BOTTOM.anchor_size(at, galley.size());
            // a backing so the label reads over the grid and the other curves
            painter.rect_filled(
                text_rect.expand(1.0),
                2.0,
                ui.visuals().extreme_bg_color.gamma_multiply(0.8),
            );
            painter.galley(text_rect.min, galley, color32(m.color));
        }
        if let Some(pos) = resp.hover_pos().filter(|p| rect.contains(*p)) {
            let x = resonance::value_at(&t.x, fraction(pos.x));
            let y_px = f64::from(pos.y - rect.top()) * ppp;
            let pinned = shown.behind.pinned;
            let under = hover::curve_under(curves, pinned, state, &t, x, y_px, 10.0 * ppp);
            let mut text = hover::hover_text(curves, pinned, state, x, under);
            if let Some(first) = curves.first() {
                let k = resonance::Scale::of(first, state);
                let runup = shown.behind.runup;
                let runup = runup.and_then(|r| r.hover_line(x, k.x, k.y, state.amp_unit));
                let orders = shown
                    .behind
                    .orders
                    .and_then(|o| o.hover_line(x, first.derived.omega0, k.x, k.y, state.amp_unit));
                for line in runup.into_iter().chain(orders) {
                    text.push('\n');
                    text.push_str(&line);
                }
            }
            resp.on_hover_text_at_pointer(text);
        }
        if legend {
            let entries = resonance::legend_entries(curves, shown.behind, dark);
            legend_ui(ui, &entries, resonance::legend_note(validation.is_some()));
        }
        selected
    }
}

/// The resonance plot's legend: each curve's a2 and a1 swatches and its name.
pub fn legend_ui(ui: &mut Ui, entries: &[LegendEntry], note: &str) {
    ui.horizontal_wrapped(|ui| {
        let swatch = |ui: &mut Ui, c, w: f32| {
            let (r, _) = ui.allocate_exact_size(Vec2::new(18.0, 10.0), egui::Sense::hover());
            ui.painter().line_segment(
                [r.left_center(), r.right_center()],
                Stroke::new(w, color32(c)),
            );
        };
        for e in entries {
            swatch(ui, e.a2, if e.pinned { 2.0 } else { 2.5 });
            ui.label(e.names[0]);
            swatch(ui, e.a1, 1.5);
            ui.label(e.names[1]);
            ui.label(&e.text);
            ui.add_space(10.0);
        }
        // the note on the entries' row where it fits, else cut short with the whole in its
        // tooltip: a second row pushes the lower row down (presenting at 1280 × 720)
        let room = ui.available_size_before_wrap().x;
        let text = RichText::new(note).weak();
        let whole = egui::WidgetText::from(text.clone())
            .into_galley(
                ui,
                Some(egui::TextWrapMode::Extend),
                f32::INFINITY,
                egui::TextStyle::Body,
            )
            .size()
            .x;
        if whole <= room || room < 120.0 {
            ui.label(text);
        } else {
            let h = ui.text_style_height(&egui::TextStyle::Body);
            // a cut label shows its whole text on hover
            ui.add_sized([room - 1.0, h], egui::Label::new(text).truncate());
        }
    });
}
