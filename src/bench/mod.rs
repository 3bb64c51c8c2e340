//! The standard workloads behind `damper-explorer bench` (criterion runs the same ones).
//!
//! `damper-explorer bench` runs them and prints each median; `--only NAME` runs those whose name
//! contains NAME, and `--json` gives one `{"median_s": …, "runs": …}` for each workload by name:
//! `closed_form_sweep_2000`, `time_domain_point`, `time_domain_sweep_50`, `hb_continuation`,
//! `runup_50s`, `signal_frame_1600x1000`, `engine_sweep_500`, `mhb_continuation`,
//! `map_closed_form_256`, `map_closed_form_256_gpu`, `map_mhb_32`, `tolerance_1024`,
//! `optimize_pressure_capped`, `optimize_pressure_capped_mhb`,
//! `optimize_pressure_capped_mhb_limited`, `render_frame_1600x1000`, `ui_frame_1600x1000`,
//! `ui_frame_1600x1000_egui_wgpu`, `ui_frame_design_1600x1000`,
//! `ui_frame_design_mapping_1600x1000` (a workload of more than 5 s is timed three times). The
//! render and UI frames and the GPU map need a GPU adapter and say `{"skipped": why}` without
//! one. `cargo bench` runs the same workloads under criterion.
//!
//! # What was measured
//!
//! One whole run of `bench` on the project's 2-core machine, Mesa llvmpipe as the GPU,
//! 2026-12-24 20:44 UTC, load about 1.8 from the bench itself (median; target). The README's
//! table is this run, but for its two rows of the window under Xvfb (2026-12-23). Since then
//! `map_mhb_32` has become faster by an eighth: 7.8–8.0 s against 8.9–9.3 s for the build of
//! this run (33380c8), two interleaved pairs on 2026-12-25 at 00:25 (load about 1.7). The machine's
//! speed moves by a third from hour to hour: compare builds only within one run, interleaved,
//! or by instruction counts (callgrind).
//!
//! - `closed_form_sweep_2000` (2000 γ, every root, a1 and a2): 51 µs; 100 µs.
//! - `hb_continuation` (housing + capped, 500 γ): 1.3 ms; 5 ms.
//! - `time_domain_point` (γ = 0.9 from rest to 10⁻⁶): 1.7 ms; 5 ms.
//! - `time_domain_sweep_50` (50 γ, both cores): 80 ms; 0.5 s.
//! - `runup_50s` (the engine preset run up from 1 000 to 6 000 rpm at 100 rpm/s in order 2,
//!   from the steady state, order-tracked): 0.27 s; 2 s.
//! - `mhb_continuation` (paper's data, 500 γ over 0.05–5, H per point and its error estimate,
//!   both cores): 52 ms; 100 ms.
//! - `engine_sweep_500` (the engine preset under orders 2, 4, 6 and 8 at once, 500 speeds from
//!   1 000 to 6 000 rpm, each order alone and the linear estimate beside, both cores): 0.73 s;
//!   1 s.
//! - `render_frame_1600x1000` (4 × 2000 points, loop, schematic, offscreen): 9.7 ms; 16 ms.
//! - `signal_frame_1600x1000` (the `runup_50s` signal, 375 000 samples, reduced on the GPU and
//!   drawn every frame, the time axis alternating so no frame reuses a reduction): 13 ms; 16 ms.
//! - `ui_frame_1600x1000` (slider drag: the multi-harmonic solve inside the frame, the UI,
//!   egui's tessellation, our pipelines): 89 ms; 16 ms. `ui_frame_1600x1000_egui_wgpu` (the same
//!   with egui's triangles drawn by egui-wgpu): 77 ms; no target. In later runs minutes apart
//!   the same frames gave 67–80 and 75–92 ms: seven runs of a frame dominated by a solve vary
//!   that much here.
//! - `ui_frame_design_1600x1000` (the Design view, p dragged, no map computing): 65 ms; 16 ms.
//! - `ui_frame_design_mapping_1600x1000` (M0 dragged: the map restarts beside every frame):
//!   83 ms; 16 ms.
//! - `map_closed_form_256` (peak a1 over γ ∈ [0.05, 5] on 256 × 256 p × C, both cores): 0.30 s;
//!   0.5 s. `map_closed_form_256_gpu` (the same with `--gpu`): 0.16 s; no target.
//! - `optimize_pressure_capped` (work-discs over p at γ = 0.3, capped, hb): 0.41 ms; 100 ms.
//!   `optimize_pressure_capped_mhb` (the same by multi-harmonic balance, the default): 27 ms;
//!   100 ms. `optimize_pressure_capped_mhb_limited` (subject to `peak-a1<=1.5`, the optimum on
//!   the limit's edge by bisection): 84 ms; no target.
//! - `map_mhb_32` (peak a1 over γ ∈ [0.05, 5] on 32 × 32 p ∈ [2·10⁴, 2·10⁵] × C ∈ [0.3, 3] log,
//!   capped, mhb, both cores): 8.3 s; 10 s.
//! - `tolerance_1024` (peak a1 over γ ∈ [0.05, 5] for 1 024 Sobol' samples of μ ±25 % uniform,
//!   p ±5 % normal, h1 and h2 ±2 % uniform, C ±15 % uniform, capped, the default solver, both
//!   cores): 13.0 s; 20 s.
//!
//! The offscreen explorer of the UI frames is synchronous, so they time the drag's solve; the
//! window solves on its worker and spends 0.7 ms of work a frame (`--frame-stats`, README). Our
//! pipeline draws egui's triangles because egui-wgpu's fragment shader runs its unused
//! manual-filtering branch under a mask on every pixel of llvmpipe: 51 against 61 ms on
//! 2026-12-23; in this run 89 against 77 ms, within the spread of frames dominated by a solve
//! (minutes later 67–68 against 75–92 ms). The headless
//! frame gives egui the window's texture limit (8192); with egui's default (2048) both frames are
//! 1.5 ms faster.
//!
//! # Where the dear workloads spend their time
//!
//! - `mhb_continuation`: Hill's eigenvalues about a quarter and the friction torque's quadrature
//!   a sixth of 105 ms of CPU; the 24 points whose Hill basis exceeds 8 harmonics (γ below about
//!   0.2) most of the eigenvalues' share, as that cost is the cube of the basis. A half-wave
//!   symmetric motion is played over half the period and mirrored, and the ring's free turning
//!   (Floquet exponents ±ikω) is split off Hill's matrices before the eigenvalues.
//! - `map_mhb_32`: on one thread 16.1–18.0 CPU s (2026-12-25 00:22, load 1.7 beside it; the
//!   build at 33380c8, before the rules of b544625, 19.1–20.0 s between them), half of it in the
//!   columns where the discs pass from slip to stick (p = 6–9·10⁴ N/m²), whose points near
//!   γ = 0.05 need 50–81 harmonics. Each of the map's 128 tiles of 8 traces its band once (to
//!   ten times the tolerance; its maxima and ends then to the tolerance) and follows the peaks
//!   through the others. The slowest cells, 0.26–0.30 s (0.90–1.01 s before), are tiles' first
//!   cells at p = 7.1–8.8·10⁴ N/m²: mostly their coarse trace (0.13–0.25 s, where a sweep's
//!   predicted start failing at its own H used to climb H four times before the neighbour's
//!   solution converged at once); at their maxima or ends near γ = 0.05, where Newton fails on
//!   the way up in H, the simulation gives the value (the way up to 81 harmonics took
//!   0.2–0.6 s).
//! - `tolerance_1024`: each sample starts from the motion of a short simulation from rest
//!   (2–5 ms) projected on the nominal's harmonics; Newton from the nominal's own solution failed
//!   for 106 of 128 samples, which lie far from it (a1 at the band's low end from 8 to 62 against
//!   the nominal 30). The 95th percentile of 1 024 samples is within 0.12 % of 8 192's.
//!
//! # Tried and dropped
//!
//! - `map_mhb_32`: tiles of 16 (17 CPU s where tiles of 4 took 20, in the build of 2026-12-24 morning; but a 16 × 16 map then no
//!   longer shares out over shards); a trace with fixed H (9 or 15: more traces failed and were
//!   redone); a looser stick rule (a dear cell lost its value); a tolerance study's simulation
//!   start for every followed peak (7 % slower: a map's neighbour is near); stopping a Newton
//!   whose linear rate predicts no convergence in its budget (replayed on 21 000 Newton
//!   histories it would have stopped 330–2 100 that converged late); the trace's fine solves
//!   without the second start from few harmonics at all (13 of 128 tolerance samples farther
//!   from the simulation); a harmonic ladder stopped where the first harmonic's change, carried
//!   to 81 harmonics as H⁻¹, would still fail its check twice over (curves lost points that
//!   settle later, e.g. p = 8·10⁴ N/m² capped at γ = 0.09 and 0.05); an AFT with the rotations in
//!   two chains and the slopes' sum in vector lanes (2.5 %, within the noise); the trace's fine
//!   solves given up after three failures of Newton, or two, not one (cells still 0.66 s, or
//!   0.52 s in a slow hour); a point's other starts first without that limit and without the
//!   climb's stop where only the most harmonics fail (a changed trace then climbed toward such
//!   a "wall" for 3.6 s).
//! - `tolerance_1024`: continuation in the parameters from the nominal design (2.8 times slower,
//!   Newton at 81 harmonics failing a sixteenth of the way); chains of samples sorted by μp, each
//!   from the one before (1.4 times faster, but a sample's answer then depends on its
//!   neighbours).

