//! The cell-mean drag of a polydisperse bed ([`PolydisperseDrag::SauterMean`]): the
//! deposited Sauter mean of cells with known particles, by hand; a bidisperse cell
//! carrying the monodisperse drag of its Sauter mean (van der Hoef et al. 2005,
//! Beetstra et al. 2007); and a monodisperse bed, or a model that keeps the particle's
//! own diameter, giving the bits of [`PolydisperseDrag::OwnDiameter`].

mod support;

use approx::assert_relative_eq;
use coupling::{
    Coupler, CouplingSettings, DragModel, Formulation, Interpolation, ParticleFluid,
    PolydisperseDrag, PorosityScheme, Stencils,
};
use dem_contact::Particles;
use drag_correlations::{DragCorrelation, DragState, polydisperse_force_coefficient};
use fv_gas::{Boundaries, GasSettings, GasSolver, Grid, Top};

/// Cells of 2^-7 m (7.8125 mm) square, 4 mm thick: positions on faces and centres are
/// exact binary fractions, so are the cloud-in-cell weights.
const H: f64 = 0.007_812_5;

fn grid() -> Grid {
    Grid::planar(16, 32, 16.0 * H, 32.0 * H, 0.004).unwrap()
}

/// Gas at rest, no inlet.
fn gas(grid: Grid) -> GasSolver {
    let bc = Boundaries {
        inlets: vec![],
        top: Top::Outlet { pressure: 0.0 },
    };
    GasSolver::try_new(grid, GasSettings::air(), bc).unwrap()
}

fn settings(
    drag: DragModel,
    porosity: PorosityScheme,
    interpolation: Interpolation,
    formulation: Formulation,
    polydisperse_drag: PolydisperseDrag,
) -> CouplingSettings {
    CouplingSettings {
        drag,
        porosity,
        interpolation,
        formulation,
        polydisperse_drag,
        ..Default::default()
    }
}

/// Particle A (2 mm) on the face between cells (5, 10) and (6, 10) at mid height of row
/// 10, particle B (4 mm) at the centre of cell (5, 10).
///
/// Cloud-in-cell: A's weights are 1/2 to each cell, B's 1 to its own, so cell (5, 10)
/// has `Σ w d² = 0.5·4 + 16 = 18 mm²`, `Σ w d³ = 0.5·8 + 64 = 68 mm³`, `d_32 = 68/18 =
/// 3.7778 mm`, and cell (6, 10) only A: 2 mm. Centre count: A is in cell (6, 10) (its
/// centre on the face belongs to the cell above it along x), so 4 mm and 2 mm.
#[test]
fn deposited_sauter_mean_is_the_hand_value() {
    let g = grid();
    let mut p = Particles::default();
    p.push([6.0 * H, 10.5 * H, 0.002], 0.001, 2500.0).unwrap();
    p.push([5.5 * H, 10.5 * H, 0.002], 0.002, 2500.0).unwrap();
    let (c5, c6) = (g.cell(5, 10, 0), g.cell(6, 10, 0));
    for (porosity, d5, d6) in [
        (PorosityScheme::CloudInCell, 68.0 / 18.0 * 1e-3, 2e-3),
        (PorosityScheme::CentreCount, 4e-3, 2e-3),
    ] {
        let c = Coupler::try_new(
            g,
            CouplingSettings {
                porosity,
                ..Default::default()
            },
        )
        .unwrap();
        let mut d32 = vec![f64::NAN; g.cells()];
        c.sauter_diameter(&p, &mut d32).unwrap();
        assert_relative_eq!(d32[c5], d5, max_relative = 1e-15);
        assert_relative_eq!(d32[c6], d6, max_relative = 1e-15);
        let empty = d32
            .iter()
            .enumerate()
            .filter(|&(k, _)| k != c5 && k != c6)
            .all(|(_, &d)| d == 0.0);
        assert!(empty, "{porosity:?}: cells without particles read 0");
    }
}

/// Three sizes in one cell, the hand Sauter mean `Σ d³ / Σ d² = (8 + 27 + 64)/(4 + 9 +
/// 16) mm = 99/29 mm = 3.41379 mm` (all at the centre, so every weight cancels).
#[test]
fn three_sizes_in_one_cell() {
    let g = grid();
    let mut p = Particles::default();
    for r in [0.001, 0.0015, 0.002] {
        p.push([3.5 * H, 7.5 * H, 0.002], r, 2500.0).unwrap();
    }
    for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
        let c = Coupler::try_new(
            g,
            CouplingSettings {
                porosity,
                ..Default::default()
            },
        )
        .unwrap();
        let mut d32 = vec![0.0; g.cells()];
        c.sauter_diameter(&p, &mut d32).unwrap();
        assert_relative_eq!(
            d32[g.cell(3, 7, 0)],
            99.0 / 29.0 * 1e-3,
            max_relative = 1e-15
        );
    }
}

