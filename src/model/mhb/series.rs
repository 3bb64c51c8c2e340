//! A twist over one period as a Fourier series with drift, in units of φst and τ = ωt:
//! x(τ) = Σ_k (c_k cos kτ + s_k sin kτ) + d τ. The mean is left out: nothing the friction
//! element or the equations of motion compute depends on it (model docs §9).

/// A truncated Fourier series with a drift rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Harmonics kept, ascending, each at least 1.
    pub ks: Vec<usize>,
    pub c: Vec<f64>,
    pub s: Vec<f64>,
    /// Mean rate dx/dτ.
    pub drift: f64,
}

impl Series {
    pub fn zeros(ks: Vec<usize>) -> Series {
        let n = ks.len();
        Series {
            ks,
            c: vec![0.0; n],
            s: vec![0.0; n],
            drift: 0.0,
        }
    }

    pub fn kmax(&self) -> usize {
        self.ks.last().copied().unwrap_or(0)
    }

    /// Half-wave symmetric, x(τ + π) = −x(τ): odd harmonics only and no drift.
    pub fn half_wave(&self) -> bool {
        self.drift == 0.0 && self.ks.iter().all(|k| k % 2 == 1)
    }

    /// x(τ) and its first two derivatives, with cos kτ, sin kτ given (index k).
    pub fn eval_with(&self, tau: f64, cos: &[f64], sin: &[f64]) -> [f64; 3] {
        let mut d = [self.drift * tau, self.drift, 0.0];
        for (i, &k) in self.ks.iter().enumerate() {
            let (c, s) = (self.c[i], self.s[i]);
            let kf = k as f64;
            let p = c * cos[k] + s * sin[k];
            d[0] += p;
            d[1] += kf * (s * cos[k] - c * sin[k]);
            d[2] -= kf * kf * p;
        }
        d
    }

    /// x′(τ) alone, as [`Series::eval_with`] gives it.
    pub fn rate_with(&self, cos: &[f64], sin: &[f64]) -> f64 {
        let mut d = self.drift;
        for (i, &k) in self.ks.iter().enumerate() {
            let (c, s) = (self.c[i], self.s[i]);
            d += k as f64 * (s * cos[k] - c * sin[k]);
        }
        d
    }

