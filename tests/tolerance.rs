//! Tolerance studies checked against what is known independently: the Ishigami function's
//! Sobol' indices (analytic), the nominal answer for zero spread, indices that the model's
//! structure fixes (μ and p enter only as μp; C has no effect on a1's peak with the paper's
//! data), shards against the whole study, and the robust optimum against a dense scan.

use damper_explorer::io::tolerance_report;
use damper_explorer::model::grid::Solver;
use damper_explorer::model::solver::SolverSpec;
use damper_explorer::model::{Backbone, DamperParams, Key};
use damper_explorer::numerics::control::Control;
use damper_explorer::study::map::Shard;
use damper_explorer::study::objective::{Band, Objective, Study};
use damper_explorer::study::optimize::{OptimizeSpec, Stage};
use damper_explorer::study::tolerance::robust::{Robust, optimize_robust};
use damper_explorer::study::tolerance::stats::sobol_indices;
use damper_explorer::study::tolerance::{
    self, Sampling, Spread, ToleranceResult, ToleranceSpec, unit_points,
};

fn spreads(texts: &[&str]) -> Vec<Spread> {
    Spread::parse_all(texts).unwrap()
}

fn at(objective: &str, gamma: f64) -> Study {
    Study::new(
        Objective::parse(objective).unwrap(),
        Band::At(gamma),
        SolverSpec::default(),
    )
    .unwrap()
}

fn band(objective: &str) -> Study {
    Study::new(
        Objective::parse(objective).unwrap(),
        Band::default(),
        SolverSpec::default(),
    )
    .unwrap()
}

fn capped() -> DamperParams {
    DamperParams {
        backbone: Backbone::Capped,
        ..DamperParams::default()
    }
}

fn run(spec: &ToleranceSpec, shard: Shard) -> ToleranceResult {
    tolerance::compute(spec, shard, &Control::default(), &mut |_| {}).unwrap()
}

#[test]
fn ishigami_indices_match_the_analytic_ones() {
    // f = sin x1 + a sin² x2 + b x3⁴ sin x1 on [−π, π]³ (Ishigami and Homma 1990)
    let (a, b) = (7.0, 0.1);
    let pi = std::f64::consts::PI;
    let f = |x: &[f64]| x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin();
    let v1 = 0.5 * (1.0 + b * pi.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * pi.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    let first = [v1 / v, v2 / v, 0.0];
    let total = [(v1 + v13) / v, v2 / v, v13 / v];
    for sampling in [Sampling::Sobol, Sampling::LatinHypercube] {
        let n = 1 << 13;
        let u = unit_points(sampling, 7, n, 6);
        let x = |j: usize, from_b: [bool; 3]| -> [f64; 3] {
            std::array::from_fn(|q| -pi + 2.0 * pi * u[j * 6 + q + if from_b[q] { 3 } else { 0 }])
        };
        let fa: Vec<Option<f64>> = (0..n).map(|j| Some(f(&x(j, [false; 3])))).collect();
        let fb: Vec<Option<f64>> = (0..n).map(|j| Some(f(&x(j, [true; 3])))).collect();
        let fab: Vec<Vec<Option<f64>>> = (0..3)
            .map(|i| {
                (0..n)
                    .map(|j| Some(f(&x(j, std::array::from_fn(|q| q == i)))))
                    .collect()
            })
            .collect();
        let got = sobol_indices(&fa, &fb, &fab, 3);
        // a Latin hypercube balances each coordinate alone, not the pairs the estimators
        // take: its error is Monte Carlo's (about 0.02 at this size)
        let within = match sampling {
            Sampling::Sobol => 0.02,
            Sampling::LatinHypercube => 0.05,
        };
        for i in 0..3 {
            let g = got[i].unwrap();
            assert!(
                (g.first - first[i]).abs() < within && (g.total - total[i]).abs() < within,
                "{sampling:?} x{}: S = {:.4} (exact {:.4}), ST = {:.4} (exact {:.4})",
                i + 1,
                g.first,
                first[i],
                g.total,
                total[i]
            );
            // the bootstrap interval is about the estimate and not absurdly wide
            assert!(g.first_ci.0 <= g.first && g.first <= g.first_ci.1);
            assert!(g.total_ci.1 - g.total_ci.0 < 0.1, "{:?}", g.total_ci);
        }
    }
}

#[test]
fn the_unit_points_are_reproducible_and_stratified() {
    let a = unit_points(Sampling::Sobol, 3, 256, 4);
    assert_eq!(a, unit_points(Sampling::Sobol, 3, 256, 4));
    assert_ne!(a, unit_points(Sampling::Sobol, 4, 256, 4));
    assert!(a.iter().all(|&u| u > 0.0 && u < 1.0));
    // a Latin hypercube holds one point in each of the n strata of each dimension
    let n = 100;
    let l = unit_points(Sampling::LatinHypercube, 3, n, 3);
    for d in 0..3 {
        let mut strata: Vec<usize> = (0..n).map(|j| (l[j * 3 + d] * n as f64) as usize).collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..n).collect::<Vec<_>>());
    }
    // so does each dimension of a Sobol' prefix of 2^k points, in its 2^k strata
    for d in 0..4 {
        let mut strata: Vec<usize> = (0..256).map(|j| (a[j * 4 + d] * 256.0) as usize).collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..256).collect::<Vec<_>>());
    }
}

