//! `fluidbed report DIR`: statistics of a run's pressure-drop series.

use super::CliError;
use bed_sim::analysis::{dominant_frequency, mean_std};
use std::io::BufRead;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// A run's output folder (holding pressure_drop.csv).
    dir: PathBuf,
    /// Start of the statistics window (s of bed time).
    #[arg(long, default_value_t = 0.4)]
    t_startup: f64,
}

pub fn report(a: ReportArgs) -> Result<(), CliError> {
    let path = a.dir.join("pressure_drop.csv");
    let io = |source| CliError::Io {
        path: path.display().to_string(),
        source,
    };
    let file = std::fs::File::open(&path).map_err(io)?;
    let (mut t, mut dp) = (Vec::new(), Vec::new());
    for line in std::io::BufReader::new(file).lines().skip(1) {
        let line = line.map_err(io)?;
        let mut it = line.split(',').map(str::parse::<f64>);
        match (it.next(), it.next()) {
            (Some(Ok(a)), Some(Ok(b))) => {
                t.push(a);
                dp.push(b);
            }
            _ => {
                return Err(CliError::BadOption {
                    option: "DIR",
                    message: format!("{}: malformed row '{line}'", path.display()),
                });
            }
        }
    }
    if t.len() < 2 {
        return Err(CliError::BadOption {
            option: "DIR",
            message: format!("{}: fewer than two rows", path.display()),
        });
    }
    let dt = t[1] - t[0];
    let start = t.partition_point(|&x| x < a.t_startup);
    let w = &dp[start..];
    let (mean, std) = mean_std(w);
    let jump = w
        .windows(2)
        .map(|p| (p[1] - p[0]).abs())
        .fold(0.0, f64::max);
    let jumps: Vec<f64> = w.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
    let (jump_mean, _) = mean_std(&jumps);
    println!(
        "{}",
        serde_json::json!({
            "rows": t.len(),
            "t_end": t[t.len() - 1],
            "t_startup": a.t_startup,
            "dp_mean_pa": mean,
            "dp_std_pa": std,
            "dp_min_pa": w.iter().copied().fold(f64::INFINITY, f64::min),
            "dp_max_pa": w.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            "frequency_hz": dominant_frequency(w, dt, 0.5, 20.0),
            "largest_one_step_jump_pa": jump,
            "mean_one_step_jump_pa": jump_mean,
        })
    );
    Ok(())
}