pub mod scene;

use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

use crate::model::closed_form::ClosedForm;
use crate::model::grid::{CurveSpec, GammaGrid, Solver};
use crate::model::harmonic;
use crate::model::solver::{SolverSpec, solve_curve};
use crate::model::time_domain::{self, SimOptions};
use crate::model::{Backbone, Coupling, DamperParams, Key, ModelError};
use crate::numerics::control::Control;
use crate::study::map::{self, MapAxis, MapSpec, Outcome, Shard};
use crate::study::objective::{Band, Objective, Study};
use crate::study::optimize::{self, DEFAULT_SCAN, OptimizeSpec};

/// A named workload: one call does the whole job once.
pub struct Workload {
    pub name: &'static str,
    pub run: Box<dyn FnMut() -> Result<(), String>>,
}

fn model<T>(r: Result<T, ModelError>) -> Result<T, String> {
    r.map_err(|e| e.to_string())
}

/// The closed form along a grid: every root's (a1, a2) at each γ, in parallel chunks whose
/// points each start Newton from the previous γ's roots.
pub fn closed_form_sweep(cf: &ClosedForm, grid: &GammaGrid, out: &mut Vec<AmplitudeSet>) {
    out.clear();
    out.resize(grid.n, AmplitudeSet::default());
    let d = *cf.derived();
    // one chunk per thread: each chunk's first point starts cold
    let chunk_len = grid.n.div_ceil(rayon::current_num_threads()).max(1);
    out.par_chunks_mut(chunk_len)
        .enumerate()
        .for_each(|(k, chunk)| {
            let gammas = (0..chunk.len()).map(|j| grid.value(k * chunk_len + j));
            for (slot, (_, q, roots)) in chunk.iter_mut().zip(cf.roots_along(gammas)) {
                let sw = q.w.sqrt();
                slot.len = roots.len;
                for (r, &x) in slot.a.iter_mut().zip(roots.as_slice()) {
                    *r = [x * x / d.phi_st, x / sw / d.phi_st];
                }
            }
        });
}

