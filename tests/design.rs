//! Design studies checked against independent computations: a map cell is the objective alone,
//! band peaks against dense scans, the near self-similarity of the microslip law in p, and the
//! interior optimum of the capped law's friction work. All with the first harmonic (the closed
//! form where it applies), whose design answers these check; `design_mhb.rs` checks the default.

mod common;

use damper_explorer::model::closed_form::ClosedForm;
use damper_explorer::model::friction::Friction;
use damper_explorer::model::grid::{GammaGrid, Solver};
use damper_explorer::model::solver::{SolverSpec, solver_for};
use damper_explorer::model::{Backbone, Coupling, DamperParams, Key};
use damper_explorer::numerics::control::Control;
use damper_explorer::study::map::{self, MapAxis, MapResult, MapSpec, Shard};
use damper_explorer::study::objective::{Band, Flags, Objective, Study};
use damper_explorer::study::optimize::{self, Bound, OptimizeSpec};
use rayon::prelude::*;

fn hb() -> SolverSpec {
    SolverSpec::from(Some(Solver::HarmonicBalance))
}

fn compute(spec: &MapSpec) -> MapResult {
    map::compute(spec, Shard::WHOLE, &Control::default(), &mut |_| {}).0
}

/// The bench's map: p ∈ [1e4, 1e6] × C ∈ [0.1, 10], both log, peak a1 over γ ∈ [0.05, 5].
fn bench_map(n: usize) -> MapSpec {
    let base = DamperParams::default();
    let x = MapAxis::new(Key::P, 1e4, 1e6, n, true, &base).unwrap();
    let y = MapAxis::new(Key::C, 0.1, 10.0, n, true, &base).unwrap();
    let study = Study::new(
        Objective::PeakA1,
        Band::default(),
        SolverSpec::first_harmonic(),
    )
    .unwrap();
    MapSpec::new(x, y, study, base).unwrap()
}

#[test]
fn a_map_cell_is_the_objective_computed_alone() {
    let base = DamperParams::default();
    let closed = bench_map(6);
    let capped = {
        let base = DamperParams {
            coupling: Coupling::Housing,
            backbone: Backbone::Capped,
            ..base
        };
        let x = MapAxis::new(Key::P, 2e4, 2e5, 3, true, &base).unwrap();
        let y = MapAxis::new(Key::R, 0.06, 0.1, 3, false, &base).unwrap();
        let study = Study::new(Objective::WorkDiscs, Band::At(0.3), hb()).unwrap();
        MapSpec::new(x, y, study, base).unwrap()
    };
    for spec in [closed, capped] {
        let r = compute(&spec);
        for j in 0..spec.y.n {
            for i in 0..spec.x.n {
                // the parameters built here, not by the map
                let mut p = spec.base;
                p.set(spec.x.key, spec.x.values()[i]).unwrap();
                p.set(spec.y.key, spec.y.values()[j]).unwrap();
                let alone = spec.study.evaluate(&p);
                let cell = r.cell(i, j).unwrap();
                let bits = |v: Option<f64>| v.map(f64::to_bits);
                assert_eq!(bits(cell.value), bits(alone.value), "({i}, {j})");
                assert_eq!(bits(cell.gamma), bits(alone.gamma), "({i}, {j})");
                assert_eq!(cell.flags, alone.flags, "({i}, {j})");
                assert!(alone.value.is_some());
            }
        }
    }
}

/// The largest a1 of a dense linear scan of [0.05, 5] by the quartic's roots, and where.
fn dense_peak_a1(p: &DamperParams, lo: f64, hi: f64, n: usize) -> (f64, f64) {
    let cf = ClosedForm::new(p).unwrap();
    let phi_st = cf.derived().phi_st;
    let gammas = (0..n).map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64);
    let mut best = (f64::NEG_INFINITY, lo);
    for (g, _, roots) in cf.roots_along(gammas) {
        for &x in roots.as_slice() {
            if x * x / phi_st > best.0 {
                best = (x * x / phi_st, g);
            }
        }
    }
    best
}

