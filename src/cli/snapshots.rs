//! The particle pictures of `fluidbed report`, as the seed's Figs. 7, 8, 10 and 12:
//! which of a run's ParaView snapshots to draw (`--times`, or `--snapshots` evenly
//! spread), each read back from its `.vtp`, and drawn as discs coloured by initial
//! height or speed, with the gas picture of the same time beside it.

use super::{CliError, plot};
use std::path::Path;

/// What colours the particles of a picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Colouring {
    /// Height of the particle's centre at t = 0 (m): the mixing of the layers.
    InitialHeight,
    /// Magnitude of the particle's velocity (m/s).
    Speed,
}

impl Colouring {
    /// The picture's file name for the `k`-th time drawn.
    fn file(self, k: usize) -> String {
        match self {
            Colouring::InitialHeight => format!("snapshot_{k}.png"),
            Colouring::Speed => format!("speed_{k}.png"),
        }
    }
}

/// At most this many times may be drawn in one report.
pub const MAX_PICTURES: usize = 200;

/// One particle of a snapshot.
#[derive(Debug, Clone, Copy)]
pub struct Particle {
    /// Centre across the width (m).
    pub x: f64,
    /// Centre height (m).
    pub y: f64,
    /// Radius (m).
    pub radius: f64,
    /// Magnitude of its velocity (m/s).
    pub speed: f64,
    /// Height of its centre at t = 0 (m).
    pub initial_height: f64,
}

/// The particles of a ParaView particle snapshot (`vtk/particles_*.vtp`).
pub fn read_particles(path: &Path) -> Result<Vec<Particle>, CliError> {
    let get = |name| bed_sim::vtk::read_array(path, name).map_err(CliError::Sim);
    let (pos, vel, radius, h0) = (
        get("Points")?,
        get("velocity")?,
        get("radius")?,
        get("initial_height")?,
    );
    let n = radius.len();
    if pos.len() != 3 * n || vel.len() != 3 * n || h0.len() != n {
        return Err(CliError::BadOption {
            option: "DIR",
            message: format!(
                "{}: {n} radii but {} point coordinates, {} velocity components and {} initial heights",
                path.display(),
                pos.len(),
                vel.len(),
                h0.len()
            ),
        });
    }
    Ok((0..n)
        .map(|i| Particle {
            x: pos[3 * i],
            y: pos[3 * i + 1],
            radius: radius[i],
            speed: (vel[3 * i].powi(2) + vel[3 * i + 1].powi(2) + vel[3 * i + 2].powi(2)).sqrt(),
            initial_height: h0[i],
        })
        .collect())
}

/// The snapshots to draw, as indices into the collection's `entries` (time, file):
/// the one nearest each of `times` (each within half a snapshot interval of the
/// collection's span; a time drawn once), or `count` spread evenly from the first to
/// the last when `times` is empty.
pub fn chosen(
    entries: &[(f64, String)],
    times: &[f64],
    count: usize,
) -> Result<Vec<usize>, CliError> {
    let Some((first, last)) = entries.first().zip(entries.last()).map(|(a, b)| (a.0, b.0)) else {
        return Ok(Vec::new());
    };
    if times.is_empty() {
        let n = count.min(entries.len());
        return Ok((0..n)
            .map(|k| {
                if n == 1 {
                    entries.len() - 1
                } else {
                    k * (entries.len() - 1) / (n - 1)
                }
            })
            .collect());
    }
    if times.len() > MAX_PICTURES {
        return Err(CliError::BadOption {
            option: "--times",
            message: format!("{} times: at most {MAX_PICTURES}", times.len()),
        });
    }
    let half_gap = if entries.len() > 1 {
        0.5 * (last - first) / (entries.len() - 1) as f64
    } else {
        1e-9
    };
    let mut picks = Vec::new();
    for &t in times {
        if !(t.is_finite() && t >= first - half_gap && t <= last + half_gap) {
            return Err(CliError::BadOption {
                option: "--times",
                message: format!(
                    "{t} s: the run's particle snapshots span {first}-{last} s ({} of them)",
                    entries.len()
                ),
            });
        }
        let nearest = (0..entries.len())
            .min_by(|&a, &b| {
                (entries[a].0 - t)
                    .abs()
                    .total_cmp(&(entries[b].0 - t).abs())
            })
            .unwrap_or(0);
        if !picks.contains(&nearest) {
            picks.push(nearest);
        }
    }
    Ok(picks)
}

