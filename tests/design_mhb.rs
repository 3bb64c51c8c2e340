//! Band figures by multi-harmonic balance whose peaks are followed from one parameter set to the
//! next (maps, optimize): each answer against a dense multi-harmonic sweep of its own band,
//! computed independently (every branch, Hill's verdicts, no peak following).

use damper_explorer::model::grid::{GammaGrid, Solver};
use damper_explorer::model::solver::{SolverSpec, solver_for};
use damper_explorer::model::time_domain::{SimOptions, simulate};
use damper_explorer::model::{Backbone, DamperParams, Key};
use damper_explorer::numerics::control::Control;
use damper_explorer::study::band_scan::point_value;
use damper_explorer::study::map::{self, MapAxis, MapSpec, Shard};
use damper_explorer::study::objective::{Band, Flags, Objective, Search, Study};
use damper_explorer::study::optimize::{OptimizeSpec, optimize};

fn mhb() -> SolverSpec {
    SolverSpec::from(Some(Solver::MultiHarmonic))
}

/// peak a1 over [lo, hi] by multi-harmonic balance.
fn peak_a1((min, max): (f64, f64)) -> Study {
    Study::new(Objective::PeakA1, Band::Range { min, max }, mhb()).unwrap()
}

/// The largest figure over every state of a dense log sweep of [lo, hi], and the most states
/// seen at one γ.
fn dense(
    params: &DamperParams,
    objective: Objective,
    (lo, hi): (f64, f64),
    n: usize,
) -> (f64, usize) {
    let solver = solver_for(params, &mhb()).unwrap();
    let points = solver.sweep(&GammaGrid::new(lo, hi, n, true).unwrap());
    let best = points
        .iter()
        .filter_map(|p| point_value(objective, p))
        .fold(f64::NEG_INFINITY, f64::max);
    let most = points.iter().map(|p| p.solutions.len()).max().unwrap_or(0);
    (best, most)
}

/// The whole map, on this thread's pool, without progress.
fn whole_map(spec: &MapSpec) -> map::MapResult {
    map::compute(spec, Shard::WHOLE, &Control::default(), &mut |_| {}).0
}

/// Within 0.5 % of the dense sweep, and not below it by more than the harmonic choice's
/// tolerance (a located peak is at least as high as the sweep's samples of it).
fn assert_near_dense(what: &str, value: f64, dense: f64) {
    let gap = (value - dense) / dense;
    assert!(
        gap.abs() <= 5e-3 && gap >= -1e-3,
        "{what}: {value} against the dense sweep's {dense} ({:+.3} %)",
        100.0 * gap
    );
}

#[test]
fn map_cells_whose_peaks_were_followed_equal_a_dense_sweep_of_their_band() {
    // the 6 × 4 map where the first harmonic is up to 62 % off: p across the discs' passage
    // from gross slip to sticking, both backbones
    for backbone in [Backbone::Capped, Backbone::Microslip] {
        let base = DamperParams {
            backbone,
            ..Default::default()
        };
        let x = MapAxis::new(Key::P, 2e4, 2e5, 6, true, &base).unwrap();
        let y = MapAxis::new(Key::C, 0.3, 3.0, 4, true, &base).unwrap();
        let band = (0.3, 3.0);
        let study = peak_a1(band);
        let spec = MapSpec::new(x, y, study, base).unwrap();
        let result = whole_map(&spec);
        for k in 0..spec.cells() {
            let cell = result.cells[k].unwrap();
            let (i, j) = spec.position(k);
            let params = spec.params_at(i, j).unwrap();
            let (d, most) = dense(&params, Objective::PeakA1, band, 301);
            assert_eq!(most, 1, "{backbone:?} cell {k}: one state at every γ");
            assert_near_dense(
                &format!("{backbone:?} cell ({i}, {j})"),
                cell.value.unwrap(),
                d,
            );
        }
        // the map's cells after its first did follow: along one row, from one cell to the next
        let mut warm = None;
        let mut followed = 0;
        for i in 0..x.n {
            let (e, w) = study.evaluate_from(&spec.params_at(i, 1).unwrap(), warm.as_ref());
            followed += usize::from(e.search == Search::Followed);
            warm = w.or(warm);
        }
        assert!(
            followed >= x.n - 2,
            "{backbone:?}: {followed} of {} followed",
            x.n
        );
    }
}

