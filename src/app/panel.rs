//! The parameter panel: every parameter as a slider in engineering units, the variant switches,
//! presets, the family builder, the γ grid and what to show.

use egui::{RichText, Ui};

use super::state::{AppState, Family, GROUPS, ui_scale};
use crate::model::{Backbone, Coupling, DamperParams, KEYS, Key};

/// One parameter's slider (typed entry included), tooltip and reset. The slider never clamps
/// a value it is shown (a loaded or typed value outside its range stays as it is); a typed
/// value the model rejects is refused with the reason.
fn param_slider(ui: &mut Ui, params: &mut DamperParams, key: Key) -> Result<(), String> {
    let info = key.info();
    let sc = ui_scale(key);
    let paper = DamperParams::default().get(key);
    let mut v = params.get(key) * sc.factor;
    let mut result = Ok(());
    ui.horizontal(|ui| {
        let slider = egui::Slider::new(&mut v, sc.min..=sc.max)
            .clamping(egui::SliderClamping::Never)
            .logarithmic(sc.log)
            .smallest_positive(sc.min.max(1e-3))
            .suffix(format!(" {}", sc.unit))
            .text(info.symbol);
        let r = ui.add(slider).on_hover_text(format!(
            "{} ({}), {} · paper value {} {}{}",
            info.meaning,
            info.name,
            sc.unit,
            paper * sc.factor,
            sc.unit,
            if info.from_paper {
                ""
            } else {
                " (assumed: not given by the paper)"
            }
        ));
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
    });
    result
}

/// The whole panel; returns a message for the status line where something was refused.
pub fn show(ui: &mut Ui, state: &mut AppState, family_text: &mut String) -> Option<String> {
    let mut message = None;
    ui.heading("Damper");
    ui.horizontal(|ui| {
        if ui.button("Reset to the paper").clicked() {
            *state = AppState {
                dark: state.dark,
                ..AppState::default()
            };
            family_text.clear();
        }
        egui::ComboBox::new("preset", "preset")
            .selected_text("Preset…")
            .show_ui(ui, |ui| {
                if let Ok(all) = crate::model::sweep::presets() {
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
    let varied = state.family.as_ref().and_then(|f| Key::parse(&f.key).ok());
    for (group, keys) in GROUPS {
        ui.label(RichText::new(group).strong());
        for &key in keys {
            let r = if varied == Some(key) {
                // the family sets this one per curve
                let r = ui.add_enabled_ui(false, |ui| param_slider(ui, &mut state.params, key));
                r.response
                    .on_disabled_hover_text("set per curve by the family below");
                r.inner
            } else {
                param_slider(ui, &mut state.params, key)
            };
            if let Err(e) = r {
                message = Some(e);
            }
        }
    }
    ui.separator();
    ui.label(RichText::new("Model").strong());
    for c in Coupling::ALL {
        ui.radio_value(&mut state.params.coupling, c, c.name())
            .on_hover_text(c.explanation());
    }
    ui.weak(state.params.coupling.explanation());
    for b in Backbone::ALL {
        ui.radio_value(&mut state.params.backbone, b, b.name())
            .on_hover_text(b.explanation());
    }
    ui.weak(state.params.backbone.explanation());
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
    ui.label(RichText::new("Frequency ratio γ").strong());
    ui.horizontal(|ui| {
        let (mut lo, mut hi) = (state.gamma_min, state.gamma_max);
        ui.add(
            egui::DragValue::new(&mut lo)
                .range(1e-3..=1e3)
                .speed(0.01)
                .prefix("from "),
        );
        ui.add(
            egui::DragValue::new(&mut hi)
                .range(1e-3..=1e3)
                .speed(0.01)
                .prefix("to "),
        );
        if lo < hi {
            state.gamma_min = lo;
            state.gamma_max = hi;
        } else if lo != state.gamma_min || hi != state.gamma_max {
            message = Some("γ: the lower end must stay below the upper".into());
        }
    });
    ui.horizontal(|ui| {
        ui.add(
            egui::DragValue::new(&mut state.gamma_points)
                .range(2..=20_000)
                .prefix("points "),
        );
        ui.checkbox(&mut state.log_gamma, "log γ");
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut state.show_a2, "a2");
        ui.checkbox(&mut state.show_a1, "a1");
        ui.checkbox(&mut state.log_amplitude, "log a");
    });
    message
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
    if out.len() > 12 {
        return Err("at most 12 curves in a family".into());
    }
    Ok(out)
}