/// `n_s` small (1.5 mm) and `n_l` large (3 mm) particles in cell (8, 16), all moving at
/// the same velocity through gas at rest: the particles' coefficients sum to the cell
/// volume times the monodisperse `beta` at the cell's porosity and Sauter mean (times
/// `eps_g` in the pressure-gradient formulation), and each is the published
/// per-particle form.
#[test]
fn a_bidisperse_cell_carries_the_drag_of_its_sauter_mean() {
    let g = grid();
    let gas = gas(g);
    let (r_s, r_l) = (0.00075, 0.0015);
    for (n_s, n_l) in [(6, 2), (2, 3), (10, 1)] {
        let mut p = Particles::default();
        for k in 0..n_s + n_l {
            // Spread over the cell's interior, away from its faces.
            let x = (8.2 + 0.6 * (k as f64 + 0.5) / (n_s + n_l) as f64) * H;
            let r = if k < n_s { r_s } else { r_l };
            p.push([x, 16.5 * H, 0.002], r, 2500.0).unwrap();
        }
        for v in &mut p.vel {
            *v = [0.1, -0.8, 0.0];
        }
        let c_cell = g.cell(8, 16, 0);
        let d_cube = n_s as f64 * (2.0 * r_s).powi(3) + n_l as f64 * (2.0 * r_l).powi(3);
        let d_square = n_s as f64 * (2.0 * r_s).powi(2) + n_l as f64 * (2.0 * r_l).powi(2);
        let d_mean = d_cube / d_square;
        for drag in [
            DragModel::Beetstra,
            DragModel::Tenneti,
            DragModel::GidaspowBlend,
        ] {
            for formulation in [Formulation::Seed, Formulation::PressureGradient] {
                let c = Coupler::try_new(
                    g,
                    settings(
                        drag,
                        PorosityScheme::CentreCount,
                        Interpolation::Cell,
                        formulation,
                        PolydisperseDrag::SauterMean,
                    ),
                )
                .unwrap();
                let mut eps = vec![0.0; g.cells()];
                c.porosity(&p, &mut eps).unwrap();
                let mut pf = ParticleFluid::default();
                c.particle_fluid(&gas, &eps, &p, &mut pf).unwrap();
                let mean = DragState {
                    eps_g: eps[c_cell],
                    slip: (0.1f64 * 0.1 + 0.8 * 0.8).sqrt(),
                    d_p: d_mean,
                    rho_g: gas.density()[c_cell],
                    mu_g: gas.settings().mu,
                };
                let total: f64 = pf.k.iter().sum();
                let mono = formulation.from_seed(drag.beta(&mean), mean.eps_g) * g.cell_volume();
                assert_relative_eq!(total, mono, max_relative = 1e-12);
                if formulation == Formulation::Seed {
                    for (k, r) in pf.k.iter().zip(&p.radius) {
                        let published = polydisperse_force_coefficient(&drag, &mean, 2.0 * r);
                        assert_relative_eq!(*k, published, max_relative = 1e-13);
                    }
                }
            }
        }
    }
}

/// Particles scattered over the grid, radius `r(k)` for the `k`-th.
fn scattered(n: usize, radius: impl Fn(usize) -> f64) -> Particles {
    let mut next = support::uniform(11u64);
    let mut p = Particles::default();
    for k in 0..n {
        let pos = [16.0 * H * next(), 32.0 * H * next(), 0.002];
        p.push(pos, radius(k), 2500.0).unwrap();
    }
    for v in &mut p.vel {
        *v = [next() - 0.5, next() - 0.5, 0.0];
    }
    p
}

/// The coefficients `K_i` of `p` (through one shared set of stencils, twice, as a time
/// loop calls them) under `settings`.
fn coefficients(settings: CouplingSettings, p: &Particles) -> Vec<u64> {
    let g = grid();
    let gas = gas(g);
    let c = Coupler::try_new(g, settings).unwrap();
    let mut st = Stencils::new();
    let mut eps = vec![0.0; g.cells()];
    c.porosity_with(&mut st, p, &mut eps).unwrap();
    let mut pf = ParticleFluid::default();
    c.particle_fluid_with(&mut st, &gas, &eps, p, &mut pf)
        .unwrap();
    c.particle_fluid_with(&mut st, &gas, &eps, p, &mut pf)
        .unwrap();
    pf.k.iter().map(|k| k.to_bits()).collect()
}

/// A monodisperse bed under `sauter-mean`, and a polydisperse one with a model that
/// keeps its own diameter, give the bits of `own-diameter`; a polydisperse bed with
/// Beetstra does not.
#[test]
fn own_diameter_bits_where_the_mean_does_not_apply() {
    let mono = scattered(400, |_| 0.0012);
    let poly = scattered(400, |k| 0.0008 + 0.0001 * (k % 7) as f64);
    for porosity in [PorosityScheme::CentreCount, PorosityScheme::CloudInCell] {
        for interpolation in [Interpolation::Cell, Interpolation::Linear] {
            for formulation in [Formulation::Seed, Formulation::PressureGradient] {
                let with = |drag, pd| settings(drag, porosity, interpolation, formulation, pd);
                for drag in DragModel::ALL {
                    let own = coefficients(with(drag, PolydisperseDrag::OwnDiameter), &mono);
                    let mean = coefficients(with(drag, PolydisperseDrag::SauterMean), &mono);
                    assert_eq!(own, mean, "{drag} monodisperse");
                    let own = coefficients(with(drag, PolydisperseDrag::OwnDiameter), &poly);
                    let mean = coefficients(with(drag, PolydisperseDrag::SauterMean), &poly);
                    if drag.uses_mean_diameter() {
                        assert_ne!(own, mean, "{drag} polydisperse");
                    } else {
                        assert_eq!(own, mean, "{drag} polydisperse");
                    }
                }
            }
        }
    }
}
