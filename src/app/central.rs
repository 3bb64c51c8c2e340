//! The central view: the resonance plot (cached between frames) with its labels and legend, and
//! below it the loop, the damper (side section or front view) and the readouts at the selected γ.

use egui::{Align2, FontId, Pos2, Rect, RichText, Stroke, Ui, UiBuilder, Vec2};
use std::sync::Arc;

use super::Explorer;
use super::hover;
use super::readouts;
use super::resonance::{self, LegendEntry, Resonance};
use super::views::{self, color32};
use crate::model::friction::Friction;

impl Explorer {
    /// The line widths' scale: the display's pixels per point (larger in presentation mode).
    pub(super) fn line_scale(ui: &Ui) -> f32 {
        ui.ctx().pixels_per_point()
    }

    /// The resonance curves `height` points high across the available width, with their axes,
    /// labels, hover readout and (where `legend`) the legend below; a click or drag selects γ.
    pub(super) fn resonance_view(&mut self, ui: &mut Ui, height: f32, legend: bool) {
        let dark = self.state.dark;
        let line_scale = Self::line_scale(ui);
        let (rect, resp) = views::allocate_plot(ui, Vec2::new(ui.available_width(), height));
        let size = views::area_px(ui, rect);
        let fraction = |x: f32| f64::from((x - rect.left()) / rect.width().max(1.0));
        let x_scale = self
            .curves
            .first()
            .map_or(1.0, |c| resonance::Scale::of(c, &self.state).x);
        if (resp.clicked() || resp.dragged())
            && let Some(pos) = resp.interact_pointer_pos()
        {
            let axis = resonance::x_axis(&self.curves, &self.state);
            let g = resonance::value_at(&axis, fraction(pos.x)) / x_scale;
            if g.is_finite() {
                self.state.selected_gamma = g.clamp(self.state.gamma_min, self.state.gamma_max);
            }
        }
        let validation = self.validator.shown(&self.curves);
        // what the resonance plot shows changes with a solve, a validation, a pin, a view
        // setting or its size, not with the animation: the plot (and its transform) is rebuilt,
        // and uploaded, only then
        let key = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            let st = &self.state;
            (self.generation, validation.map(<[_]>::len), dark).hash(&mut h);
            (st.show_a1, st.show_a2, st.log_amplitude, st.log_gamma).hash(&mut h);
            (st.x_unit, st.order.to_bits(), st.amp_unit).hash(&mut h);
            (self.pins.generation(), line_scale.to_bits()).hash(&mut h);
            self.first_harmonic.generation().hash(&mut h);
            (self.runup_shown().is_some(), self.runup.generation()).hash(&mut h);
            (self.orders_shown().is_some(), self.orders.generation()).hash(&mut h);
            let envelope = self.tolerance.envelope_generation();
            (self.envelope_shown().is_some(), envelope).hash(&mut h);
            st.selected_gamma.to_bits().hash(&mut h);
            (size[0].to_bits(), size[1].to_bits()).hash(&mut h);
            h.finish()
        };
        let (plot, labels, peaks) = match &self.resonance {
            Some((k, r)) if *k == key => (r.plot.clone(), r.labels.clone(), r.peaks.clone()),
            _ => {
                let t = resonance::transform(&self.curves, self.behind(), &self.state, size);
                let r: Resonance = resonance::build(
                    &self.curves,
                    self.behind(),
                    &self.state,
                    t,
                    validation,
                    dark,
                    line_scale,
                    true,
                );
                let out = (r.plot.clone(), r.labels.clone(), r.peaks.clone());
                self.resonance = Some((key, r));
                out
            }
        };
        let t = plot.transform;
        views::paint_plot(ui, ui.scope_id().with("resonance"), rect, plot, Some(key));
        let x_label = resonance::x_label(&self.curves, &self.state);
        views::axes(ui, rect, &t, &x_label, self.state.amp_unit.axis_label());
        let ppp = f64::from(ui.ctx().pixels_per_point());
        let painter = ui.painter_at(rect);
        for l in &labels {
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
        for m in &peaks {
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
            let under = hover::curve_under(
                &self.curves,
                self.pins.curves(),
                &self.state,
                &t,
                x,
                y_px,
                10.0 * ppp,
            );
            let mut text =
                hover::hover_text(&self.curves, self.pins.curves(), &self.state, x, under);
            if let (Some(r), Some(first)) = (self.runup_shown(), self.curves.first()) {
                let k = resonance::Scale::of(first, &self.state);
                if let Some(line) = r.hover_line(x, k.x, k.y, self.state.amp_unit) {
                    text.push('\n');
                    text.push_str(&line);
                }
            }
            if let (Some(o), Some(first)) = (self.orders_shown(), self.curves.first()) {
                let k = resonance::Scale::of(first, &self.state);
                let line = o.hover_line(x, first.derived.omega0, k.x, k.y, self.state.amp_unit);
                if let Some(line) = line {
                    text.push('\n');
                    text.push_str(&line);
                }
            }
            resp.on_hover_text_at_pointer(text);
        }
        if legend {
            let simulated = self.validation_shown().is_some();
            let entries = resonance::legend_entries(&self.curves, self.behind(), self.state.dark);
            legend_ui(ui, &entries, resonance::legend_note(simulated));
        }
    }

