//! The coupling's per-particle loops under a 2-thread rayon pool give the same bits as
//! on the calling thread ([`Par::Seq`]), for every scheme and formulation.

mod support;

use coupling::{
    Coupler, CouplingSettings, Formulation, Interpolation, Par, ParticleFluid, PorosityScheme,
    Stencils,
};
use dem_contact::Particles;
use fv_gas::{Exchange, GasSolver, Grid};

/// The seed's grid with 20 gas steps from a jet inlet.
fn developed_gas(grid: Grid) -> GasSolver {
    support::developed_gas(grid, (0.05, 0.10), 20)
}

/// `n` particles over (and a little beyond) the grid, more than one rayon chunk.
fn scattered(n: usize) -> Particles {
    let mut next = support::uniform(5u64);
    let mut p = Particles::default();
    for _ in 0..n {
        let x = -0.004 + 0.158 * next();
        let y = -0.004 + 0.908 * next();
        p.push([x, y, 0.002], 0.001 + 0.001 * next(), 2700.0)
            .unwrap();
    }
    for v in &mut p.vel {
        *v = [2.0 * next() - 1.0, 2.0 * next() - 1.0, 0.0];
    }
    p
}

/// Every result of one fluid step's coupling calls, as bits.
fn pass(c: &Coupler, gas: &GasSolver, p: &Particles, par: Par) -> Vec<u64> {
    let n = gas.grid().cells();
    let mut st = Stencils::new();
    let mut eps = vec![0.0; n];
    c.porosity_par(&mut st, p, &mut eps, par).unwrap();
    let mut pf = ParticleFluid::default();
    c.particle_fluid_par(&mut st, gas, &eps, p, &mut pf, par)
        .unwrap();
    let mut ex = Exchange::none(n);
    c.exchange_par(&mut st, gas, &pf, p, &mut ex, par).unwrap();
    // Again at the same positions, as after the gas step: the porosity at the
    // particles is the first call's.
    let k_first = pf.k.clone();
    c.particle_fluid_par(&mut st, gas, &eps, p, &mut pf, par)
        .unwrap();
    let mut f = vec![[0.0; 3]; p.len()];
    c.forces_par(&mut st, gas, &pf, p, &mut f, par).unwrap();
    let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
    [
        eps,
        k_first,
        pf.k,
        flat(&pf.u_g),
        pf.eps,
        flat(&f),
        ex.implicit,
        flat(&ex.explicit),
    ]
    .concat()
    .iter()
    .map(|x| x.to_bits())
    .collect()
}

#[test]
fn a_two_thread_pool_gives_the_bits_of_one_thread() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let gas = developed_gas(grid);
    let mut p = scattered(1500);
    p.pos[700][1] = f64::NAN;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
        for interpolation in [Interpolation::Cell, Interpolation::Linear] {
            for formulation in [Formulation::Seed, Formulation::PressureGradient] {
                let settings = CouplingSettings {
                    porosity,
                    interpolation,
                    formulation,
                    ..Default::default()
                };
                let c = Coupler::try_new(grid, settings).unwrap();
                let seq = pass(&c, &gas, &p, Par::Seq);
                let rayon = pool.install(|| pass(&c, &gas, &p, Par::Rayon));
                assert_eq!(seq.len(), rayon.len());
                let differ = seq.iter().zip(&rayon).filter(|(a, b)| a != b).count();
                assert_eq!(
                    differ, 0,
                    "{porosity:?}/{interpolation:?}/{formulation:?}: {differ} values differ"
                );
            }
        }
    }
}
