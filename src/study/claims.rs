//! The paper's claims about its resonance curves (model docs §6), evaluated on computed curves:
//! each says whether it holds and shows the numbers behind the verdict.
//!
//! # What they give on the paper's data
//!
//! With the paper's data and families on γ ∈ [0.05, 5] (the explorer evaluates the same claims live
//! for whatever family is shown, under "The paper's claims"):
//!
//! - Figs. 3 and 5 (p and μ): the resonance peak falls and moves right as p or μ grows, as the paper
//!   says (peak a1 0.336 → 0.224 → 0.179 at γ = 1.10 → 1.35 → 1.51 for p).
//! - Fig. 4 (C): the curves barely move: peak a2 0.4297 → 0.4291 → 0.4270 with the peak fixed at
//!   γ ≈ 0.89; the peak of a1 even rises slightly. The claim does not hold for C.
//! - Fig. 6 (M0): the non-dimensional peak rises and moves left as M0 grows (a1 0.54 → 0.90 at
//!   γ = 0.87 → 0.67): the √ law softens with amplitude. The claim does not hold for M0.
//! - a1 is far below a2 at low γ (0.09 against 41 at γ = 0.05) but not at the resonance, where
//!   a1/a2 ≈ 1.12.
//! - After the resonance both amplitudes fall monotonically towards zero.

use crate::model::grid::Curve;
use crate::model::steady::SteadyState;

#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    pub text: &'static str,
    /// `None` where the curves cannot decide it (a single curve for a family claim).
    pub holds: Option<bool>,
    pub evidence: String,
}

/// The resonance peak of one amplitude: its largest interior local maximum (γ, value), if the
/// curve has one; a curve that only falls from the low end of the range has none.
pub fn interior_peak(c: &Curve, amp: fn(&SteadyState) -> f64) -> Option<(f64, f64)> {
    let top: Vec<(f64, f64)> = c
        .points
        .iter()
        .filter_map(|p| {
            p.solutions
                .iter()
                .map(amp)
                .reduce(f64::max)
                .map(|v| (p.gamma, v))
        })
        .collect();
    top.windows(3)
        .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1)
        .map(|w| w[1])
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

fn a1(s: &SteadyState) -> f64 {
    s.a1
}

fn a2(s: &SteadyState) -> f64 {
    s.a2
}

fn join(v: impl Iterator<Item = f64>) -> String {
    v.map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(" → ")
}

/// A family claim about each amplitude's peaks, in order of the varied value: `trend` decides
/// it from consecutive peaks; amplitudes without a peak on some curve are left out, and said so.
fn family_claim(
    text: &'static str,
    curves: &[Curve],
    order: &[usize],
    what: fn((f64, f64)) -> f64,
    trend: fn(f64, f64) -> bool,
) -> Claim {
    let mut verdicts = Vec::new();
    let mut evidence = Vec::new();
    for (name, amp) in [("a1", a1 as fn(&SteadyState) -> f64), ("a2", a2)] {
        let peaks: Option<Vec<(f64, f64)>> = order
            .iter()
            .map(|&i| interior_peak(&curves[i], amp))
            .collect();
        match peaks {
            Some(p) => {
                verdicts.push(p.windows(2).all(|w| trend(what(w[0]), what(w[1]))));
                evidence.push(format!("{name}: {}", join(p.iter().map(|&x| what(x)))));
            }
            None => evidence.push(format!("{name}: no resonance peak on every curve")),
        }
    }
    Claim {
        text,
        holds: (!verdicts.is_empty()).then(|| verdicts.iter().all(|&v| v)),
        evidence: evidence.join("; "),
    }
}

