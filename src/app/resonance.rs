//! The resonance plot as plain data: the curves in the units chosen, a1 in a lighter tone of its
//! curve's hue, dashed where the slow flow says unstable, shaded where a solution leaves
//! microslip, pinned curves faded behind, a label at each curve's end, the legend and the hover
//! readout. The window, the PNG and the SVG draw the same data.

use std::sync::Arc;

use super::orders::OrdersShown;
use super::runup::RunUpShown;
use super::state::AppState;
use super::views::color;
use crate::model::grid::Curve;
use crate::model::steady::SteadyState;
use crate::model::time_domain::SimResult;
use crate::render::{
    Area, Axis, AxisScale, Band, GridStyle, Plot, PlotArea, PlotTransform, Rgba, Series,
};
use crate::study::tolerance::Envelope;

/// Which amplitude a series shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Amp {
    A1,
    A2,
}

impl Amp {
    pub fn name(self) -> &'static str {
        match self {
            Amp::A1 => "a1",
            Amp::A2 => "a2",
        }
    }

    pub fn of(self, s: &SteadyState) -> f64 {
        match self {
            Amp::A1 => s.a1,
            Amp::A2 => s.a2,
        }
    }
}

/// How one curve's (γ, a) map to the plot's axes: multiply by these.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    pub x: f64,
    pub y: f64,
}

impl Scale {
    pub const ONE: Scale = Scale { x: 1.0, y: 1.0 };

    /// The units `state` asks for, with `curve`'s own ω0 and φst.
    pub fn of(curve: &Curve, state: &AppState) -> Scale {
        Scale {
            x: state.x_unit.factor(curve.derived.omega0, state.order),
            y: state.amp_unit.factor(curve.derived.phi_st),
        }
    }
}

/// The lighter tone of a curve's hue that a1 is drawn in.
pub fn a1_color(c: Rgba) -> Rgba {
    let [r, g, b, a] = c.0;
    let t = |v: f32| v + (1.0 - v) * 0.45;
    Rgba::new(t(r), t(g), t(b), a)
}

/// A pinned curve's colour: its hue greyed and faded, behind the current curves.
pub fn pinned_color(c: Rgba) -> Rgba {
    let [r, g, b, _] = c.0;
    let grey = (r + g + b) / 3.0;
    let t = |v: f32| 0.5 * v + 0.5 * grey;
    Rgba::new(t(r), t(g), t(b), 0.55)
}

/// The colours of curve `i`'s a2 and a1, current or pinned.
pub fn curve_colors(i: usize, pinned: bool) -> (Rgba, Rgba) {
    let c = color(i);
    if pinned {
        (pinned_color(c), pinned_color(a1_color(c)))
    } else {
        (c, a1_color(c))
    }
}

/// The polylines of one amplitude of one curve: solutions with the same index at consecutive γ
/// with the same number of solutions are joined; a piece is dashed where either end is unstable.
pub fn branch_series(curve: &Curve, which: Amp, color: Rgba, width: f32) -> Vec<Series> {
    branch_series_scaled(curve, which, color, width, Scale::ONE)
}

/// [`branch_series`] in the plot's units.
pub fn branch_series_scaled(
    curve: &Curve,
    which: Amp,
    color: Rgba,
    width: f32,
    scale: Scale,
) -> Vec<Series> {
    let mut out = Vec::new();
    let mut push = |pts: Vec<[f64; 2]>, stable: bool| {
        if pts.len() >= 2 {
            out.push(if stable {
                Series::line(pts, color, width)
            } else {
                Series::dashed(pts, color, width, 7.0 * width / 2.2, 5.0 * width / 2.2)
            });
        }
    };
    let at = |gamma: f64, s: &SteadyState| [gamma * scale.x, which.of(s) * scale.y];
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
                let last = *run.last().unwrap_or(&at(p.gamma, s));
                push(std::mem::take(&mut run), run_stable);
                run.push(last);
            }
            run_stable = stable;
            if run.is_empty() {
                run.push(at(p.gamma, s));
            }
            run.push(at(q.gamma, t));
        }
        push(run, run_stable);
    }
    out
}

/// γ ranges where some solution of some curve leaves the microslip range (γ of the curves'
/// grid, which they share).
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

/// Whether the curves share one frequency scale (a family that varies ω0 does not).
fn one_x_scale(curves: &[Curve], state: &AppState) -> bool {
    let mut xs = curves.iter().map(|c| Scale::of(c, state).x);
    let first = xs.next();
    xs.all(|x| Some(x) == first)
}