/// Up to three (a1, a2) pairs.
#[derive(Clone, Copy, Debug, Default)]
pub struct AmplitudeSet {
    pub a: [[f64; 2]; 3],
    pub len: usize,
}

pub fn workloads() -> Result<Vec<Workload>, ModelError> {
    let paper = DamperParams::default();
    let cf = ClosedForm::new(&paper)?;
    let grid = GammaGrid::new(0.05, 5.0, 2000, false)?;
    let mut buf = Vec::with_capacity(grid.n);
    let hb = harmonic::Hb::new(&DamperParams {
        coupling: Coupling::Housing,
        backbone: Backbone::Capped,
        ..paper
    })?;
    let hb_grid = GammaGrid::new(0.05, 5.0, 500, false)?;
    Ok(vec![
        Workload {
            name: "closed_form_sweep_2000",
            run: Box::new(move || {
                closed_form_sweep(&cf, &grid, &mut buf);
                black_box(&buf);
                Ok(())
            }),
        },
        Workload {
            name: "time_domain_point",
            run: Box::new(move || {
                let opts = SimOptions::default();
                black_box(model(time_domain::simulate(
                    &paper,
                    0.9,
                    &opts,
                    &Control::default(),
                ))?);
                Ok(())
            }),
        },
        Workload {
            name: "time_domain_sweep_50",
            run: Box::new(move || {
                let gammas = model(GammaGrid::new(0.05, 5.0, 50, false))?.values();
                let opts = SimOptions::default();
                black_box(model(time_domain::sweep(
                    &paper,
                    &gammas,
                    &opts,
                    &Control::default(),
                ))?);
                Ok(())
            }),
        },
        Workload {
            name: "hb_continuation",
            run: Box::new(move || {
                black_box(model(harmonic::sweep(&hb, &hb_grid))?);
                Ok(())
            }),
        },
        runup_workload()?,
        engine_sweep_workload()?,
        mhb_workload()?,
        map_workload()?,
        map_mhb_workload()?,
        tolerance_workload()?,
        optimize_workload()?,
        optimize_mhb_workload()?,
        optimize_limited_workload()?,
    ])
}

