//! The explorer's pictures: what to draw is computed here from the solved curves (plain data,
//! testable without a GPU); `gpu::paint` hands it to our pipelines; egui draws the text.

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use std::f64::consts::TAU;
use std::sync::Arc;

use super::gpu::{self, Content};
use super::state::AppState;
use crate::model::friction::Friction;
use crate::model::grid::Curve;
use crate::model::steady::SteadyState;
use crate::model::time_domain::SimResult;
use crate::render::{
    Axis, Band, GridStyle, LoopView, Plot, PlotArea, PlotTransform, Rgba, SchematicState, Series,
    schematic,
};

/// Series colours: distinguishable, and readable on dark and light backgrounds.
pub const PALETTE: [[u8; 4]; 6] = [
    [31, 119, 180, 255],
    [255, 127, 14, 255],
    [44, 160, 44, 255],
    [214, 39, 40, 255],
    [148, 103, 189, 255],
    [23, 190, 207, 255],
];

pub fn color(i: usize) -> Rgba {
    Rgba::from_srgba_u8(PALETTE[i % PALETTE.len()])
}

fn color32(c: Rgba) -> Color32 {
    let [r, g, b, a] = c.0.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgba_unmultiplied(r, g, b, a)
}

/// Which amplitude a series shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Amp {
    A1,
    A2,
}

fn amp(s: &SteadyState, which: Amp) -> f64 {
    match which {
        Amp::A1 => s.a1,
        Amp::A2 => s.a2,
    }
}

/// The polylines of one amplitude of one curve: solutions with the same index at consecutive γ
/// with the same number of solutions are joined; a piece is dashed where either end is unstable.
pub fn branch_series(curve: &Curve, which: Amp, color: Rgba, width: f32) -> Vec<Series> {
    let mut out = Vec::new();
    let mut push = |pts: Vec<[f64; 2]>, stable: bool| {
        if pts.len() >= 2 {
            out.push(if stable {
                Series::line(pts, color, width)
            } else {
                Series::dashed(pts, color, width, 7.0, 5.0)
            });
        }
    };
    let n_branches = curve
        .points
        .iter()
        .map(|p| p.solutions.len())
        .max()
        .unwrap_or(0);
    for b in 0..n_branches {
        let mut run: Vec<[f64; 2]> = Vec::new();
        let mut run_stable = true;
        for w in curve.points.windows(2) {
            let (p, q) = (&w[0], &w[1]);
            let joined = p.solutions.len() == q.solutions.len() && b < p.solutions.len();
            if !joined {
                push(std::mem::take(&mut run), run_stable);
                continue;
            }
            let (s, t) = (&p.solutions[b], &q.solutions[b]);
            let stable = s.stable != Some(false) && t.stable != Some(false);
            if !run.is_empty() && stable != run_stable {
                let last = *run.last().unwrap_or(&[p.gamma, amp(s, which)]);
                push(std::mem::take(&mut run), run_stable);
                run.push(last);
            }
            run_stable = stable;
            if run.is_empty() {
                run.push([p.gamma, amp(s, which)]);
            }
            run.push([q.gamma, amp(t, which)]);
        }
        push(run, run_stable);
    }
    out
}