/// The shaded ranges in plot units: per curve where the curves' frequency scales differ.
fn bands(curves: &[Curve], state: &AppState) -> Vec<(f64, f64)> {
    if one_x_scale(curves, state) {
        let k = curves.first().map_or(1.0, |c| Scale::of(c, state).x);
        return slip_bands(curves)
            .into_iter()
            .map(|(a, b)| (a * k, b * k))
            .collect();
    }
    curves
        .iter()
        .flat_map(|c| {
            let k = Scale::of(c, state).x;
            slip_bands(std::slice::from_ref(c))
                .into_iter()
                .map(move |(a, b)| (a * k, b * k))
        })
        .collect()
}

/// The y range of everything shown, padded; on a log axis only positive values count.
fn y_range(curves: &[&Curve], state: &AppState) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in curves {
        let k = Scale::of(c, state).y;
        for p in &c.points {
            for s in &p.solutions {
                for (show, v) in [(state.show_a1, s.a1), (state.show_a2, s.a2)] {
                    let v = v * k;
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

/// The frequency axis: the γ range in the unit chosen (the widest over the curves' scales).
pub fn x_axis(curves: &[Curve], state: &AppState) -> Axis {
    let (mut k0, mut k1) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in curves {
        let k = Scale::of(c, state).x;
        if k.is_finite() && k > 0.0 {
            k0 = k0.min(k);
            k1 = k1.max(k);
        }
    }
    if !(k0.is_finite() && k1.is_finite()) {
        // no curve yet: γ itself
        (k0, k1) = (1.0, 1.0);
    }
    let (g0, g1) = (
        state.gamma_min,
        state.gamma_max.max(state.gamma_min * (1.0 + 1e-9)),
    );
    Axis::spaced(g0 * k0, g1 * k1, state.log_gamma)
}

/// The frequency axis' title: its unit, and the ω0 of the current parameters.
pub fn x_label(curves: &[Curve], state: &AppState) -> String {
    let omega0 = state.params.derived().ok().map(|d| d.omega0);
    let mut s = state.x_unit.axis_label(omega0, state.order);
    if !one_x_scale(curves, state) {
        s.push_str(" (each curve at its own ω0)");
    }
    s
}

/// The curves drawn faded behind the current ones: those the user pinned, and the paper's first
/// harmonic of the current inputs where it is shown beside the accurate curves.
#[derive(Clone, Copy, Debug, Default)]
pub struct Behind<'a> {
    pub pinned: &'a [Curve],
    pub first_harmonic: &'a [Curve],
    /// A run-up of the first curve's design, drawn over the curves.
    pub runup: Option<&'a RunUpShown>,
    /// The first curve's design under an engine's orders at once, drawn over the curves.
    pub orders: Option<&'a OrdersShown>,
    /// A tolerance study's 5–95 % envelope about the design, shaded behind the curves.
    pub envelope: Option<&'a Envelope>,
}

impl<'a> Behind<'a> {
    pub fn pinned(pinned: &'a [Curve]) -> Behind<'a> {
        Behind {
            pinned,
            first_harmonic: &[],
            runup: None,
            orders: None,
            envelope: None,
        }
    }
}

/// The run-up's colours (a2, a1): amber, apart from every curve's hue.
fn runup_colors(dark: bool) -> (Rgba, Rgba) {
    let a2 = if dark {
        Rgba::new(1.0, 0.72, 0.2, 0.95)
    } else {
        Rgba::new(0.85, 0.45, 0.0, 0.95)
    };
    (a2, a1_color(a2))
}

/// The run-up's legend entry.
fn runup_legend(r: &RunUpShown, dark: bool) -> LegendEntry {
    let spec = &r.key.spec;
    let (a2, a1) = runup_colors(dark);
    LegendEntry {
        text: format!(
            "{} at {} rpm/s, order {} (simulation, order-tracked over {} revolution{})",
            r.what(),
            crate::format::sig(spec.rate, 3),
            crate::format::short(spec.order),
            spec.window_revs,
            if spec.window_revs == 1 { "" } else { "s" }
        ),
        a2,
        a1,
        pinned: false,
        names: AMPLITUDES,
    }
}

/// The engine-orders overlay's colours: one a order, apart from every curve's hue, and the
/// total's.
fn order_color(i: usize, dark: bool) -> Rgba {
    const HUES: [[f32; 3]; 4] = [
        [0.55, 0.25, 0.75],
        [0.05, 0.55, 0.55],
        [0.6, 0.4, 0.15],
        [0.8, 0.25, 0.5],
    ];
    let [r, g, b] = HUES[i % HUES.len()];
    let c = Rgba::new(r, g, b, 0.9);
    if dark { a1_color(c) } else { c }
}

fn orders_total_color(dark: bool) -> Rgba {
    if dark {
        Rgba::new(0.9, 0.9, 0.95, 0.95)
    } else {
        Rgba::new(0.2, 0.2, 0.28, 0.95)
    }
}

/// The overlay's curves in plot units (`k` the first curve's scale, `omega0` its ω0): each
/// order's a1, the total's half peak-to-peak and its linear estimate, each with its colour, a
/// name and whether dashed.
fn orders_curves(
    o: &OrdersShown,
    k: Scale,
    omega0: f64,
    dark: bool,
) -> Vec<(Vec<[f64; 2]>, Rgba, String, bool)> {
    let x = |rpm: f64| o.gamma(rpm, omega0) * k.x;
    let states: Vec<(f64, &crate::model::engine_steady::EngineState)> = o
        .speeds
        .iter()
        .filter_map(|s| s.state.as_ref().map(|st| (x(s.rpm), st)))
        .collect();
    let mut out: Vec<(Vec<[f64; 2]>, Rgba, String, bool)> = o
        .orders
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let pts = states
                .iter()
                .filter_map(|(x, st)| Some([*x, st.orders.get(i)?.a1 * k.y]))
                .collect();
            (
                pts,
                order_color(i, dark),
                format!("a1 {}×", crate::format::short(*n)),
                false,
            )
        })
        .collect();
    let total = orders_total_color(dark);
    let pp = states
        .iter()
        .map(|(x, st)| [*x, st.a1_half_peak_to_peak * k.y])
        .collect();
    let linear = states
        .iter()
        .filter_map(|(x, st)| Some([*x, st.linear_a1_half_peak_to_peak? * k.y]))
        .collect();
    out.push((pp, total, "a1 all orders".into(), false));
    out.push((linear, total.with_alpha(0.6), "linear".into(), true));
    out
}

/// The envelope's shaded areas, a2's and a1's, from the 5th to the 95th percentile, in the
/// first curve's colour, faded (where a γ has no sample's answer the area breaks).
fn envelope_areas(e: &Envelope, k: Scale, state: &AppState, color: Rgba) -> Vec<Area> {
    let [r, g, b, _] = color.0;
    let mut out = Vec::new();
    for (show, band, alpha) in [(state.show_a2, &e.a2, 0.22), (state.show_a1, &e.a1, 0.15)] {
        if !show {
            continue;
        }
        let (lo, hi) = (&band[0], &band[2]);
        let points: Vec<[f64; 3]> = e
            .gamma
            .iter()
            .zip(lo.iter().zip(hi))
            .map(|(&g, (l, h))| match (l, h) {
                (Some(l), Some(h)) => [g * k.x, l * k.y, h * k.y],
                _ => [f64::NAN; 3],
            })
            .collect();
        out.push(Area {
            points,
            color: Rgba::new(r, g, b, alpha),
        });
    }
    out
}

/// How a set of curves is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Set {
    Pinned,
    FirstHarmonic,
    Current,
}

/// A first-harmonic overlay curve's colour: the current curve's hue, faded.
fn overlay_color(c: Rgba) -> Rgba {
    let [r, g, b, _] = c.0;
    Rgba::new(r, g, b, 0.4)
}

/// The resonance plot's transform for a data area of `size` physical pixels.
pub fn transform(
    curves: &[Curve],
    behind: Behind,
    state: &AppState,
    size: [f64; 2],
) -> PlotTransform {
    let all: Vec<&Curve> = curves
        .iter()
        .chain(behind.pinned)
        .chain(behind.first_harmonic)
        .collect();
    let (y0, mut y1) = y_range(&all, state);
    // a run-up above the steady peak (a coast-down can be) stays inside the plot
    if let (Some(r), Some(first)) = (behind.runup, curves.first()) {
        let k = Scale::of(first, state).y;
        for row in &r.rows {
            for (show, v) in [(state.show_a1, row.a1), (state.show_a2, row.a2)] {
                let v = v * k;
                if show && v.is_finite() && v > y1 {
                    y1 = v * if state.log_amplitude { 1.5 } else { 1.05 };
                }
            }
        }
    }
    // so does the engine-orders overlay's total
    if let (Some(o), Some(first), true) = (behind.orders, curves.first(), state.show_a1) {
        let k = Scale::of(first, state);
        for (pts, ..) in orders_curves(o, k, first.derived.omega0, false) {
            for p in pts {
                if p[1].is_finite() && p[1] > y1 {
                    y1 = p[1] * if state.log_amplitude { 1.5 } else { 1.05 };
                }
            }
        }
    }
    let y = Axis::spaced(y0, y1, state.log_amplitude);
    PlotTransform::new(
        x_axis(curves, state),
        y,
        PlotArea::new(0.0, 0.0, size[0], size[1]),
    )
}

/// A label at a curve's right end, in the data area's pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct EndLabel {
    pub px: [f64; 2],
    pub text: String,
    pub color: Rgba,
}

