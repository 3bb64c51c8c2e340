//! What a sample of one figure says: its moments, percentiles and histogram, the probability
//! that it breaks a limit, and the Sobol' sensitivity indices of a Saltelli design.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// The q-th percentile (0 ≤ q ≤ 100) of sorted values, linear between order statistics
/// (Hyndman and Fan's type 7, the default of R and NumPy). `None` for no values.
pub fn percentile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * (q / 100.0).clamp(0.0, 1.0);
    let i = h.floor() as usize;
    let frac = h - i as f64;
    let lo = sorted[i];
    Some(match sorted.get(i + 1) {
        Some(&hi) if frac > 0.0 => lo + frac * (hi - lo),
        _ => lo,
    })
}

/// Counts in equal bins over [lo, hi].
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    pub lo: f64,
    pub hi: f64,
    pub counts: Vec<usize>,
}

/// Bins of a histogram.
pub const BINS: usize = 32;

impl Histogram {
    fn of(sorted: &[f64]) -> Histogram {
        let (lo, hi) = (sorted[0], sorted[sorted.len() - 1]);
        let mut counts = vec![0; BINS];
        for &v in sorted {
            let b = match hi > lo {
                true => (((v - lo) / (hi - lo)) * BINS as f64) as usize,
                false => BINS / 2,
            };
            counts[b.min(BINS - 1)] += 1;
        }
        Histogram { lo, hi, counts }
    }
}

/// The percentiles every summary reports.
pub const PERCENTILES: [f64; 3] = [5.0, 50.0, 95.0];

/// One figure's sample summarised: the answered designs only.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub answered: usize,
    pub mean: f64,
    /// Sample standard deviation (n − 1); 0 for one value.
    pub std: f64,
    pub min: f64,
    pub max: f64,
    /// (q, value) for [`PERCENTILES`] and any asked for.
    pub percentiles: Vec<(f64, f64)>,
    pub histogram: Histogram,
}

impl Summary {
    /// `None` where no design has an answer.
    pub fn of(values: &[f64], extra: &[f64]) -> Option<Summary> {
        if values.is_empty() {
            return None;
        }
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        // about the least value: exact for a sample of one value repeated
        let mean = sorted[0] + sorted.iter().map(|v| v - sorted[0]).sum::<f64>() / n as f64;
        let std = match n {
            1 => 0.0,
            _ => (sorted.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt(),
        };
        let mut qs: Vec<f64> = PERCENTILES.iter().chain(extra).copied().collect();
        qs.sort_by(f64::total_cmp);
        qs.dedup();
        Some(Summary {
            answered: n,
            mean,
            std,
            min: sorted[0],
            max: sorted[n - 1],
            percentiles: qs
                .into_iter()
                .filter_map(|q| percentile(&sorted, q).map(|v| (q, v)))
                .collect(),
            histogram: Histogram::of(&sorted),
        })
    }

    pub fn at(&self, q: f64) -> Option<f64> {
        self.percentiles
            .iter()
            .find(|(p, _)| *p == q)
            .map(|&(_, v)| v)
    }
}

/// A proportion with its 95 % Wilson score interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proportion {
    pub hits: usize,
    pub of: usize,
    pub p: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Proportion {
    pub fn new(hits: usize, of: usize) -> Proportion {
        if of == 0 {
            return Proportion {
                hits,
                of,
                p: f64::NAN,
                lo: 0.0,
                hi: 1.0,
            };
        }
        let (k, n, z) = (hits as f64, of as f64, 1.959_963_984_540_054);
        let p = k / n;
        let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
        let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
        Proportion {
            hits,
            of,
            p,
            lo: (centre - half).max(0.0),
            hi: (centre + half).min(1.0),
        }
    }
}

/// One input's Sobol' indices with their 95 % bootstrap intervals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Indices {
    /// First-order index S_i (Saltelli 2010): the share of the variance that the input
    /// explains alone.
    pub first: f64,
    pub first_ci: (f64, f64),
    /// Total index S_Ti (Jansen 1999): its share with every interaction.
    pub total: f64,
    pub total_ci: (f64, f64),
    /// Rows of the design that had every answer the estimate needs.
    pub rows: usize,
}

/// Bootstrap resamples of the indices.
pub const BOOTSTRAP: usize = 256;

