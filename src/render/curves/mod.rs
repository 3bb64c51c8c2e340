//! Plots: thick anti-aliased polylines (solid or dashed), circle markers, shaded x-bands and grid
//! lines, all drawn by one pipeline (`shaders/curves.wgsl`).
//!
//! How it works: data arrive as f64 and are mapped by a [`PlotTransform`] to view-local pixels,
//! still in f64; segments are clipped on the CPU to the plot area (so huge or far-away values
//! never reach f32) and only then stored as f32 instances ([`instances`]). Each instance is a
//! quad around one primitive, reaching half a pixel beyond it (where the coverage ramp ends);
//! the fragment shader computes coverage from the distance to a capsule (round joins), a circle
//! or a rect. Dashes follow the cumulative arclength in pixels, carried per segment. Non-finite
//! points, and points ≤ 0 on a log axis, break the polyline.
//!
//! Before upload ([`CurvesView::prepare`], in [`pipeline`]), runs of sub-pixel segments are
//! merged into the fewest segments within 0.02 px of the polyline ([`simplify`]), opaque rects
//! are split into a fully covered interior (drawn without blending) and a blended rim, and each
//! primitive becomes four vertices of an indexed quad. Each kind has its own pipeline;
//! consecutive primitives of one kind make one draw, so drawing order is kept. All of this
//! matters on software rasterisers (llvmpipe), where per-triangle and per-fragment costs
//! dominate; instancing is slow there too.

pub mod instances;
pub mod pipeline;
pub mod simplify;

pub use super::axis::{Axis, AxisScale, PlotArea, PlotTransform};
pub use instances::{Instance, KIND_CIRCLE, KIND_RECT, KIND_SEGMENT, build_instances};
pub use pipeline::{CurvePipeline, CurvesView};

use super::Rgba;

/// How a polyline is stroked. Lengths in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LineStyle {
    Solid {
        width: f32,
    },
    /// Dash and gap lengths measured along the curve.
    Dashed {
        width: f32,
        dash: f32,
        gap: f32,
    },
}

impl LineStyle {
    pub(crate) fn width(&self) -> f32 {
        match *self {
            LineStyle::Solid { width } | LineStyle::Dashed { width, .. } => width,
        }
    }
}

/// Filled circles at the data points. Radius in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarkerStyle {
    pub radius: f32,
    pub color: Rgba,
}

/// One data series: a polyline, markers, or both.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub points: Vec<[f64; 2]>,
    pub color: Rgba,
    pub line: Option<LineStyle>,
    pub markers: Option<MarkerStyle>,
}

impl Series {
    pub fn line(points: Vec<[f64; 2]>, color: Rgba, width: f32) -> Self {
        Series {
            points,
            color,
            line: Some(LineStyle::Solid { width }),
            markers: None,
        }
    }

    pub fn dashed(points: Vec<[f64; 2]>, color: Rgba, width: f32, dash: f32, gap: f32) -> Self {
        Series {
            points,
            color,
            line: Some(LineStyle::Dashed { width, dash, gap }),
            markers: None,
        }
    }

    pub fn markers(points: Vec<[f64; 2]>, color: Rgba, radius: f32) -> Self {
        Series {
            points,
            color,
            line: None,
            markers: Some(MarkerStyle { radius, color }),
        }
    }
}

/// A shaded x-range across the full plot height (e.g. where microslip no longer holds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub x0: f64,
    pub x1: f64,
    pub color: Rgba,
}

/// A shaded area between two curves (an envelope, a histogram's bars): (x, lo, hi) in data
/// units, x ascending; a repeated x is a vertical step. Drawn as one rect a pixel column, lo
/// and hi interpolated in pixels between the points (so it meets the curves drawn through the
/// same points), over the bands and under the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Area {
    pub points: Vec<[f64; 3]>,
    pub color: Rgba,
}

/// Grid lines at the ticks of both axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridStyle {
    pub color: Rgba,
    /// Minor ticks (log axes) use this colour with its alpha halved.
    pub width: f32,
    pub target_ticks: usize,
}

impl Default for GridStyle {
    fn default() -> Self {
        GridStyle {
            color: Rgba::new(0.5, 0.5, 0.5, 0.35),
            width: 1.0,
            target_ticks: 6,
        }
    }
}

/// A plot: transform, optional area background and grid, bands, then series in drawing order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    pub transform: PlotTransform,
    pub background: Option<Rgba>,
    pub grid: Option<GridStyle>,
    pub bands: Vec<Band>,
    pub areas: Vec<Area>,
    pub series: Vec<Series>,
}

impl Plot {
    pub fn new(transform: PlotTransform) -> Self {
        Plot {
            transform,
            background: None,
            grid: None,
            bands: Vec::new(),
            areas: Vec::new(),
            series: Vec::new(),
        }
    }
}

/// A hysteresis loop: closed (twist, torque) polyline and dashed lines at ±Ms.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopView {
    pub transform: PlotTransform,
    /// (twist, torque) points; the loop is closed if the last point differs from the first.
    pub points: Vec<[f64; 2]>,
    /// Friction moment Ms at which gross slip starts (torque units of the points).
    pub ms: f64,
    pub color: Rgba,
    pub width: f32,
    pub ms_color: Rgba,
    pub grid: Option<GridStyle>,
    pub background: Option<Rgba>,
}

impl LoopView {
    /// The plot that draws this loop.
    pub fn to_plot(&self) -> Plot {
        let mut pts = self.points.clone();
        if let (Some(&first), Some(&last)) = (pts.first(), pts.last())
            && first != last
        {
            pts.push(first);
        }
        let x = [self.transform.x.min, self.transform.x.max];
        let mut plot = Plot::new(self.transform);
        plot.grid = self.grid;
        plot.background = self.background;
        for ms in [self.ms, -self.ms] {
            plot.series.push(Series::dashed(
                vec![[x[0], ms], [x[1], ms]],
                self.ms_color,
                1.5,
                6.0,
                4.0,
            ));
        }
        plot.series.push(Series::line(pts, self.color, self.width));
        plot
    }
}
