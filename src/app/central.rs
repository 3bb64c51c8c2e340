//! The central view: the resonance plot (`resonance_view`) and below it the loop, the damper
//! (side section or front view) and the readouts at the selected γ.

use egui::{Pos2, Rect, Ui, UiBuilder, Vec2};
use std::sync::Arc;

use super::Explorer;
use super::readouts;
use super::resonance_view;
use super::views;
use crate::model::friction::Friction;

impl Explorer {
    /// The resonance curves `height` points high across the available width, with their axes,
    /// labels, hover readout and (where `legend`) the legend below; a click or drag selects γ.
    pub(super) fn resonance_ui(&mut self, ui: &mut Ui, height: f32, legend: bool) {
        let mut view = std::mem::take(&mut self.resonance);
        let behind = self.behind();
        // what the plot shows beside the state changes with a solve, a validation, a pin or an
        // overlay, each of which counts its changes
        let generations = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            (
                self.validations,
                self.solves.generation(),
                self.pins.generation(),
            )
                .hash(&mut h);
            self.first_harmonic.generation().hash(&mut h);
            (behind.runup.is_some(), self.runup.generation()).hash(&mut h);
            (behind.orders.is_some(), self.orders.generation()).hash(&mut h);
            let envelope = self.tolerance.envelope_generation();
            (behind.envelope.is_some(), envelope).hash(&mut h);
            h.finish()
        };
        let shown = resonance_view::Shown {
            curves: self.solves.curves(),
            behind,
            validation: self.validator.shown(self.solves.curves()),
            generations,
        };
        let selected = view.ui(ui, height, legend, &self.state, shown);
        self.resonance = view;
        if let Some(g) = selected {
            self.state.selected_gamma = g;
        }
    }

    pub(super) fn central_ui(&mut self, ui: &mut Ui) {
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
            self.design_ui(ui);
            self.central_tabs_ui(ui, tabs);
            return;
        }
        if !self.tour.is_on() && self.design.tab == super::design::CentralTab::Engine {
            self.engine_ui(ui);
            if self.engine.only.is_none() {
                self.central_tabs_ui(ui, tabs);
            }
            return;
        }
        // presenting, the lower row gets more, and most on a step about the damper (the first)
        let share = match (self.tour.is_on(), self.tour.focus()) {
            (false, _) => 0.58,
            (true, Some(super::present::Focus::Below)) => 0.36,
            (true, _) => 0.48,
        };
        self.resonance_ui(ui, (ui.available_height() * share).max(160.0), true);
        if !self.tour.is_on() {
            self.central_tabs_ui(ui, tabs);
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
        let Some(s) =
            views::selected_solution(self.solves.curves(), self.state.selected_gamma).cloned()
        else {
            return;
        };
        let Some(curve) = self.solves.curves().first() else {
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
            curves: self.solves.curves(),
            pins: &self.pins,
            claims: self.solves.claims(),
        };
        self.info.ui(&mut ui, &s, &label, &mut self.state, shown);
    }
}
