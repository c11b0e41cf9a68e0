//! The coupling calls of one fluid step, repeated: an instruction-count probe
//! (`valgrind --tool=callgrind`). 2400 particles on the seed's 15 x 45 grid; per fluid
//! step the porosity, the particle fluid state and the exchange, then (as after the gas
//! step) the particle fluid state again and the forces, at the same positions, which
//! then move a little before the next step.
//!
//! `cargo run --release -p coupling --example coupling_cost -- [seed|default] [steps]
//! [dense|dilute]`: `seed` is centre count, cell interpolation; `default` cloud-in-cell,
//! linear. `dense` packs the particles into the lowest third of the grid (porosity
//! about 0.55: the Ergun branch of the Gidaspow drag), `dilute` spreads them over all
//! of it (about 0.85: the Wen–Yu branch, with its `powf`s). A fourth argument `plain`
//! calls the forms without stencils (fresh stencils per call) instead of the `*_with`
//! forms sharing one [`Stencils`].

use coupling::{
    Coupler, CouplingSettings, Exchange, GasSolver, Grid, Interpolation, ParticleFluid, Particles,
    PorosityScheme, Stencils,
};
use fv_gas::{Boundaries, GasSettings, Inlet, Top};

fn particles(n: usize, height: f64) -> Particles {
    let mut s = 11u64;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut p = Particles::default();
    for _ in 0..n {
        p.push([0.15 * next(), height * next(), 0.002], 0.002, 2700.0)
            .unwrap();
    }
    for v in &mut p.vel {
        *v = [next() - 0.5, next() - 0.5, 0.0];
    }
    p
}

fn main() {
    let mut args = std::env::args().skip(1);
    let scheme = args.next().unwrap_or_else(|| "default".into());
    let steps: usize = args.next().map_or(200, |s| s.parse().unwrap());
    let height = match args.next().as_deref() {
        Some("dilute") => 0.9,
        _ => 0.3,
    };
    let plain = args.next().as_deref() == Some("plain");
    let settings = match scheme.as_str() {
        "seed" => CouplingSettings {
            porosity: PorosityScheme::CentreCount,
            interpolation: Interpolation::Cell,
            ..Default::default()
        },
        _ => CouplingSettings::default(),
    };
    let grid = Grid::planar(15, 45, 0.15, 0.9, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, 0.15, 0.5)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let c = Coupler::try_new(grid, settings).unwrap();
    let mut p = particles(2400, height);
    let mut eps = vec![1.0; grid.cells()];
    let mut pf = ParticleFluid::default();
    let mut ex = Exchange::none(grid.cells());
    let mut f = vec![[0.0; 3]; p.len()];
    let mut st = Stencils::new();
    let mut check = 0.0;
    for step in 0..steps {
        // The DEM moves the particles between fluid steps: a nudge changes every
        // position's bits, so each step starts with new stencils as in a run.
        let nudge = if step % 2 == 0 { 1e-7 } else { -1e-7 };
        for x in &mut p.pos {
            x[1] += nudge;
        }
        if plain {
            c.porosity(&p, &mut eps).unwrap();
            c.particle_fluid(&gas, &eps, &p, &mut pf).unwrap();
            c.exchange(&gas, &pf, &p, &mut ex).unwrap();
            c.particle_fluid(&gas, &eps, &p, &mut pf).unwrap();
            c.forces(&gas, &pf, &p, &mut f).unwrap();
        } else {
            c.porosity_with(&mut st, &p, &mut eps).unwrap();
            c.particle_fluid_with(&mut st, &gas, &eps, &p, &mut pf)
                .unwrap();
            c.exchange_with(&mut st, &gas, &pf, &p, &mut ex).unwrap();
            c.particle_fluid_with(&mut st, &gas, &eps, &p, &mut pf)
                .unwrap();
            c.forces_with(&mut st, &gas, &pf, &p, &mut f).unwrap();
        }
        check += f[0][1] + ex.implicit[0];
    }
    println!("{scheme}: {steps} steps, check {check:e}");
}
