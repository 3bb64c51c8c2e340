//! The parameter panel: every parameter as a slider in engineering units, the variant switches,
//! presets, the family builder, the γ grid and what to show.

use egui::{Key as K, Modifiers, RichText, Ui};

use super::state::{AppState, Family, MAX_CURVES, MAX_POINTS};
use crate::format::units::{self, AmpUnit, XUnit};
use crate::format::{sig, tidy};
use crate::model::params::{GROUPS, UiScale};
use crate::model::{Backbone, Coupling, DamperParams, KEYS, Key};
use crate::study::tolerance::{Shape, Spread, Width};
use std::collections::BTreeMap;

/// What the sliders tell the explorer about the keyboard and the wheel: their ids in panel
/// order (Tab moves between them) and whether the pointer is over one (the wheel steps it
/// instead of scrolling the panel).
#[derive(Clone, Debug, Default)]
pub struct Sliders {
    pub ids: Vec<egui::Id>,
    pub hovered: bool,
    /// Each slider's key and the rect of its row (rail first), for the marks drawn on it.
    pub rails: Vec<(Key, egui::Rect)>,
    /// Given to the panel: a note to add to a slider's tooltip (the sweet spot's).
    pub notes: Vec<(Key, String)>,
}

/// Share of a slider's rail one small step (the wheel) and one large step (PageUp/PageDown) move.
pub const WHEEL_STEP: f64 = 0.02;
pub const PAGE_STEP: f64 = 0.10;
/// What a Shift-drag moves a slider by, against a plain drag: a tenth.
pub const FINE_DRAG: f64 = 0.1;

/// Where `v` sits along the slider's rail, 0 at its left end and 1 at its right (beyond them
/// for a value outside the range).
pub fn rail_fraction(sc: &UiScale, v: f64) -> f64 {
    if sc.log && sc.min > 0.0 && v > 0.0 {
        (v / sc.min).ln() / (sc.max / sc.min).ln()
    } else {
        (v - sc.min) / (sc.max - sc.min)
    }
}

/// The value at rail fraction `t` (clamped to the rail).
pub fn rail_value(sc: &UiScale, t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    if sc.log && sc.min > 0.0 {
        sc.min * (sc.max / sc.min).powf(t)
    } else {
        sc.min + t * (sc.max - sc.min)
    }
}

