//! The closed form's map with its band scan on the GPU (llvmpipe in CI), checked against the
//! f64 CPU map cell by cell.

use damper_explorer::model::solver::SolverSpec;
use damper_explorer::model::{DamperParams, Key};
use damper_explorer::numerics::control::Control;
use damper_explorer::study::gpu_map::{GpuMaps, kind_of};
use damper_explorer::study::map::{self, MapAxis, MapResult, MapSpec, Outcome, Shard};
use damper_explorer::study::objective::{Band, Objective, Study};
use std::sync::OnceLock;

fn gpu() -> &'static GpuMaps {
    static GPU: OnceLock<Result<GpuMaps, String>> = OnceLock::new();
    match GPU.get_or_init(GpuMaps::new) {
        Ok(g) => g,
        Err(e) => {
            panic!("no compute-capable GPU adapter for the GPU map tests ({e}); CI has llvmpipe")
        }
    }
}

fn spec(base: DamperParams, objective: Objective, y: (Key, f64, f64), n: usize) -> MapSpec {
    let x = MapAxis::new(Key::P, 1e4, 1e6, n, true, &base).unwrap();
    let y = MapAxis::new(y.0, y.1, y.2, n, true, &base).unwrap();
    let study = Study::new(objective, Band::default(), SolverSpec::first_harmonic()).unwrap();
    MapSpec::new(x, y, study, base).unwrap()
}

fn both(spec: &MapSpec) -> (MapResult, MapResult, usize) {
    let cpu = map::compute(spec, Shard::WHOLE, &Control::default(), &mut |_| {}).0;
    let (g, outcome, report) = gpu()
        .compute(spec, Shard::WHOLE, &Control::default(), &mut |_| {})
        .unwrap();
    assert_eq!(outcome, Outcome::Complete);
    assert_eq!(report.cells, spec.cells());
    (cpu, g, report.on_cpu)
}

fn agree(cpu: &MapResult, gpu: &MapResult) -> f64 {
    let mut worst = 0.0f64;
    for (k, (c, g)) in cpu.cells.iter().zip(&gpu.cells).enumerate() {
        let (c, g) = (c.unwrap(), g.unwrap());
        assert_eq!(c.flags, g.flags, "cell {k}");
        let (c, g) = (c.value.unwrap(), g.value.unwrap());
        worst = worst.max((c - g).abs() / c.abs());
    }
    worst
}

#[test]
fn gpu_cells_agree_with_the_cpu_map() {
    let base = DamperParams::default();
    for objective in [
        Objective::PeakA1,
        Objective::PeakA2,
        Objective::PeakTorqueRatio,
        Objective::WorkDiscs,
        Objective::PeakHeatDiscs,
        Objective::GammaPeakA1,
    ] {
        let s = spec(base, objective, (Key::C, 0.1, 10.0), 24);
        let (cpu, g, on_cpu) = both(&s);
        let worst = agree(&cpu, &g);
        eprintln!(
            "{}: worst {worst:.1e}, {on_cpu} of {} cells on the CPU",
            objective.name(),
            s.cells()
        );
        // a peak's value is found to round-off, its place only to about √ε (the top is flat)
        let tol = if objective == Objective::GammaPeakA1 {
            1e-6
        } else {
            1e-9
        };
        assert!(worst < tol, "{}: {worst}", objective.name());
        assert!(on_cpu < s.cells() / 10);
    }
}

#[test]
fn jump_regions_are_left_to_the_cpu() {
    // a heavy ring: a jump region and an isola appear as C grows
    let base = DamperParams {
        i3: 1.0,
        ..Default::default()
    };
    let s = spec(base, Objective::PeakA1, (Key::C, 10.0, 3000.0), 12);
    let (cpu, g, on_cpu) = both(&s);
    assert!(on_cpu > 0);
    assert!(agree(&cpu, &g) < 1e-9);
}

#[test]
fn what_the_gpu_path_does_not_cover_is_refused() {
    let base = DamperParams::default();
    let s = spec(base, Objective::PeakHeatOil, (Key::C, 0.1, 10.0), 4);
    assert!(kind_of(&s).is_err());
    let mut at = spec(base, Objective::PeakA1, (Key::C, 0.1, 10.0), 4);
    at.study = Study::new(
        Objective::PeakA1,
        Band::At(0.9),
        SolverSpec::first_harmonic(),
    )
    .unwrap();
    assert!(kind_of(&at).is_err());
}