/// One legend row: a curve's name, its a2 and a1 colours, whether it is drawn faded behind
/// (pinned, or the first harmonic beside the accurate curves).
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub text: String,
    pub a2: Rgba,
    pub a1: Rgba,
    pub pinned: bool,
    /// What the two swatches stand for: a curve's [`AMPLITUDES`].
    pub names: [&'static str; 2],
}

/// A curve's legend swatches: a2, then a1.
pub const AMPLITUDES: [&str; 2] = ["a2", "a1"];

/// What the legend says after the entries; the dots are named where the simulation is shown.
pub fn legend_note(simulated: bool) -> &'static str {
    if simulated {
        "dots: the time-domain simulation · dashed: unstable · shaded: outside microslip"
    } else {
        "dashed: unstable · shaded: outside microslip"
    }
}

/// A curve's resonance peak marked on the plot: the marker's pixel, and its label's (the
/// label's bottom centre, moved up where it would cover another).
#[derive(Clone, Debug, PartialEq)]
pub struct PeakMark {
    /// The peak in the plot's units.
    pub at: [f64; 2],
    pub px: [f64; 2],
    pub label_px: [f64; 2],
    pub text: String,
    pub color: Rgba,
}

/// The resonance plot and what is written on it.
pub struct Resonance {
    pub plot: Arc<Plot>,
    pub labels: Vec<EndLabel>,
    pub peaks: Vec<PeakMark>,
}

