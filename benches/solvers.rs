//! The same workloads as `damper-explorer bench`, under criterion.

use criterion::{Criterion, criterion_group, criterion_main};
use damper_explorer::bench::workloads;

fn solvers(c: &mut Criterion) {
    let Ok(all) = workloads() else {
        eprintln!("the standard workloads could not be set up");
        return;
    };
    for mut w in all {
        c.bench_function(w.name, |b| {
            b.iter(|| {
                if let Err(e) = (w.run)() {
                    eprintln!("{}: {e}", w.name);
                }
            })
        });
    }
}

criterion_group!(benches, solvers);
criterion_main!(benches);