/// One parameter's slider (typed entry included), tooltip and reset. The slider never clamps
/// a value it is shown (a loaded or typed value outside its range stays as it is); a typed
/// value the model rejects is refused with the reason. Focused, PageUp/PageDown move it by a
/// tenth of its rail, Home/End to its ends; hovered, the wheel steps it.
fn param_slider_ui(
    ui: &mut Ui,
    params: &mut DamperParams,
    spread: Option<&mut BTreeMap<String, String>>,
    key: Key,
    sliders: &mut Sliders,
) -> Result<(), String> {
    let info = key.info();
    let sc = key.ui();
    let paper = DamperParams::default().get(key);
    let mut v = params.get(key) * sc.factor;
    let before = v;
    let mut result = Ok(());
    ui.horizontal(|ui| {
        let slider = egui::Slider::new(&mut v, sc.min..=sc.max)
            .clamping(egui::SliderClamping::Never)
            .logarithmic(sc.log)
            .smallest_positive(sc.min.max(1e-3))
            .suffix(sc.suffix())
            .text(info.symbol);
        let mut tip = format!(
            "{} ({}), {} · paper value {}{}{}",
            info.meaning,
            info.name,
            if sc.unit == "–" {
                "dimensionless"
            } else {
                sc.unit
            },
            tidy(paper * sc.factor, 2),
            sc.suffix(),
            if info.from_paper {
                ""
            } else {
                " (assumed: not given by the paper)"
            }
        );
        if let Some((_, note)) = sliders.notes.iter().find(|(k, _)| *k == key) {
            tip.push_str(&format!("\n\n{note}"));
        }
        let mut r = ui.add(slider).on_hover_text(tip);
        sliders.ids.push(r.id);
        sliders.rails.push((key, r.rect));
        let mut to = None;
        // Shift held: the drag moves the value by a tenth of the pointer's travel, from where it
        // was (the slider itself puts it under the pointer)
        // (from the press to the release frame, on each of which it would jump to the pointer)
        let held = r.dragged() || r.drag_stopped() || r.is_pointer_button_down_on();
        if held && ui.input(|i| i.modifiers.shift) {
            let rail = f64::from(ui.spacing().slider_width.max(1.0));
            let dx = f64::from(r.drag_delta().x);
            v = before;
            to = Some(rail_value(
                &sc,
                rail_fraction(&sc, before) + FINE_DRAG * dx / rail,
            ));
        }
        if r.has_focus() {
            ui.input_mut(|i| {
                let t = rail_fraction(&sc, v);
                if i.consume_key(Modifiers::NONE, K::PageUp) {
                    to = Some(rail_value(&sc, t + PAGE_STEP));
                } else if i.consume_key(Modifiers::NONE, K::PageDown) {
                    to = Some(rail_value(&sc, t - PAGE_STEP));
                } else if i.consume_key(Modifiers::NONE, K::Home) {
                    to = Some(sc.min);
                } else if i.consume_key(Modifiers::NONE, K::End) {
                    to = Some(sc.max);
                }
            });
        }
        if r.hovered() {
            sliders.hovered = true;
            let notches: i32 = ui.input(|i| {
                i.events
                    .iter()
                    .map(|e| match e {
                        egui::Event::MouseWheel { delta, .. } if delta.y > 0.0 => 1,
                        egui::Event::MouseWheel { delta, .. } if delta.y < 0.0 => -1,
                        _ => 0,
                    })
                    .sum()
            });
            if notches != 0 {
                let t = rail_fraction(&sc, v) + WHEEL_STEP * f64::from(notches);
                to = Some(rail_value(&sc, t));
            }
        }
        if let Some(x) = to.filter(|x| *x != v) {
            v = x;
            r.mark_changed();
        }
        if r.changed() {
            result = params.set(key, v / sc.factor).map_err(|e| e.to_string());
        }
        if ui
            .add_enabled(params.get(key) != paper, egui::Button::new("reset").small())
            .on_hover_text("reset to the paper's value")
            .clicked()
        {
            *params.field_mut(key) = paper;
        }
        if let Some(spread) = spread {
            spread_button_ui(ui, spread, key);
        }
    });
    result
}

/// The parameter sliders' rail in the panel \[points\].
pub const PANEL_RAIL: f32 = 80.0;

/// The shapes a spread takes in the panel.
const SHAPES: [Shape; 3] = [Shape::Uniform, Shape::Normal, Shape::LogNormal];