#[test]
fn zero_spread_gives_the_nominal_answer_exactly() {
    let base = capped();
    let objectives = vec![at("work-discs", 0.3), band("peak-a1")];
    let spec = ToleranceSpec::new(
        base,
        spreads(&["mu=uniform:0%", "p=normal:0", "c=lognormal:0%"]),
        objectives.clone(),
        Vec::new(),
        16,
        Sampling::Sobol,
        1,
        true,
    )
    .unwrap();
    let r = run(&spec, Shard::WHOLE);
    for (f, study) in objectives.iter().enumerate() {
        let nominal = study.evaluate(&base).value.unwrap();
        let s = r.figure(f);
        let sum = s.summary.unwrap();
        assert_eq!(sum.answered, 16);
        assert_eq!(sum.mean, nominal);
        assert_eq!(sum.std, 0.0);
        assert_eq!((sum.min, sum.max), (nominal, nominal));
        assert!(sum.percentiles.iter().all(|&(_, v)| v == nominal));
        // no variance: no index can be given
        assert!(s.indices.iter().all(Option::is_none));
    }
}

#[test]
fn mu_and_p_with_equal_log_spread_have_equal_indices() {
    // the model takes μ and p only as their product (β, Ms): swapping their scatter is a
    // relabelling, so their indices agree within the estimates' own intervals
    let spec = ToleranceSpec::new(
        DamperParams::default(),
        spreads(&["mu=lognormal:10%", "p=lognormal:10%"]),
        vec![at("work-discs", 0.3)],
        Vec::new(),
        256,
        Sampling::Sobol,
        1,
        true,
    )
    .unwrap();
    let r = run(&spec, Shard::WHOLE);
    let s = r.figure(0);
    let (mu, p) = (s.indices[0].unwrap(), s.indices[1].unwrap());
    let overlap = |a: (f64, f64), b: (f64, f64)| a.0 <= b.1 && b.0 <= a.1;
    assert!(overlap(mu.first_ci, p.first_ci), "{mu:?} {p:?}");
    assert!(overlap(mu.total_ci, p.total_ci), "{mu:?} {p:?}");
    // each explains about half: ln(μp) is the sum of two equal independent parts
    for i in [mu, p] {
        assert!(
            (i.first - 0.5).abs() < 0.15 && (i.total - 0.5).abs() < 0.15,
            "{i:?}"
        );
    }
}

