//! The lid-driven cavity of Ghia, Ghia & Shin (1982, J. Comput. Phys. 48: 387–411), a
//! standard check of the incompressible solver: a unit square, lid speed 1, `rho = 1`,
//! `mu = 1/Re`, marched to steady state.

use fv_gas::{
    Boundaries, DensityModel, Exchange, GasError, GasSettings, GasSolver, Grid, PressureForm, Top,
};

/// Ghia et al. (1982) Table I: `u` on the vertical centreline, `(y, u)`, for Re = 100
/// and Re = 1000.
pub const GHIA_U: [(f64, f64, f64); 17] = [
    (1.0000, 1.00000, 1.00000),
    (0.9766, 0.84123, 0.65928),
    (0.9688, 0.78871, 0.57492),
    (0.9609, 0.73722, 0.51117),
    (0.9531, 0.68717, 0.46604),
    (0.8516, 0.23151, 0.33304),
    (0.7344, 0.00332, 0.18719),
    (0.6172, -0.13641, 0.05702),
    (0.5000, -0.20581, -0.06080),
    (0.4531, -0.21090, -0.10648),
    (0.2813, -0.15662, -0.27805),
    (0.1719, -0.10150, -0.38289),
    (0.1016, -0.06434, -0.29730),
    (0.0703, -0.04775, -0.22220),
    (0.0625, -0.04192, -0.20196),
    (0.0547, -0.03717, -0.18109),
    (0.0000, 0.00000, 0.00000),
];

/// Ghia et al. (1982) Table II: `v` on the horizontal centreline, `(x, v_100, v_1000)`.
pub const GHIA_V: [(f64, f64, f64); 17] = [
    (1.0000, 0.00000, 0.00000),
    (0.9688, -0.05906, -0.21388),
    (0.9609, -0.07391, -0.27669),
    (0.9531, -0.08864, -0.33714),
    (0.9453, -0.10313, -0.39188),
    (0.9063, -0.16914, -0.51550),
    (0.8594, -0.22445, -0.42665),
    (0.8047, -0.24533, -0.31966),
    (0.5000, 0.05454, 0.02526),
    (0.2344, 0.17527, 0.32235),
    (0.2266, 0.17507, 0.33075),
    (0.1563, 0.16077, 0.37095),
    (0.0938, 0.12317, 0.32627),
    (0.0781, 0.10890, 0.30353),
    (0.0703, 0.10091, 0.29012),
    (0.0625, 0.09233, 0.27485),
    (0.0000, 0.00000, 0.00000),
];

/// Centreline profiles of a converged cavity.
#[derive(Debug, Clone, PartialEq)]
pub struct CavityResult {
    /// `(y, u)` on the vertical centreline `x = 0.5`, at cell-centre heights, with the
    /// wall values `(0, 0)` and `(1, 1)` added.
    pub vertical: Vec<(f64, f64)>,
    /// `(x, v)` on the horizontal centreline `y = 0.5`, walls `(0, 0)`, `(1, 0)` added.
    pub horizontal: Vec<(f64, f64)>,
    /// Simulated time to steady state.
    pub time: f64,
    /// Largest deviation from Ghia's points, `u` and `v` (lid speed 1).
    pub max_error: (f64, f64),
}

fn interpolate(profile: &[(f64, f64)], x: f64) -> f64 {
    let k = profile
        .partition_point(|p| p.0 < x)
        .clamp(1, profile.len() - 1);
    let (a, b) = (profile[k - 1], profile[k]);
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}

/// Runs the cavity at Reynolds number `re` (100 or 1000 for the comparison) on `n × n`
/// cells (`n` even) until the velocity changes by less than `1e-7` per unit time.
pub fn run(re: f64, n: usize) -> Result<CavityResult, GasError> {
    let grid = Grid::planar(n, n, 1.0, 1.0, 1.0)?;
    let settings = GasSettings {
        density: DensityModel::Constant { rho: 1.0 },
        mu: 1.0 / re,
        gravity: [0.0; 3],
        pressure_form: PressureForm::Gradient,
        ..GasSettings::air()
    };
    let bc = Boundaries {
        inlets: Vec::new(),
        top: Top::MovingWall { velocity: 1.0 },
    };
    let mut gas = GasSolver::try_new(grid, settings, bc)?;
    let t = march_to_steady(&mut gas, n)?;
    let h = 1.0 / n as f64;
    let mut vertical = vec![(0.0, 0.0)];
    for j in 0..n {
        vertical.push((
            (j as f64 + 0.5) * h,
            gas.velocity(0)[grid.face(0, n / 2, j, 0)],
        ));
    }
    vertical.push((1.0, 1.0));
    let mut horizontal = vec![(0.0, 0.0)];
    for i in 0..n {
        horizontal.push((
            (i as f64 + 0.5) * h,
            gas.velocity(1)[grid.face(1, i, n / 2, 0)],
        ));
    }
    horizontal.push((1.0, 0.0));
    let col = |r: &(f64, f64, f64)| if re < 500.0 { r.1 } else { r.2 };
    let eu = GHIA_U
        .iter()
        .map(|r| (interpolate(&vertical, r.0) - col(r)).abs())
        .fold(0.0, f64::max);
    let ev = GHIA_V
        .iter()
        .map(|r| (interpolate(&horizontal, r.0) - col(r)).abs())
        .fold(0.0, f64::max);
    Ok(CavityResult {
        vertical,
        horizontal,
        time: t,
        max_error: (eu, ev),
    })
}

/// Steps `gas` (an `n × n` cavity) until the velocity changes by less than `1e-7` per
/// unit time (or t = 400); returns the time reached.
fn march_to_steady(gas: &mut GasSolver, n: usize) -> Result<f64, GasError> {
    let cells = gas.grid().cells();
    let (eps, none) = (vec![1.0; cells], Exchange::none(cells));
    let mut t = 0.0;
    let snapshot = |gas: &GasSolver| -> Vec<f64> {
        gas.velocity(0)
            .iter()
            .chain(gas.velocity(1))
            .copied()
            .collect()
    };
    let mut prev = snapshot(gas);
    let mut t_prev = 0.0;
    let (mut sweeps, mut steps) = (0usize, 0usize);
    loop {
        // A fixed nominal step, cut by `step_adaptive` only where the Courant number
        // asks: the pressure matrix then stays the same from step to step.
        let dt = 0.5 / n as f64;
        let rep = gas.step_adaptive(dt, &eps, &none)?;
        sweeps += rep.predictor_sweeps;
        steps += 1;
        t += dt;
        if t - t_prev >= 1.0 {
            let now = snapshot(gas);
            let change = now
                .iter()
                .zip(&prev)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            prev = now;
            let per_time = change / (t - t_prev);
            t_prev = t;
            if per_time < 1e-7 || t > 400.0 {
                break;
            }
        }
    }
    eprintln!(
        "mean predictor sweeps {:.1} over {steps} steps",
        sweeps as f64 / steps as f64
    );
    Ok(t)
}