#[test]
fn a_climb_whose_long_step_fails_goes_on_to_the_peak() {
    // following from p = 5·10⁴ to 10⁵ at C = 0.5 the climb's doubling step once failed to solve
    // and was taken for a fold: the cell stopped 2.5 % below the peak (11 % at 2·10⁵)
    let band = (0.5, 3.0);
    let study = peak_a1(band);
    let at = |p| DamperParams {
        p,
        c: 0.5,
        ..Default::default()
    };
    let (_, mut warm) = study.evaluate_from(&at(5e4), None);
    for p in [1e5, 2e5] {
        let (e, w) = study.evaluate_from(&at(p), warm.as_ref());
        assert_eq!(e.search, Search::Followed, "p = {p}");
        let (d, _) = dense(&at(p), Objective::PeakA1, band, 601);
        assert_near_dense(&format!("p = {p}"), e.value.unwrap(), d);
        warm = w.or(warm);
    }
}

#[test]
fn shards_of_followed_peaks_equal_the_whole_map_and_resume_from_a_checkpoint() {
    // 32 × 16 cells in tiles of four cells of a column (128 tiles of up to 5); shard 1 of 2
    // holds 64; its checkpoint, as a kill leaves it, lacks a tile and a cell of another
    let base = DamperParams::default();
    let x = MapAxis::new(Key::P, 5e4, 2e5, 32, true, &base).unwrap();
    let y = MapAxis::new(Key::C, 0.5, 2.0, 16, false, &base).unwrap();
    let spec = MapSpec::new(x, y, peak_a1((0.5, 3.0)), base).unwrap();
    assert_eq!((spec.tile_length(), spec.tiles()), (5, 128));
    let (whole, _) = map::compute(&spec, Shard::WHOLE, &Control::default(), &mut |_| {});
    let shard = Shard::new(1, 2).unwrap();
    let tiles = shard.tiles(&spec);
    assert_eq!(tiles.len(), 64);
    let finished = std::sync::Mutex::new(Vec::new());
    let on_tile = |cells: &[(usize, damper_explorer::study::objective::Evaluation)]| {
        let followed = cells.iter().filter(|(_, e)| e.search == Search::Followed);
        finished
            .lock()
            .unwrap()
            .push((cells.len(), followed.count()));
    };
    let resume = map::Resume {
        from: None,
        on_tile: &on_tile,
    };
    let (part, _) = map::compute_resuming(&spec, shard, &Control::default(), &mut |_| {}, &resume);
    assert!(part.is_complete());
    // each tile's other cells followed from its first
    assert_eq!(*finished.lock().unwrap(), vec![(4, 3); 64]);
    for k in (0..spec.cells()).filter(|&k| shard.holds(&spec, k)) {
        assert_eq!(part.cells[k], whole.cells[k], "cell {k}");
    }
    let mut cut = part.clone();
    for &k in spec.tile_cells(tiles[1])[1..]
        .iter()
        .chain(&spec.tile_cells(tiles[2]))
    {
        cut.cells[k] = None;
    }
    let control = Control::default();
    let resume = map::Resume {
        from: Some(&cut),
        on_tile: &|_| {},
    };
    let (resumed, _) = map::compute_resuming(&spec, shard, &control, &mut |_| {}, &resume);
    assert_eq!(resumed, part);
    // both unfinished tiles again, all of them (a first cell's peaks are not kept)
    assert_eq!(control.done(), 8, "cells computed again");
}

#[test]
fn a_peak_that_moves_from_the_band_s_end_inside_is_followed_to_the_right_answer() {
    // capped, C = 0.3: below p ≈ 9·10⁴ the discs slip and a1 is largest at the band's lower end
    // (γ = 0.05, a boundary maximum), above it the resonance near γ ≈ 1.1 is the peak: the
    // number and the place of the peaks change along the chain
    let study = peak_a1((0.05, 5.0));
    let mut warm = None;
    let mut seen_end = false;
    let mut seen_inside = false;
    for p in [6.1e4, 7.6e4, 9.5e4, 1.1e5] {
        let params = DamperParams {
            p,
            c: 0.3,
            backbone: Backbone::Capped,
            ..Default::default()
        };
        let (e, w) = study.evaluate_from(&params, warm.as_ref());
        warm = w.or(warm);
        let g = e.gamma.unwrap();
        seen_end |= g == 0.05;
        seen_inside |= g > 0.5;
        let (d, _) = dense(&params, Objective::PeakA1, (0.05, 5.0), 97);
        assert_near_dense(&format!("p = {p}"), e.value.unwrap(), d);
    }
    assert!(
        seen_end && seen_inside,
        "the chain crosses from the end to the inside"
    );
}

