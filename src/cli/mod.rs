//! Subcommands of the `fluidbed` binary.

mod drag;
pub mod list;

use clap::{Parser, Subcommand};

/// fluidbed: CFD-DEM simulation of gas-solid fluidized beds.
#[derive(Debug, Parser)]
#[command(name = "fluidbed", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Tabulate drag correlations as CSV (model,eps_g,slip,re_p,beta,force).
    Drag(drag::DragArgs),
}

/// Errors of the command line, each with the context a user needs.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A value given on the command line is out of range.
    #[error("{option}: {message}")]
    BadOption {
        /// The option, e.g. `--eps-g`.
        option: &'static str,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Drag(a) => drag::run(a),
    }
}
