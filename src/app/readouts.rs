//! The column beside the damper (`InfoColumn`): the readouts at the selected γ, the paper's
//! claims evaluated on the curves shown, and, while a design is pinned, the comparison with it.

use egui::{Color32, Ui};

use super::design::plus_minus;
use super::pins::Pins;
use super::resonance::{self, Amp, Scale};
use super::state::AppState;
use super::status::ERROR_COLOR;
use crate::format::units::{self, AmpUnit, XUnit};
use crate::format::{change_pct, si, sig};
use crate::model::grid::Curve;
use crate::model::grid::Solver;
use crate::model::steady::{Motion, SteadyState};
use crate::model::{Backbone, KEYS};
use crate::study::claims::Claim;

/// Work per cycle and mean power, both with an SI prefix and three significant digits.
pub fn energy(per_cycle: f64, power: f64) -> String {
    format!("{} per cycle, {}", si(per_cycle, "J"), si(power, "W"))
}

/// A figure of a steady state compared between designs: its name, its value, its text.
type Figure = (&'static str, fn(&SteadyState) -> f64, fn(f64) -> String);

/// Why the microslip law's answer is shaded where the torque passes Ms: the law does not limit
/// the torque, real discs slip as a whole there.
pub fn gross_slip_note(s: &SteadyState) -> String {
    format!(
        "The paper's microslip law lets the friction torque grow past the slip torque \
         (here {:.1} N m > Ms = {:.1} N m): real discs would slip as a whole for {:.0} % of \
         the period, which this law leaves out. The capped law models it.",
        s.torque_amplitude,
        s.ms,
        100.0 * s.gross_slip_share
    )
}

/// What the column shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InfoTab {
    #[default]
    Readouts,
    Claims,
    /// The current design against the pinned one (offered while one is pinned).
    Compare,
}

/// The column beside the damper: its tab.
#[derive(Debug, Default)]
pub struct InfoColumn {
    tab: InfoTab,
}

/// What the column reads: the curves shown, the pinned ones and the claims on the curves.
pub struct Shown<'a> {
    pub curves: &'a [Curve],
    pub pins: &'a Pins,
    pub claims: &'a [Claim],
}

impl InfoColumn {
    /// The column at the selected solution `s` of the curve `label`; its readouts may switch the
    /// design to the capped law.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        s: &SteadyState,
        label: &str,
        state: &mut AppState,
        shown: Shown,
    ) {
        ui.label(egui::RichText::new(format!("γ = {:.3} · {label}", s.gamma)).strong());
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tab, InfoTab::Readouts, "readouts");
            ui.selectable_value(&mut self.tab, InfoTab::Claims, "The paper's claims");
            if !shown.pins.is_empty() {
                ui.selectable_value(&mut self.tab, InfoTab::Compare, "compare")
                    .on_hover_text("the current design against the pinned one: what differs, Δ %");
            }
        });
        if shown.pins.is_empty() && self.tab == InfoTab::Compare {
            self.tab = InfoTab::Readouts;
        }
        egui::ScrollArea::both()
            .id_salt("info")
            .auto_shrink([false, false])
            .show(ui, |ui| match self.tab {
                InfoTab::Readouts => readouts_ui(ui, s, state, shown.curves),
                InfoTab::Claims => claims_ui(ui, shown.claims),
                InfoTab::Compare => compare_ui(ui, state, shown.curves, shown.pins),
            });
    }
}

/// The readouts at `s` (the first curve's ω0 converts the frequency).
fn readouts_ui(ui: &mut Ui, s: &SteadyState, state: &mut AppState, curves: &[Curve]) {
    let st = &*state;
    let first = curves.first();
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
                        (Some(_), _) => format!("{} (± from H = 7)", c.solver.legend()),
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
                        sig(s.amp1.to_degrees(), 3),
                        sig(s.amp2.to_degrees(), 3)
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
                            sig(100.0 * top / a1, 2)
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
    if state.params.backbone == Backbone::Microslip && s.gross_slip_share > 0.0 {
        ui.colored_label(Color32::from_rgb(230, 160, 60), gross_slip_note(s));
        if ui
            .button("use the capped law")
            .on_hover_text(Backbone::Capped.explanation())
            .clicked()
        {
            state.params.backbone = Backbone::Capped;
        }
    }
}