/// Evaluates every claim on `curves`; `values` are the varied parameter's values, one per curve.
pub fn evaluate(curves: &[Curve], values: Option<&[f64]>) -> Vec<Claim> {
    let mut out = Vec::new();
    match values {
        Some(v) if v.len() >= 2 && v.len() == curves.len() => {
            let mut order: Vec<usize> = (0..v.len()).collect();
            order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
            out.push(family_claim(
                "the resonance amplitude falls as the parameter grows (peak values)",
                curves,
                &order,
                |p| p.1,
                |a, b| b < a,
            ));
            out.push(family_claim(
                "the resonance moves right as the parameter grows (γ at the peak)",
                curves,
                &order,
                |p| p.0,
                |a, b| b > a,
            ));
        }
        _ => {
            for text in [
                "the resonance amplitude falls as the parameter grows (peak values)",
                "the resonance moves right as the parameter grows (γ at the peak)",
            ] {
                out.push(Claim {
                    text,
                    holds: None,
                    evidence: "needs a family of at least two curves".into(),
                });
            }
        }
    }
    // "about an order of magnitude": a1/a2 at most 0.3 at a1's peak (or over the whole curve)
    let ratios: Vec<f64> = curves
        .iter()
        .filter_map(|c| {
            let g = interior_peak(c, a1)?.0;
            let p = c.points.iter().find(|p| p.gamma == g)?;
            let s = p.solutions.iter().max_by(|x, y| x.a1.total_cmp(&y.a1))?;
            Some(s.a1 / s.a2)
        })
        .collect();
    out.push(Claim {
        text: "a1 is about an order of magnitude below a2 (a1/a2 ≤ 0.3 at the resonance of a1)",
        holds: (!ratios.is_empty()).then(|| ratios.iter().all(|&r| r <= 0.3)),
        evidence: if ratios.is_empty() {
            "a1 has no resonance peak on this range".into()
        } else {
            format!(
                "a1/a2 there: {}",
                ratios
                    .iter()
                    .map(|r| format!("{r:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
    });
    // after resonance the amplitude falls towards zero: monotone past the last peak of a1, and
    // a2 at the end of the range below 5 % of its value there
    let tails: Vec<(bool, f64)> = curves
        .iter()
        .filter_map(|c| {
            let g = interior_peak(c, a1).map_or(c.points.first()?.gamma, |p| p.0);
            let after: Vec<f64> = c
                .points
                .iter()
                .filter(|p| p.gamma >= g)
                .filter_map(|p| p.solutions.iter().map(|s| s.a2).reduce(f64::max))
                .collect();
            let mono = after.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-9));
            Some((mono, after.last()? / after.first()?))
        })
        .collect();
    out.push(Claim {
        text: "after resonance the amplitude falls towards zero",
        holds: (!tails.is_empty()).then(|| tails.iter().all(|&(m, r)| m && r < 0.05)),
        evidence: format!(
            "a2 at the end of the range / at the resonance: {}{}",
            tails
                .iter()
                .map(|t| format!("{:.3}", t.1))
                .collect::<Vec<_>>()
                .join(", "),
            if tails.iter().all(|t| t.0) {
                " (falling throughout)"
            } else {
                " (not monotone)"
            }
        ),
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DamperParams;
    use crate::model::grid::GammaGrid;
    use crate::model::solver::SolverSpec;
    use crate::study::sweep;

    #[test]
    fn claims_are_decided_on_the_paper_families() {
        let grid = GammaGrid::new(0.05, 5.0, 400, false).unwrap();
        for name in ["fig3", "fig4", "fig5", "fig6"] {
            let p = sweep::preset(name).unwrap();
            let specs = p.curves(&DamperParams::default(), &[]).unwrap();
            let curves = sweep::solve_family(&specs, &grid, &SolverSpec::default()).unwrap();
            let claims = evaluate(&curves, Some(&p.values));
            assert_eq!(claims.len(), 4);
            assert!(
                claims.iter().all(|c| c.holds.is_some()),
                "{name}: {claims:?}"
            );
        }
    }

    /// The verdicts the README gives for the paper's data ("What the curves show"): (a) Fig. 3,
    /// p: the peak falls and moves right, as the paper says; (b) Fig. 4, C: it does not; (c)
    /// Fig. 5, μ: as the paper says; (d) Fig. 6, M0: it does not; (e) a1 an order of magnitude
    /// below a2: not at the resonance; (f) the fall towards zero after resonance: it holds.
    #[test]
    fn the_papers_claims_get_the_papers_verdicts() {
        let grid = GammaGrid::new(0.05, 5.0, 500, false).unwrap();
        let verdicts = |name: &str| {
            let p = sweep::preset(name).unwrap();
            let specs = p.curves(&DamperParams::default(), &[]).unwrap();
            let curves = sweep::solve_family(&specs, &grid, &SolverSpec::default()).unwrap();
            evaluate(&curves, Some(&p.values))
                .iter()
                .map(|c| c.holds)
                .collect::<Vec<_>>()
        };
        let (t, f) = (Some(true), Some(false));
        // falls, moves right, a1 an order below a2, falls towards zero after resonance
        assert_eq!(verdicts("fig3"), [t, t, f, t], "(a) p");
        assert_eq!(verdicts("fig4"), [f, f, f, t], "(b) C");
        assert_eq!(verdicts("fig5"), [t, t, f, t], "(c) μ");
        assert_eq!(verdicts("fig6"), [f, f, f, t], "(d) M0");
    }

    /// The same verdicts from the numbers alone, by another solver (first-harmonic balance) and
    /// peaks found here: what the claims module decides must be what the curves show.
    #[test]
    fn the_verdicts_follow_from_peaks_found_independently() {
        use crate::model::grid::Solver;
        let hb = SolverSpec::from(Some(Solver::HarmonicBalance));
        let grid = GammaGrid::new(0.05, 5.0, 500, false).unwrap();
        // the largest of each amplitude at each γ
        let top = |c: &Curve, f: fn(&SteadyState) -> f64| -> Vec<(f64, f64)> {
            c.points
                .iter()
                .map(|p| (p.gamma, p.solutions.iter().map(f).fold(f64::MIN, f64::max)))
                .collect()
        };
        // the resonance: the highest point above both neighbours (not an end of the range)
        let resonance = |v: &[(f64, f64)]| {
            (1..v.len() - 1)
                .filter(|&i| v[i].1 > v[i - 1].1 && v[i].1 >= v[i + 1].1)
                .max_by(|&i, &j| v[i].1.total_cmp(&v[j].1))
                .expect("a resonance on the paper's range")
        };
        for name in ["fig3", "fig4", "fig5", "fig6"] {
            let p = sweep::preset(name).unwrap();
            let specs = p.curves(&DamperParams::default(), &[]).unwrap();
            let curves = sweep::solve_family(&specs, &grid, &hb).unwrap();
            // per curve: (γ, a1) and (γ, a2) at their resonances, a1/a2 at a1's, and whether a2
            // falls monotonically after a1's resonance to under 5 % of its value there
            let pk: Vec<_> = curves
                .iter()
                .map(|c| {
                    let (v1, v2) = (top(c, |s| s.a1), top(c, |s| s.a2));
                    let (i1, i2) = (resonance(&v1), resonance(&v2));
                    let s = c.points[i1]
                        .solutions
                        .iter()
                        .max_by(|x, y| x.a1.total_cmp(&y.a1))
                        .unwrap();
                    let after = &v2[i1..];
                    let falls = after.windows(2).all(|w| w[1].1 <= w[0].1 * (1.0 + 1e-9));
                    let to_zero = falls && after.last().unwrap().1 < 0.05 * after[0].1;
                    (v1[i1], v2[i2], s.a1 / s.a2, to_zero)
                })
                .collect();
            let falls = pk
                .windows(2)
                .all(|w| w[1].0.1 < w[0].0.1 && w[1].1.1 < w[0].1.1);
            let right = pk
                .windows(2)
                .all(|w| w[1].0.0 > w[0].0.0 && w[1].1.0 > w[0].1.0);
            let order_below = pk.iter().all(|p| p.2 <= 0.3);
            let to_zero = pk.iter().all(|p| p.3);
            let claims = {
                let curves = sweep::solve_family(&specs, &grid, &SolverSpec::default()).unwrap();
                evaluate(&curves, Some(&p.values))
            };
            let got: Vec<_> = claims.iter().map(|c| c.holds).collect();
            assert_eq!(
                got,
                [Some(falls), Some(right), Some(order_below), Some(to_zero)],
                "{name}: {pk:?}"
            );
        }
    }

    #[test]
    fn a_single_curve_leaves_family_claims_open() {
        let grid = GammaGrid::new(0.05, 5.0, 100, false).unwrap();
        let specs = sweep::preset("paper")
            .unwrap()
            .curves(&DamperParams::default(), &[])
            .unwrap();
        let curves = sweep::solve_family(&specs, &grid, &SolverSpec::default()).unwrap();
        let claims = evaluate(&curves, None);
        assert_eq!(claims[0].holds, None);
        assert!(claims[2].holds.is_some());
    }
}