/// Curves of a family beyond this many get no peak marks: the plot would be all labels.
const MARKED_CURVES: usize = 4;

/// The highest interior local maximum of `which` along `c` (the largest solution at each γ),
/// as (γ, a); none where the curve only rises or falls over the range (its top is at an end,
/// where the range, not the damper, decides it).
pub fn peak(c: &Curve, which: Amp) -> Option<(f64, f64)> {
    let amp: fn(&SteadyState) -> f64 = match which {
        Amp::A1 => |s| s.a1,
        Amp::A2 => |s| s.a2,
    };
    crate::study::claims::interior_peak(c, amp)
}

/// The peak marks of the current curves: both amplitudes for one curve (and for the first
/// pinned one beside it), a2 (or what is shown) for each of a family's first few.
fn peak_marks(
    curves: &[Curve],
    pinned: &[Curve],
    state: &AppState,
    transform: &PlotTransform,
    scale: f64,
) -> Vec<PeakMark> {
    let mut marks: Vec<PeakMark> = Vec::new();
    // one design against one pinned: both marked, to be compared
    let pinned = if curves.len() == 1 {
        pinned.first()
    } else {
        None
    };
    let sets = curves
        .iter()
        .take(MARKED_CURVES)
        .enumerate()
        .map(|(i, c)| (i, c, false))
        .chain(pinned.map(|c| (0, c, true)));
    let amps: &[Amp] = if curves.len() == 1 {
        &[Amp::A2, Amp::A1]
    } else if state.show_a2 {
        &[Amp::A2]
    } else {
        &[Amp::A1]
    };
    let line = 15.0 * scale;
    for (i, c, is_pinned) in sets {
        let k = Scale::of(c, state);
        for &which in amps {
            let shown = match which {
                Amp::A1 => state.show_a1,
                Amp::A2 => state.show_a2,
            };
            let Some((g, a)) = peak(c, which).filter(|_| shown) else {
                continue;
            };
            let at = [g * k.x, a * k.y];
            let Some(px) = transform.to_pixel(at) else {
                continue;
            };
            let (c2, c1) = curve_colors(i, is_pinned);
            let text = format!(
                "{}{} {} at {}",
                if is_pinned { "pinned " } else { "" },
                which.name(),
                state.amp_unit.show(a * k.y),
                state.x_unit.show(g * k.x)
            );
            // a rough width: the painter's font decides the real one
            let half = 0.5 * 6.5 * scale * text.chars().count() as f64;
            let mut label_px = [
                px[0].clamp(half, (transform.area.width - half).max(half)),
                (px[1] - 6.0 * scale).max(line),
            ];
            // up past every label it would cover
            while marks.iter().any(|m| {
                (m.label_px[1] - label_px[1]).abs() < line
                    && (m.label_px[0] - label_px[0]).abs()
                        < half + 0.5 * 6.5 * scale * m.text.chars().count() as f64
            }) && label_px[1] > 2.0 * line
            {
                label_px[1] -= line;
            }
            marks.push(PeakMark {
                at,
                px,
                label_px,
                text,
                color: if which == Amp::A2 { c2 } else { c1 },
            });
        }
    }
    marks
}