/// The ± beside a slider: the key's scatter for the Tolerance study ("±25%" once set), edited
/// in a popup (shape and width in per cent of the value).
fn spread_button_ui(ui: &mut Ui, spread: &mut BTreeMap<String, String>, key: Key) {
    let name = key.info().name;
    let parsed = spread
        .get(name)
        .and_then(|t| Spread::parse(&format!("{name}={t}")).ok());
    let label = match parsed.map(|s| s.width) {
        Some(Width::Relative(f)) => format!("±{}%", sig(f * 100.0, 2)),
        Some(Width::Absolute(a)) => format!("±{}", sig(a, 2)),
        None => "±".into(),
    };
    let tip = match spread.get(name) {
        Some(t) => format!("the scatter of {name} in the Tolerance study: {t}; click to change"),
        None => format!("give {name} a scatter for the Tolerance study (below Run-up)"),
    };
    let b = ui
        .add(egui::Button::new(label).small().selected(parsed.is_some()))
        .on_hover_text(tip);
    egui::Popup::menu(&b)
        .close_behavior(egui::PopupCloseBehavior::CloseOnClickOutside)
        .show(|ui| {
            ui.label(format!("scatter of {name}"));
            let mut shape = parsed.map(|s| s.shape);
            let mut percent = match parsed.map(|s| s.width) {
                Some(Width::Relative(f)) => f * 100.0,
                _ => 10.0,
            };
            ui.horizontal(|ui| {
                ui.radio_value(&mut shape, None, "none");
                for sh in SHAPES {
                    ui.radio_value(&mut shape, Some(sh), sh.name());
                }
            });
            let width = ui
                .add(
                    egui::DragValue::new(&mut percent)
                        .range(0.0..=300.0)
                        .speed(0.2)
                        .suffix(" %"),
                )
                .on_hover_text(
                    "uniform: ± half-width; normal: σ; lognormal: σ of ln — in per cent of the \
                     value (absolute widths: the [spread] table of a state file)",
                );
            let keep_absolute = matches!(parsed.map(|s| s.width), Some(Width::Absolute(_)))
                && !width.changed()
                && shape == parsed.map(|s| s.shape);
            match shape {
                None => {
                    spread.remove(name);
                }
                Some(_) if keep_absolute => {}
                Some(sh) => {
                    spread.insert(
                        name.to_string(),
                        format!("{}:{}%", sh.name(), sig(percent, 4)),
                    );
                }
            }
        });
}

/// The whole panel; returns a message for the status line where something was refused.
pub fn panel_ui(ui: &mut Ui, state: &mut AppState, family_text: &mut String) -> Option<String> {
    panel_with_ui(ui, state, family_text, &mut Sliders::default())
}

/// The sliders of `keys` alone (presentation mode); a family's key stays greyed out.
pub fn sliders_ui(
    ui: &mut Ui,
    state: &mut AppState,
    keys: &[Key],
    sliders: &mut Sliders,
    spreads: bool,
) -> Option<String> {
    let varied = state.family.as_ref().and_then(|f| Key::parse(&f.key).ok());
    let mut message = None;
    for &key in keys {
        let r = if varied == Some(key) {
            let r = ui.add_enabled_ui(false, |ui| {
                param_slider_ui(ui, &mut state.params, None, key, sliders)
            });
            r.response
                .on_disabled_hover_text("set per curve by the family");
            r.inner
        } else {
            let spread = spreads.then_some(&mut state.spread);
            param_slider_ui(ui, &mut state.params, spread, key, sliders)
        };
        if let Err(e) = r {
            message = Some(e);
        }
    }
    message
}

