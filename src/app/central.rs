//! The central view: the resonance plot (cached between frames), and below it the loop, the
//! schematic and the readouts at the selected γ.

use egui::{RichText, Ui, Vec2};
use std::sync::Arc;

use super::validate::shown;
use super::{Explorer, views};
use crate::model::friction::Friction;

impl Explorer {
    /// The resonance curves `height` points high across the available width, with their axes,
    /// hover readout and (where `legend`) the legend below; a click or drag selects γ.
    pub(super) fn resonance_view(&mut self, ui: &mut Ui, height: f32, legend: bool) {
        let dark = self.state.dark;
        let (rect, resp) = views::allocate_plot(ui, Vec2::new(ui.available_width(), height));
        let size = views::area_px(ui, rect);
        let fraction = |x: f32| f64::from((x - rect.left()) / rect.width().max(1.0));
        if (resp.clicked() || resp.dragged())
            && let Some(pos) = resp.interact_pointer_pos()
        {
            let g = views::gamma_at(&views::gamma_axis(&self.state), fraction(pos.x));
            self.state.selected_gamma = g.clamp(self.state.gamma_min, self.state.gamma_max);
        }
        let validation = shown(&self.validated, &self.curves);
        // what the resonance plot shows changes with a solve, a validation, a view setting or
        // its size, not with the animation: the plot (and its transform) is rebuilt, and
        // uploaded, only then
        let key = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            let st = &self.state;
            (self.generation, validation.map(<[_]>::len), dark).hash(&mut h);
            (st.show_a1, st.show_a2, st.log_amplitude, st.log_gamma).hash(&mut h);
            st.selected_gamma.to_bits().hash(&mut h);
            (size[0].to_bits(), size[1].to_bits()).hash(&mut h);
            h.finish()
        };
        let plot = match &self.resonance {
            Some((k, plot)) if *k == key => plot.clone(),
            _ => {
                let t = views::resonance_transform(&self.curves, &self.state, size);
                let plot = Arc::new(views::resonance_plot(
                    &self.curves,
                    &self.state,
                    t,
                    validation,
                    dark,
                ));
                self.resonance = Some((key, plot.clone()));
                plot
            }
        };
        let t = plot.transform;
        views::paint_plot(ui, ui.scope_id().with("resonance"), rect, plot, Some(key));
        views::axes(ui, rect, &t, "γ = ω/ω0", "a = A/φst");
        if let Some(pos) = resp.hover_pos().filter(|p| rect.contains(*p)) {
            let text = self.hover_text(views::gamma_at(&t.x, fraction(pos.x)));
            resp.on_hover_text_at_pointer(text);
        }
        if legend {
            views::legend(ui, &self.curves);
        }
    }

    pub(super) fn central(&mut self, ui: &mut Ui) {
        let dark = self.state.dark;
        self.resonance_view(ui, (ui.available_height() * 0.58).max(160.0), true);
        // the loop, the schematic and the readouts at the selected γ
        let Some(s) = views::selected_solution(&self.curves, self.state.selected_gamma).cloned()
        else {
            return;
        };
        let Some(curve) = self.curves.first() else {
            return;
        };
        let friction = Friction::of(&curve.params, &curve.derived);
        let theta = self.phase;
        let h = (ui.available_height() - 6.0).max(120.0);
        ui.horizontal(|ui| {
            let w = (ui.available_width() / 3.0).max(120.0);
            let (rect, _) = views::allocate_plot(ui, Vec2::new(w, h));
            let lp = views::loop_plot(&s, &friction, theta, views::area_px(ui, rect), dark);
            let lt = lp.transform;
            views::paint_plot(ui, ui.scope_id().with("loop"), rect, Arc::new(lp), None);
            views::axes(ui, rect, &lt, "φ1 [µrad]", "M [N m]");
            let side = h.min(w);
            let (srect, _) = ui.allocate_exact_size(Vec2::splat(side), egui::Sense::hover());
            views::paint_schematic(
                ui,
                ui.scope_id().with("schematic"),
                srect,
                views::schematic_state(&s, &friction, theta),
            );
            let label = curve.label.clone();
            ui.vertical(|ui| {
                ui.label(RichText::new(format!("γ = {:.3} · {label}", s.gamma)).strong());
                self.readouts(ui, &s);
            });
        });
    }

    fn hover_text(&self, gamma: f64) -> String {
        let mut out = format!("γ = {gamma:.4}");
        for c in &self.curves {
            let Some(p) = c
                .points
                .iter()
                .min_by(|a, b| (a.gamma - gamma).abs().total_cmp(&(b.gamma - gamma).abs()))
            else {
                continue;
            };
            out.push_str(&format!(
                "\n{} ({} solution{})",
                c.label,
                p.solutions.len(),
                if p.solutions.len() == 1 { "" } else { "s" }
            ));
            for s in &p.solutions {
                let stable = match s.stable {
                    Some(true) => "stable",
                    Some(false) => "unstable",
                    None => "stability undecided",
                };
                out.push_str(&format!("\n  a1 = {:.4}, a2 = {:.4}, {stable}", s.a1, s.a2));
                if !s.within_microslip {
                    out.push_str(&format!(
                        "\n  outside microslip: torque {:.1} N m > Ms = {:.1} N m",
                        s.torque_amplitude, s.ms
                    ));
                }
            }
        }
        out
    }
}