/// The indices of each input from a Saltelli design: `fa[j]`, `fb[j]` at the rows of the two
/// independent matrices A and B, `fab[i][j]` at A's row j with column i taken from B. Rows
/// where a value is missing drop out of that input's estimate. `None` for an input with
/// fewer than 2 complete rows or a figure with no variance.
pub fn sobol_indices(
    fa: &[Option<f64>],
    fb: &[Option<f64>],
    fab: &[Vec<Option<f64>>],
    seed: u64,
) -> Vec<Option<Indices>> {
    let both: Vec<f64> = fa.iter().chain(fb).filter_map(|v| *v).collect();
    // centred on the sample's mean: the first-order estimator's products then carry the
    // figure's scatter, not its size (a figure of mean 10⁻⁴ and spread 10⁻⁵ otherwise gives
    // intervals wider than the index)
    let centre = both.iter().sum::<f64>() / both.len().max(1) as f64;
    let both: Vec<f64> = both.iter().map(|v| v - centre).collect();
    let shift = |v: &[Option<f64>]| -> Vec<Option<f64>> {
        v.iter().map(|x| x.map(|x| x - centre)).collect()
    };
    let (fa, fb) = (&shift(fa)[..], &shift(fb)[..]);
    let fab: Vec<Vec<Option<f64>>> = fab.iter().map(|c| shift(c)).collect();
    let variance = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n
    };
    let var = variance(&both);
    fab.iter()
        .enumerate()
        .map(|(i, col)| {
            let rows: Vec<(f64, f64, f64)> = (0..fa.len())
                .filter_map(|j| Some((fa[j]?, fb[j]?, col[j]?)))
                .collect();
            if rows.len() < 2 || var.is_nan() || var <= 0.0 {
                return None;
            }
            // the bootstrap's estimate from resampled rows, each with its own variance
            let estimate = |pick: &mut dyn FnMut() -> (f64, f64, f64)| {
                let picked: Vec<(f64, f64, f64)> = (0..rows.len()).map(|_| pick()).collect();
                let all: Vec<f64> = picked.iter().flat_map(|&(a, b, _)| [a, b]).collect();
                let v = variance(&all);
                (s1_of(&picked, v), st_of(&picked, v))
            };
            let (Some(first), Some(total)) = (s1_of(&rows, var), st_of(&rows, var)) else {
                return None;
            };
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(
                seed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            );
            let (mut b1, mut bt) = (Vec::with_capacity(BOOTSTRAP), Vec::with_capacity(BOOTSTRAP));
            for _ in 0..BOOTSTRAP {
                let (s1, st) = estimate(&mut || rows[rng.random_range(0..rows.len())]);
                if let (Some(s1), Some(st)) = (s1, st) {
                    b1.push(s1);
                    bt.push(st);
                }
            }
            b1.sort_by(f64::total_cmp);
            bt.sort_by(f64::total_cmp);
            let ci = |v: &[f64], x: f64| {
                (
                    percentile(v, 2.5).unwrap_or(x),
                    percentile(v, 97.5).unwrap_or(x),
                )
            };
            Some(Indices {
                first,
                first_ci: ci(&b1, first),
                total,
                total_ci: ci(&bt, total),
                rows: rows.len(),
            })
        })
        .collect()
}

/// S_i of complete rows (a, b, ab) against the variance `var`.
fn s1_of(rows: &[(f64, f64, f64)], var: f64) -> Option<f64> {
    let n = rows.len() as f64;
    Some(rows.iter().map(|(a, b, ab)| b * (ab - a)).sum::<f64>() / n / var)
        .filter(|s| s.is_finite())
}