/// Everything the resonance plot draws, given its transform; `line_scale` widens every line
/// (the display's pixels per point); `cursor` draws the line at the selected γ.
#[allow(clippy::too_many_arguments)]
pub fn build(
    curves: &[Curve],
    behind: Behind,
    state: &AppState,
    transform: PlotTransform,
    validation: Option<&[SimResult]>,
    dark: bool,
    line_scale: f32,
    cursor: bool,
) -> Resonance {
    let s = line_scale.max(0.1);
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
        width: GridStyle::default().width * s,
        ..GridStyle::default()
    });
    let band = Rgba::new(0.95, 0.7, 0.2, if dark { 0.10 } else { 0.16 });
    plot.bands = bands(curves, state)
        .into_iter()
        .map(|(x0, x1)| Band {
            x0,
            x1,
            color: band,
        })
        .collect();
    let mut labels = Vec::new();
    let sets = [
        (behind.pinned, Set::Pinned),
        (behind.first_harmonic, Set::FirstHarmonic),
        (curves, Set::Current),
    ];
    for (set, kind) in sets {
        for (i, c) in set.iter().enumerate() {
            let scale = Scale::of(c, state);
            let (c2, c1) = match kind {
                Set::Pinned => curve_colors(i, true),
                Set::FirstHarmonic => {
                    let (a, b) = curve_colors(i, false);
                    (overlay_color(a), overlay_color(b))
                }
                Set::Current => curve_colors(i, false),
            };
            let (w2, w1) = if kind == Set::Current {
                (2.2, 1.5)
            } else {
                (1.8, 1.2)
            };
            for (show, which, col, w) in [
                (state.show_a2, Amp::A2, c2, w2),
                (state.show_a1, Amp::A1, c1, w1),
            ] {
                if !show {
                    continue;
                }
                let series = branch_series_scaled(c, which, col, w * s, scale);
                let end = series
                    .iter()
                    .filter_map(|s| s.points.last())
                    .filter(|p| transform.to_pixel(**p).is_some())
                    .max_by(|a, b| a[0].total_cmp(&b[0]));
                if let Some(px) = end.and_then(|p| transform.to_pixel(*p)) {
                    let text = match kind {
                        Set::Pinned => format!("{} pinned", which.name()),
                        Set::FirstHarmonic => format!("{} first harmonic", which.name()),
                        Set::Current => which.name().to_string(),
                    };
                    labels.push(EndLabel {
                        px,
                        text,
                        color: col,
                    });
                }
                plot.series.extend(series);
            }
        }
    }
    if let (Some(e), Some(first)) = (behind.envelope, curves.first()) {
        plot.areas
            .extend(envelope_areas(e, Scale::of(first, state), state, color(0)));
    }
    if let (Some(r), Some(first)) = (behind.runup, curves.first()) {
        let k = Scale::of(first, state);
        let (c2, c1) = runup_colors(dark);
        for (show, which, col, w) in [
            (state.show_a2, Amp::A2, c2, 1.8),
            (state.show_a1, Amp::A1, c1, 1.2),
        ] {
            if !show {
                continue;
            }
            let pts: Vec<[f64; 2]> = r
                .rows
                .iter()
                .map(|row| {
                    let a = if which == Amp::A2 { row.a2 } else { row.a1 };
                    [row.gamma * k.x, a * k.y]
                })
                .collect();
            let end = pts
                .iter()
                .filter(|p| transform.to_pixel(**p).is_some())
                .max_by(|a, b| a[0].total_cmp(&b[0]))
                .and_then(|p| transform.to_pixel(*p));
            if let Some(px) = end {
                labels.push(EndLabel {
                    px,
                    text: format!("{} {}", which.name(), r.what()),
                    color: col,
                });
            }
            plot.series.push(Series::line(pts, col, w * s));
        }
    }
    if let (Some(o), Some(first), true) = (behind.orders, curves.first(), state.show_a1) {
        let k = Scale::of(first, state);
        for (pts, col, name, dashed) in orders_curves(o, k, first.derived.omega0, dark) {
            let end = pts
                .iter()
                .filter(|p| transform.to_pixel(**p).is_some())
                .max_by(|a, b| a[0].total_cmp(&b[0]))
                .and_then(|p| transform.to_pixel(*p));
            if let (Some(px), false) = (end, dashed) {
                labels.push(EndLabel {
                    px,
                    text: name,
                    color: col,
                });
            }
            plot.series.push(if dashed {
                Series::dashed(pts, col, 1.3 * s, 6.0 * s, 4.0 * s)
            } else {
                Series::line(pts, col, 1.4 * s)
            });
        }
    }
    if let (Some(v), Some(first)) = (validation, curves.first()) {
        let k = Scale::of(first, state);
        let marker = if dark { Rgba::WHITE } else { Rgba::BLACK };
        for (show, which) in [(state.show_a2, Amp::A2), (state.show_a1, Amp::A1)] {
            if show {
                let pts = v
                    .iter()
                    .map(|r| {
                        let a = if which == Amp::A2 { r.a2 } else { r.a1 };
                        [r.gamma * k.x, a * k.y]
                    })
                    .collect();
                plot.series.push(Series::markers(pts, marker, 3.0 * s));
            }
        }
    }
    let (y0, y1) = (transform.y.min, transform.y.max);
    let g = state.selected_gamma * curves.first().map_or(1.0, |c| Scale::of(c, state).x);
    let sel = if dark {
        Rgba::new(0.9, 0.9, 0.9, 0.6)
    } else {
        Rgba::new(0.2, 0.2, 0.2, 0.6)
    };
    if cursor {
        plot.series
            .push(Series::line(vec![[g, y0], [g, y1]], sel, 1.0 * s));
    }
    spread(&mut labels, 13.0 * f64::from(s), transform.area.height);
    let peaks = peak_marks(curves, behind.pinned, state, &transform, f64::from(s));
    for m in &peaks {
        plot.series
            .push(Series::markers(vec![m.at], m.color, 4.0 * s));
    }
    Resonance {
        plot: Arc::new(plot),
        labels,
        peaks,
    }
}