#[test]
fn the_ring_s_damping_has_no_say_in_a1_s_peak_in_fig_4_s_range() {
    // Fig. 4's family (C from 1 to 2 N m s) leaves a1's peak where it was (model docs §6: the
    // paper's claim fails); a friction scatter of 10 % moves it
    let base = DamperParams::default().with(Key::C, 1.5).unwrap();
    let spec = ToleranceSpec::new(
        base,
        spreads(&["mu=uniform:10%", "c=uniform:0.5"]),
        vec![band("peak-a1")],
        Vec::new(),
        64,
        Sampling::Sobol,
        1,
        true,
    )
    .unwrap();
    let r = run(&spec, Shard::WHOLE);
    let s = r.figure(0);
    let (mu, c) = (s.indices[0].unwrap(), s.indices[1].unwrap());
    assert!(c.total < 0.01 && c.total_ci.1 < 0.02, "{c:?}");
    assert!(mu.total > 0.9, "{mu:?}");
}

#[test]
fn shards_merge_into_the_whole_study_bit_for_bit() {
    let base = capped();
    let spec = ToleranceSpec::new(
        base,
        spreads(&["mu=uniform:25%", "p=normal:5%", "h1=uniform:2%"]),
        vec![at("work-discs", 0.3), at("peak-a1", 0.3)],
        vec![damper_explorer::study::limits::Limit::parse("peak-torque-ratio<1").unwrap()],
        24,
        Sampling::Sobol,
        5,
        true,
    )
    .unwrap();
    let whole = run(&spec, Shard::WHOLE);
    let text = tolerance_report::tolerance_json(&whole, None);
    // reproducible from its seed
    assert_eq!(
        text,
        tolerance_report::tolerance_json(&run(&spec, Shard::WHOLE), None)
    );
    let parts: Vec<(String, tolerance_report::TolerancePart)> = (1..=3)
        .map(|k| {
            let part = run(&spec, Shard::new(k, 3).unwrap());
            let file = tolerance_report::part_json(&part, &[]);
            (
                format!("part-{k}.json"),
                tolerance_report::read_part(&file).unwrap(),
            )
        })
        .collect();
    let merged = tolerance_report::merge(&parts).unwrap();
    assert_eq!(tolerance_report::tolerance_json(&merged, None), text);
    // a part missing, a part twice, a damaged part: refused
    assert!(tolerance_report::merge(&parts[..2]).is_err());
    let twice = [parts[0].clone(), parts[0].clone(), parts[2].clone()];
    assert!(tolerance_report::merge(&twice).is_err());
    let file = tolerance_report::part_json(&run(&spec, Shard::new(1, 3).unwrap()), &[]);
    let damaged = file.replacen("\"rows\":[[0,[", "\"rows\":[[0,[1.5,", 1);
    assert_ne!(damaged, file);
    assert!(tolerance_report::read_part(&damaged).is_err());
    // the probability of breaking the limit is the share of samples that break it
    let (_, p) = whole.limits()[0];
    let f = spec.figures().len() - 1;
    let broken = (0..spec.samples)
        .filter(|&j| whole.rows[j].as_ref().unwrap().values[f].is_none_or(|v| v >= 1.0))
        .count();
    assert_eq!((p.hits, p.of), (broken, spec.samples));
}