#[test]
fn in_a_jump_region_the_band_is_traced_and_flagged() {
    // a heavy ring in viscous oil: three states for γ ≈ 0.39–0.82; the upper branch's peak
    let study = peak_a1((0.3, 1.2));
    let mut warm = None;
    for c in [900.0, 1000.0] {
        let params = DamperParams {
            i3: 1.0,
            c,
            ..Default::default()
        };
        let (e, w) = study.evaluate_from(&params, warm.as_ref());
        warm = w.or(warm);
        assert!(e.flags.contains(Flags::JUMP), "C = {c}: {e:?}");
        assert_ne!(e.search, Search::Followed, "C = {c}");
        let (d, most) = dense(&params, Objective::PeakA1, (0.3, 1.2), 181);
        assert_eq!(most, 3);
        let v = e.value.unwrap();
        // the climb may follow the upper branch past where a sweep's continuation (traced at
        // three harmonics) turns back: such a state is a steady state all the same, but not
        // one the damper is known to settle to, and it says so
        if v > d * 1.005 {
            assert!(
                e.flags.contains(Flags::UNSTABLE) || e.flags.contains(Flags::STABILITY_UNKNOWN),
                "C = {c}: {e:?} above {d}"
            );
        } else {
            assert_near_dense(&format!("C = {c}"), v, d);
        }
    }
}

#[test]
fn an_optimum_over_pressure_of_a_band_figure_equals_a_dense_scan() {
    // the capped backbone's pressure that minimises peak a1 over γ ∈ [0.3, 3] with thin oil: the scan's
    // chains follow the peaks, Brent's evaluations start from the nearest scan point's
    let base = DamperParams {
        backbone: Backbone::Capped,
        c: 0.3,
        ..Default::default()
    };
    let band = (0.3, 3.0);
    let study = peak_a1(band);
    let spec = OptimizeSpec::new(Key::P, (1e5, 2e5), None, 17, study, base).unwrap();
    let o = optimize(&spec).unwrap();
    let best = &o.optima[0];
    assert!(best.at_bound.is_none(), "{best:?}");
    let at = |p: f64| {
        let params = DamperParams { p, ..base };
        dense(&params, Objective::PeakA1, band, 241).0
    };
    // the optimum's value against the dense sweep there, and no better pressure nearby
    assert_near_dense("the optimum", best.value(), at(best.x));
    for s in [0.9, 1.1] {
        assert!(
            at(best.x * s) >= at(best.x) * (1.0 - 1e-3),
            "p = {} is better than the optimum {}",
            best.x * s,
            best.x
        );
    }
}

#[test]
fn the_capped_torque_ratio_is_not_followed_past_a_new_stretch_of_slip() {
    // its largest value is a plateau at 1 wherever the discs slip: following p = 8.9·10⁴'s
    // plateau to p = 10⁵ found 0.956, where a trace of the band finds slip (1) near γ = 0.32
    let base = DamperParams {
        backbone: Backbone::Capped,
        ..Default::default()
    };
    let study = Study::new(Objective::PeakTorqueRatio, Band::default(), mhb()).unwrap();
    let near = base.with(Key::P, 8.9125e4).unwrap();
    let (_, warm) = study.evaluate_from(&near, None);
    let at = base.with(Key::P, 1e5).unwrap();
    let (e, _) = study.evaluate_from(&at, warm.as_ref());
    let (dense, _) = dense(&at, Objective::PeakTorqueRatio, (0.05, 5.0), 400);
    assert_eq!(dense, 1.0, "the band slips somewhere");
    assert_eq!(e.value, Some(1.0), "{e:?}");
}