/// Moves labels apart vertically so that none overlaps the next (`gap` pixels), inside the area.
fn spread(labels: &mut [EndLabel], gap: f64, height: f64) {
    labels.sort_by(|a, b| a.px[1].total_cmp(&b.px[1]));
    for i in 1..labels.len() {
        let min = labels[i - 1].px[1] + gap;
        if labels[i].px[1] < min {
            labels[i].px[1] = min;
        }
    }
    // pushed past the bottom: shift the run back up
    let over = labels.last().map_or(0.0, |l| l.px[1] - height);
    if over > 0.0 {
        for l in labels.iter_mut() {
            l.px[1] -= over;
        }
    }
}

/// Most differing parameters a pinned curve's name lists before "and N more".
const NAMED_DIFFERENCES: usize = 3;

/// A pinned curve's name: which inputs differ from `now` (the current curve it is compared
/// with), each as its slider shows it: "p = 0.80 × 10⁵ N/m², capped"; "the same design" where
/// none does (the solver is named beside it).
pub fn pin_label(pinned: &Curve, now: Option<&Curve>) -> String {
    let Some(now) = now else {
        return pinned.label.clone();
    };
    let diffs = differences(&pinned.params, &now.params);
    match diffs.len() {
        0 => "the same design".to_string(),
        n if n > NAMED_DIFFERENCES => format!(
            "{} and {} more",
            diffs[..NAMED_DIFFERENCES].join(", "),
            n - NAMED_DIFFERENCES
        ),
        _ => diffs.join(", "),
    }
}

/// What an exported picture says it shows: the inputs that differ from the paper's data, the
/// law and the solver: "the paper's data but p = 0.80 × 10⁵ N/m², capped · multi-harmonic".
pub fn annotation(state: &AppState) -> String {
    let diffs = differences(&state.params, &crate::model::DamperParams::default());
    let data = if diffs.is_empty() {
        "the paper's data".to_string()
    } else {
        format!("the paper's data but {}", diffs.join(", "))
    };
    let solver = state.solver.spec().resolve(&state.params).legend();
    format!("{data} · {solver}")
}