/// A 50 s run-up of the engine preset from 1 000 to 6 000 rpm at 100 rpm/s in order 2 (through
/// its resonance at about 2 970 rpm), from the steady state at 1 000 rpm, order-tracked.
fn runup_workload() -> Result<Workload, ModelError> {
    use crate::model::time_domain::runup::{RunUpSpec, run_up};
    let engine = crate::study::sweep::preset("engine")?.base(&DamperParams::default())?;
    let spec = RunUpSpec::new(1_000.0, 6_000.0, 100.0, 2.0);
    Ok(Workload {
        name: "runup_50s",
        run: Box::new(move || {
            let mut rows = 0usize;
            let s = model(run_up(&engine, &spec, &Control::default(), |_| {
                rows += 1;
                std::ops::ControlFlow::Continue(())
            }))?;
            black_box((s, rows));
            Ok(())
        }),
    })
}

/// The run-up of `runup_50s` (about 375 000 samples of its twist) drawn as a time signal at
/// 1600×1000 offscreen: every frame reduces every sample to its column's min and max on the GPU
/// and draws them (the time axis alternates between the whole run and its second half, so no
/// frame reuses the last one's reduction), waiting for the GPU.
pub fn signal_frame_workload() -> Result<Workload, String> {
    use crate::model::time_domain::runup::{RunUpSpec, run_up_traced};
    use crate::render::{
        Axis, Frame, OffscreenRenderer, PixelRect, Plot, PlotArea, PlotTransform, Rgba,
        SignalBuilder, SignalPlot, View, ViewContent,
    };
    let engine = model(crate::study::sweep::preset("engine"))?;
    let engine = model(engine.base(&DamperParams::default()))?;
    let spec = RunUpSpec::new(1_000.0, 6_000.0, 100.0, 2.0);
    let mut b = SignalBuilder::new((spec.revolutions() * spec.samples_per_rev as f64) as usize);
    let cancel = Control::default();
    let go_on = |_: &_| std::ops::ControlFlow::Continue(());
    model(run_up_traced(&engine, &spec, &cancel, go_on, |s| {
        b.push(s.time, s.phi1)
    }))?;
    let signal = std::sync::Arc::new(b.finish());
    let (t0, t1) = signal.time_range().ok_or("the run traced no samples")?;
    let gpu = crate::render::Gpu::new().map_err(|e| e.to_string())?;
    let mut renderer =
        OffscreenRenderer::new(&gpu, wgpu::TextureFormat::Rgba8Unorm).map_err(|e| e.to_string())?;
    let (w, h) = (1600u32, 1000u32);
    let area = PlotArea::new(60.0, 20.0, f64::from(w) - 80.0, f64::from(h) - 70.0);
    let frame_of = |from: f64| Frame {
        background: Rgba::BLACK,
        views: vec![View {
            rect: PixelRect::new(0, 0, w, h),
            content: ViewContent::Signal(SignalPlot {
                plot: Plot::new(PlotTransform::new(
                    Axis::linear(from, t1),
                    Axis::linear(-0.5, 0.5),
                    area,
                )),
                signal: signal.clone(),
                color: Rgba::WHITE,
            }),
        }],
    };
    let frames = [frame_of(t0), frame_of(0.5 * (t0 + t1))];
    let mut tick = 0usize;
    Ok(Workload {
        name: "signal_frame_1600x1000",
        run: Box::new(move || {
            tick += 1;
            renderer
                .render_only(&gpu, &frames[tick % 2], w, h)
                .map_err(|e| e.to_string())
        }),
    })
}