/// The current design against the pinned one (each family's first curve): the inputs that
/// differ, the peaks in the units shown, and at the selected γ the amplitudes, the heat and
/// the torque against Ms, each with its change in per cent.
fn compare_ui(ui: &mut Ui, st: &AppState, curves: &[Curve], pins: &Pins) {
    let (Some(now), Some(old)) = (curves.first(), pins.curves().first()) else {
        return;
    };
    ui.weak(format!(
        "pinned: {} · {}",
        resonance::pin_label(old, Some(now)),
        old.solver.legend()
    ));
    let pct = |o: f64, n: f64| change_pct(o, n).unwrap_or_default();
    egui::Grid::new("compare")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            let row = |ui: &mut Ui, k: &str, a: String, b: String, d: String| {
                ui.label(k);
                ui.label(a);
                ui.label(b);
                ui.label(d);
                ui.end_row();
            };
            for t in ["", "pinned", "current", "Δ"] {
                ui.strong(t);
            }
            ui.end_row();
            for i in &KEYS {
                let (a, b) = (old.params.get(i.key), now.params.get(i.key));
                if (a - b).abs() > 1e-9 * a.abs().max(b.abs()) {
                    let sc = i.key.ui();
                    row(ui, i.symbol, sc.show(a), sc.show(b), pct(a, b));
                }
            }
            if old.params.backbone != now.params.backbone {
                let (a, b) = (old.params.backbone.name(), now.params.backbone.name());
                row(ui, "friction law", a.into(), b.into(), String::new());
            }
            if old.params.coupling != now.params.coupling {
                let (a, b) = (old.params.coupling.name(), now.params.coupling.name());
                row(ui, "coupling", a.into(), b.into(), String::new());
            }
            for which in [Amp::A1, Amp::A2] {
                let shown = |c: &Curve| {
                    let k = Scale::of(c, st);
                    resonance::peak(c, which).map(|(g, a)| (g * k.x, a * k.y))
                };
                let (a, b) = (shown(old), shown(now));
                let value =
                    |p: Option<(f64, f64)>| p.map_or("none".into(), |p| st.amp_unit.show(p.1));
                let place =
                    |p: Option<(f64, f64)>| p.map_or(String::new(), |p| st.x_unit.show(p.0));
                let (dv, dx) = match (a, b) {
                    (Some(a), Some(b)) => (pct(a.1, b.1), pct(a.0, b.0)),
                    _ => (String::new(), String::new()),
                };
                row(
                    ui,
                    &format!("peak {}", which.name()),
                    value(a),
                    value(b),
                    dv,
                );
                row(ui, "  where", place(a), place(b), dx);
            }
            // the state the readouts show
            let at = |c: &Curve| {
                super::views::selected_solution(std::slice::from_ref(c), st.selected_gamma).cloned()
            };
            if let (Some(a), Some(b)) = (at(old), at(now)) {
                ui.strong(format!("at γ = {:.3}", b.gamma));
                ui.end_row();
                let figures: [Figure; 5] = [
                    ("a1", |s| s.a1, |v| sig(v, 4)),
                    ("a2", |s| s.a2, |v| sig(v, 4)),
                    ("heat: discs", |s| s.heat_discs, |v| si(v, "W")),
                    ("heat: oil", |s| s.heat_oil, |v| si(v, "W")),
                    ("torque / Ms", |s| s.torque_amplitude / s.ms, |v| sig(v, 3)),
                ];
                for (name, f, show) in figures {
                    let (x, y) = (f(&a), f(&b));
                    row(ui, name, show(x), show(y), pct(x, y));
                }
            }
        });
}

/// The paper's claims, evaluated on the curves shown.
fn claims_ui(ui: &mut Ui, claims: &[Claim]) {
    {
        for c in claims {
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
