//! The `fluidbed` command line: parses arguments and calls the libraries.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // Each error's message already carries its causes: printed once.
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