/// The engine preset under four orders at once (the illustrative four-cylinder's 2, 4 and 6
/// with order 8 added at 4 N m), 500 speeds from 1 000 to 6 000 rpm by multi-harmonic balance,
/// each with every order alone and the linear estimate beside it.
fn engine_sweep_workload() -> Result<Workload, ModelError> {
    use crate::model::engine::{EngineOrder, Orders};
    use crate::model::engine_steady::{EngineSteady, Speeds};
    let engine = crate::study::sweep::preset("engine")?
        .base(&DamperParams::default())?
        .with(crate::model::Key::M0, 100.0)?;
    let order =
        |order: f64, torque: f64, phase: f64| EngineOrder::constant(order, torque / 100.0, phase);
    let orders = Orders::new(&[
        order(2.0, 100.0, 0.0),
        order(4.0, 35.0, 0.6),
        order(6.0, 12.0, 1.3),
        order(8.0, 4.0, 2.0),
    ])?;
    let solver = EngineSteady::new(&engine, &orders, Default::default())?;
    let speeds = Speeds::new(1_000.0, 6_000.0, 500)?;
    Ok(Workload {
        name: "engine_sweep_500",
        run: Box::new(move || {
            black_box(model(solver.sweep(&speeds))?);
            Ok(())
        }),
    })
}

/// The explorer's multi-harmonic curve of the paper's data: 500 γ over [0.05, 5], H chosen per
/// point to the default tolerance, Hill stability, the chunks on every core.
fn mhb_workload() -> Result<Workload, ModelError> {
    let spec = CurveSpec {
        label: "paper".into(),
        params: DamperParams::default(),
    };
    let grid = GammaGrid::new(0.05, 5.0, 500, false)?;
    let solver = SolverSpec {
        kind: Some(Solver::MultiHarmonic),
        ..SolverSpec::default()
    };
    Ok(Workload {
        name: "mhb_continuation",
        run: Box::new(move || {
            black_box(model(solve_curve(&spec, &grid, &solver))?);
            Ok(())
        }),
    })
}

fn closed_form() -> SolverSpec {
    SolverSpec::from(Some(Solver::ClosedForm))
}