/// Checks every cell of a bench map against a dense 2000-point scan: never below it (but for
/// round-off), and within 1e-4 of it, or, where the scan's own spacing misses the top by more,
/// equal to a second dense scan between the first one's neighbours of its best point.
fn check_against_dense(n: usize) {
    let spec = bench_map(n);
    let r = compute(&spec);
    let (xs, ys) = (spec.x.values(), spec.y.values());
    let dn = 2000;
    let step = (5.0 - 0.05) / (dn - 1) as f64;
    let report: Vec<(f64, f64, bool)> = (0..spec.cells())
        .into_par_iter()
        .map(|k| {
            let (i, j) = spec.position(k);
            let p = spec
                .base
                .with(Key::P, xs[i])
                .unwrap()
                .with(Key::C, ys[j])
                .unwrap();
            let cell = r.cell(i, j).unwrap();
            assert!(!cell.flags.contains(Flags::PARTIAL), "({i}, {j})");
            let v = cell.value.unwrap();
            let (dense, at) = dense_peak_a1(&p, 0.05, 5.0, dn);
            assert!(
                v >= dense * (1.0 - 1e-12),
                "({i}, {j}): {v} below the dense scan's {dense}"
            );
            let excess = (v - dense) / dense;
            let zoomed = excess > 1e-4;
            if zoomed {
                let (z, _) = dense_peak_a1(&p, (at - step).max(0.05), (at + step).min(5.0), dn);
                assert_rel!(v, z, 1e-8, "({i}, {j}): {v} vs the zoomed scan's {z}");
            }
            (excess, (dense - v).max(0.0) / dense, zoomed)
        })
        .collect();
    let worst_above = report.iter().map(|r| r.0).fold(0.0, f64::max);
    let worst_below = report.iter().map(|r| r.1).fold(0.0, f64::max);
    let zoomed = report.iter().filter(|r| r.2).count();
    eprintln!(
        "{n}×{n} map: peak above the dense scan by at most {worst_above:.2e} (relative), below \
         by at most {worst_below:.1e}; {zoomed} cells needed the zoomed scan"
    );
}

#[test]
fn map_peaks_are_never_below_a_dense_scan() {
    check_against_dense(24);
}

#[test]
#[ignore = "the whole 256 × 256 bench map against 2000-point scans: about 15 s on 2 cores"]
fn bench_map_peaks_are_never_below_a_dense_scan() {
    check_against_dense(256);
}

#[test]
fn harmonic_balance_peaks_against_its_dense_sweep() {
    for (coupling, backbone, p) in [
        (Coupling::Housing, Backbone::Capped, 6e4),
        (Coupling::Printed, Backbone::Capped, 2e5),
        (Coupling::Housing, Backbone::Microslip, 1e5),
    ] {
        let params = DamperParams {
            coupling,
            backbone,
            p,
            ..Default::default()
        };
        for objective in [Objective::PeakA1, Objective::WorkDiscs] {
            let study = Study::new(objective, Band::default(), hb()).unwrap();
            let e = study.evaluate(&params);
            let solver = solver_for(&params, &hb()).unwrap();
            let dense = solver
                .sweep(&GammaGrid::new(0.05, 5.0, 2000, false).unwrap())
                .iter()
                .flat_map(|pt| pt.solutions.iter().map(|s| objective.of_state(s)))
                .fold(f64::NEG_INFINITY, f64::max);
            let v = e.value.unwrap();
            // continuation and a fresh solve at the same γ differ by round-off
            assert!(v >= dense * (1.0 - 1e-12), "{objective:?}: {v} < {dense}");
            assert!(v <= dense * (1.0 + 1e-3), "{objective:?}: {v} ≫ {dense}");
        }
    }
}

#[test]
fn microslip_is_nearly_self_similar_in_pressure() {
    // the peak moves up as √p: a band reaching γ = 10 holds it up to p = 2e6
    let band = Band::parse_range("0.05:10").unwrap();
    let study = Study::new(Objective::PeakA1, band, SolverSpec::first_harmonic()).unwrap();
    let gamma = Study::new(Objective::GammaPeakA1, band, SolverSpec::first_harmonic()).unwrap();
    let base = DamperParams::default();
    let ps: Vec<f64> = (0..25)
        .map(|k| 1e4 * 200f64.powf(k as f64 / 24.0))
        .collect();
    let mut product = Vec::new();
    let mut shift = Vec::new();
    for &p in &ps {
        let params = base.with(Key::P, p).unwrap();
        let a1 = study.evaluate(&params).value.unwrap();
        product.push(a1 * p);
        shift.push(gamma.evaluate(&params).value.unwrap() / p.sqrt());
    }
    let spread = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        hi / lo - 1.0
    };
    eprintln!(
        "p ∈ [1e4, 2e6]: peak a1 × p varies by {:.3} %, γ_peak/√p by {:.3} %",
        100.0 * spread(&product),
        100.0 * spread(&shift)
    );
    assert!(spread(&product) < 0.005);
    assert!(spread(&shift) < 0.005);
    // an independent look at the two ends: dense scans of the quartic
    let ends: Vec<f64> = [1e4, 2e6]
        .iter()
        .map(|&p| dense_peak_a1(&base.with(Key::P, p).unwrap(), 0.05, 10.0, 20_000).0 * p)
        .collect();
    assert_rel!(ends[0], ends[1], 0.005, "{ends:?}");
    // so no pressure is best: more always means less slip, up to the range's end
    let spec = OptimizeSpec::new(Key::P, (1e4, 2e6), None, 41, study, base).unwrap();
    let o = optimize::optimize(&spec).unwrap();
    assert_eq!(o.optima[0].at_bound, Some(Bound::Upper), "{:?}", o.optima);
    assert_eq!(o.optima[0].x, 2e6);
}

