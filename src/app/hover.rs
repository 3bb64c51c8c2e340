//! The hover readout of the resonance plot: the curve under the pointer, the frequency in
//! every unit, and each curve's solutions there, in the units shown.

use super::resonance::{self, Amp, Scale};
use super::state::AppState;
use crate::format::units::{self, XUnit};
use crate::model::grid::{Curve, Point};
use crate::render::PlotTransform;

/// The grid point of `c` nearest `gamma`.
fn nearest(c: &Curve, gamma: f64) -> Option<&Point> {
    c.points
        .iter()
        .min_by(|a, b| (a.gamma - gamma).abs().total_cmp(&(b.gamma - gamma).abs()))
}

/// The curve under the pointer at plot x `x` and pixel row `y_px`: "a2 of LABEL", if one passes
/// within `reach` pixels.
pub fn curve_under(
    curves: &[Curve],
    pinned: &[Curve],
    state: &AppState,
    t: &PlotTransform,
    x: f64,
    y_px: f64,
    reach: f64,
) -> Option<String> {
    let mut best: Option<(f64, String)> = None;
    let sets = [(curves, false), (pinned, true)];
    for (set, is_pinned) in sets {
        for (i, c) in set.iter().enumerate() {
            let k = Scale::of(c, state);
            let Some(p) = nearest(c, x / k.x) else {
                continue;
            };
            for s in &p.solutions {
                for (show, which) in [(state.show_a2, Amp::A2), (state.show_a1, Amp::A1)] {
                    let Some(py) = t.y_to_pixel(which.of(s) * k.y).filter(|_| show) else {
                        continue;
                    };
                    let d = (py - y_px).abs();
                    if d <= reach && best.as_ref().is_none_or(|(b, _)| d < *b) {
                        let name = if is_pinned {
                            let now = resonance::counterpart(curves, i);
                            format!("pinned {}", resonance::pin_label(c, now))
                        } else {
                            c.label.clone()
                        };
                        best = Some((d, format!("{} of {name}", which.name())));
                    }
                }
            }
        }
    }
    best.map(|(_, s)| s)
}

/// The hover readout at plot x `x`: the curve under the pointer, the frequency in every unit, and
/// each curve's solutions there.
pub fn hover_text(
    curves: &[Curve],
    pinned: &[Curve],
    state: &AppState,
    x: f64,
    under: Option<String>,
) -> String {
    let mut out = String::new();
    if let Some(u) = under {
        out.push_str(&format!("under the pointer: {u}\n"));
    }
    let unit = state.amp_unit;
    let sets = [(curves, false), (pinned, true)];
    let mut first_line = true;
    for (set, is_pinned) in sets {
        for (i, c) in set.iter().enumerate() {
            let k = Scale::of(c, state);
            let gamma = x / k.x;
            let Some(p) = nearest(c, gamma) else {
                continue;
            };
            let now = resonance::counterpart(curves, i).filter(|_| is_pinned);
            if first_line {
                let w0 = c.derived.omega0;
                let f = XUnit::Hz.factor(w0, 1.0) * p.gamma;
                let rpm = XUnit::Rpm.factor(w0, state.order) * p.gamma;
                out.push_str(&format!(
                    "γ = {:.4} · {} · {} (order {})",
                    p.gamma,
                    XUnit::Hz.show(f),
                    XUnit::Rpm.show(rpm),
                    units::order_text(state.order)
                ));
                first_line = false;
            }
            let name = match now {
                Some(n) => format!("pinned: {}", resonance::pin_label(c, Some(n))),
                None => c.label.clone(),
            };
            out.push_str(&format!(
                "\n{name} ({} solution{})",
                p.solutions.len(),
                if p.solutions.len() == 1 { "" } else { "s" }
            ));
            if let Some(d) = now.and_then(|n| change_from(c, n, x, state)) {
                out.push_str(&format!("\n  {d}"));
            }
            for s in &p.solutions {
                let stable = match s.stable {
                    Some(true) => "stable",
                    Some(false) => "unstable",
                    None => "stability undecided",
                };
                out.push_str(&format!(
                    "\n  a1 = {}, a2 = {}, {stable}",
                    unit.show(s.a1 * k.y),
                    unit.show(s.a2 * k.y)
                ));
                if !s.within_microslip {
                    out.push_str(&format!(
                        "\n  outside microslip: torque {:.1} N m > Ms = {:.1} N m",
                        s.torque_amplitude, s.ms
                    ));
                }
            }
        }
    }
    out
}

/// The largest solution's amplitudes at plot x `x`, in the units shown.
fn largest_at(c: &Curve, x: f64, state: &AppState) -> Option<[f64; 2]> {
    let k = Scale::of(c, state);
    let p = nearest(c, x / k.x)?;
    let top = |w: Amp| p.solutions.iter().map(|s| w.of(s) * k.y).reduce(f64::max);
    Some([top(Amp::A1)?, top(Amp::A2)?])
}

/// How the current curve differs from a pinned one at plot x `x`: "Δ a1 = +12.0 %, Δ a2 = …"
/// (the current design's change from the pinned, their largest solutions), as the compare tab
/// gives it.
fn change_from(pinned: &Curve, now: &Curve, x: f64, state: &AppState) -> Option<String> {
    let (old, new) = (largest_at(pinned, x, state)?, largest_at(now, x, state)?);
    let pct = |o: f64, n: f64| crate::format::change_pct(o, n).unwrap_or_else(|| "—".into());
    Some(format!(
        "current against it: Δ a1 = {}, Δ a2 = {}",
        pct(old[0], new[0]),
        pct(old[1], new[1])
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::resonance::{Behind, transform};
    use crate::model::DamperParams;
    use crate::model::grid::{CurveSpec, GammaGrid};
    use crate::model::solver::{SolverSpec, solve_curve};

    fn paper(grid: &GammaGrid) -> Curve {
        solve_curve(
            &CurveSpec {
                label: "p".into(),
                params: DamperParams::default(),
            },
            grid,
            &SolverSpec::default(),
        )
        .unwrap()
    }

    #[test]
    fn the_hover_names_the_curve_under_the_pointer() {
        let grid = GammaGrid::new(0.05, 5.0, 200, false).unwrap();
        let curves = [paper(&grid)];
        let state = AppState::default();
        let t = transform(&curves, Behind::default(), &state, [800.0, 400.0]);
        // at γ = 0.2 a2 lies far above a1
        let p = nearest(&curves[0], 0.2).unwrap();
        let (y1, y2) = (
            t.y_to_pixel(p.solutions[0].a1).unwrap(),
            t.y_to_pixel(p.solutions[0].a2).unwrap(),
        );
        assert!(y1 - y2 > 50.0);
        let under = |y: f64| curve_under(&curves, &[], &state, &t, p.gamma, y, 10.0);
        assert_eq!(under(y2 + 4.0).as_deref(), Some("a2 of p"));
        assert_eq!(under(y1 - 4.0).as_deref(), Some("a1 of p"));
        assert_eq!(under(0.5 * (y1 + y2)), None);
        let text = hover_text(&curves, &[], &state, p.gamma, under(y2));
        assert!(text.starts_with("under the pointer: a2 of p\n"), "{text}");
        assert!(
            text.contains(" Hz") && text.contains(" rpm (order 2)"),
            "{text}"
        );
    }
}
