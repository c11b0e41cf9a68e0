//! ns per beta evaluation for each drag model, over 1024 states spread across the
//! domain the seed's bed visits (eps_g 0.36-1, slip 0-5 m/s, 4 mm particles in air).
//!
//! ```text
//! cargo bench --bench drag
//! ```

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fluidbed::drag::{DragCorrelation, DragModel, DragState};
use std::hint::black_box;

fn states() -> Vec<DragState> {
    (0..1024)
        .map(|i| {
            let x = (i as f64 * 0.618_033_988_75).fract();
            let y = (i as f64 * 0.414_213_562_37).fract();
            DragState::try_new(0.36 + 0.64 * x, 5.0 * y, 4e-3, 1.205, 1.8e-5).unwrap()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let states = states();
    let mut g = c.benchmark_group("beta");
    g.throughput(Throughput::Elements(states.len() as u64));
    for m in DragModel::ALL {
        g.bench_function(m.name(), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for s in &states {
                    acc += black_box(m).beta(black_box(s));
                }
                acc
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
