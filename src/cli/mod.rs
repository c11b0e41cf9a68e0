//! Subcommands of the `fluidbed` binary.

mod defluidize;
mod drag;
pub mod list;
mod mixing;
mod plot;
mod report;
mod run;
mod snapshots;
mod sweep;
mod sweep_report;
mod trade;
mod trade_timing;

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
    /// Fluidize a scene: prepares (or reuses) its packed bed, runs the coupled model and
    /// writes the pressure drop, diagnostics and a summary.
    Run(run::RunArgs),
    /// Prepare a scene's packed bed (particles settled with no gas) into the beds folder.
    Prepare(run::PrepareArgs),
    /// Print a built-in scene (the seed's Tsuji bed) as TOML, the start of a scene file.
    Scene(run::SceneCmdArgs),
    /// A finished run's statistics (mean, std, dominant frequency, largest one-step
    /// jump of dp, Lacey's mixing index) as JSON, with PNG plots (dp, its spectrum, bed
    /// height, the mixing index, particle snapshots) and mixing.csv in DIR/report/ and
    /// a Markdown summary DIR/report.md.
    Report(report::ReportArgs),
    /// A sweep: the grid of values of scene keys (--set KEY=V1,V2,...) times replicas
    /// that differ only in the lattice jitter seed; each case a `fluidbed run` in its
    /// own folder of DIR, listed in DIR/cases.toml and cases.csv. Runs --jobs cases at a
    /// time, resumes stopped ones and skips finished ones when repeated; --plan exports
    /// it for Slurm and GNU parallel, --case I runs one case.
    Sweep(sweep::SweepArgs),
    /// Defluidize a scene (the seed's section 3.2, Fig. 5): one run whose superficial
    /// velocity steps down from fluidized to packed, then per step the mean and std of
    /// dp and the bed height (defluidization.csv, .png) and u_mf where a fitted packed branch
    /// (Ergun's form, and two straight lines beside it) meets the plateau.
    Defluidize(defluidize::DefluidizeArgs),
    /// The speed-accuracy trade of sweeps against a reference setting: per setting its
    /// wall time per bed second and each statistic's deviation (Welch's 95 % interval)
    /// over its tolerance, in trade.md and trade.csv, and a Pareto plot trade.png.
    Trade(trade::TradeArgs),
    /// Tabulate drag correlations as CSV (model,eps_g,slip_m_s,re_p,beta_kg_m3_s,force_n).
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
    /// A scene file that does not parse or validate.
    #[error("{path}: {message}")]
    Scene {
        /// The file.
        path: String,
        /// What is wrong (key, value, range; or line and column).
        message: String,
    },
    /// A simulation error.
    #[error(transparent)]
    Sim(bed_sim::SimError),
    /// A sweep that cannot be made as asked.
    #[error(transparent)]
    Sweep(#[from] bed_sim::sweep::SweepError),
    /// Cases of a sweep that failed (the others ran or were finished).
    #[error("{failed} of {cases} cases failed: {details}")]
    CasesFailed {
        /// How many failed.
        failed: usize,
        /// How many were run.
        cases: usize,
        /// Each failed case with its error.
        details: String,
    },
    /// A mixing index that cannot be computed from a particle snapshot.
    #[error("{path}: {source}")]
    Mixing {
        /// The snapshot.
        path: String,
        /// Why.
        #[source]
        source: bed_sim::mixing::MixingError,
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
        Command::Run(a) => run::run(a),
        Command::Prepare(a) => run::prepare(a),
        Command::Scene(a) => run::scene(a),
        Command::Report(a) => report::report(a),
        Command::Sweep(a) => sweep::sweep(a),
        Command::Defluidize(a) => defluidize::defluidize(a),
        Command::Trade(a) => trade::trade(a),
    }
}
