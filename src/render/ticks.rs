//! Tick selection on the CPU: nice 1-2-5 steps on linear axes, decades on log axes. A UI draws
//! the labels; the renderer uses the same ticks for grid lines.

use super::axis::{Axis, AxisScale, PlotTransform};

/// One tick: its value in data units, a label (empty for minor ticks) and whether it is major.
#[derive(Clone, Debug, PartialEq)]
pub struct Tick {
    pub value: f64,
    pub label: String,
    pub major: bool,
}

/// Most ticks ever returned, whatever the axis; guards against absurd spans.
const MAX_TICKS: usize = 2000;

/// Ticks inside the axis range, about `target` major ones (at least 2 are aimed for).
/// A degenerate or non-finite range, or a log axis with a bound ≤ 0, gives no ticks.
pub fn ticks(axis: &Axis, target: usize) -> Vec<Tick> {
    let (lo, hi) = if axis.min <= axis.max {
        (axis.min, axis.max)
    } else {
        (axis.max, axis.min)
    };
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let target = target.max(2);
    match axis.scale {
        AxisScale::Linear => linear_ticks(lo, hi, target),
        AxisScale::Log10 => {
            if lo <= 0.0 {
                Vec::new()
            } else {
                log_ticks(lo, hi, target)
            }
        }
    }
}

impl PlotTransform {
    /// Ticks of the x axis with their pixel positions.
    pub fn x_ticks(&self, target: usize) -> Vec<(Tick, f64)> {
        with_pixels(ticks(&self.x, target), |v| self.x_to_pixel(v))
    }

    /// Ticks of the y axis with their pixel positions.
    pub fn y_ticks(&self, target: usize) -> Vec<(Tick, f64)> {
        with_pixels(ticks(&self.y, target), |v| self.y_to_pixel(v))
    }
}

fn with_pixels(t: Vec<Tick>, f: impl Fn(f64) -> Option<f64>) -> Vec<(Tick, f64)> {
    t.into_iter()
        .filter_map(|t| f(t.value).map(|p| (t, p)))
        .collect()
}

/// The nice step (1, 2 or 5 times a power of ten) nearest above `raw`.
pub fn nice_step(raw: f64) -> f64 {
    let (f, e) = nice_step_parts(raw);
    scaled(f, e)
}

/// `raw` rounded up to `f`·10^`e` with `f` in {1, 2, 5}.
fn nice_step_parts(raw: f64) -> (f64, i32) {
    let mut e = raw.log10().floor() as i32;
    let norm = raw / 10f64.powi(e);
    let f = if norm <= 1.0 {
        1.0
    } else if norm <= 2.0 {
        2.0
    } else if norm <= 5.0 {
        5.0
    } else {
        e += 1;
        1.0
    };
    (f, e)
}

/// m·10^e, dividing for negative e so that 3·0.2 comes out as the double nearest 0.6.
fn scaled(m: f64, e: i32) -> f64 {
    if e >= 0 {
        m * 10f64.powi(e)
    } else {
        m / 10f64.powi(-e)
    }
}

fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<Tick> {
    let raw = (hi - lo) / target as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return Vec::new();
    }
    let (f, e) = nice_step_parts(raw);
    let step = scaled(f, e);
    // Integer multiples of the step, so values do not drift by accumulation.
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let decimals = (-e).max(0) as usize;
    let biggest = lo.abs().max(hi.abs());
    let scientific = step < 1e-4 || biggest >= 1e6;
    // "50k" reads at a glance on a projector where "50000" has to be counted.
    let thousands = !scientific && biggest >= 1e4 && e >= 2;
    let k_decimals = (3 - e).max(0) as usize;
    (first..=last)
        .take(MAX_TICKS)
        .map(|i| {
            let v = scaled(i as f64 * f, e);
            let label = if scientific {
                format_sci(v, step)
            } else if thousands && v != 0.0 {
                format!("{:.k_decimals$}k", v / 1000.0)
            } else {
                format!("{v:.decimals$}")
            };
            Tick {
                value: v,
                label,
                major: true,
            }
        })
        .collect()
}