/// The solver's largest friction work per cycle at γ = 0.3, read off its states directly.
fn work_at(params: &DamperParams) -> (f64, f64) {
    let point = solver_for(params, &hb()).unwrap().solve_at(0.3);
    point
        .solutions
        .iter()
        .map(|s| (s.energy_discs, s.amp1))
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

#[test]
fn capped_friction_work_has_an_interior_maximum_in_pressure() {
    let base = DamperParams {
        backbone: Backbone::Capped,
        ..Default::default()
    };
    let study = Study::new(Objective::WorkDiscs, Band::At(0.3), hb()).unwrap();
    let spec = OptimizeSpec::new(Key::P, (1e4, 1e6), None, 41, study, base).unwrap();
    let o = optimize::optimize(&spec).unwrap();
    let best = &o.optima[0];
    assert_eq!(best.at_bound, None, "{:?}", o.optima);
    // a dense scan in p, then a second one between the first one's neighbours of its best
    let scan = |lo: f64, hi: f64, n: usize| {
        (0..n)
            .into_par_iter()
            .map(|k| {
                let p = lo * (hi / lo).powf(k as f64 / (n - 1) as f64);
                (p, work_at(&base.with(Key::P, p).unwrap()).0)
            })
            .collect::<Vec<_>>()
    };
    let argmax = |v: &[(f64, f64)]| {
        (0..v.len())
            .max_by(|&a, &b| v[a].1.total_cmp(&v[b].1))
            .unwrap()
    };
    let coarse = scan(1e4, 1e6, 2000);
    let k = argmax(&coarse);
    let fine = scan(coarse[k - 1].0, coarse[k + 1].0, 400);
    let (p_ref, w_ref) = fine[argmax(&fine)];
    eprintln!(
        "capped, γ = 0.3: friction work peaks at {:.6e} J at p = {:.6e} N/m² (dense scan: \
         {w_ref:.6e} J at {p_ref:.6e})",
        best.value(),
        best.x
    );
    assert_rel!(best.x, p_ref, 1e-3, "{} vs {p_ref}", best.x);
    assert!(best.value() >= coarse[k].1 * (1.0 - 1e-12));
    assert_rel!(best.value(), w_ref, 1e-6);
    // the figures: about 1.7e-3 J near 6e4 N/m²
    assert!((1.5e-3..1.9e-3).contains(&best.value()));
    assert!((5e4..7e4).contains(&best.x));
    // the work is the loop's area: a shoelace over the Masing loop at the optimum's amplitude
    let params = base.with(Key::P, best.x).unwrap();
    let (_, amp1) = work_at(&params);
    let friction = Friction::of(&params, &params.derived().unwrap());
    let pts = friction.loop_points(amp1, 20_000);
    let area: f64 = (0..pts.len())
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
            0.5 * (a[0] * b[1] - b[0] * a[1])
        })
        .sum();
    assert_rel!(area.abs(), best.value(), 1e-4, "{area} vs {}", best.value());
}

#[test]
fn a_jump_region_is_counted_and_flagged() {
    // the README's jump region: a heavy ring in very viscous oil, γ ≈ 0.39–0.82
    let params = common::heavy_ring();
    let count = Study::new(
        Objective::Solutions,
        Band::default(),
        SolverSpec::first_harmonic(),
    )
    .unwrap();
    let e = count.evaluate(&params);
    assert_eq!(e.value, Some(3.0));
    assert!(e.flags.contains(Flags::JUMP));
    // where it says, the quartic has three positive roots (besides the README's region this
    // data has a narrow isola of huge amplitude near γ = 0.11, which the scan finds too)
    let cf = ClosedForm::new(&params).unwrap();
    let g = e.gamma.unwrap();
    assert_eq!(cf.roots(cf.derived().omega(g)).len, 3, "γ = {g}");
    assert_eq!(cf.roots(cf.derived().omega(0.6)).len, 3);
    let peak = Study::new(
        Objective::PeakA1,
        Band::default(),
        SolverSpec::first_harmonic(),
    )
    .unwrap();
    let e = peak.evaluate(&params);
    assert!(e.flags.contains(Flags::JUMP));
    // the isola's top, against a dense scan of the quartic around it
    let (dense, _) = dense_peak_a1(&params, 0.09, 0.13, 40_000);
    assert_rel!(e.value.unwrap(), dense, 1e-6, "{e:?} vs {dense}");
    // the paper's data has none
    let e = count.evaluate(&DamperParams::default());
    assert_eq!(e.value, Some(1.0));
    assert!(!e.flags.contains(Flags::JUMP));
}

