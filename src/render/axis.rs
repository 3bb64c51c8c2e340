//! Axes, scales, the plot area and the data-to-pixel transform: a leaf that every plot (the
//! curves, the map) builds on. Tick selection lives in [`super::ticks`](mod@super::ticks), which also gives a
//! transform its ticks with their pixel positions.

/// Linear or base-10 logarithmic axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AxisScale {
    #[default]
    Linear,
    Log10,
}

/// The data range shown on one axis. `min > max` flips the axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pub min: f64,
    pub max: f64,
    pub scale: AxisScale,
}

impl Axis {
    pub fn linear(min: f64, max: f64) -> Self {
        Axis {
            min,
            max,
            scale: AxisScale::Linear,
        }
    }

    pub fn log10(min: f64, max: f64) -> Self {
        Axis {
            min,
            max,
            scale: AxisScale::Log10,
        }
    }

    /// Logarithmic where `log`, else linear.
    pub fn spaced(min: f64, max: f64, log: bool) -> Self {
        if log {
            Axis::log10(min, max)
        } else {
            Axis::linear(min, max)
        }
    }

    /// Position of `v` as a fraction of the range (0 at min, 1 at max); None when not mappable.
    pub fn fraction(&self, v: f64) -> Option<f64> {
        let f = match self.scale {
            AxisScale::Linear => (v - self.min) / (self.max - self.min),
            AxisScale::Log10 => {
                if v <= 0.0 || self.min <= 0.0 || self.max <= 0.0 {
                    return None;
                }
                (v.log10() - self.min.log10()) / (self.max.log10() - self.min.log10())
            }
        };
        f.is_finite().then_some(f)
    }
}

/// The plot area in view-local pixels (origin at the view's top left, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotArea {
    pub left: f64,
    pub top: f64,
    pub width: f64,
    pub height: f64,
}

impl PlotArea {
    pub fn new(left: f64, top: f64, width: f64, height: f64) -> Self {
        PlotArea {
            left,
            top,
            width,
            height,
        }
    }

    pub fn right(&self) -> f64 {
        self.left + self.width
    }

    pub fn bottom(&self) -> f64 {
        self.top + self.height
    }

    /// The area grown by `m` pixels on every side.
    pub(crate) fn expanded(&self, m: f64) -> PlotArea {
        PlotArea::new(
            self.left - m,
            self.top - m,
            self.width + 2.0 * m,
            self.height + 2.0 * m,
        )
    }
}

/// Maps data coordinates to view-local pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotTransform {
    pub x: Axis,
    pub y: Axis,
    pub area: PlotArea,
}

impl PlotTransform {
    pub fn new(x: Axis, y: Axis, area: PlotArea) -> Self {
        PlotTransform { x, y, area }
    }

    /// Pixel x of a data x, or None (non-finite, or ≤ 0 on a log axis).
    pub fn x_to_pixel(&self, x: f64) -> Option<f64> {
        self.x
            .fraction(x)
            .map(|f| self.area.left + f * self.area.width)
    }

    /// Pixel y of a data y (y grows downwards in pixels), or None.
    pub fn y_to_pixel(&self, y: f64) -> Option<f64> {
        self.y
            .fraction(y)
            .map(|f| self.area.top + (1.0 - f) * self.area.height)
    }

    /// Pixel position of a data point, or None when either coordinate is not mappable.
    pub fn to_pixel(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        Some([self.x_to_pixel(p[0])?, self.y_to_pixel(p[1])?])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tr() -> PlotTransform {
        PlotTransform::new(
            Axis::linear(0.0, 10.0),
            Axis::log10(1.0, 100.0),
            PlotArea::new(10.0, 20.0, 100.0, 50.0),
        )
    }

    #[test]
    fn mapping_linear_and_log() {
        let t = tr();
        assert_eq!(t.to_pixel([0.0, 100.0]), Some([10.0, 20.0]));
        assert_eq!(t.to_pixel([10.0, 1.0]), Some([110.0, 70.0]));
        let p = t.to_pixel([5.0, 10.0]).unwrap();
        assert!((p[0] - 60.0).abs() < 1e-12 && (p[1] - 45.0).abs() < 1e-12);
        assert_eq!(t.to_pixel([1.0, 0.0]), None);
        assert_eq!(t.to_pixel([f64::NAN, 10.0]), None);
    }
}