fn format_sci(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    // Enough mantissa digits to tell neighbouring ticks apart.
    let digits = (v.abs().log10().floor() - step.log10().floor()).clamp(0.0, 15.0) as usize;
    format!("{v:.digits$e}")
}

fn log_ticks(lo: f64, hi: f64, target: usize) -> Vec<Tick> {
    let e_lo = lo.log10().floor() as i64;
    let e_hi = hi.log10().ceil() as i64;
    let decades = (e_hi - e_lo).max(1) as usize;
    let every = decades.div_ceil(target).max(1) as i64;
    let in_range = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let mut out = Vec::new();
    for e in e_lo..=e_hi {
        let base = 10f64.powi(e as i32);
        if e.rem_euclid(every) == 0 && in_range(base) {
            out.push(Tick {
                value: base,
                label: format_decade(e),
                major: true,
            });
        }
        // Minor ticks 2..9 only when decades are not skipped.
        if every == 1 {
            for m in 2..=9 {
                let v = f64::from(m) * base;
                if in_range(v) {
                    out.push(Tick {
                        value: v,
                        label: String::new(),
                        major: false,
                    });
                }
            }
        }
        if out.len() >= MAX_TICKS {
            break;
        }
    }
    out
}

fn format_decade(e: i64) -> String {
    match e {
        0..=4 => format!("{}", 10u64.pow(e as u32)),
        -3..=-1 => format!("{:.*}", (-e) as usize, 10f64.powi(e as i32)),
        _ => format!("1e{e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(min: f64, max: f64, scale: AxisScale) -> Axis {
        Axis { min, max, scale }
    }

    #[test]
    fn linear_steps_are_nice() {
        let t = ticks(&axis(0.0, 1.0, AxisScale::Linear), 5);
        let v: Vec<f64> = t.iter().map(|t| t.value).collect();
        assert_eq!(v, vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(t[1].label, "0.2");
        let t = ticks(&axis(-3.0, 7.0, AxisScale::Linear), 4);
        assert!(t.iter().any(|t| t.value == 0.0 && t.label == "0"));
        assert_eq!(nice_step(0.03), 0.05);
        assert_eq!(nice_step(7.0), 10.0);
    }

    #[test]
    fn large_linear_ticks_read_in_thousands() {
        let labels = |lo, hi, n| -> Vec<String> {
            ticks(&axis(lo, hi, AxisScale::Linear), n)
                .into_iter()
                .map(|t| t.label)
                .collect()
        };
        assert_eq!(labels(0.0, 150_000.0, 3), ["0", "50k", "100k", "150k"]);
        assert_eq!(
            labels(10_000.0, 12_000.0, 4),
            ["10.0k", "10.5k", "11.0k", "11.5k", "12.0k"]
        );
        // Below ten thousand the digits are few enough to stay as they are.
        assert_eq!(labels(0.0, 6000.0, 3), ["0", "2000", "4000", "6000"]);
    }

    #[test]
    fn log_ticks_are_decades() {
        let t = ticks(&axis(0.01, 1000.0, AxisScale::Log10), 6);
        let major: Vec<&str> = t
            .iter()
            .filter(|t| t.major)
            .map(|t| t.label.as_str())
            .collect();
        assert_eq!(major, vec!["0.01", "0.1", "1", "10", "100", "1000"]);
        assert!(t.iter().any(|t| !t.major && (t.value - 20.0).abs() < 1e-9));
        let t = ticks(&axis(1e-12, 1e12, AxisScale::Log10), 5);
        assert!(t.iter().all(|t| t.major) && t.len() <= 6);
        assert!(ticks(&axis(-1.0, 10.0, AxisScale::Log10), 5).is_empty());
    }

    #[test]
    fn degenerate_ranges_give_nothing() {
        assert!(ticks(&axis(1.0, 1.0, AxisScale::Linear), 5).is_empty());
        assert!(ticks(&axis(f64::NAN, 1.0, AxisScale::Linear), 5).is_empty());
    }
}