/// γ ranges where some solution of some curve leaves the microslip range.
pub fn slip_bands(curves: &[Curve]) -> Vec<(f64, f64)> {
    let Some(first) = curves.first() else {
        return Vec::new();
    };
    let outside = |i: usize| {
        curves.iter().any(|c| {
            c.points
                .get(i)
                .is_some_and(|p| p.solutions.iter().any(|s| !s.within_microslip))
        })
    };
    let gammas: Vec<f64> = first.points.iter().map(|p| p.gamma).collect();
    let mut bands = Vec::new();
    let mut start: Option<usize> = None;
    for i in 0..gammas.len() {
        match (outside(i), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                bands.push((gammas[s], gammas[i.saturating_sub(1)].max(gammas[s])));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        bands.push((gammas[s], gammas[gammas.len() - 1]));
    }
    bands
}

/// The y range of everything shown, padded; on a log axis only positive values count.
fn y_range(curves: &[Curve], state: &AppState) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in curves {
        for p in &c.points {
            for s in &p.solutions {
                for (show, v) in [(state.show_a1, s.a1), (state.show_a2, s.a2)] {
                    if show && v.is_finite() && (!state.log_amplitude || v > 0.0) {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                }
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return if state.log_amplitude {
            (0.01, 10.0)
        } else {
            (0.0, 1.0)
        };
    }
    if state.log_amplitude {
        let (lo, hi) = (lo / 1.5, hi * 1.5);
        if hi / lo < 10.0 {
            (lo / 3.0, hi * 3.0)
        } else {
            (lo, hi)
        }
    } else {
        let pad = 0.05 * (hi - lo).max(hi.abs() * 1e-3).max(1e-12);
        (0.0f64.min(lo - pad), hi + pad)
    }
}

/// The γ axis of the resonance plot.
pub fn gamma_axis(state: &AppState) -> Axis {
    let (g0, g1) = (
        state.gamma_min,
        state.gamma_max.max(state.gamma_min * (1.0 + 1e-9)),
    );
    if state.log_gamma {
        Axis::log10(g0, g1)
    } else {
        Axis::linear(g0, g1)
    }
}

/// The resonance plot's transform for a data area of `size` physical pixels.
pub fn resonance_transform(curves: &[Curve], state: &AppState, size: [f64; 2]) -> PlotTransform {
    let (y0, y1) = y_range(curves, state);
    let x = gamma_axis(state);
    let y = if state.log_amplitude {
        Axis::log10(y0, y1)
    } else {
        Axis::linear(y0, y1)
    };
    PlotTransform::new(x, y, PlotArea::new(0.0, 0.0, size[0], size[1]))
}

/// Everything the resonance plot draws, given its transform.
pub fn resonance_plot(
    curves: &[Curve],
    state: &AppState,
    transform: PlotTransform,
    validation: Option<&[SimResult]>,
    dark: bool,
) -> Plot {
    let mut plot = Plot::new(transform);
    plot.background = Some(if dark {
        Rgba::from_srgba_u8([20, 22, 26, 255])
    } else {
        Rgba::WHITE
    });
    plot.grid = Some(GridStyle {
        color: if dark {
            Rgba::new(0.6, 0.6, 0.6, 0.25)
        } else {
            Rgba::new(0.4, 0.4, 0.4, 0.25)
        },
        ..GridStyle::default()
    });
    let band = Rgba::new(0.95, 0.7, 0.2, if dark { 0.10 } else { 0.16 });
    plot.bands = slip_bands(curves)
        .into_iter()
        .map(|(x0, x1)| Band {
            x0,
            x1,
            color: band,
        })
        .collect();
    for (i, c) in curves.iter().enumerate() {
        if state.show_a2 {
            plot.series.extend(branch_series(c, Amp::A2, color(i), 2.2));
        }
        if state.show_a1 {
            plot.series
                .extend(branch_series(c, Amp::A1, color(i).with_alpha(0.75), 1.3));
        }
    }
    if let Some(v) = validation {
        let marker = if dark { Rgba::WHITE } else { Rgba::BLACK };
        for (show, which) in [(state.show_a2, Amp::A2), (state.show_a1, Amp::A1)] {
            if show {
                let pts = v
                    .iter()
                    .map(|r| [r.gamma, if which == Amp::A2 { r.a2 } else { r.a1 }])
                    .collect();
                plot.series.push(Series::markers(pts, marker, 3.0));
            }
        }
    }
    let (y0, y1) = (transform.y.min, transform.y.max);
    let g = state.selected_gamma;
    let sel = if dark {
        Rgba::new(0.9, 0.9, 0.9, 0.6)
    } else {
        Rgba::new(0.2, 0.2, 0.2, 0.6)
    };
    plot.series
        .push(Series::line(vec![[g, y0], [g, y1]], sel, 1.0));
    plot
}

/// The γ at a fraction (0 left, 1 right) of the γ axis.
pub fn gamma_at(x: &Axis, fraction: f64) -> f64 {
    let (a, b) = (x.min, x.max);
    match x.scale {
        crate::render::AxisScale::Linear => a + fraction * (b - a),
        crate::render::AxisScale::Log10 => (a.ln() + fraction * (b.ln() - a.ln())).exp(),
    }
}

/// The solution the loop and the schematic follow: at the grid point nearest `gamma` on the
/// first curve, the stable one with the largest a2 (else the first).
pub fn selected_solution(curves: &[Curve], gamma: f64) -> Option<&SteadyState> {
    let c = curves.first()?;
    let p = c
        .points
        .iter()
        .min_by(|a, b| (a.gamma - gamma).abs().total_cmp(&(b.gamma - gamma).abs()))?;
    p.solutions
        .iter()
        .filter(|s| s.stable != Some(false))
        .max_by(|a, b| a.a2.total_cmp(&b.a2))
        .or(p.solutions.first())
}

/// Twist (µrad) and torque of the steady loop, with the moving point at phase `theta`.
pub fn loop_plot(
    s: &SteadyState,
    friction: &Friction,
    theta: f64,
    size: [f64; 2],
    dark: bool,
) -> Plot {
    let a_urad = s.amp1 * 1e6;
    let m = friction.torque_amplitude(s.amp1).max(s.ms) * 1.15;
    let t = PlotTransform::new(
        Axis::linear(-1.15 * a_urad, 1.15 * a_urad),
        Axis::linear(-m, m),
        PlotArea::new(0.0, 0.0, size[0], size[1]),
    );
    let pts = friction
        .loop_points(s.amp1, 160)
        .into_iter()
        .map(|[x, y]| [x * 1e6, y])
        .collect();
    let lv = LoopView {
        transform: t,
        points: pts,
        ms: s.ms,
        color: color(0),
        width: 2.0,
        ms_color: Rgba::new(0.9, 0.4, 0.3, 0.9),
        grid: Some(GridStyle::default()),
        background: Some(if dark {
            Rgba::from_srgba_u8([20, 22, 26, 255])
        } else {
            Rgba::WHITE
        }),
    };
    let mut plot = lv.to_plot();
    let (phi, torque) = loop_point(s, friction, theta);
    plot.series.push(Series::markers(
        vec![[phi * 1e6, torque]],
        if dark { Rgba::WHITE } else { Rgba::BLACK },
        4.5,
    ));
    plot
}

/// (φ1, M) on the steady loop at phase θ = ωt − ϕ1 of φ1 = A1 cos θ.
pub fn loop_point(s: &SteadyState, friction: &Friction, theta: f64) -> (f64, f64) {
    let th = theta.rem_euclid(TAU);
    let phi = s.amp1 * th.cos();
    // θ in (0, π): φ1 falls
    (
        phi,
        friction.loop_torque(s.amp1, phi, th > std::f64::consts::PI),
    )
}

/// The schematic at phase θ: relative twists exaggerated so the largest swing is about 0.35 rad;
/// the interface coloured by its state, the oil by its shear rate.
pub fn schematic_state(s: &SteadyState, friction: &Friction, theta: f64) -> SchematicState {
    let k = 0.35 / (s.amp1 + s.amp2).max(1e-300);
    let phi1 = s.amp1 * theta.cos();
    let phi2 = s.amp2 * (theta - s.phase2).cos();
    let v1 = -s.amp1 * theta.sin();
    let v2 = -s.amp2 * (theta - s.phase2).sin();
    // from the last reversal (θ = 0 or π), the Masing increment passes 2Ms once x ≥ φs
    let since = theta.rem_euclid(std::f64::consts::PI);
    let x = s.amp1 * (0.5 * since).sin().powi(2);
    let state = if v1.abs() < 0.05 * s.amp1 {
        schematic::STUCK
    } else if x >= friction.phi_s {
        schematic::GROSS_SLIP
    } else {
        schematic::MICROSLIP
    };
    let body1 = 0.15 * theta;
    SchematicState {
        angles: [body1, body1 - k * phi1, body1 - k * (phi1 + phi2)],
        friction_state: state,
        oil_shear: ((v2.abs()) / s.amp2.max(1e-300)).min(1.0) as f32,
    }
}

/// Draws axis ticks and labels around a plot's data `rect` (points) from its transform (pixels).
pub fn axes(ui: &Ui, rect: Rect, t: &PlotTransform, x_label: &str, y_label: &str) {
    let ppp = ui.ctx().pixels_per_point() as f64;
    let painter = ui.painter();
    let text = ui.visuals().text_color();
    let weak = ui.visuals().weak_text_color();
    let font = FontId::proportional(11.0);
    painter.rect_stroke(rect, 0.0, Stroke::new(1.0, weak), egui::StrokeKind::Outside);
    for (tick, px) in t.x_ticks(7) {
        let x = rect.left() + (px / ppp) as f32;
        if tick.major {
            painter.line_segment(
                [
                    Pos2::new(x, rect.bottom()),
                    Pos2::new(x, rect.bottom() + 4.0),
                ],
                Stroke::new(1.0, weak),
            );
            painter.text(
                Pos2::new(x, rect.bottom() + 5.0),
                Align2::CENTER_TOP,
                &tick.label,
                font.clone(),
                text,
            );
        }
    }
    for (tick, px) in t.y_ticks(6) {
        let y = rect.top() + (px / ppp) as f32;
        if tick.major {
            painter.line_segment(
                [Pos2::new(rect.left() - 4.0, y), Pos2::new(rect.left(), y)],
                Stroke::new(1.0, weak),
            );
            painter.text(
                Pos2::new(rect.left() - 6.0, y),
                Align2::RIGHT_CENTER,
                &tick.label,
                font.clone(),
                text,
            );
        }
    }
    painter.text(
        Pos2::new(rect.center().x, rect.bottom() + 20.0),
        Align2::CENTER_TOP,
        x_label,
        FontId::proportional(13.0),
        text,
    );
    painter.text(
        Pos2::new(rect.left() - 44.0, rect.top() - 2.0),
        Align2::LEFT_BOTTOM,
        y_label,
        FontId::proportional(13.0),
        text,
    );
}

/// Margins (points) around a plot's data area for ticks and labels.
pub const MARGIN: egui::Margin = egui::Margin {
    left: 50,
    right: 10,
    top: 18,
    bottom: 38,
};

/// Allocates a plot widget of `size` and returns (data rect, response).
pub fn allocate_plot(ui: &mut Ui, size: Vec2) -> (Rect, egui::Response) {
    let (outer, resp) = ui.allocate_exact_size(size, Sense::click_and_drag());
    let inner = Rect::from_min_max(
        outer.min + Vec2::new(MARGIN.left as f32, MARGIN.top as f32),
        outer.max - Vec2::new(MARGIN.right as f32, MARGIN.bottom as f32),
    );
    (inner, resp)
}

/// The data area's size in physical pixels, as the callback's viewport will be.
pub fn area_px(ui: &Ui, rect: Rect) -> [f64; 2] {
    let [w, h] = gpu::viewport_px(rect, ui.ctx().pixels_per_point());
    [f64::from(w), f64::from(h)]
}

pub fn paint_plot(ui: &Ui, id: egui::Id, rect: Rect, plot: Arc<Plot>, key: Option<u64>) {
    gpu::paint(ui, id, rect, Content::Plot(plot), key);
}

pub fn paint_schematic(ui: &Ui, id: egui::Id, rect: Rect, s: SchematicState) {
    gpu::paint(ui, id, rect, Content::Schematic(s), None);
}

/// A legend entry's colour swatch and label.
pub fn legend(ui: &mut Ui, curves: &[Curve]) {
    ui.horizontal_wrapped(|ui| {
        for (i, c) in curves.iter().enumerate() {
            let (r, _) = ui.allocate_exact_size(Vec2::new(18.0, 10.0), Sense::hover());
            ui.painter().line_segment(
                [r.left_center(), r.right_center()],
                Stroke::new(2.5, color32(color(i))),
            );
            ui.label(format!("{} ({})", c.label, c.solver.name()));
        }
        ui.weak("  thick a2, thin a1, dashed unstable, shaded: outside microslip");
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DamperParams;
    use crate::model::grid::{CurveSpec, GammaGrid};
    use crate::model::solver::{SolverSpec, solve_curve};
    use crate::render::LineStyle;

    #[test]
    fn a_jump_region_draws_its_unstable_branch_dashed() {
        // heavy ring in viscous oil: three steady states for γ ≈ 0.39–0.82, the middle a saddle
        let params = DamperParams {
            i3: 1.0,
            c: 1000.0,
            ..Default::default()
        };
        let grid = GammaGrid::new(0.05, 2.0, 400, false).unwrap();
        let curve = solve_curve(
            &CurveSpec {
                label: "j".into(),
                params,
            },
            &grid,
            &SolverSpec::default(),
        )
        .unwrap();
        let series = branch_series(&curve, Amp::A2, color(0), 2.0);
        let dashed: Vec<_> = series
            .iter()
            .filter(|s| matches!(s.line, Some(LineStyle::Dashed { .. })))
            .collect();
        assert!(!dashed.is_empty(), "no dashed branch");
        // every dashed point lies where three solutions exist
        for s in &dashed {
            for p in &s.points {
                let at = curve.points.iter().find(|q| q.gamma == p[0]).unwrap();
                assert_eq!(at.solutions.len(), 3, "γ = {}", p[0]);
            }
        }
        assert!(
            series
                .iter()
                .all(|s| s.points.iter().all(|p| p[0].is_finite() && p[1] > 0.0))
        );
        // the paper's data: one solid curve per amplitude, shaded where outside microslip
        let paper = solve_curve(
            &CurveSpec {
                label: "p".into(),
                params: DamperParams::default(),
            },
            &grid,
            &SolverSpec::default(),
        )
        .unwrap();
        let s = branch_series(&paper, Amp::A2, color(0), 2.0);
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].points.len(), 400);
        // A1 > φs at every γ of this grid, so one band covers all of it
        let d = paper.derived;
        assert!(
            paper
                .points
                .iter()
                .all(|p| p.solutions[0].a1 * d.phi_st > d.phi_s)
        );
        let (first, last) = (paper.points[0].gamma, paper.points[399].gamma);
        assert_eq!(slip_bands(&[paper]), vec![(first, last)]);
    }
}