#[test]
fn the_robust_optimum_is_the_best_of_a_dense_scan_of_the_percentile() {
    // the first harmonic keeps the dense scan cheap; the search does not depend on the solver
    let base = capped();
    let study = Study::new(
        Objective::parse("work-discs").unwrap(),
        Band::At(0.3),
        SolverSpec::from(Some(Solver::HarmonicBalance)),
    )
    .unwrap();
    let spec = OptimizeSpec::new(Key::P, (1e4, 1e6), None, 41, study, base).unwrap();
    let tol = ToleranceSpec::new(
        base,
        spreads(&["mu=uniform:25%"]),
        vec![study],
        Vec::new(),
        128,
        Sampling::Sobol,
        1,
        false,
    )
    .unwrap();
    let robust = Robust::new(tol, 5.0).unwrap();
    let never = Control::default();
    let o = optimize_robust(&spec, &robust, &never, &|_: Stage| {})
        .unwrap()
        .unwrap();
    let best = &o.optima[0];
    let n = 2000;
    let (lo, hi) = (1e4f64.ln(), 1e6f64.ln());
    let step = (hi - lo) / (n - 1) as f64;
    let (x_dense, v_dense) = (0..n)
        .map(|i| {
            let x = (lo + step * i as f64).exp();
            (
                x,
                robust
                    .evaluate_from(&spec, x, None)
                    .0
                    .value
                    .unwrap_or(f64::MIN),
            )
        })
        .fold((0.0, f64::MIN), |b, c| if c.1 > b.1 { c } else { b });
    // an empirical percentile switches between order statistics as p moves: it ripples by
    // about a sample's share, finer than the scan that brackets the optimum, so the search
    // lands on a ripple's top near the dense scan's best
    assert!(
        (best.x / x_dense - 1.0).abs() < 0.02,
        "robust optimum p = {} against the dense scan's {x_dense}",
        best.x
    );
    assert!(
        best.value() >= v_dense * (1.0 - 1e-3),
        "{} < {v_dense}",
        best.value()
    );
    // the robust pressure differs from the nominal one: the scatter matters
    let nominal = damper_explorer::study::optimize::optimize(&spec).unwrap();
    assert!((nominal.optima[0].x / best.x - 1.0).abs() > 0.01);
    // and it is better at its own criterion, the nominal one at the nominal objective
    let at_nominal = robust
        .evaluate_from(&spec, nominal.optima[0].x, None)
        .0
        .value
        .unwrap();
    assert!(best.value() >= at_nominal);
    assert!(nominal.optima[0].value() >= spec.evaluate(best.x).value.unwrap());
}

#[test]
fn the_envelope_brackets_its_median_and_zero_spread_is_the_nominal_curve() {
    let base = DamperParams::default();
    let spec = ToleranceSpec::new(
        base,
        spreads(&["mu=uniform:20%"]),
        vec![band("peak-a1")],
        Vec::new(),
        8,
        Sampling::Sobol,
        1,
        false,
    )
    .unwrap();
    let e = tolerance::envelope(
        &spec,
        8,
        &tolerance::band_grid(Band::default()),
        &Control::default(),
    )
    .unwrap()
    .unwrap();
    assert_eq!(e.curves, 8);
    let mut spread_somewhere = false;
    for k in 0..e.gamma.len() {
        let (lo, mid, hi) = (
            e.a1[0][k].unwrap(),
            e.a1[1][k].unwrap(),
            e.a1[2][k].unwrap(),
        );
        assert!(lo <= mid && mid <= hi, "γ = {}", e.gamma[k]);
        spread_somewhere |= hi > lo * 1.05;
    }
    assert!(spread_somewhere);
    let fixed = ToleranceSpec::new(
        base,
        spreads(&["mu=uniform:0%"]),
        vec![band("peak-a1")],
        Vec::new(),
        4,
        Sampling::Sobol,
        1,
        false,
    )
    .unwrap();
    let e = tolerance::envelope(
        &fixed,
        4,
        &tolerance::band_grid(Band::default()),
        &Control::default(),
    )
    .unwrap()
    .unwrap();
    let curve = damper_explorer::model::solver::solver_for(&base, &SolverSpec::default())
        .unwrap()
        .sweep(&damper_explorer::model::grid::GammaGrid {
            n: tolerance::ENVELOPE_POINTS,
            ..Default::default()
        });
    for (k, p) in curve.iter().enumerate() {
        let top = p.solutions.iter().map(|s| s.a1).fold(f64::MIN, f64::max);
        for q in 0..3 {
            assert_eq!(e.a1[q][k], Some(top));
        }
    }
}

