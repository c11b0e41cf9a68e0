//! Files: the prepared bed (exact f64 text), the pressure-drop series, the summary.

use crate::{Scene, SimError};
use dem_contact::Particles;
use std::io::{BufRead, Write};
use std::path::Path;

pub(crate) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename, so a reader (or a
/// restart after a kill) never sees half a file.
pub(crate) fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), SimError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Writes particles as CSV `id,x,y,z,vx,vy,vz,wx,wy,wz,radius` with every f64 in its
/// shortest round-trip form, so reading it back is exact. Written to a temporary file
/// and renamed, so a reader never sees half a file.
pub fn write_particles(path: &Path, p: &Particles) -> Result<(), SimError> {
    let mut s = String::from("id,x,y,z,vx,vy,vz,wx,wy,wz,radius\n");
    for i in 0..p.len() {
        let (x, v, w) = (p.pos[i], p.vel[i], p.omega[i]);
        s.push_str(&format!(
            "{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
            p.id[i], x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], p.radius[i]
        ));
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    write_atomic(path, s)
}

/// Reads what [`write_particles`] wrote, with the given density (kg/m³).
pub fn read_particles(path: &Path, density: f64) -> Result<Particles, SimError> {
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    let mut p = Particles::default();
    for (n, line) in std::io::BufReader::new(file).lines().enumerate().skip(1) {
        let line = line.map_err(io_err(path))?;
        let bad = || SimError::Io {
            path: path.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("line {}: {line}", n + 1),
            ),
        };
        let v: Vec<f64> = line
            .split(',')
            .skip(1)
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        if v.len() != 10 {
            return Err(bad());
        }
        let i = p.push([v[0], v[1], v[2]], v[9], density)?;
        p.vel[i] = [v[3], v[4], v[5]];
        p.omega[i] = [v[6], v[7], v[8]];
    }
    Ok(p)
}

/// A CSV file that gets whole rows appended and flushed, so a killed run leaves only
/// complete rows.
#[derive(Debug)]
pub struct CsvLog {
    file: std::fs::File,
    buf: String,
    path: String,
    /// Bytes in the file after the last flush.
    written: u64,
}

impl CsvLog {
    /// Creates (truncates) `path` with `header`.
    pub fn create(path: &Path, header: &str) -> Result<Self, SimError> {
        let mut file = std::fs::File::create(path).map_err(io_err(path))?;
        writeln!(file, "{header}").map_err(io_err(path))?;
        Ok(Self {
            file,
            buf: String::new(),
            path: path.display().to_string(),
            written: header.len() as u64 + 1,
        })
    }

    /// Reopens `path` cut back to its first `len` bytes (the length recorded with a
    /// checkpoint), to append from there.
    pub fn resume(path: &Path, len: u64) -> Result<Self, SimError> {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io_err(path))?;
        let now = file.metadata().map_err(io_err(path))?.len();
        if now < len {
            return Err(SimError::Io {
                path: path.display().to_string(),
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("{now} bytes, shorter than the checkpoint's {len}"),
                ),
            });
        }
        file.set_len(len).map_err(io_err(path))?;
        Ok(Self {
            file,
            buf: String::new(),
            path: path.display().to_string(),
            written: len,
        })
    }

    /// Bytes in the file after the last flush.
    #[must_use]
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Queues one row (without the newline).
    pub fn row(&mut self, row: std::fmt::Arguments<'_>) {
        use std::fmt::Write as _;
        let _ = self.buf.write_fmt(row);
        self.buf.push('\n');
    }

    /// Writes the queued whole rows in one call.
    pub fn flush(&mut self) -> Result<(), SimError> {
        self.file
            .write_all(self.buf.as_bytes())
            .map_err(|source| SimError::Io {
                path: self.path.clone(),
                source,
            })?;
        self.written += self.buf.len() as u64;
        self.buf.clear();
        Ok(())
    }
}

/// The `dp` column of a `pressure_drop.csv` (`t,dp`).
pub fn read_pressure_drop(path: &Path) -> Result<Vec<f64>, SimError> {
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    let mut dp = Vec::new();
    for (n, line) in std::io::BufReader::new(file).lines().enumerate().skip(1) {
        let line = line.map_err(io_err(path))?;
        let v = line
            .split(',')
            .nth(1)
            .and_then(|x| x.parse::<f64>().ok())
            .ok_or_else(|| SimError::Io {
                path: path.display().to_string(),
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("line {}: '{line}' is not t,dp", n + 1),
                ),
            })?;
        dp.push(v);
    }
    Ok(dp)
}

/// The run's summary, written as `summary.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Mean pressure drop after the start-up (Pa).
    pub dp_mean_pa: f64,
    /// Its standard deviation (Pa).
    pub dp_std_pa: f64,
    /// Dominant fluctuation frequency (Hz), 0.5–20 Hz band; null if none.
    pub frequency_hz: Option<f64>,
    /// Start of the statistics window (s).
    pub t_startup: f64,
    /// Bed time reached (s).
    pub t_end: f64,
    /// Wall time of the fluidization (s).
    pub wall_seconds: f64,
    /// Packed-bed height at t = 0 (m, mean column top).
    pub bed_height_initial: f64,
    /// Bed height at t = 0.2 s relative to t = 0 (the seed's start-up expansion).
    pub expansion_at_0_2_s: Option<f64>,
    /// Bed weight over the cross-section (Pa): the pressure drop of a fully fluidized bed.
    pub bed_weight_pa: f64,
    /// DEM sub-steps per fluid step.
    pub dem_substeps: usize,
    /// The scene that ran.
    pub scene: Scene,
}

/// Writes `summary.json` atomically.
pub fn write_summary(path: &Path, s: &Summary) -> Result<(), SimError> {
    write_atomic(
        path,
        serde_json::to_string_pretty(s).expect("a summary serialises"),
    )
}