/// [`panel_ui`], telling the explorer about its sliders.
pub fn panel_with_ui(
    ui: &mut Ui,
    state: &mut AppState,
    family_text: &mut String,
    sliders: &mut Sliders,
) -> Option<String> {
    let mut message = None;
    // a shorter rail than egui's 100 points: the ± beside each slider fits the panel's 330
    ui.spacing_mut().slider_width = PANEL_RAIL;
    ui.heading("Damper");
    ui.horizontal(|ui| {
        if ui
            .button("Reset to the paper")
            .on_hover_text("the paper's data, no family, the default γ range; the view is kept")
            .clicked()
        {
            *state = paper_keeping_view(state);
            family_text.clear();
        }
        egui::ComboBox::new("preset", "preset")
            .selected_text("Preset…")
            .show_ui(ui, |ui| {
                if let Ok(all) = crate::study::sweep::presets() {
                    for p in all {
                        if ui.selectable_label(false, &p.title).clicked() {
                            match state.apply_preset(&p.name) {
                                Ok(()) => *family_text = family_values_text(state),
                                Err(e) => message = Some(e.to_string()),
                            }
                        }
                    }
                }
            });
    });
    ui.separator();
    for (group, keys) in GROUPS {
        ui.label(RichText::new(group).strong());
        if let Some(m) = sliders_ui(ui, state, keys, sliders, true) {
            message = Some(m);
        }
    }
    ui.separator();
    ui.label(RichText::new("Model").strong());
    // one row each: the panel must show everything down to the units on a 900 px window
    ui.horizontal(|ui| {
        for c in Coupling::ALL {
            ui.radio_value(&mut state.params.coupling, c, c.name())
                .on_hover_text(c.explanation());
        }
    });
    ui.horizontal(|ui| {
        for b in Backbone::ALL {
            ui.radio_value(&mut state.params.backbone, b, b.name())
                .on_hover_text(b.explanation());
        }
    });
    solver_ui(ui, state);
    ui.separator();
    ui.label(RichText::new("Family").strong());
    let current = state.family.as_ref().map(|f| f.key.clone());
    let mut chosen = current.clone();
    egui::ComboBox::new("family-key", "varies")
        .selected_text(chosen.clone().unwrap_or_else(|| "none".into()))
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut chosen, None, "none");
            for info in &KEYS {
                ui.selectable_value(&mut chosen, Some(info.name.to_string()), info.name);
            }
        });
    if chosen != current {
        match &chosen {
            None => state.family = None,
            Some(k) => {
                let v = Key::parse(k)
                    .map(|key| state.params.get(key))
                    .unwrap_or(1.0);
                state.family = Some(Family {
                    key: k.clone(),
                    values: vec![0.5 * v, v, 2.0 * v],
                });
            }
        }
        *family_text = family_values_text(state);
    }
    if let Some(f) = &mut state.family {
        let r = ui
            .add(
                egui::TextEdit::singleline(family_text)
                    .hint_text("values, SI units, comma separated"),
            )
            .on_hover_text("one curve per value, SI units (p in N/m², lengths in m)");
        if r.changed() {
            match parse_values(family_text, &f.key, &state.params) {
                Ok(v) => f.values = v,
                Err(e) => message = Some(e),
            }
        }
    }
    ui.separator();
    // entered in the unit the plot shows, by the current design's ω0; held as γ
    let omega0 = state.params.derived().ok().map(|d| d.omega0);
    let factor = omega0
        .map(|w| state.x_unit.factor(w, state.order))
        .filter(|f| f.is_finite() && *f > 0.0)
        .unwrap_or(1.0);
    let unit = if factor == 1.0 {
        XUnit::Gamma
    } else {
        state.x_unit
    };
    let title = match unit {
        XUnit::Gamma => "Frequency ratio γ",
        XUnit::Hz => "Frequency range",
        XUnit::Rpm => "Engine speed range",
    };
    // the grid's points on the title's row, at its right end: the title's width changes with
    // the unit
    ui.horizontal(|ui| {
        ui.label(RichText::new(title).strong());
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            ui.checkbox(&mut state.log_gamma, "log γ");
            ui.add(
                egui::DragValue::new(&mut state.gamma_points)
                    .range(2..=MAX_POINTS)
                    .prefix("points "),
            );
        });
    });
    ui.horizontal(|ui| {
        let (mut lo, mut hi) = (state.gamma_min, state.gamma_max);
        let hover = match unit {
            XUnit::Gamma => "the frequency ratio γ = ω/ω0".to_string(),
            _ => format!(
                "in the plot's unit, by the current design's ω0; held as γ ({} to {})",
                sig(lo, 3),
                sig(hi, 3)
            ),
        };
        gamma_value_ui(ui, &mut lo, factor, unit, "from ").on_hover_text(&hover);
        gamma_value_ui(ui, &mut hi, factor, unit, "to ").on_hover_text(&hover);
        if lo < hi {
            state.gamma_min = lo;
            state.gamma_max = hi;
        } else if lo != state.gamma_min || hi != state.gamma_max {
            message = Some("γ: the lower end must stay below the upper".into());
        }
    });
    message
}