/// S_Ti of complete rows against the variance `var`.
fn st_of(rows: &[(f64, f64, f64)], var: f64) -> Option<f64> {
    let n = rows.len() as f64;
    Some(rows.iter().map(|(a, _, ab)| (a - ab).powi(2)).sum::<f64>() / (2.0 * n) / var)
        .filter(|s| s.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), Some(1.0));
        assert_eq!(percentile(&v, 100.0), Some(5.0));
        assert_eq!(percentile(&v, 50.0), Some(3.0));
        assert_eq!(percentile(&v, 95.0), Some(4.8));
        assert_eq!(percentile(&[7.0], 5.0), Some(7.0));
        assert_eq!(percentile(&[], 5.0), None);
    }

    #[test]
    fn a_constant_sample_has_every_percentile_equal_and_no_spread() {
        let s = Summary::of(&[2.5; 10], &[1.0]).unwrap();
        assert_eq!(s.std, 0.0);
        assert!(s.percentiles.iter().all(|&(_, v)| v == 2.5));
        assert_eq!(s.histogram.counts.iter().sum::<usize>(), 10);
    }

    #[test]
    fn a_summary_of_one_to_ten_is_what_the_textbook_says() {
        let v: Vec<f64> = (1..=10).rev().map(f64::from).collect();
        let s = Summary::of(&v, &[25.0, 50.0]).unwrap();
        assert_eq!((s.answered, s.min, s.max), (10, 1.0, 10.0));
        assert!((s.mean - 5.5).abs() < 1e-15);
        // sample variance of 1..10: 55/6
        assert!((s.std - (55.0f64 / 6.0).sqrt()).abs() < 1e-14);
        // type 7: h = 9 q
        for (q, want) in [(5.0, 1.45), (25.0, 3.25), (50.0, 5.5), (95.0, 9.55)] {
            assert!(
                (s.at(q).unwrap() - want).abs() < 1e-12,
                "{q}: {:?}",
                s.at(q)
            );
        }
        // 50 asked twice, once listed
        assert_eq!(s.percentiles.len(), 4);
        assert_eq!(s.at(10.0), None);
        // each value in the bin of floor((v − 1)/9 · 32), the last in the last
        let mut want = vec![0; BINS];
        for x in 1..=10 {
            let b = ((f64::from(x) - 1.0) / 9.0 * BINS as f64) as usize;
            want[b.min(BINS - 1)] += 1;
        }
        assert_eq!(s.histogram.counts, want);
        assert_eq!((s.histogram.lo, s.histogram.hi), (1.0, 10.0));
        assert_eq!(Summary::of(&[], &[]), None);
    }

    #[test]
    fn the_wilson_interval_is_the_textbook_s() {
        // 5 of 100: [0.02154, 0.11175] (Wilson 1927; Newcombe 1998, table I)
        let p = Proportion::new(5, 100);
        assert!(
            (p.lo - 0.02154).abs() < 1e-4 && (p.hi - 0.11175).abs() < 1e-4,
            "{p:?}"
        );
        assert_eq!(p.p, 0.05);
        let none = Proportion::new(0, 0);
        assert!(none.p.is_nan() && none.lo == 0.0 && none.hi == 1.0);
        let all = Proportion::new(20, 20);
        assert!(
            all.hi > 1.0 - 1e-12 && all.lo > 0.8 && all.lo < 0.9,
            "{all:?}"
        );
    }

    #[test]
    fn the_indices_of_an_additive_function_are_its_variance_shares_and_missing_rows_drop() {
        // f = 2 x1 + x2, x uniform: S = ST = 4/5 and 1/5, every row complete but the ones made
        // missing below
        let n = 4096;
        let u =
            crate::study::tolerance::unit_points(crate::study::tolerance::Sampling::Sobol, 9, n, 4);
        let f = |a: f64, b: f64| 2.0 * a + b;
        let fa: Vec<Option<f64>> = (0..n).map(|j| Some(f(u[4 * j], u[4 * j + 1]))).collect();
        let mut fb: Vec<Option<f64>> = (0..n)
            .map(|j| Some(f(u[4 * j + 2], u[4 * j + 3])))
            .collect();
        let fab = vec![
            (0..n)
                .map(|j| Some(f(u[4 * j + 2], u[4 * j + 1])))
                .collect::<Vec<_>>(),
            (0..n)
                .map(|j| Some(f(u[4 * j], u[4 * j + 3])))
                .collect::<Vec<_>>(),
        ];
        for j in (0..n).step_by(8) {
            fb[j] = None;
        }
        let got = sobol_indices(&fa, &fb, &fab, 1);
        for (g, share) in got.iter().zip([0.8, 0.2]) {
            let g = g.unwrap();
            assert!(
                (g.first - share).abs() < 0.02 && (g.total - share).abs() < 0.02,
                "{g:?}"
            );
            assert!(g.first_ci.0 < share && share < g.first_ci.1, "{g:?}");
            assert_eq!(g.rows, n - n / 8);
        }
        // a constant figure has no index
        let c = vec![Some(1.0); 8];
        assert!(sobol_indices(&c, &c, std::slice::from_ref(&c), 1)[0].is_none());
    }

    #[test]
    fn wilson_interval_brackets_the_proportion() {
        let p = Proportion::new(5, 100);
        assert!(p.lo < 0.05 && 0.05 < p.hi && p.hi < 0.12);
        let none = Proportion::new(0, 1000);
        assert!(none.lo < 1e-12);
        assert!(none.hi > 0.0 && none.hi < 0.005);
    }
}
