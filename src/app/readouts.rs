//! The readouts at the selected γ and the paper's claims evaluated on the curves shown.

use egui::{Color32, Ui};

use super::Explorer;
use super::status::ERROR_COLOR;
use crate::model::steady::SteadyState;

impl Explorer {
    pub(super) fn readouts(&self, ui: &mut Ui, s: &SteadyState) {
        egui::Grid::new("readouts")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                let row = |ui: &mut Ui, k: &str, v: String| {
                    ui.label(k);
                    ui.label(v);
                    ui.end_row();
                };
                row(
                    ui,
                    "A1, A2",
                    format!("{:.2}, {:.2} µrad", s.amp1 * 1e6, s.amp2 * 1e6),
                );
                row(
                    ui,
                    "phase lags",
                    format!(
                        "{:.1}°, {:.1}°",
                        s.phase1.to_degrees(),
                        s.phase2.to_degrees()
                    ),
                );
                row(
                    ui,
                    "torque / Ms",
                    format!("{:.1} / {:.1} N m", s.torque_amplitude, s.ms),
                );
                row(
                    ui,
                    "in gross slip",
                    format!("{:.0} % of the period", 100.0 * s.gross_slip_share),
                );
                row(
                    ui,
                    "energy: discs",
                    format!("{:.3e} J/cycle, {:.2} W", s.energy_discs, s.heat_discs),
                );
                row(
                    ui,
                    "energy: oil",
                    format!("{:.3e} J/cycle, {:.2} W", s.energy_oil, s.heat_oil),
                );
            });
        if s.energy_oil < 0.0 {
            ui.colored_label(
                Color32::from_rgb(230, 160, 60),
                "the printed coupling feeds energy in through the oil here",
            );
        }
        ui.collapsing("The paper's claims", |ui| {
            for c in &self.claims {
                let (mark, color) = match c.holds {
                    Some(true) => ("holds", Color32::from_rgb(90, 180, 90)),
                    Some(false) => ("does not hold", ERROR_COLOR),
                    None => ("undecided", ui.visuals().weak_text_color()),
                };
                ui.horizontal_wrapped(|ui| {
                    ui.colored_label(color, mark);
                    ui.label(c.text);
                });
                ui.weak(&c.evidence);
            }
        });
    }
}
