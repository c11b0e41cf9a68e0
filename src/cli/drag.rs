//! `fluidbed drag`: tabulate drag correlations.

use super::CliError;
use super::list::parse_list;
use drag_correlations::{DragCorrelation, DragModel, DragState};
use std::io::Write;

#[derive(Debug, clap::Args)]
pub struct DragArgs {
    /// Comma-separated model names (gidaspow, gidaspow-blend, di-felice, ehkl, ergun,
    /// wen-yu, beetstra, tenneti).
    #[arg(long, default_value = "gidaspow,di-felice,ehkl", value_delimiter = ',')]
    models: Vec<String>,
    /// Gas volume fractions eps_g (-): a comma list or start:end:step, each in (0, 1].
    #[arg(long = "eps-g", default_value = "0.4:1.0:0.005")]
    eps_g: String,
    /// Slip speeds |u_g - v_p| in m/s: a comma list or start:end:step, each >= 0.
    #[arg(long, default_value = "0.5,1,2")]
    slip: String,
    /// Particle diameter d_p in m.
    #[arg(long, default_value_t = 0.004)]
    dp: f64,
    /// Gas density rho_g in kg/m^3 (air at 293 K and 1 atm: 1.205).
    #[arg(long = "rho-g", default_value_t = 1.205)]
    rho_g: f64,
    /// Gas dynamic viscosity mu_g in Pa s.
    #[arg(long = "mu-g", default_value_t = 1.8e-5)]
    mu_g: f64,
    /// Write the CSV to this file instead of standard output.
    #[arg(long)]
    out: Option<String>,
}

pub fn run(a: DragArgs) -> Result<(), CliError> {
    let bad = |option, message| CliError::BadOption { option, message };
    let models = a
        .models
        .iter()
        .map(|m| m.parse::<DragModel>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| bad("--models", e.to_string()))?;
    let eps = parse_list(&a.eps_g).map_err(|m| bad("--eps-g", m))?;
    let slips = parse_list(&a.slip).map_err(|m| bad("--slip", m))?;
    let rows = (models.len() as u128) * (eps.len() as u128) * (slips.len() as u128);
    if rows > MAX_ROWS {
        return Err(bad(
            "--models/--eps-g/--slip",
            format!("{rows} rows; at most {MAX_ROWS} (about 1 GB of CSV): use fewer values"),
        ));
    }
    // Every value is checked before a row is written, so an error leaves no half table.
    let state = |e: f64, slip: f64| {
        DragState::try_new(e, slip, a.dp, a.rho_g, a.mu_g).map_err(|err| {
            use drag_correlations::DragStateError as E;
            let option = match err {
                E::Porosity(_) => "--eps-g",
                E::Slip(_) => "--slip",
                E::Diameter(_) => "--dp",
                E::Density(_) => "--rho-g",
                E::Viscosity(_) => "--mu-g",
            };
            bad(option, err.to_string())
        })
    };
    for &e in &eps {
        state(e, slips[0])?;
    }
    for &slip in &slips {
        state(eps[0], slip)?;
    }
    let (mut sink, name): (Box<dyn Write>, String) = match &a.out {
        Some(path) => (
            Box::new(std::fs::File::create(path).map_err(|source| CliError::Io {
                path: path.clone(),
                source,
            })?),
            path.clone(),
        ),
        None => (Box::new(std::io::stdout().lock()), "<stdout>".into()),
    };
    let mut w = std::io::BufWriter::new(&mut sink);
    let io = |source| CliError::Io {
        path: name.clone(),
        source,
    };
    writeln!(w, "model,eps_g,slip_m_s,re_p,beta_kg_m3_s,force_n").map_err(io)?;
    for m in &models {
        for &slip in &slips {
            for &e in &eps {
                let s = state(e, slip)?;
                let force = m.force_coefficient(&s) * s.slip;
                writeln!(
                    w,
                    "{m},{},{},{},{},{}",
                    s.eps_g,
                    s.slip,
                    s.re_p(),
                    m.beta(&s),
                    force
                )
                .map_err(io)?;
            }
        }
    }
    w.flush().map_err(io)
}

/// Most rows `fluidbed drag` writes.
const MAX_ROWS: u128 = 20_000_000;