/// The inputs of `a` that differ from `b`, each as its slider shows it, then the law and the
/// coupling where they differ.
fn differences(a: &crate::model::DamperParams, b: &crate::model::DamperParams) -> Vec<String> {
    let mut diffs: Vec<String> = crate::model::KEYS
        .iter()
        .filter(|i| {
            let (x, y) = (a.get(i.key), b.get(i.key));
            (x - y).abs() > 1e-9 * x.abs().max(y.abs())
        })
        .map(|i| format!("{} = {}", i.symbol, i.key.ui().show(a.get(i.key))))
        .collect();
    if a.backbone != b.backbone {
        diffs.push(a.backbone.name().to_string());
    }
    if a.coupling != b.coupling {
        diffs.push(format!("{} coupling", a.coupling.name()));
    }
    diffs
}

/// The current curve a pinned curve `i` is compared with: the one in its place, else the first.
pub fn counterpart(curves: &[Curve], i: usize) -> Option<&Curve> {
    curves.get(i).or(curves.first())
}

/// The legend's rows: the current curves, the first harmonic beside them, then the pinned ones.
pub fn legend_entries(curves: &[Curve], behind: Behind, dark: bool) -> Vec<LegendEntry> {
    let entry = |i: usize, c: &Curve, kind: Set| {
        let name = format!("{} · {}", c.label, c.solver.legend());
        let (a2, a1) = curve_colors(i, kind == Set::Pinned);
        let (a2, a1, text) = match kind {
            Set::Current => (a2, a1, name),
            Set::Pinned => (a2, a1, format!("pinned: {name}")),
            Set::FirstHarmonic => (
                overlay_color(a2),
                overlay_color(a1),
                format!("{name} (the paper's approximation, faded)"),
            ),
        };
        LegendEntry {
            text,
            a2,
            a1,
            pinned: kind != Set::Current,
            names: AMPLITUDES,
        }
    };
    let current = curves
        .iter()
        .enumerate()
        .map(|(i, c)| entry(i, c, Set::Current));
    let fh = behind
        .first_harmonic
        .iter()
        .enumerate()
        .map(|(i, c)| entry(i, c, Set::FirstHarmonic));
    let old = behind.pinned.iter().enumerate().map(|(i, c)| {
        let mut e = entry(i, c, Set::Pinned);
        e.text = format!(
            "pinned: {} · {}",
            pin_label(c, counterpart(curves, i)),
            c.solver.legend()
        );
        e
    });
    let runup = behind.runup.map(|r| runup_legend(r, dark));
    let orders = behind.orders.map(|o| LegendEntry {
        text: format!(
            "{} at once (multi-harmonic balance); dashed: the linear estimate, each order alone, \
             added",
            o.title
        ),
        a2: orders_total_color(dark),
        a1: order_color(0, dark),
        pinned: false,
        names: ["a1 all orders", "each order's a1"],
    });
    let envelope = behind.envelope.map(|e| {
        let (a2, a1) = curve_colors(0, false);
        LegendEntry {
            text: format!(
                "shaded: 5–95 % of {} sampled designs' curves (Tolerance)",
                e.curves
            ),
            a2: a2.with_alpha(0.35),
            a1: a1.with_alpha(0.3),
            pinned: false,
            names: AMPLITUDES,
        }
    });
    current
        .chain(envelope)
        .chain(runup)
        .chain(orders)
        .chain(fh)
        .chain(old)
        .collect()
}