    /// x(τ) and its first two derivatives (cos kτ, sin kτ by rotation, re-anchored every 64).
    pub fn eval(&self, tau: f64) -> [f64; 3] {
        let mut d = [self.drift * tau, self.drift, 0.0];
        let (s1, c1) = tau.sin_cos();
        let (mut c, mut s) = (1.0, 0.0);
        let mut k = 0;
        for (i, &kk) in self.ks.iter().enumerate() {
            while k < kk {
                k += 1;
                if k % 64 == 0 {
                    (s, c) = (k as f64 * tau).sin_cos();
                } else {
                    (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
                }
            }
            let kf = k as f64;
            let (a, b) = (self.c[i], self.s[i]);
            let p = a * c + b * s;
            d[0] += p;
            d[1] += kf * (b * c - a * s);
            d[2] -= kf * kf * p;
        }
        d
    }

    /// x′ at t0 + j h for j = 0..=n, by rotating each harmonic's phase from one sample to the
    /// next (re-anchored every 64 samples).
    fn slopes(&self, t0: f64, h: f64, n: usize) -> Vec<f64> {
        let m = self.ks.len();
        let step: Vec<(f64, f64)> = self.ks.iter().map(|&k| (k as f64 * h).sin_cos()).collect();
        let mut now: Vec<(f64, f64)> = vec![(0.0, 1.0); m];
        let mut out = Vec::with_capacity(n + 1);
        for j in 0..=n {
            if j % 64 == 0 {
                let t = t0 + h * j as f64;
                for (q, &k) in now.iter_mut().zip(&self.ks) {
                    *q = (k as f64 * t).sin_cos();
                }
            }
            let mut v = self.drift;
            for (i, &k) in self.ks.iter().enumerate() {
                let (sn, cs) = now[i];
                v += k as f64 * (self.s[i] * cs - self.c[i] * sn);
                let (ds, dc) = step[i];
                now[i] = (sn * dc + cs * ds, cs * dc - sn * ds);
            }
            out.push(v);
        }
        out
    }

    /// x(b) − x(a) without cancellation when b is near a.
    pub fn difference(&self, a: f64, b: f64) -> f64 {
        let mut sum = self.drift * (b - a);
        for (i, &k) in self.ks.iter().enumerate() {
            let kf = k as f64;
            let sh = (0.5 * kf * (b - a)).sin();
            let (sm, cm) = (0.5 * kf * (b + a)).sin_cos();
            // cos kb − cos ka = −2 sin(k(b+a)/2) sin(k(b−a)/2), sin kb − sin ka = 2 cos(…) sin(…)
            sum += 2.0 * sh * (self.s[i] * cm - self.c[i] * sm);
        }
        sum
    }

    /// The zeros of x′ in (t0, t0 + 2π], ascending, each with the direction of the turn (−1: a
    /// maximum of x). Found as sign changes on a grid of `8 k_max` (at least 64) samples, each
    /// refined by Newton kept inside its bracket: two turns closer than the grid's spacing (an
    /// inner loop of a 16th of the highest harmonic's period) are not seen, and nor is the
    /// loop's torque, which is of the order of that twist to the power 3/2.
    pub fn stationary_points(&self, t0: f64) -> Vec<(f64, f64)> {
        let n = (8 * self.kmax()).max(64);
        let two_pi = 2.0 * std::f64::consts::PI;
        let h = two_pi / n as f64;
        let start = self.eval(t0);
        // is t0 itself a turn? then it belongs to the window's end, not its start
        let scale = self
            .ks
            .iter()
            .zip(self.c.iter().zip(&self.s))
            .map(|(&k, (c, s))| k as f64 * c.hypot(*s))
            .sum::<f64>()
            + self.drift.abs();
        let at_turn = start[1].abs() <= 1e-12 * scale && start[2] != 0.0;
        // a half-wave symmetric series, x(τ + π) = −x(τ), turns the other way half a period
        // after each turn: the first half is scanned and mirrored (where t0 is no turn, whose
        // mirror would fall on the half's end)
        if self.half_wave() && !at_turn {
            let first = self.turns_in(t0, h, n / 2, start, false);
            let pi = std::f64::consts::PI;
            let second: Vec<(f64, f64)> = first.iter().map(|&(t, d)| (t + pi, -d)).collect();
            return first.into_iter().chain(second).collect();
        }
        self.turns_in(t0, h, n, start, at_turn)
    }

    /// The turns in (t0, t0 + n h] found on a grid of step h, `start` being x at t0; where
    /// `at_turn` (n h a period), t0 is a turn and is counted at the window's end.
    fn turns_in(
        &self,
        t0: f64,
        h: f64,
        n: usize,
        start: [f64; 3],
        at_turn: bool,
    ) -> Vec<(f64, f64)> {
        let slope = self.slopes(t0, h, n);
        let mut out = Vec::new();
        let mut prev = if at_turn { start[2] * h } else { start[1] };
        for (i, &v) in slope.iter().enumerate().skip(1) {
            let t = t0 + h * i as f64;
            if i == n && at_turn {
                break;
            }
            if (prev > 0.0 && v <= 0.0) || (prev < 0.0 && v >= 0.0) {
                let root = self.refine(t - h, t, prev);
                // the bracket's direction decides where x″ vanishes too
                out.push((root, if prev > 0.0 { -1.0 } else { 1.0 }));
            }
            prev = v;
        }
        if at_turn {
            out.push((t0 + h * n as f64, if start[2] < 0.0 { -1.0 } else { 1.0 }));
        }
        out
    }

    /// The zero of x′ between a and b (x′(a) has the sign of `va`), to round-off.
    fn refine(&self, a: f64, b: f64, va: f64) -> f64 {
        let (mut lo, mut hi) = (a, b);
        let rising = va < 0.0;
        let mut t = 0.5 * (a + b);
        for _ in 0..100 {
            let d = self.eval(t);
            if d[1] == 0.0 {
                return t;
            }
            if (d[1] > 0.0) == rising {
                hi = t;
            } else {
                lo = t;
            }
            let step = d[1] / d[2];
            if d[2] != 0.0 && step.abs() < 1e-15 * (1.0 + t.abs()) {
                return t - step;
            }
            let next = t - step;
            t = if next > lo && next < hi && d[2] != 0.0 {
                next
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo < 1e-15 * (1.0 + t.abs()) {
                break;
            }
        }
        t
    }

    /// Amplitude of harmonic k (0 where not kept).
    pub fn amplitude(&self, k: usize) -> f64 {
        self.ks
            .iter()
            .position(|&j| j == k)
            .map_or(0.0, |i| self.c[i].hypot(self.s[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sample() -> Series {
        Series {
            ks: vec![1, 3, 5],
            c: vec![1.0, 0.2, -0.05],
            s: vec![0.3, -0.1, 0.02],
            drift: 0.0,
        }
    }

    #[test]
    fn differences_and_derivatives_are_consistent() {
        let x = sample();
        let (a, b) = (0.7, 0.7 + 1e-9);
        let direct = x.eval(b)[0] - x.eval(a)[0];
        assert!((x.difference(a, b) - direct).abs() < 1e-15);
        // a central difference of x′ is x″
        let h = 1e-5;
        let fd = (x.eval(2.0 + h)[1] - x.eval(2.0 - h)[1]) / (2.0 * h);
        assert!((fd - x.eval(2.0)[2]).abs() < 1e-8);
    }

    /// The sample with an even harmonic: no longer half-wave symmetric.
    fn with_second(x: &Series, c2: f64) -> Series {
        Series {
            ks: vec![1, 2, 3, 5],
            c: vec![x.c[0], c2, x.c[1], x.c[2]],
            s: vec![x.s[0], 0.5 * c2, x.s[1], x.s[2]],
            drift: 0.0,
        }
    }

    #[test]
    fn stationary_points_are_found_and_typed() {
        let x = sample();
        let turn = x.stationary_points(0.0)[0].0;
        // symmetric (half a period scanned and mirrored, or, from a turn, the whole period),
        // and not symmetric; from τ = 0 and from a turn
        for (y, t0) in [
            (x.clone(), 0.0),
            (x.clone(), turn),
            (with_second(&x, 0.15), 0.0),
            (with_second(&x, 0.15), 1.0),
        ] {
            let pts = y.stationary_points(t0);
            // a dense scan finds the same number of sign changes of x′
            let n = 100_000;
            let t = |j: usize| t0 + 2.0 * PI * j as f64 / n as f64;
            let changes = (0..n)
                .filter(|&i| (y.eval(t(i))[1] > 0.0) != (y.eval(t(i + 1))[1] > 0.0))
                .count();
            assert_eq!(pts.len(), changes, "t0 = {t0}");
            for &(t, sign) in &pts {
                assert!(y.eval(t)[1].abs() < 1e-12);
                assert_eq!(sign, y.eval(t)[2].signum());
                assert!(
                    t > t0 && t <= t0 + 2.0 * PI,
                    "{t} outside the window from {t0}"
                );
            }
            assert!(pts.windows(2).all(|w| w[0].0 < w[1].0), "not ascending");
        }
        // the mirrored half period gives the turns the whole period's scan gives
        let mirrored = x.stationary_points(0.0);
        let whole = with_second(&x, 0.0).stationary_points(0.0);
        assert_eq!(mirrored.len(), whole.len());
        for (a, b) in mirrored.iter().zip(&whole) {
            assert!((a.0 - b.0).abs() < 1e-12 && a.1 == b.1, "{a:?} vs {b:?}");
        }
    }
}