/// peak a1 over γ ∈ [0.05, 5] on 256 × 256 cells of p ∈ [1e4, 1e6] × C ∈ [0.1, 10], both log,
/// the paper's data otherwise, the closed form, on every core.
fn map_workload() -> Result<Workload, ModelError> {
    let base = DamperParams::default();
    let x = MapAxis::new(Key::P, 1e4, 1e6, 256, true, &base)?;
    let y = MapAxis::new(Key::C, 0.1, 10.0, 256, true, &base)?;
    let study = Study::new(Objective::PeakA1, Band::default(), closed_form())?;
    Ok(map_run(
        "map_closed_form_256",
        MapSpec::new(x, y, study, base)?,
    ))
}

/// The same map with the band scan on the GPU (`gpu_map`). `Err` says why it cannot run here.
pub fn map_gpu_workload() -> Result<Workload, String> {
    let gpu = crate::study::gpu_map::GpuMaps::new()?;
    let base = DamperParams::default();
    let spec = (|| {
        let x = MapAxis::new(Key::P, 1e4, 1e6, 256, true, &base)?;
        let y = MapAxis::new(Key::C, 0.1, 10.0, 256, true, &base)?;
        let study = Study::new(Objective::PeakA1, Band::default(), closed_form())?;
        MapSpec::new(x, y, study, base)
    })()
    .map_err(|e| e.to_string())?;
    Ok(Workload {
        name: "map_closed_form_256_gpu",
        run: Box::new(move || {
            let control = Control::default();
            let (r, outcome, _) = gpu.compute(&spec, Shard::WHOLE, &control, &mut |_| {})?;
            if outcome != Outcome::Complete || r.computed() != spec.cells() {
                return Err("the map did not complete".into());
            }
            black_box(r);
            Ok(())
        }),
    })
}

/// `map --backbone capped --objective peak-a1 --x p=2e4:2e5:32 --y c=0.3:3:32 --log-x --log-y`:
/// peak a1 over γ ∈ [0.05, 5] on 32 × 32 cells of p ∈ [2e4, 2e5] × C ∈ [0.3, 3], both log, the
/// capped backbone, the paper's data otherwise, multi-harmonic balance at its default tolerance,
/// the peaks followed from cell to cell, on every core.
fn map_mhb_workload() -> Result<Workload, ModelError> {
    let base = DamperParams {
        backbone: Backbone::Capped,
        ..DamperParams::default()
    };
    let x = MapAxis::new(Key::P, 2e4, 2e5, 32, true, &base)?;
    let y = MapAxis::new(Key::C, 0.3, 3.0, 32, true, &base)?;
    let mhb = SolverSpec::from(Some(Solver::MultiHarmonic));
    let study = Study::new(Objective::PeakA1, Band::default(), mhb)?;
    Ok(map_run("map_mhb_32", MapSpec::new(x, y, study, base)?))
}

/// `tolerance --backbone capped --objective peak-a1 --spread mu=uniform:25% --spread
/// p=normal:5% --spread h1=uniform:2% --spread h2=uniform:2% --spread c=uniform:15%
/// --samples 1024`: the band's peak of a1 for 1 024 designs by multi-harmonic balance, on
/// every core.
fn tolerance_workload() -> Result<Workload, ModelError> {
    use crate::study::tolerance::{self, Sampling, Spread, ToleranceSpec};
    let base = DamperParams {
        backbone: Backbone::Capped,
        ..DamperParams::default()
    };
    let spreads = Spread::parse_all(&[
        "mu=uniform:25%",
        "p=normal:5%",
        "h1=uniform:2%",
        "h2=uniform:2%",
        "c=uniform:15%",
    ])?;
    let study = Study::new(Objective::PeakA1, Band::default(), SolverSpec::default())?;
    let spec = ToleranceSpec::new(
        base,
        spreads,
        vec![study],
        Vec::new(),
        1024,
        Sampling::Sobol,
        tolerance::DEFAULT_SEED,
        false,
    )?;
    Ok(Workload {
        name: "tolerance_1024",
        run: Box::new(move || {
            let never = Control::default();
            let r = tolerance::compute(&spec, Shard::WHOLE, &never, &mut |_| {})
                .ok_or("the study did not complete")?;
            black_box(r);
            Ok(())
        }),
    })
}

