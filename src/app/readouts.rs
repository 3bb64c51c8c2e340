//! The readouts at the selected γ and the paper's claims evaluated on the curves shown.

use egui::{Color32, Ui};

use super::Explorer;
use super::design::plus_minus;
use super::status::ERROR_COLOR;
use crate::model::grid::Solver;
use crate::model::steady::{Motion, SteadyState};
use crate::units::{self, AmpUnit, XUnit};

/// Work per cycle and mean power, both with an SI prefix and three significant digits.
pub fn energy(per_cycle: f64, power: f64) -> String {
    format!(
        "{} per cycle, {}",
        units::si(per_cycle, "J"),
        units::si(power, "W")
    )
}

impl Explorer {
    pub(super) fn readouts(&self, ui: &mut Ui, s: &SteadyState) {
        let st = &self.state;
        let first = self.curves.first();
        egui::Grid::new("readouts")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                let row = |ui: &mut Ui, k: &str, v: String| {
                    ui.label(k);
                    ui.label(v);
                    ui.end_row();
                };
                if let Some(c) = first {
                    let w0 = c.derived.omega0;
                    let f = XUnit::Hz.factor(w0, 1.0) * s.gamma;
                    let rpm = XUnit::Rpm.factor(w0, st.order) * s.gamma;
                    row(
                        ui,
                        "frequency",
                        format!(
                            "{} · {} (order {})",
                            XUnit::Hz.show(f),
                            XUnit::Rpm.show(rpm),
                            units::order_text(st.order)
                        ),
                    );
                }
                row(
                    ui,
                    "a1, a2",
                    format!(
                        "{:.4}, {:.4} (A/φst){}",
                        s.a1,
                        s.a2,
                        plus_minus(s.error_estimate)
                    ),
                );
                if let Some(c) = first {
                    row(
                        ui,
                        "solved by",
                        match (s.error_estimate, c.solver) {
                            (Some(_), Solver::MultiHarmonic) => {
                                format!("{} (± from the change in H)", c.solver.legend())
                            }
                            (Some(_), _) => {
                                format!("{} (± from H = 7)", c.solver.legend())
                            }
                            (None, _) => {
                                format!("{}: no estimate (see Validate)", c.solver.legend())
                            }
                        },
                    );
                }
                row(
                    ui,
                    "A1, A2",
                    format!("{:.2}, {:.2} µrad", s.amp1 * 1e6, s.amp2 * 1e6),
                );
                if st.amp_unit == AmpUnit::Degree {
                    row(
                        ui,
                        "A1, A2 [°]",
                        format!(
                            "{}, {}",
                            units::sig(s.amp1.to_degrees(), 3),
                            units::sig(s.amp2.to_degrees(), 3)
                        ),
                    );
                }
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
                row(ui, "energy: discs", energy(s.energy_discs, s.heat_discs));
                row(ui, "energy: oil", energy(s.energy_oil, s.heat_oil));
                if let Some(m) = &s.motion {
                    let a = Motion::amplitudes(&m.phi1);
                    let a1 = a.get(1).copied().unwrap_or(0.0).max(f64::MIN_POSITIVE);
                    let (k, top) = a
                        .iter()
                        .enumerate()
                        .skip(2)
                        .max_by(|x, y| x.1.total_cmp(y.1))
                        .map_or((0, 0.0), |(k, v)| (k, *v));
                    row(
                        ui,
                        "harmonics kept",
                        if k > 0 {
                            format!(
                                "up to {} (harmonic {k}: {} %)",
                                m.harmonics,
                                units::sig(100.0 * top / a1, 2)
                            )
                        } else {
                            format!("up to {}", m.harmonics)
                        },
                    );
                    row(
                        ui,
                        "peak |φ1|, |φ2|",
                        format!("{:.4}, {:.4} (/φst)", m.a1_max(), m.a2_max()),
                    );
                    if m.drift1 != 0.0 {
                        row(
                            ui,
                            "ratcheting",
                            format!("{:.4} φst per period", m.drift_per_period()),
                        );
                    }
                }
            });
        if s.energy_oil < 0.0 {
            ui.colored_label(
                Color32::from_rgb(230, 160, 60),
                "the printed coupling feeds energy in through the oil here",
            );
        }
    }

    /// The paper's claims, evaluated on the curves shown.
    pub(super) fn claims_ui(&self, ui: &mut Ui) {
        {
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
        }
    }
}
