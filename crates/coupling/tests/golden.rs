//! Golden hashes of the coupling: the bits of the porosity, the per-particle fluid
//! state, the forces and the exchange for 600 scattered moving particles in the seed's
//! 15 x 45 grid with a developed gas field, for every porosity scheme, interpolation
//! and formulation, through the plain calls and through the `*_with` calls sharing one
//! set of stencils. A refactor of the coupling must leave every hash unchanged.

mod support;

use coupling::{
    Coupler, CouplingSettings, Formulation, Interpolation, ParticleFluid, PorosityScheme, Stencils,
};
use dem_contact::Particles;
use fv_gas::{Exchange, GasSolver, Grid};

/// FNV-1a 64 over the bits of a sequence of values.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn f64(&mut self, x: f64) {
        for b in x.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn vec3(&mut self, v: &[[f64; 3]]) {
        v.iter().flatten().for_each(|&x| self.f64(x));
    }

    fn scalars(&mut self, v: &[f64]) {
        v.iter().for_each(|&x| self.f64(x));
    }
}

/// The seed's grid with 30 gas steps from a jet inlet: a non-uniform velocity and
/// pressure field.
fn developed_gas(grid: Grid) -> GasSolver {
    support::developed_gas(grid, (0.05, 0.10), 30)
}

/// 600 particles scattered over (and a little beyond) the grid, radii 1–2 mm, random
/// velocities.
fn scattered(n: usize, seed: u64) -> Particles {
    let mut next = support::uniform(seed);
    let mut p = Particles::default();
    for _ in 0..n {
        let x = -0.004 + 0.158 * next();
        let y = -0.004 + 0.908 * next();
        let r = 0.001 + 0.001 * next();
        p.push([x, y, 0.002], r, 2700.0).unwrap();
    }
    for v in &mut p.vel {
        *v = [2.0 * next() - 1.0, 2.0 * next() - 1.0, 0.0];
    }
    p
}

/// The hash of one fluid step's coupling calls with these settings.
fn coupling_hash(grid: Grid, gas: &GasSolver, p: &Particles, settings: CouplingSettings) -> u64 {
    let c = Coupler::try_new(grid, settings).unwrap();
    let n = grid.cells();
    let mut eps = vec![0.0; n];
    c.porosity(p, &mut eps).unwrap();
    let mut pf = ParticleFluid::default();
    c.particle_fluid(gas, &eps, p, &mut pf).unwrap();
    let mut ex = Exchange::none(n);
    c.exchange(gas, &pf, p, &mut ex).unwrap();
    let mut f = vec![[0.0; 3]; p.len()];
    c.forces(gas, &pf, p, &mut f).unwrap();
    hash(&eps, &pf, &f, &ex)
}

/// The hash of the same calls through the `*_with` forms sharing one [`Stencils`], in
/// a time loop's order: porosity, particle fluid state and exchange, then the particle
/// fluid state again and the forces.
fn coupling_hash_with(
    grid: Grid,
    gas: &GasSolver,
    p: &Particles,
    settings: CouplingSettings,
) -> u64 {
    let c = Coupler::try_new(grid, settings).unwrap();
    let mut st = Stencils::new();
    let n = grid.cells();
    let mut eps = vec![0.0; n];
    c.porosity_with(&mut st, p, &mut eps).unwrap();
    let mut pf = ParticleFluid::default();
    c.particle_fluid_with(&mut st, gas, &eps, p, &mut pf)
        .unwrap();
    let mut ex = Exchange::none(n);
    c.exchange_with(&mut st, gas, &pf, p, &mut ex).unwrap();
    c.particle_fluid_with(&mut st, gas, &eps, p, &mut pf)
        .unwrap();
    let mut f = vec![[0.0; 3]; p.len()];
    c.forces_with(&mut st, gas, &pf, p, &mut f).unwrap();
    hash(&eps, &pf, &f, &ex)
}

/// FNV-1a of every result of one fluid step's coupling.
fn hash(eps: &[f64], pf: &ParticleFluid, f: &[[f64; 3]], ex: &Exchange) -> u64 {
    let mut h = Fnv::new();
    h.scalars(eps);
    h.scalars(&pf.k);
    h.vec3(&pf.u_g);
    h.scalars(&pf.eps);
    h.vec3(f);
    h.scalars(&ex.implicit);
    h.vec3(&ex.explicit);
    h.0
}

/// (porosity scheme, interpolation, formulation, hash).
const GOLDEN: [(PorosityScheme, Interpolation, Formulation, u64); 8] = [
    (
        PorosityScheme::CentreCount,
        Interpolation::Cell,
        Formulation::Seed,
        0xeee1_8949_3820_5026,
    ),
    (
        PorosityScheme::CentreCount,
        Interpolation::Cell,
        Formulation::PressureGradient,
        0x0822_5a83_b7d0_279c,
    ),
    (
        PorosityScheme::CentreCount,
        Interpolation::Linear,
        Formulation::Seed,
        0x285f_e476_913f_13d7,
    ),
    (
        PorosityScheme::CentreCount,
        Interpolation::Linear,
        Formulation::PressureGradient,
        0xa2bf_ca07_b40c_9e71,
    ),
    (
        PorosityScheme::CloudInCell,
        Interpolation::Cell,
        Formulation::Seed,
        0xfa7d_6b44_e71e_0142,
    ),
    (
        PorosityScheme::CloudInCell,
        Interpolation::Cell,
        Formulation::PressureGradient,
        0x5465_3ff1_cea1_4e74,
    ),
    (
        PorosityScheme::CloudInCell,
        Interpolation::Linear,
        Formulation::Seed,
        0x1089_cc09_08fc_5ecd,
    ),
    (
        PorosityScheme::CloudInCell,
        Interpolation::Linear,
        Formulation::PressureGradient,
        0x9ece_96c5_7c19_ea4b,
    ),
];

#[test]
fn coupling_bits_are_pinned() {
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let gas = developed_gas(grid);
    let p = scattered(600, 7);
    let mut wrong = Vec::new();
    for (porosity, interpolation, formulation, golden) in GOLDEN {
        let settings = CouplingSettings {
            porosity,
            interpolation,
            formulation,
            ..Default::default()
        };
        let h = coupling_hash(grid, &gas, &p, settings);
        let h_with = coupling_hash_with(grid, &gas, &p, settings);
        for (form, h) in [("plain", h), ("with stencils", h_with)] {
            if h != golden {
                wrong.push(format!(
                    "{porosity:?}/{interpolation:?}/{formulation:?} {form}: {h:#018x}, pinned {golden:#018x}"
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "coupling bits changed:\n{}",
        wrong.join("\n")
    );
}