/// With the cap, a1 can rise steeply to the band's lower end where the first harmonic (which
/// outlines the band for the follower) stays flat: at p = 8.55·10⁴ N/m², C = 0.545 N m s,
/// multi-harmonic balance gives a1 = 2.47 at γ = 0.05 and the first harmonic 0.074. Followed
/// along p from a design whose peak is interior (p = 1.18·10⁵, peak 0.11 at γ ≈ 1.4), the
/// answer was that interior peak, 0.167, without a flag; a dense sweep of the band says 2.47.
#[test]
fn a_figure_that_rises_to_the_band_s_end_is_found_when_followed_from_one_that_does_not() {
    let study = peak_a1((0.05, 5.0));
    let at = |p: f64| DamperParams {
        backbone: Backbone::Capped,
        p,
        c: 0.5454545454545454,
        ..Default::default()
    };
    let mut warm = None;
    let mut last = None;
    for p in [118181.81818181818, 101818.18181818181, 85454.54545454546] {
        let (e, w) = study.evaluate_from(&at(p), warm.as_ref());
        warm = w.or(warm);
        last = Some(e);
    }
    let e = last.unwrap();
    let (best, _) = dense(&at(85454.54545454546), Objective::PeakA1, (0.05, 5.0), 60);
    let value = e.value.expect("an answer");
    assert!(
        (value - best).abs() <= 0.01 * best,
        "followed {value} at γ = {:?} ({:?}), the dense sweep {best}",
        e.gamma,
        e.flags
    );
}

/// Where the discs pass from slip to stick (capped, p = 8.2·10⁴ N/m², C = 0.40 N m s) a1 is
/// largest at the band's lower end, γ = 0.05, in a motion that needs most of the harmonics
/// allowed: a band's trace to a looser tolerance misses it (it gave the interior peak, 0.239),
/// so the study traces the band again to the tolerance and finds it. Against the simulation
/// at that γ, computed independently.
#[test]
fn a_stick_slip_rise_to_the_band_s_end_is_found_and_agrees_with_the_simulation() {
    use damper_explorer::model::time_domain::{SimOptions, simulate};
    let params = DamperParams {
        p: 82_022.541_411_026_09,
        c: 0.403_788_097_246_609_36,
        backbone: Backbone::Capped,
        ..Default::default()
    };
    let e = peak_a1((0.05, 5.0)).evaluate(&params);
    let (value, gamma) = (e.value.unwrap(), e.gamma.unwrap());
    assert_eq!(gamma, 0.05, "{e:?}");
    let sim = simulate(&params, 0.05, &SimOptions::default(), &Control::default()).unwrap();
    assert!(sim.converged, "{sim:?}");
    let gap = value / sim.a1 - 1.0;
    assert!(
        gap.abs() < 0.01,
        "peak a1 {value} at γ = {gamma} against the simulation's {} ({:+.2} %)",
        sim.a1,
        100.0 * gap
    );
}

