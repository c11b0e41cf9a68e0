//! One PISO step of fv-gas on the seed's bed (0.15 × 0.9 m, 48 m/s jet, packed lower
//! quarter with Ergun exchange that changes every step, so the pressure matrix is
//! refactorised each step) at 15×45 (the seed's grid), 30×90, 60×180 and 150×450 cells,
//! with and without reuse of the symbolic Cholesky factorisation.
//!
//! ```text
//! cargo bench --bench gas
//! ```

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use fluidbed::gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, Inlet, Top};

fn setup(nx: usize, ny: usize) -> (GasSolver, Vec<f64>, Exchange) {
    let grid = Grid::planar(nx, ny, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.07, 0.08, 48.0)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let n = grid.cells();
    let eps: Vec<f64> = (0..n)
        .map(|c| {
            if grid.cell_centre(c)[1] < 0.23 {
                0.45
            } else {
                1.0
            }
        })
        .collect();
    gas.set_porosity(&eps).unwrap();
    let mut ex = Exchange::none(n);
    for (a, e) in ex.implicit.iter_mut().zip(&eps) {
        *a = if *e < 1.0 { 3.0e3 } else { 0.0 };
    }
    let dt = (0.4 * gas.max_stable_dt()).min(1e-5);
    let dt = if dt.is_finite() { dt } else { 1e-5 };
    for _ in 0..20 {
        gas.step(dt.min(2e-6), &eps, &ex).unwrap();
    }
    (gas, eps, ex)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("piso_step");
    g.sample_size(20);
    for (nx, ny) in [(15, 45), (30, 90), (60, 180), (150, 450)] {
        for reuse in [true, false] {
            let (mut gas, eps, mut ex) = setup(nx, ny);
            gas.set_reuse_symbolic(reuse);
            let label = if reuse {
                "reuse-symbolic"
            } else {
                "symbolic-each-step"
            };
            let mut k = 0u64;
            g.bench_function(BenchmarkId::new(label, format!("{nx}x{ny}")), |b| {
                b.iter(|| {
                    k += 1;
                    // Change the exchange a little so the numeric factorisation is redone.
                    let s = 1.0 + 1e-3 * ((k % 7) as f64);
                    for a in ex.implicit.iter_mut().filter(|a| **a > 0.0) {
                        *a = 3.0e3 * s;
                    }
                    let dt = (0.4 * gas.max_stable_dt()).min(2e-6);
                    gas.step(dt, &eps, &ex).unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
