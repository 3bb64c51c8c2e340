//! One-dimensional search: Brent's minimiser on a bracket, the local optima of a sampled curve
//! (the brackets to refine), and the root of a monotone function in a bracket (Newton
//! safeguarded by bisection; the closed form's roots and the band scan's largest root).
//!
//! Values are `Option<f64>`: a point where the model has no answer is never the optimum, so it
//! reads as +∞ to the minimiser.

/// The golden-section fraction (3 − √5)/2.
const GOLDEN: f64 = 0.381_966_011_250_105_1;

/// A point of a search and its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    pub x: f64,
    pub value: f64,
}

/// Brent's method (golden section with parabolic steps, Brent 1973, ch. 5) for a minimum of `f`
/// inside (a, b): stops when the bracket is below `2 (rel |x| + abs)`, or after `max_evals`
/// evaluations of `f`. Non-finite values count as +∞. The endpoints are never evaluated.
pub fn brent_min(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    rel: f64,
    abs: f64,
    max_evals: usize,
) -> Found {
    let value = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    let (mut a, mut b) = if a <= b { (a, b) } else { (b, a) };
    let mut x = a + GOLDEN * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = value(f(x));
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 1..max_evals.max(1) {
        let m = 0.5 * (a + b);
        let tol = rel * x.abs() + abs;
        let t2 = 2.0 * tol;
        if (x - m).abs() <= t2 - 0.5 * (b - a) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let r = e;
            e = d;
            if p.abs() < (0.5 * q * r).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < t2 || b - u < t2 {
                    d = if x < m { tol } else { -tol };
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x < m { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else if d > 0.0 {
            x + tol
        } else {
            x - tol
        };
        let fu = value(f(u));
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Found { x, value: fx }
}

/// Indices of the local maxima of sampled values, best first, at most `limit`: a sample that is
/// above its left neighbour (or is the first) and not below its right one (or is the last).
/// Samples without a value are never maxima; on a plateau only its first sample counts.
pub fn local_maxima(values: &[Option<f64>], limit: usize) -> Vec<usize> {
    let at = |i: usize| values[i].unwrap_or(f64::NEG_INFINITY);
    let mut out: Vec<usize> = (0..values.len())
        .filter(|&i| {
            values[i].is_some()
                && (i == 0 || at(i) > at(i - 1))
                && (i + 1 == values.len() || at(i) >= at(i + 1))
        })
        .collect();
    out.sort_by(|&i, &j| at(j).total_cmp(&at(i)).then(i.cmp(&j)));
    out.truncate(limit);
    out
}

/// The root of a function monotone on [lo, hi] that changes sign there, by Newton safeguarded
/// by bisection; `p` returns the value and the derivative, `rising` says which way it goes.
pub fn bracketed_root(
    p: impl Fn(f64) -> (f64, f64),
    lo: f64,
    hi: f64,
    start: f64,
    rising: bool,
) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    let mut x = start.clamp(lo, hi);
    for _ in 0..100 {
        let (fx, dfx) = p(x);
        if fx == 0.0 {
            return x;
        }
        if (fx > 0.0) == rising {
            hi = x;
        } else {
            lo = x;
        }
        let step = fx / dfx;
        // Newton's error after a step of relative size 1e-8 is ~1e-16: done. (Waiting for a
        // round-off-sized step would make the bracket test below bisect on noise.)
        if step.abs() <= 1e-8 * x.abs() {
            return x - step;
        }
        let mut next = x - step;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if hi - lo <= 4.0 * f64::EPSILON * hi {
            return next;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_a_smooth_minimum_in_few_evaluations() {
        let mut n = 0;
        let f = |x: f64| {
            n += 1;
            (x - 1.234_567).powi(2) * (1.0 + x * x) + 3.0
        };
        let r = brent_min(f, 0.0, 3.0, 1e-10, 1e-14, 200);
        assert!((r.x - 1.234_567).abs() < 1e-8, "{r:?}");
        assert!(n < 40, "{n} evaluations");
    }

    #[test]
    fn brent_survives_kinks_holes_and_a_budget() {
        // |x − 0.3| has a kink at its minimum; NaN to the left must not attract it
        let f = |x: f64| if x < 0.1 { f64::NAN } else { (x - 0.3).abs() };
        let r = brent_min(f, 0.0, 1.0, 1e-9, 1e-12, 200);
        assert!((r.x - 0.3).abs() < 1e-7, "{r:?}");
        let r = brent_min(|x| x, 0.0, 1.0, 1e-12, 0.0, 5);
        assert!(r.x > 0.0 && r.x < 1.0);
    }

    #[test]
    fn local_maxima_ranked_and_plateaus_once() {
        let v = [
            Some(1.0),
            Some(3.0),
            Some(2.0),
            None,
            Some(5.0),
            Some(5.0),
            Some(4.0),
            Some(6.0),
        ];
        assert_eq!(local_maxima(&v, 10), vec![7, 4, 1]);
        assert_eq!(local_maxima(&v, 2), vec![7, 4]);
        assert_eq!(local_maxima(&[Some(2.0), Some(1.0)], 3), vec![0]);
        assert!(local_maxima(&[None, None], 3).is_empty());
    }
}
