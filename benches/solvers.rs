//! The same workloads as `damper-explorer bench`, under criterion.

use criterion::{Criterion, criterion_group, criterion_main};
use damper_explorer::bench::{
    Workload, map_gpu_workload, render_workload, ui_frame_egui_wgpu_workload, ui_frame_workload,
    workloads,
};

fn solvers(c: &mut Criterion) {
    let Ok(mut all) = workloads() else {
        eprintln!("the standard workloads could not be set up");
        return;
    };
    type Make = fn() -> Result<Workload, String>;
    let gpu: [Make; 4] = [
        render_workload,
        ui_frame_workload,
        ui_frame_egui_wgpu_workload,
        map_gpu_workload,
    ];
    for make in gpu {
        match make() {
            Ok(w) => all.push(w),
            Err(why) => eprintln!("a GPU workload is skipped: {why}"),
        }
    }
    for mut w in all {
        let mut run = move |b: &mut criterion::Bencher| {
            b.iter(|| {
                if let Err(e) = (w.run)() {
                    eprintln!("{}: {e}", w.name);
                }
            })
        };
        // a workload of a good part of a second (the maps, multi-harmonic balance) takes ten
        // samples, not a hundred
        if w.name.starts_with("map_") || w.name.starts_with("mhb_") {
            let mut group = c.benchmark_group("slow");
            group.sample_size(10);
            group.bench_function(w.name, &mut run);
            group.finish();
        } else {
            c.bench_function(w.name, run);
        }
    }
}

criterion_group!(benches, solvers);
criterion_main!(benches);
