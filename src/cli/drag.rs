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
    let mut states = Vec::with_capacity(eps.len() * slips.len());
    for &slip in &slips {
        for &e in &eps {
            let s = DragState::try_new(e, slip, a.dp, a.rho_g, a.mu_g).map_err(|err| {
                use drag_correlations::DragStateError as E;
                let option = match err {
                    E::Porosity(_) => "--eps-g",
                    E::Slip(_) => "--slip",
                    E::Diameter(_) => "--dp",
                    E::Density(_) => "--rho-g",
                    E::Viscosity(_) => "--mu-g",
                };
                bad(option, err.to_string())
            })?;
            states.push(s);
        }
    }
    let mut csv = String::from("model,eps_g,slip,re_p,beta,force\n");
    for m in &models {
        for s in &states {
            let force = m.force_coefficient(s) * s.slip;
            csv.push_str(&format!(
                "{m},{},{},{},{},{}\n",
                s.eps_g,
                s.slip,
                s.re_p(),
                m.beta(s),
                force
            ));
        }
    }
    match &a.out {
        Some(path) => std::fs::write(path, csv).map_err(|source| CliError::Io {
            path: path.clone(),
            source,
        }),
        None => std::io::stdout()
            .write_all(csv.as_bytes())
            .map_err(|source| CliError::Io {
                path: "<stdout>".into(),
                source,
            }),
    }
}
