//! The standard workloads behind `damper-explorer bench` (criterion runs the same ones).

use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

use crate::model::closed_form::ClosedForm;
use crate::model::grid::{CurveSpec, GammaGrid, Solver};
use crate::model::harmonic;
use crate::model::map::{self, Control, MapAxis, MapSpec, Outcome, Shard};
use crate::model::objective::{Band, Objective, Study};
use crate::model::optimize::{self, DEFAULT_SCAN, OptimizeSpec};
use crate::model::solver::{SolverSpec, solve_curve};
use crate::model::time_domain::{self, SimOptions};
use crate::model::{Backbone, Coupling, DamperParams, Key, ModelError};
use std::sync::atomic::AtomicBool;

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
                    &AtomicBool::new(false),
                ))?);
                Ok(())
            }),
        },
        Workload {
            name: "time_domain_sweep_50",
            run: Box::new(move || {
                let gammas = model(GammaGrid::new(0.05, 5.0, 50, false))?.values();
                let opts = SimOptions::default();
                let none = |_: usize, _: usize| {};
                black_box(model(time_domain::sweep(
                    &paper,
                    &gammas,
                    &opts,
                    &AtomicBool::new(false),
                    &none,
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
        mhb_workload()?,
        map_workload()?,
        map_mhb_workload()?,
        optimize_workload()?,
        optimize_mhb_workload()?,
    ])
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
    let gpu = crate::gpu_map::GpuMaps::new()?;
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
            let (r, outcome, _) =
                gpu.compute(&spec, Shard::WHOLE, &control, &|_, _| {}, &mut |_| {})?;
            if outcome != Outcome::Complete || r.computed() != spec.cells() {
                return Err("the map did not complete".into());
            }
            black_box(r);
            Ok(())
        }),
    })
}

/// `optimize --over p=1e4:1e6 --objective work-discs --at 0.3 --backbone capped --solver hb`.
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

/// A workload that computes the whole map on every core.
fn map_run(name: &'static str, spec: MapSpec) -> Workload {
    Workload {
        name,
        run: Box::new(move || {
            let control = Control::default();
            let (r, outcome) = map::compute(&spec, Shard::WHOLE, &control, &|_, _| {}, &mut |_| {});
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
    optimize_by("optimize_pressure_capped_mhb", Solver::MultiHarmonic)
}

fn optimize_workload() -> Result<Workload, ModelError> {
    optimize_by("optimize_pressure_capped", Solver::HarmonicBalance)
}

/// work-discs over p ∈ [1e4, 1e6] at γ = 0.3, capped, the paper's data otherwise.
fn optimize_by(name: &'static str, solver: Solver) -> Result<Workload, ModelError> {
    let base = DamperParams {
        backbone: Backbone::Capped,
        ..DamperParams::default()
    };
    let study = Study::new(Objective::WorkDiscs, Band::At(0.3), Some(solver).into())?;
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
    let mut frame = crate::render::bench_frame(1600, 1000).map_err(|e| e.to_string())?;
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
/// the first included, for a workload of more than [`LONG_RUN`] seconds).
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
