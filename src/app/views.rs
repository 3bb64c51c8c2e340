//! The explorer's pictures: what to draw is computed here from the solved curves (plain data,
//! testable without a GPU); `gpu::paint` hands it to our pipelines; egui draws the text.

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use std::f64::consts::TAU;
use std::sync::Arc;

use super::gpu::{self, Content};
use crate::model::friction::Friction;
use crate::model::grid::Curve;
use crate::model::steady::{Motion, SteadyState};
use crate::render::{
    Axis, GridStyle, LoopView, Plot, PlotArea, PlotTransform, Rgba, SchematicState, Series,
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

pub fn color32(c: Rgba) -> Color32 {
    let [r, g, b, a] = c.0.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    Color32::from_rgba_unmultiplied(r, g, b, a)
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

/// Twist (µrad) and torque of the steady loop, with the moving point at phase `theta`: the
/// multi-harmonic loop where the solver gave the whole motion, else the first harmonic's.
pub fn loop_plot(
    s: &SteadyState,
    friction: &Friction,
    theta: f64,
    size: [f64; 2],
    dark: bool,
) -> Plot {
    let (pts, a_max, m_max): (Vec<[f64; 2]>, f64, f64) = match motion_of(s) {
        Some(m) => {
            let mut pts: Vec<[f64; 2]> = m
                .loop_points
                .iter()
                .map(|p| [p.phi1 * 1e6, p.torque])
                .collect();
            pts.push(pts[0]);
            let a = pts.iter().fold(0.0f64, |a, p| a.max(p[0].abs()));
            let t = pts.iter().fold(0.0f64, |a, p| a.max(p[1].abs()));
            (pts, a, t)
        }
        None => (
            friction
                .loop_points(s.amp1, 160)
                .into_iter()
                .map(|[x, y]| [x * 1e6, y])
                .collect(),
            s.amp1 * 1e6,
            friction.torque_amplitude(s.amp1),
        ),
    };
    let a_urad = a_max.max(1e-300);
    let m = m_max.max(s.ms) * 1.15;
    let t = PlotTransform::new(
        Axis::linear(-1.15 * a_urad, 1.15 * a_urad),
        Axis::linear(-m, m),
        PlotArea::new(0.0, 0.0, size[0], size[1]),
    );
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

/// The whole motion, where the solver gave one with a loop to draw.
fn motion_of(s: &SteadyState) -> Option<&Motion> {
    s.motion.as_deref().filter(|m| !m.loop_points.is_empty())
}

/// (φ1, M) on the steady loop at phase θ = ωt − ϕ1 (φ1 = A1 cos θ for the first harmonic).
pub fn loop_point(s: &SteadyState, friction: &Friction, theta: f64) -> (f64, f64) {
    if let Some(p) = motion_of(s).and_then(|m| m.loop_at(theta + s.phase1)) {
        return (p.phi1, p.torque);
    }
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
    let body1 = 0.15 * theta;
    if let Some(m) = motion_of(s) {
        // in units of φst, the drift (ratcheting) left out so that the picture repeats
        let tau = theta + s.phase1;
        let w = m.twists_at(tau);
        let (a1, a2) = (m.a1_max(), m.a2_max());
        let k = 0.35 / (a1 + a2).max(1e-300);
        let gross = m.loop_at(tau).is_some_and(|p| p.gross_slip);
        let state = if w.v1.abs() < 0.05 * a1 {
            schematic::STUCK
        } else if gross {
            schematic::GROSS_SLIP
        } else {
            schematic::MICROSLIP
        };
        return SchematicState {
            angles: [body1, body1 - k * w.phi1, body1 - k * (w.phi1 + w.phi2)],
            friction_state: state,
            oil_shear: (w.v2.abs() / a2.max(1e-300)).min(1.0) as f32,
            label_row: 0.0,
        };
    }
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
    SchematicState {
        angles: [body1, body1 - k * phi1, body1 - k * (phi1 + phi2)],
        friction_state: state,
        oil_shear: ((v2.abs()) / s.amp2.max(1e-300)).min(1.0) as f32,
        label_row: 0.0,
    }
}

/// The side section at phase θ: as [`schematic_state`], seen turning with the plunger, each
/// body's index mark starting part-way up its rim so that it is seen.
pub fn section_state(s: &SteadyState, friction: &Friction, theta: f64) -> SchematicState {
    let st = schematic_state(s, friction, theta);
    let base = st.angles[0];
    SchematicState {
        angles: st.angles.map(|a| a - base + 0.6),
        ..st
    }
}

/// Names the loop plot's dashed lines at ±Ms, inside the plot at its right edge.
pub fn ms_labels(ui: &Ui, rect: Rect, t: &PlotTransform, ms: f64) {
    let ppp = ui.ctx().pixels_per_point() as f64;
    let color = Color32::from_rgb(230, 102, 77);
    let font = FontId::proportional(11.0);
    for (m, text, align) in [
        (ms, "+Ms, the slip torque", Align2::RIGHT_BOTTOM),
        (-ms, "−Ms", Align2::RIGHT_TOP),
    ] {
        let Some(py) = t.y_to_pixel(m) else {
            continue;
        };
        let y = rect.top() + (py / ppp) as f32;
        if (rect.top()..=rect.bottom()).contains(&y) {
            ui.painter().text(
                Pos2::new(rect.right() - 4.0, y),
                align,
                text,
                font.clone(),
                color,
            );
        }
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

/// A hash of `parts`, for a picture's key.
pub fn key_of(parts: impl std::hash::Hash) -> u64 {
    use std::hash::Hasher;
    let mut h = std::collections::hash_map::DefaultHasher::new();
    parts.hash(&mut h);
    h.finish()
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

pub fn paint_section(ui: &Ui, id: egui::Id, rect: Rect, s: SchematicState) {
    gpu::paint(ui, id, rect, Content::Section(s), None);
}