/// A workload that computes the whole map on every core.
fn map_run(name: &'static str, spec: MapSpec) -> Workload {
    Workload {
        name,
        run: Box::new(move || {
            let control = Control::default();
            let (r, outcome) = map::compute(&spec, Shard::WHOLE, &control, &mut |_| {});
            if outcome != Outcome::Complete || r.computed() != spec.cells() {
                return Err("the map did not complete".into());
            }
            black_box(r);
            Ok(())
        }),
    }
}

/// `optimize_pressure_capped` by multi-harmonic balance.
fn optimize_mhb_workload() -> Result<Workload, ModelError> {
    optimize_by("optimize_pressure_capped_mhb", Solver::MultiHarmonic, &[])
}

/// The same subject to a1 ≤ 1.5 at that γ: the optimum on the limit's edge, by bisection.
fn optimize_limited_workload() -> Result<Workload, ModelError> {
    optimize_by(
        "optimize_pressure_capped_mhb_limited",
        Solver::MultiHarmonic,
        &["peak-a1<=1.5"],
    )
}

fn optimize_workload() -> Result<Workload, ModelError> {
    optimize_by("optimize_pressure_capped", Solver::HarmonicBalance, &[])
}

/// work-discs over p ∈ [1e4, 1e6] at γ = 0.3, capped, the paper's data otherwise, subject to
/// `limits`.
fn optimize_by(
    name: &'static str,
    solver: Solver,
    limits: &[&str],
) -> Result<Workload, ModelError> {
    let base = DamperParams {
        backbone: Backbone::Capped,
        ..DamperParams::default()
    };
    let study = Study::new(Objective::WorkDiscs, Band::At(0.3), Some(solver).into())?
        .with_limits(crate::study::limits::Limits::parse(limits)?)?;
    let spec = OptimizeSpec::new(Key::P, (1e4, 1e6), None, DEFAULT_SCAN, study, base)?;
    Ok(Workload {
        name,
        run: Box::new(move || {
            black_box(model(optimize::optimize(&spec))?);
            Ok(())
        }),
    })
}

/// The offscreen frame of the renderer: four curves of 2000 points, the loop and the schematic.
/// `Err` says why it cannot run here (no adapter).
pub fn render_workload() -> Result<Workload, String> {
    let mut frame = scene::bench_frame(1600, 1000).map_err(|e| e.to_string())?;
    Ok(Workload {
        name: "render_frame_1600x1000",
        run: Box::new(move || frame().map_err(|e| e.to_string())),
    })
}

/// A whole explorer frame at 1600×1000 offscreen while the pressure slider moves: the solve,
/// the UI pass, egui's and our pipelines, waiting for the GPU.
pub fn ui_frame_workload() -> Result<Workload, String> {
    ui_frame(true)
}

/// The same frame with every egui triangle left to egui-wgpu's pipeline (see `app::mesh`).
pub fn ui_frame_egui_wgpu_workload() -> Result<Workload, String> {
    ui_frame(false)
}

