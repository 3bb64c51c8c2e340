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
    let mut x = brent_first(a, b);
    let (mut a, mut b) = if a <= b { (a, b) } else { (b, a) };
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

/// The largest value of `f` on [a, b], its ends included, for `f` unimodal there (NaN: no
/// value): both ends, then Brent's method inside, unless the larger end is above Brent's first
/// point and above the point `tol` inside it. Then `f` falls from that end and the end is the
/// answer Brent would close in on, for 4 evaluations instead of about 15 (for a costly `f`
/// whose maximum is most often at an end). `f` is called at most once at each point; `None`
/// where it has no value anywhere it was called.
pub fn max_on_stretch(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    tol: f64,
    max_evals: usize,
) -> Option<Found> {
    let mut seen: Vec<(f64, f64)> = Vec::new();
    // minus the value, as the minimiser wants it
    let mut at = |x: f64| {
        if let Some(&(_, v)) = seen.iter().find(|s| s.0 == x) {
            return v;
        }
        let v = -f(x);
        seen.push((x, v));
        v
    };
    let fa = at(a);
    if (a - b).abs() > tol {
        let fb = at(b);
        let (end, f_end) = if fb < fa || fa.is_nan() {
            (b, fb)
        } else {
            (a, fa)
        };
        let inside = end + tol * (a + b - 2.0 * end).signum();
        let falls = !f_end.is_nan() && at(brent_first(a, b)) > f_end && at(inside) >= f_end;
        if !falls {
            brent_min(&mut at, a, b, 0.0, tol, max_evals);
        }
    }
    seen.iter()
        .filter(|s| !s.1.is_nan())
        .min_by(|p, q| p.1.total_cmp(&q.1))
        .map(|&(x, v)| Found { x, value: -v })
}

/// Where [`brent_min`] on (a, b) evaluates first.
fn brent_first(a: f64, b: f64) -> f64 {
    let (a, b) = if a <= b { (a, b) } else { (b, a) };
    a + GOLDEN * (b - a)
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

    /// The plain search `max_on_stretch` shortens: both ends, then Brent inside.
    fn ends_then_brent(f: impl Fn(f64) -> f64, a: f64, b: f64) -> (Found, usize) {
        let mut n = 0;
        let mut best = Found {
            x: f64::NAN,
            value: f64::NEG_INFINITY,
        };
        let mut g = |x: f64| {
            n += 1;
            let v = f(x);
            if v > best.value {
                best = Found { x, value: v };
            }
            -v
        };
        g(a);
        g(b);
        brent_min(&mut g, a, b, 0.0, 1e-3, 16);
        (best, n)
    }

    #[test]
    fn a_stretch_s_maximum_at_its_end_in_four_evaluations_and_inside_as_brent_finds_it() {
        let counted = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
            let mut n = 0;
            let found = max_on_stretch(
                |x| {
                    n += 1;
                    f(x)
                },
                a,
                b,
                1e-3,
                16,
            );
            (found.unwrap(), n)
        };
        // falling from either end (given either way round), rising to a kink at an end,
        // and a peak inside (smooth, and off-centre near an end)
        let falling = |x: f64| 4.0 - x;
        let rising = |x: f64| 1.0 - (0.4 - x).abs().sqrt();
        let inside = |x: f64| -(x - 0.31).powi(2);
        let near_end = |x: f64| -(x - 0.002).powi(2);
        type Case<'a> = (&'a dyn Fn(f64) -> f64, f64, f64, bool);
        let cases: [Case; 6] = [
            (&falling, 0.0, 0.4, true),
            (&falling, 0.4, 0.0, true),
            (&rising, 0.0, 0.4, true),
            (&rising, 0.4, 0.0, true),
            (&inside, 0.0, 0.4, false),
            (&near_end, 0.0, 0.4, false),
        ];
        for (f, a, b, at_end) in cases {
            let (found, n) = counted(f, a, b);
            let (plain, plain_n) = ends_then_brent(f, a, b);
            if at_end {
                assert_eq!(n, 4, "{a}..{b}");
                assert_eq!((found.x, found.value), (plain.x, plain.value), "{a}..{b}");
                assert!(plain_n > 10, "{plain_n}");
            } else {
                // Brent's own answer, each point run once (its first point is the check's)
                assert!(
                    (found.value - plain.value).abs() <= 1e-12,
                    "{found:?} {plain:?}"
                );
                assert!(n < plain_n + 2, "{n} against {plain_n}");
            }
        }
        // no value at an end, or anywhere
        let holed = |x: f64| {
            if x < 0.1 {
                f64::NAN
            } else {
                -(x - 0.3).powi(2)
            }
        };
        let found = max_on_stretch(holed, 0.0, 1.0, 1e-3, 16).unwrap();
        assert!((found.x - 0.3).abs() < 2e-3, "{found:?}");
        assert!(max_on_stretch(|_| f64::NAN, 0.0, 1.0, 1e-3, 16).is_none());
        // a stretch within the tolerance: one point
        let mut n = 0;
        let found = max_on_stretch(
            |x| {
                n += 1;
                x
            },
            0.5,
            0.5005,
            1e-3,
            16,
        );
        assert_eq!((found.map(|f| f.x), n), (Some(0.5), 1));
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