    pub(super) fn central(&mut self, ui: &mut Ui) {
        // what the Resonance, Design and Engine switch takes at the top right, with a gap
        const TABS_WIDTH: f32 = 225.0;
        let dark = self.state.dark;
        self.damper.begin_frame();
        // the switch to the Design view, at the top right (over the plot's top margin)
        let tabs = {
            let r = ui.available_rect_before_wrap();
            Rect::from_min_max(
                Pos2::new(r.right() - 260.0, r.top()),
                Pos2::new(r.right(), r.top() + 18.0),
            )
        };
        if !self.tour.is_on() && self.design.tab == super::design::CentralTab::Design {
            self.design_view(ui);
            self.central_tabs(ui, tabs);
            return;
        }
        if !self.tour.is_on() && self.design.tab == super::design::CentralTab::Engine {
            self.engine_view(ui);
            if self.engine.only.is_none() {
                self.central_tabs(ui, tabs);
            }
            return;
        }
        // presenting, the lower row gets more, and most on a step about the damper (the first)
        let share = match (self.tour.is_on(), self.tour.focus()) {
            (false, _) => 0.58,
            (true, Some(super::present::Focus::Below)) => 0.36,
            (true, _) => 0.48,
        };
        self.resonance_view(ui, (ui.available_height() * share).max(160.0), true);
        if !self.tour.is_on() {
            self.central_tabs(ui, tabs);
            // what the plot shows, left of the switch and clear of the amplitude axis's title;
            // cut where a wide panel leaves the plot too narrow for the whole row
            let left = ui.min_rect().left() + 90.0;
            let strip = Rect::from_min_max(
                Pos2::new(
                    (tabs.right() - TABS_WIDTH - super::panel::VIEW_STRIP_WIDTH).max(left),
                    tabs.top(),
                ),
                Pos2::new(tabs.right() - TABS_WIDTH, tabs.bottom() + 4.0),
            );
            let mut strip_ui = ui.new_child(
                egui::UiBuilder::new()
                    .max_rect(strip)
                    .layout(egui::Layout::right_to_left(egui::Align::Center)),
            );
            strip_ui.set_clip_rect(strip.intersect(ui.clip_rect()));
            super::panel::view_strip_ui(&mut strip_ui, &mut self.state);
        }
        // the loop, the damper and the readouts at the selected γ
        let Some(s) = views::selected_solution(&self.curves, self.state.selected_gamma).cloned()
        else {
            return;
        };
        let Some(curve) = self.curves.first() else {
            return;
        };
        let friction = Friction::of(&curve.params, &curve.derived);
        let theta = self.damper.phase();
        let h = (ui.available_height() - 6.0).max(120.0);
        let label = curve.label.clone();
        // three columns, each clipped to its own rect: the loop, the damper, the readouts
        // (presenting, the damper takes the readouts' room)
        let (row, _) =
            ui.allocate_exact_size(Vec2::new(ui.available_width(), h), egui::Sense::hover());
        let presenting = self.tour.is_on();
        let shares = if presenting {
            [0.34, 0.66]
        } else {
            [0.30, 0.36]
        };
        let gap = ui.spacing().item_spacing.x;
        let w0 = (row.width() * shares[0]).max(120.0);
        let w1 = (row.width() * shares[1]).max(120.0);
        let loop_rect = Rect::from_min_size(row.min, Vec2::new(w0, h));
        let damper_rect = Rect::from_min_size(row.min + Vec2::new(w0 + gap, 0.0), Vec2::new(w1, h));
        let info_rect =
            Rect::from_min_max(Pos2::new(damper_rect.right() + gap, row.top()), row.max);
        let column = |ui: &mut Ui, r: Rect| {
            let mut c = ui.new_child(
                UiBuilder::new()
                    .max_rect(r)
                    .layout(egui::Layout::top_down(egui::Align::Min)),
            );
            c.set_clip_rect(r.intersect(ui.clip_rect()));
            c
        };
        let mut col = column(ui, loop_rect);
        let (rect, _) = views::allocate_plot(&mut col, loop_rect.size());
        let lp = views::loop_plot(&s, &friction, theta, views::area_px(&col, rect), dark);
        let lt = lp.transform;
        views::paint_plot(&col, col.scope_id().with("loop"), rect, Arc::new(lp), None);
        views::axes(&col, rect, &lt, "φ1 [µrad]", "M [N m]");
        views::ms_labels(&col, rect, &lt, s.ms);
        let mut col = column(ui, damper_rect);
        self.damper.ui(
            &mut col,
            &s,
            &friction,
            &mut self.state.schematic,
            presenting,
        );
        if presenting || info_rect.width() < 40.0 {
            return;
        }
        let mut ui = column(ui, info_rect);
        let shown = readouts::Shown {
            curves: &self.curves,
            pins: &self.pins,
            claims: &self.claims,
        };
        self.info.ui(&mut ui, &s, &label, &mut self.state, shown);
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