#[test]
fn the_study_s_extremes_are_accepted_or_refused_by_name() {
    let base = DamperParams::default();
    let make = |texts: &[&str], samples: usize| {
        ToleranceSpec::new(
            base,
            spreads(texts),
            vec![at("peak-a1", 0.5)],
            Vec::new(),
            samples,
            Sampling::Sobol,
            1,
            false,
        )
    };
    assert!(make(&["mu=uniform:10%"], 1).is_err());
    assert!(make(&["mu=uniform:10%"], tolerance::MAX_SAMPLES + 1).is_err());
    let big = make(&["mu=uniform:10%"], tolerance::MAX_SAMPLES).unwrap();
    assert_eq!(big.rows(), tolerance::MAX_SAMPLES);
    assert!(make(&[], 16).is_err());
    // a lognormal of a zero mean torque, a relative spread of it (zero width: the nominal)
    assert!(make(&["mm=lognormal:10%"], 16).is_err());
    assert!(make(&["mm=normal:10%"], 16).is_ok());
    // absurd widths stay inside the accepted ranges: every design is valid and answered
    let wide = make(
        &["p=normal:1000%", "mu=uniform:500%", "c=lognormal:300%"],
        32,
    )
    .unwrap();
    for r in 0..wide.rows() {
        wide.params(r).unwrap().validate().unwrap();
    }
    let r = run(&wide, Shard::WHOLE);
    let s = r.figure(0);
    assert_eq!(s.solved, 32);
    let sum = s.summary.unwrap();
    assert!(sum.mean.is_finite() && sum.std.is_finite());
    assert_eq!(sum.answered + s.no_answer, 32);
    // two samples: the smallest study
    let two = run(&make(&["mu=uniform:10%"], 2).unwrap(), Shard::WHOLE);
    assert_eq!(two.figure(0).summary.unwrap().answered, 2);
}

/// Each sample's a1 against the simulation of its design at the γ `gamma_of` its row gives,
/// computed independently, within 1 %.
fn assert_samples_agree_with_the_simulation(
    spec: &ToleranceSpec,
    gamma_of: impl Fn(&tolerance::Row) -> f64,
) {
    use damper_explorer::model::time_domain::{SimOptions, simulate};
    let r = run(spec, Shard::WHOLE);
    for j in 0..spec.samples {
        let params = spec.params(j).unwrap();
        let row = r.rows[j].as_ref().unwrap();
        let (value, gamma) = (row.values[0].unwrap(), gamma_of(row));
        let sim = simulate(&params, gamma, &SimOptions::default(), &Control::default()).unwrap();
        assert!(sim.converged, "{sim:?}");
        assert!(
            (value / sim.a1 - 1.0).abs() < 0.01,
            "sample {j} (μ = {}, p = {}) at γ = {gamma}: {value} against the simulation's {}",
            params.mu,
            params.p,
            sim.a1
        );
    }
}

#[test]
fn the_sampled_designs_agree_with_the_simulation() {
    // each sample's figure is its design's steady state
    let spec = ToleranceSpec::new(
        capped(),
        spreads(&["mu=uniform:25%", "p=normal:5%", "h2=uniform:2%"]),
        vec![at("peak-a1", 0.5)],
        Vec::new(),
        6,
        Sampling::Sobol,
        2,
        false,
    )
    .unwrap();
    assert_samples_agree_with_the_simulation(&spec, |_| 0.5);
}

#[test]
fn band_figures_followed_from_the_nominal_design_agree_with_the_simulation() {
    // each sample's largest a1 over the band with the cap, followed from the nominal design's
    // peak (a quarter more or less friction moves it by up to a half), at the γ found
    let spec = ToleranceSpec::new(
        capped(),
        spreads(&[
            "mu=uniform:25%",
            "p=normal:5%",
            "h1=uniform:2%",
            "h2=uniform:2%",
            "c=uniform:15%",
        ]),
        vec![band("peak-a1"), band("gamma-peak-a1")],
        Vec::new(),
        16,
        Sampling::Sobol,
        3,
        false,
    )
    .unwrap();
    assert_samples_agree_with_the_simulation(&spec, |row| row.values[1].unwrap());
}