/// The largest simulated a1 (from rest, the reference) over a dense log grid of [lo, hi].
fn dense_simulated(params: &DamperParams, (lo, hi): (f64, f64), n: usize) -> (f64, f64) {
    use damper_explorer::model::time_domain::{SimOptions, simulate};
    let grid = GammaGrid::new(lo, hi, n, true).unwrap();
    (0..n)
        .map(|i| {
            let g = grid.value(i);
            let r = simulate(params, g, &SimOptions::default(), &Control::default()).unwrap();
            assert!(r.converged, "γ = {g}: {r:?}");
            (r.a1, g)
        })
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

/// With the cap at p = 8.2·10⁴ N/m² the discs stick and slip near γ = 0.05 in a way 81
/// harmonics do not resolve (a dense multi-harmonic sweep has no answer there), and a1 rises
/// to the band's end: the answer is the simulation's there, flagged so, not a partial one read
/// off wherever the balance happened to converge (it gave 3.0 and 4.2 in neighbouring cells
/// of a column whose simulated values lie between 4.42 and 4.37). Against a dense simulated
/// scan of the band's low end, computed independently; traced and followed alike.
#[test]
fn where_the_balance_cannot_resolve_the_band_s_best_the_simulation_gives_it() {
    let band = (0.05, 5.0);
    let study = peak_a1(band);
    let at = |c: f64| DamperParams {
        p: 8.203e4,
        c,
        backbone: Backbone::Capped,
        ..Default::default()
    };
    // the premise: the balance alone has no answer at the band's low end
    let solver = solver_for(&at(0.7318), &mhb()).unwrap();
    let low = solver.sweep(&GammaGrid::new(0.05, 0.06, 6, true).unwrap());
    assert!(
        low.iter().any(|p| p.solutions.is_empty()),
        "the balance resolves γ 0.05–0.06 here: the test no longer tests the fallback"
    );
    let mut warm = None;
    for (n, c) in [0.7318, 0.7885, 0.85].into_iter().enumerate() {
        let params = at(c);
        let (e, w) = study.evaluate_from(&params, warm.as_ref());
        assert_eq!(
            e.search,
            if n == 0 {
                Search::Scanned
            } else {
                Search::Followed
            },
            "C = {c}: {e:?}"
        );
        warm = w.or(warm);
        let (sim, sim_gamma) = dense_simulated(&params, (0.05, 0.08), 12);
        let value = e.value.unwrap();
        let gap = value / sim - 1.0;
        assert!(
            gap.abs() < 2e-3,
            "C = {c}: {value} at γ = {:?} against the simulated scan's {sim} at {sim_gamma} \
             ({:+.3} %)",
            e.gamma,
            100.0 * gap
        );
        assert!(e.flags.contains(Flags::SIMULATED), "C = {c}: {e:?}");
        assert!(!e.flags.contains(Flags::PARTIAL), "C = {c}: {e:?}");
        assert!(!e.flags.doubtful(), "C = {c}: {e:?}");
        let why = e.why.unwrap();
        assert!(why.contains("by the simulation"), "C = {c}: {why}");
        assert!(why.contains("multi-harmonic balance"), "C = {c}: {why}");
    }
}

#[test]
fn every_cell_of_the_balance_says_how_sure_it_is_across_the_slip_stick_passage() {
    // capped, p = 8.2·10⁴ and 8.8·10⁴ N/m², C 0.4–0.5: where the discs pass from slip to stick
    // the motion solved with fewer harmonics does not converge. Each cell is either the
    // simulation's (where Newton fails on the way to the tolerance: the column at 8.8·10⁴)
    // or the balance's with its gap to a simulation from rest, which a simulation here must
    // confirm
    let base = DamperParams {
        backbone: Backbone::Capped,
        ..DamperParams::default()
    };
    let x = MapAxis::new(
        Key::P,
        82022.54141102609,
        88346.89406280137,
        2,
        false,
        &base,
    )
    .unwrap();
    let y = MapAxis::new(Key::C, 0.4, 0.5, 4, false, &base).unwrap();
    let spec = MapSpec::new(x, y, peak_a1((0.05, 5.0)), base).unwrap();
    let result = whole_map(&spec);
    let mut balance = 0;
    for (k, cell) in result.cells.iter().enumerate() {
        let cell = cell.expect("every cell computed");
        let (i, j) = (k % 2, k / 2);
        let p = base
            .with(Key::P, spec.x.value(i))
            .unwrap()
            .with(Key::C, spec.y.value(j))
            .unwrap();
        let never = Control::default();
        let sim = simulate(&p, cell.gamma.unwrap(), &SimOptions::default(), &never).unwrap();
        assert!(sim.converged);
        let gap = (cell.value.unwrap() - sim.a1).abs() / sim.a1;
        if cell.flags.contains(Flags::SIMULATED) {
            // the band's shorter run and this one settle on the same motion
            assert!(gap < 2e-3, "cell {k}: {cell:?} against {}", sim.a1);
            continue;
        }
        balance += 1;
        let estimate = cell
            .error_estimate
            .unwrap_or_else(|| panic!("cell {k} has no error estimate: {cell:?}"));
        assert!(
            gap <= 1.05 * estimate + 1e-6,
            "cell {k}: a1 {} against the simulation's {}: gap {gap:.2e}, estimate {estimate:.2e}",
            cell.value.unwrap(),
            sim.a1
        );
    }
    assert!(balance >= 3, "{balance} cells by the balance");
}