fn ui_frame(own_meshes: bool) -> Result<Workload, String> {
    use crate::app::headless::{Rendering, Window};
    use crate::app::state::AppState;
    let gpu = crate::render::Gpu::new().map_err(|e| e.to_string())?;
    let mut w = Window::new(&gpu, AppState::default(), 1600, 1000, Rendering::AsWindow)?;
    #[cfg(feature = "own-ui-meshes")]
    if !own_meshes {
        w.explorer.ui_meshes = None;
    }
    #[cfg(not(feature = "own-ui-meshes"))]
    if own_meshes {
        return Err("built without the own-ui-meshes feature".into());
    }
    w.frame(&gpu)?;
    let mut k = 0u32;
    Ok(Workload {
        name: if own_meshes {
            "ui_frame_1600x1000"
        } else {
            "ui_frame_1600x1000_egui_wgpu"
        },
        run: Box::new(move || {
            k = k.wrapping_add(1);
            // a drag: a new pressure every frame
            w.explorer.state.params.p = 0.6e5 * (1.0 + 1e-3 * f64::from(k % 200));
            w.frame(&gpu)
        }),
    })
}

/// The explorer with the Design view open on its default map (48 × 48 p × C, peak a1 over the
/// band), that map finished.
fn design_window(gpu: &crate::render::Gpu) -> Result<crate::app::headless::Window, String> {
    use crate::app::design::CentralTab;
    use crate::app::headless::{Rendering, Window};
    use crate::app::state::AppState;
    let mut w = Window::new(gpu, AppState::default(), 1600, 1000, Rendering::AsWindow)?;
    w.explorer.design.tab = CentralTab::Design;
    let t = Instant::now();
    loop {
        w.frame(gpu)?;
        let d = &w.explorer.design;
        if d.idle() && d.shown().is_some_and(|s| s.complete) {
            return Ok(w);
        }
        if t.elapsed().as_secs() > 60 {
            return Err("the Design view's map never finished".into());
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// A frame of the Design view with no map computing: a drag of p, one of the map's keys, so
/// the curves are solved again and the current design's marker moves every frame, but the map
/// and its picture stay.
pub fn ui_frame_design_workload() -> Result<Workload, String> {
    design_frames("ui_frame_design_1600x1000", |e, k| {
        e.state.params.p = 0.6e5 * (1.0 + 1e-3 * f64::from(k % 200));
    })
}

/// The same frame while the map computes: a drag of M0, not one of the map's keys, so every
/// frame cancels the map under way and starts it again on the design workers (beside the UI
/// thread, with the sweet spot of p), and draws the latest pass that arrived.
pub fn ui_frame_design_mapping_workload() -> Result<Workload, String> {
    design_frames("ui_frame_design_mapping_1600x1000", |e, k| {
        e.state.params.m0 = 100.0 * (1.0 + 1e-3 * f64::from(k % 200));
    })
}

/// Frames of the Design view, `step(explorer, k)` before the k-th.
fn design_frames(
    name: &'static str,
    step: fn(&mut crate::app::Explorer, u32),
) -> Result<Workload, String> {
    let gpu = crate::render::Gpu::new().map_err(|e| e.to_string())?;
    let mut w = design_window(&gpu)?;
    let mut k = 0u32;
    Ok(Workload {
        name,
        run: Box::new(move || {
            k = k.wrapping_add(1);
            step(&mut w.explorer, k);
            w.frame(&gpu)
        }),
    })
}

/// A workload whose first run takes longer than this many seconds is timed three times.
const LONG_RUN: f64 = 5.0;

/// Median wall time of `f` over repeated runs: at least 7, and about half a second in all (3,
/// the first included, for a workload of more than `LONG_RUN` seconds).
pub fn median_seconds(f: &mut dyn FnMut() -> Result<(), String>) -> Result<(f64, usize), String> {
    let t = Instant::now();
    f()?; // warm-up
    let first = t.elapsed().as_secs_f64();
    let mut times = Vec::new();
    // a workload of many seconds (the multi-harmonic map) warms nothing up: it counts, and
    // three runs make its median
    let runs = if first > LONG_RUN { 3 } else { 7 };
    if first > LONG_RUN {
        times.push(first);
    }
    let start = Instant::now();
    while times.len() < runs || (start.elapsed().as_secs_f64() < 0.5 && times.len() < 100_000) {
        let t = Instant::now();
        f()?;
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok((times[times.len() / 2], times.len()))
}