#[test]
fn cells_without_a_steady_state_are_marked_with_the_reason() {
    // capped with a mean torque beyond Ms at low pressure: no steady state exists there
    let base = DamperParams {
        backbone: Backbone::Capped,
        mm: 40.0,
        ..Default::default()
    };
    let x = MapAxis::new(Key::P, 1e4, 1e6, 4, true, &base).unwrap();
    let y = MapAxis::new(Key::C, 0.5, 2.0, 2, false, &base).unwrap();
    let study = Study::new(Objective::PeakA1, Band::At(0.9), hb()).unwrap();
    let r = compute(&MapSpec::new(x, y, study, base).unwrap());
    let first = r.cell(0, 0).unwrap();
    assert_eq!(first.value, None);
    assert!(first.flags.contains(Flags::NO_ANSWER));
    assert!(r.reasons[0].1.contains("slip"), "{:?}", r.reasons);
    assert!(r.cell(3, 0).unwrap().value.is_some());
}

/// Candidates from another search are confirmed best first, and a later one whose confirmed
/// value beats the first's wins: a candidate whose claimed value is far too high (γ = 3, where
/// a1 is small) must not keep the answer from the resonance's.
#[test]
fn a_confirmed_candidate_that_beats_the_first_one_wins() {
    let p = DamperParams::default();
    let band = Band::parse_range("0.05:5").unwrap();
    let study = Study::new(Objective::PeakA1, band, hb()).unwrap();
    let solver = solver_for(&p, &hb()).unwrap();
    let a1 = |g: f64| {
        solver
            .solve_at(g)
            .solutions
            .iter()
            .map(|s| s.a1)
            .fold(f64::NAN, f64::max)
    };
    let e = study.confirm_candidates(&p, &[(3.0, 100.0), (0.9, 50.0), (1.5, 10.0)]);
    assert_eq!(e.gamma, Some(0.9), "{e:?}");
    let v = e.value.unwrap();
    assert_rel!(v, a1(0.9), 1e-12, "{v} against {}", a1(0.9));
    assert!(a1(0.9) > 2.0 * a1(3.0) && a1(0.9) > a1(1.5));
    // another search's candidates carry no count of states: where the confirmed point has
    // several (the jump region at γ = 0.6), the answer says so itself
    let heavy = common::heavy_ring();
    let e = study.confirm_candidates(&heavy, &[(0.6, 1.0)]);
    assert_eq!(
        solver_for(&heavy, &hb())
            .unwrap()
            .solve_at(0.6)
            .solutions
            .len(),
        3
    );
    assert!(e.flags.contains(Flags::JUMP), "{e:?}");
}

/// An answer's flags say exactly what holds at its state, by the first harmonic and by
/// multi-harmonic balance: the paper's data peaks past the slip torque (gross-slip: the
/// microslip law beyond its validity) with one stable state (no jump, nothing unstable); the
/// same design under the cap is clean (the cap is the gross-slip law); a pressure high enough
/// to keep the paper's law within microslip at its peak is clean too.
#[test]
fn an_answers_flags_say_exactly_what_holds_at_its_state() {
    let mhb = SolverSpec::from(Some(Solver::MultiHarmonic));
    let paper = DamperParams::default();
    let capped = DamperParams {
        backbone: Backbone::Capped,
        ..paper
    };
    let stiff = DamperParams { p: 1e6, ..paper };
    for spec in [hb(), mhb] {
        let study = Study::new(Objective::PeakA1, Band::default(), spec).unwrap();
        let at = |p: &DamperParams| {
            let e = study.evaluate(p);
            let point = solver_for(p, &spec).unwrap().solve_at(e.gamma.unwrap());
            (e, point)
        };
        let (e, point) = at(&paper);
        assert_eq!(point.solutions.len(), 1);
        assert!(!point.solutions[0].within_microslip);
        assert_eq!(e.flags, Flags::GROSS_SLIP, "{:?}: {e:?}", spec.kind);
        let (e, _) = at(&capped);
        assert_eq!(e.flags, Flags::default(), "{:?}: {e:?}", spec.kind);
        let (e, point) = at(&stiff);
        assert!(
            point.solutions[0].within_microslip,
            "{:?}",
            point.solutions[0]
        );
        assert_eq!(e.flags, Flags::default(), "{:?}: {e:?}", spec.kind);
    }
}