/// What the resonance plot shows and in which units, in one row over the plot's top margin
/// (the panel must fit a 768 px window): the frequency unit with the engine order, the
/// amplitude unit, the amplitudes drawn and their scale. Laid out right to left from the
/// Design tab's switch, each choice a fixed width so that nothing moves as units change.
pub fn view_strip_ui(ui: &mut Ui, state: &mut AppState) {
    ui.checkbox(&mut state.log_amplitude, "log a");
    ui.checkbox(&mut state.show_a1, "a1");
    ui.checkbox(&mut state.show_a2, "a2");
    ui.separator();
    egui::ComboBox::new("amp-unit", "y axis")
        .width(AMP_CHOICE_WIDTH)
        .selected_text(amp_unit_text(state.amp_unit))
        .show_ui(ui, |ui| {
            for u in AmpUnit::ALL {
                ui.selectable_value(&mut state.amp_unit, u, amp_unit_text(u));
            }
        });
    let (lo, hi) = units::ORDER_RANGE;
    ui.add_enabled(
        state.x_unit == XUnit::Rpm,
        egui::DragValue::new(&mut state.order)
            .range(lo..=hi)
            .speed(0.05)
            .prefix("order "),
    )
    .on_hover_text("engine order: excitations per revolution (2 for a four-stroke four-cylinder)");
    let shown = match state.x_unit {
        XUnit::Rpm => "rpm",
        u => x_unit_text(u),
    };
    egui::ComboBox::new("x-unit", "x axis")
        .width(UNIT_CHOICE_WIDTH)
        .selected_text(shown)
        .show_ui(ui, |ui| {
            for u in XUnit::ALL {
                ui.selectable_value(&mut state.x_unit, u, x_unit_text(u));
            }
        });
}

/// Points the row of [`view_strip_ui`] takes.
pub const VIEW_STRIP_WIDTH: f32 = 560.0;

/// The paper's design (data, no family, the default γ grid and selected γ) in the view the
/// user has set up: theme, animation, units, axes, the amplitudes shown, the solver and the
/// overlay stay as they are.
pub fn paper_keeping_view(state: &AppState) -> AppState {
    let paper = AppState::default();
    AppState {
        params: paper.params,
        family: paper.family,
        gamma_min: paper.gamma_min,
        gamma_max: paper.gamma_max,
        gamma_points: paper.gamma_points,
        log_gamma: paper.log_gamma,
        selected_gamma: paper.selected_gamma,
        ..state.clone()
    }
}

pub fn x_unit_text(u: XUnit) -> &'static str {
    match u {
        XUnit::Gamma => "γ = ω/ω0",
        XUnit::Hz => "Hz",
        XUnit::Rpm => "rpm (engine order)",
    }
}

pub fn amp_unit_text(u: AmpUnit) -> &'static str {
    match u {
        AmpUnit::Ratio => "a = A/φst",
        AmpUnit::Microrad => "µrad",
        AmpUnit::Degree => "degrees",
    }
}