/// The axis value at a fraction (0 left, 1 right) of an axis.
pub fn value_at(x: &Axis, fraction: f64) -> f64 {
    let (a, b) = (x.min, x.max);
    match x.scale {
        AxisScale::Linear => a + fraction * (b - a),
        AxisScale::Log10 => (a.ln() + fraction * (b.ln() - a.ln())).exp(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DamperParams;
    use crate::model::grid::{CurveSpec, GammaGrid};
    use crate::model::solver::{SolverSpec, solve_curve};
    use crate::render::LineStyle;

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
        let paper = paper(&grid);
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

    #[test]
    fn units_scale_the_curves_by_their_own_omega0_and_phi_st() {
        let grid = GammaGrid::new(0.5, 2.0, 50, false).unwrap();
        let c = paper(&grid);
        let state = AppState {
            x_unit: crate::format::units::XUnit::Hz,
            amp_unit: crate::format::units::AmpUnit::Microrad,
            ..AppState::default()
        };
        let d = DamperParams::default().derived().unwrap();
        let s = branch_series_scaled(&c, Amp::A2, color(0), 2.0, Scale::of(&c, &state));
        // f = γ ω0/2π and A2 = a2 φst, from the model's own derived quantities
        for (p, q) in s[0].points.iter().zip(&c.points) {
            let f = q.gamma * d.omega0 / std::f64::consts::TAU;
            assert!((p[0] - f).abs() < 1e-9 * f);
            let a = q.solutions[0].amp2 * 1e6;
            assert!((p[1] - a).abs() < 1e-9 * a);
        }
    }

    #[test]
    fn end_labels_name_both_amplitudes_apart() {
        let grid = GammaGrid::new(0.05, 5.0, 200, false).unwrap();
        let curves = [paper(&grid)];
        let state = AppState::default();
        let t = transform(&curves, Behind::default(), &state, [800.0, 400.0]);
        let r = build(
            &curves,
            Behind::pinned(&curves),
            &state,
            t,
            None,
            true,
            1.0,
            true,
        );
        let names: Vec<&str> = r.labels.iter().map(|l| l.text.as_str()).collect();
        for n in ["a1", "a2", "a1 pinned", "a2 pinned"] {
            assert!(names.contains(&n), "{names:?}");
        }
        // at γ = 5 a1 and a2 lie close; their labels are still apart
        for w in r.labels.windows(2) {
            assert!(w[1].px[1] - w[0].px[1] >= 13.0 - 1e-9, "{:?}", r.labels);
        }
        // the current curve's labels sit at its right end
        let a2 = r.labels.iter().find(|l| l.text == "a2").unwrap();
        assert!((a2.px[0] - 800.0).abs() < 1.0, "{a2:?}");
    }

    #[test]
    fn peaks_are_marked_where_the_curve_tops_inside_the_range() {
        let grid = GammaGrid::new(0.05, 5.0, 300, false).unwrap();
        let c = paper(&grid);
        // a2 rises towards γ → 0 (the microslip law), so its largest value is at the left end;
        // the mark is the resonance's top, a local maximum with both neighbours below it
        let (g, a) = peak(&c, Amp::A2).unwrap();
        let at = c.points.iter().position(|p| p.gamma == g).unwrap();
        assert!(at > 0 && at + 1 < c.points.len());
        let a2 = |i: usize| c.points[i].solutions[0].a2;
        assert!(
            a2(at - 1) <= a && a2(at + 1) < a && a2(0) > a,
            "γ = {g}, a2 = {a}"
        );
        assert!((0.8..1.2).contains(&g), "γ = {g}");
        let state = AppState {
            x_unit: crate::format::units::XUnit::Rpm,
            ..AppState::default()
        };
        let curves = [c];
        let t = transform(&curves, Behind::default(), &state, [800.0, 400.0]);
        let r = build(&curves, Behind::default(), &state, t, None, true, 1.0, true);
        assert_eq!(r.peaks.len(), 2, "{:?}", r.peaks);
        for m in &r.peaks {
            assert!(m.text.ends_with(" rpm"), "{}", m.text);
            assert!(
                m.label_px[1] < m.px[1],
                "the label sits above its mark: {m:?}"
            );
        }
        // the two peaks lie close; their labels do not share a line
        assert!((r.peaks[0].label_px[1] - r.peaks[1].label_px[1]).abs() >= 15.0 - 1e-9);
        // a curve that only falls has no peak
        let falling = GammaGrid::new(1.5, 5.0, 50, false).unwrap();
        assert_eq!(peak(&paper(&falling), Amp::A1), None);
    }

    #[test]
    fn pinned_curves_are_named_by_what_differs() {
        let grid = GammaGrid::new(0.5, 2.0, 20, false).unwrap();
        let now = paper(&grid);
        assert_eq!(pin_label(&now, Some(&now)), "the same design");
        let mut old = now.clone();
        old.params.p = 0.8e5;
        old.params.backbone = crate::model::Backbone::Capped;
        assert_eq!(pin_label(&old, Some(&now)), "p = 0.80 × 10⁵ N/m², capped");
        old.params.mu = 0.3;
        old.params.c = 2.0;
        assert_eq!(
            pin_label(&old, Some(&now)),
            "p = 0.80 × 10⁵ N/m², μ = 0.30, C = 2.0 N m s and 1 more"
        );
        let mut state = AppState::default();
        assert_eq!(annotation(&state), "the paper's data · multi-harmonic");
        state.params = old.params;
        assert_eq!(
            annotation(&state),
            "the paper's data but p = 0.80 × 10⁵ N/m², μ = 0.30, C = 2.0 N m s, capped · \
             multi-harmonic"
        );
        let e = legend_entries(
            std::slice::from_ref(&now),
            Behind::pinned(std::slice::from_ref(&old)),
            true,
        );
        assert!(e[1].text.starts_with("pinned: p = 0.80"), "{}", e[1].text);
    }
}