/// Where and how the pictures are drawn.
pub struct Pictures<'a> {
    /// The run's folder.
    pub run: &'a Path,
    /// The report's folder, where the PNGs go.
    pub out: &'a Path,
    /// The run's scene.
    pub scene: &'a bed_sim::Scene,
    /// The colourings, one picture each per time.
    pub colourings: &'a [Colouring],
}

/// Draws the particle pictures of the snapshots `picks` of `entries` (and the gas
/// picture of each time when the run has one); returns the figures for the report, as
/// (caption, path relative to the run folder).
pub fn draw(
    p: &Pictures<'_>,
    entries: &[(f64, String)],
    picks: &[usize],
) -> Result<Vec<(&'static str, String)>, CliError> {
    let snapshots = picks
        .iter()
        .map(|&i| read_particles(&p.run.join(&entries[i].1)))
        .collect::<Result<Vec<_>, _>>()?;
    // One speed scale for every picture, so that times compare by colour.
    let top_speed = snapshots
        .iter()
        .flatten()
        .map(|q| q.speed)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-3);
    let h0_range = plot::bounds(snapshots.iter().flatten().map(|q| q.initial_height));
    let bed = (p.scene.bed.width, p.scene.bed.height);
    let mut figures = Vec::new();
    for (k, (&i, particles)) in picks.iter().zip(&snapshots).enumerate() {
        let time = entries[i].0;
        for &c in p.colourings {
            let (scale, value): (_, fn(&Particle) -> f64) = match c {
                Colouring::InitialHeight => (
                    plot::ColourScale {
                        label: "height at t = 0 (m)",
                        lo: h0_range.0,
                        hi: h0_range.1,
                    },
                    |q| q.initial_height,
                ),
                Colouring::Speed => (
                    plot::ColourScale {
                        label: "speed (m/s)",
                        lo: 0.0,
                        hi: top_speed,
                    },
                    |q| q.speed,
                ),
            };
            let discs: Vec<plot::Disc> = particles
                .iter()
                .map(|q| plot::Disc {
                    x: q.x,
                    y: q.y,
                    radius: q.radius,
                    value: value(q),
                })
                .collect();
            let png = c.file(k);
            plot::particles(
                &p.out.join(&png),
                &format!("Particles at t = {time:.3} s"),
                bed,
                &discs,
                &scale,
            )?;
            figures.push(("Snapshot", format!("report/{png}")));
        }
        if let Some(gas) = super::report::gas_file(p.run, time)? {
            let png = format!("gas_{k}.png");
            super::report::gas_picture(
                &p.out.join(&png),
                &gas,
                &format!("t = {time:.3} s"),
                p.scene,
            )?;
            figures.push(("Gas", format!("report/{png}")));
        }
    }
    Ok(figures)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(times: &[f64]) -> Vec<(f64, String)> {
        times.iter().map(|&t| (t, format!("{t}.vtp"))).collect()
    }

    #[test]
    fn times_pick_the_nearest_snapshot_once_and_outside_ones_are_refused() {
        let e = entries(&[0.0, 0.1, 0.2, 0.3]);
        assert_eq!(chosen(&e, &[0.21, 0.0, 0.19, 0.34], 4).unwrap(), [2, 0, 3]);
        for t in [-0.06, 0.36, f64::NAN] {
            let err = chosen(&e, &[t], 4).unwrap_err().to_string();
            assert!(err.contains("--times") && err.contains("0-0.3 s"), "{err}");
        }
        let many = vec![0.1; MAX_PICTURES + 1];
        assert!(chosen(&e, &many, 4).is_err());
    }

    #[test]
    fn without_times_the_count_is_spread_from_first_to_last() {
        let e = entries(&[0.0, 0.1, 0.2, 0.3, 0.4]);
        assert_eq!(chosen(&e, &[], 3).unwrap(), [0, 2, 4]);
        assert_eq!(chosen(&e, &[], 1).unwrap(), [4]);
        assert_eq!(chosen(&e, &[], 9).unwrap(), [0, 1, 2, 3, 4]);
        assert!(chosen(&[], &[0.1], 3).unwrap().is_empty());
    }
}