/// The solver: first harmonic (closed form where it applies) or multi-harmonic balance, with
/// its harmonics chosen to a tolerance or fixed.
fn solver_ui(ui: &mut Ui, state: &mut AppState) {
    let sv = &mut state.solver;
    ui.vertical(|ui| {
        ui.radio_value(&mut sv.multi, true, "multi-harmonic (accurate)")
            .on_hover_text(
                "multi-harmonic balance, the default: every harmonic the motion needs (within \
                 1 % of the simulation), stability by Hill's method (solved off the frame; a \
                 preview while a slider moves)",
            );
        ui.radio_value(
            &mut sv.multi,
            false,
            "first harmonic — the paper's approximation",
        )
        .on_hover_text(
            "the paper's closed form where it applies, first-harmonic \
                 balance elsewhere (fast; off by up to a third near superharmonic resonances \
                 and with the cap)",
        );
    });
    if sv.multi {
        ui.checkbox(
            &mut state.first_harmonic_overlay,
            "show the first harmonic too (faded)",
        )
        .on_hover_text(
            "the paper's approximation of the same inputs drawn faded behind the accurate \
             curves, labelled; where it needs multi-harmonic balance itself (the cap with a \
             mean torque) it is left out",
        );
        ui.horizontal(|ui| {
            let mut fixed = sv.harmonics.is_some();
            ui.checkbox(&mut fixed, "fixed H")
                .on_hover_text("keep exactly the harmonics up to H; else H is chosen per point");
            match (fixed, sv.harmonics) {
                (true, None) => sv.harmonics = Some(7),
                (false, Some(_)) => sv.harmonics = None,
                _ => {}
            }
            if let Some(h) = &mut sv.harmonics {
                ui.add(egui::DragValue::new(h).range(1..=81).prefix("H = "));
            } else {
                let mut exp = sv.tol.log10();
                let r = ui
                    .add(
                        egui::DragValue::new(&mut exp)
                            .range(-6.0..=-1.0)
                            .speed(0.05)
                            .prefix("tol 1e")
                            .fixed_decimals(1),
                    )
                    .on_hover_text(
                        "the highest two harmonics kept carry less than this of the first",
                    );
                if r.changed() {
                    sv.tol = 10f64.powf(exp);
                }
            }
        });
    }
    if state.params.mm != 0.0 && state.params.backbone == Backbone::Capped && !state.solver.multi {
        ui.weak("with the cap and a mean torque the curves are multi-harmonic anyway");
    }
}

pub fn family_values_text(state: &AppState) -> String {
    state
        .family
        .as_ref()
        .map(|f| {
            f.values
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

/// Values for a family, each checked against its parameter's range.
pub fn parse_values(text: &str, key: &str, params: &DamperParams) -> Result<Vec<f64>, String> {
    let key = Key::parse(key).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for part in text.split([',', ';', ' ']).filter(|s| !s.trim().is_empty()) {
        let v: f64 = part
            .trim()
            .parse()
            .map_err(|_| format!("'{}' is not a number", part.trim()))?;
        params.with(key, v).map_err(|e| e.to_string())?;
        out.push(v);
    }
    if out.is_empty() {
        return Err("a family needs at least one value".into());
    }
    if out.len() > MAX_CURVES {
        return Err(format!("at most {MAX_CURVES} curves in a family"));
    }
    Ok(out)
}

/// Points of a frequency field: "from 176380 rpm" fits.
pub const FREQUENCY_FIELD_WIDTH: f32 = 124.0;

/// Points of the frequency unit's choice, the widest ("γ = ω/ω0") fitting.
const UNIT_CHOICE_WIDTH: f32 = 84.0;

/// Points of the amplitude unit's choice ("a = A/φst").
const AMP_CHOICE_WIDTH: f32 = 90.0;

/// A frequency ratio edited in the unit shown (`factor`: the unit's value of γ = 1).
pub fn gamma_value_ui(
    ui: &mut Ui,
    gamma: &mut f64,
    factor: f64,
    unit: XUnit,
    prefix: &str,
) -> egui::Response {
    let mut shown = *gamma * factor;
    let text = match (unit, prefix) {
        (XUnit::Gamma, "") => "γ = ",
        _ => prefix,
    };
    let suffix = match unit {
        XUnit::Gamma => "",
        XUnit::Hz => " Hz",
        XUnit::Rpm => " rpm",
    };
    // one width for every unit, so that changing the unit moves nothing after the field
    let size = egui::vec2(FREQUENCY_FIELD_WIDTH, ui.spacing().interact_size.y);
    let r = ui.add_sized(
        size,
        egui::DragValue::new(&mut shown)
            .speed(0.01 * factor)
            .range(1e-3 * factor..=1e3 * factor)
            .prefix(text)
            .suffix(suffix),
    );
    if shown != *gamma * factor {
        *gamma = (shown / factor).clamp(1e-3, 1e3);
    }
    r
}
