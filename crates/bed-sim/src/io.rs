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

/// The columns of a bed file; a bed of particles of several densities adds `mass_kg`.
const BED_HEADER: &str = "id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,radius_m";

/// Writes particles as CSV `id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,radius_m`
/// (and `mass_kg` when the particles are not all of one density: a mixture of species)
/// with every f64 in its shortest round-trip form, so reading it back is exact. Written
/// to a temporary file and renamed, so a reader never sees half a file.
pub fn write_particles(path: &Path, p: &Particles) -> Result<(), SimError> {
    let with_mass = !one_density(p);
    let mut s = String::from(BED_HEADER);
    s.push_str(if with_mass { ",mass_kg\n" } else { "\n" });
    for i in 0..p.len() {
        let (x, v, w) = (p.pos[i], p.vel[i], p.omega[i]);
        s.push_str(&format!(
            "{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            p.id[i], x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], p.radius[i]
        ));
        if with_mass {
            s.push_str(&format!(",{:?}", p.mass[i]));
        }
        s.push('\n');
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    write_atomic(path, s)
}

/// Whether every particle has the density of the first (to 1e-9 relative).
fn one_density(p: &Particles) -> bool {
    let rho = |i: usize| p.mass[i] / (4.0 / 3.0 * std::f64::consts::PI * p.radius[i].powi(3));
    (1..p.len()).all(|i| (rho(i) / rho(0) - 1.0).abs() <= 1e-9)
}

/// Fastest particle (or particle surface) in a bed file (m/s): a bed starts at or near
/// rest; faster is not a bed.
pub const MAX_BED_SPEED: f64 = 100.0;

/// Reads what [`write_particles`] wrote, as the packed bed of `scene` (the masses of
/// its `mass_kg` column, else of the scene's one particle density). Refused, naming the
/// file and the line: a file with no particles, a row that is not 11 numbers (12 with
/// `mass_kg`), a file without masses for a scene of several densities, a radius more
/// than a factor 2 outside the scene's radii (`particles.diameter / 2`, or those its
/// species draw), a centre outside the bed, and two particles overlapping by
/// more than 10 % of the smaller radius (a packed bed's contacts overlap by well under
/// 1 %; more is a file of another scene, or a placement that would explode), and a
/// particle faster than [`MAX_BED_SPEED`].
pub fn read_particles(path: &Path, scene: &Scene) -> Result<Particles, SimError> {
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    let bad = |what: String| SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, what),
    };
    let species = scene.species()?;
    let r_min = 0.5
        * species
            .iter()
            .map(|s| s.d_min())
            .fold(f64::INFINITY, f64::min);
    let r_scene = 0.5 * species.iter().map(|s| s.d_max()).fold(0.0, f64::max);
    let density = species[0].density;
    let one_density = species.iter().all(|s| s.density == density);
    let size = [scene.bed.width, scene.bed.height, scene.bed.thickness];
    let mut p = Particles::default();
    let mut lines = std::io::BufReader::new(file).lines().enumerate();
    let with_mass = match lines.next() {
        Some((_, header)) => header
            .map_err(io_err(path))?
            .trim_end()
            .ends_with(",mass_kg"),
        None => false,
    };
    if !with_mass && !one_density {
        return Err(bad(
            "has no mass_kg column, and the scene's species have several densities".into(),
        ));
    }
    let columns = if with_mass { 11 } else { 10 };
    for (n, line) in lines {
        let line = line.map_err(io_err(path))?;
        let row = || format!("line {}: '{}'", n + 1, clip(&line));
        let v: Vec<f64> = line
            .split(',')
            .skip(1)
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|_| bad(format!("{}: not id and {columns} numbers", row())))?;
        if v.len() != columns || v.iter().any(|x| !x.is_finite()) {
            return Err(bad(format!(
                "{}: not id and {columns} finite numbers",
                row()
            )));
        }
        if !(0.5 * r_min..=2.0 * r_scene).contains(&v[9]) {
            let scene_r = if r_min == r_scene {
                format!("{r_scene} m")
            } else {
                format!("[{r_min}, {r_scene}] m")
            };
            return Err(bad(format!(
                "{}: radius {} m is not within a factor 2 of the scene's {scene_r}",
                row(),
                v[9]
            )));
        }
        if with_mass && v[10] <= 0.0 {
            return Err(bad(format!("{}: mass {} kg is not > 0", row(), v[10])));
        }
        let speed = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5]).sqrt();
        let spin = (v[6] * v[6] + v[7] * v[7] + v[8] * v[8]).sqrt();
        if speed > MAX_BED_SPEED || spin * r_scene > MAX_BED_SPEED {
            return Err(bad(format!(
                "{}: speed {speed:e} m/s or surface speed {:e} m/s above {MAX_BED_SPEED} m/s",
                row(),
                spin * r_scene
            )));
        }
        if (0..3).any(|d| v[d] < 0.0 || v[d] > size[d]) {
            return Err(bad(format!(
                "{}: the centre lies outside the bed {size:?} m",
                row()
            )));
        }
        let i = p
            .push([v[0], v[1], v[2]], v[9], density)
            .map_err(|e| bad(format!("{}: {e}", row())))?;
        if with_mass {
            p.mass[i] = v[10];
        }
        p.vel[i] = [v[3], v[4], v[5]];
        p.omega[i] = [v[6], v[7], v[8]];
    }
    if p.is_empty() {
        return Err(bad("holds no particles (a header and no rows)".into()));
    }
    if let Some((a, b, overlap)) = deepest_overlap(&p) {
        return Err(bad(format!(
            "particles {a} and {b} (rows {} and {}) overlap by {overlap:.3e} m, more than 10 % of the smaller radius",
            a + 2,
            b + 2
        )));
    }
    Ok(p)
}

/// The first pair overlapping by more than 10 % of the smaller radius, found with a
/// uniform grid of cells one largest diameter wide (each pair is looked at once).
fn deepest_overlap(p: &Particles) -> Option<(usize, usize, f64)> {
    let h = 2.0 * p.radius.iter().copied().fold(0.0, f64::max);
    let key = |x: [f64; 3]| x.map(|c| (c / h).floor() as i64);
    let mut cells: std::collections::HashMap<[i64; 3], Vec<usize>> = Default::default();
    for i in 0..p.len() {
        cells.entry(key(p.pos[i])).or_default().push(i);
    }
    for i in 0..p.len() {
        let c = key(p.pos[i]);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &j in list.iter().filter(|&&j| j > i) {
                        let d2: f64 = (0..3).map(|d| (p.pos[i][d] - p.pos[j][d]).powi(2)).sum();
                        let overlap = p.radius[i] + p.radius[j] - d2.sqrt();
                        if overlap > 0.1 * p.radius[i].min(p.radius[j]) {
                            return Some((i, j, overlap));
                        }
                    }
                }
            }
        }
    }
    None
}

/// At most 120 characters of `line`.
fn clip(line: &str) -> String {
    if line.chars().count() > 120 {
        format!("{}…", line.chars().take(120).collect::<String>())
    } else {
        line.to_string()
    }
}

/// Decimals that write a bed time `k dt` so that consecutive fluid steps differ by at
/// least ten units of the last digit (6 for the seed's 1e-5 s, 8 for 1e-7 s).
#[must_use]
pub fn time_decimals(dt: f64) -> usize {
    (0..=15)
        .find(|&k| dt * 10f64.powi(k as i32) >= 10.0 * (1.0 - 1e-9))
        .unwrap_or(15)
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

/// A run's pressure-drop series (`pressure_drop.csv`): bed time (s) and Δp (Pa).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Bed time of each row (s), increasing.
    pub t: Vec<f64>,
    /// Δp of each row (Pa).
    pub dp: Vec<f64>,
}

/// Reads `pressure_drop.csv` (`t_s,dp_pa`); refuses, naming the line, a row that is not two
/// finite numbers or whose time does not increase.
pub fn read_pressure_drop(path: &Path) -> Result<Series, SimError> {
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    let mut s = Series::default();
    for (n, line) in std::io::BufReader::new(file).lines().enumerate().skip(1) {
        let line = line.map_err(io_err(path))?;
        let bad = |why: &str| SimError::Io {
            path: path.display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("line {}: '{}' {why}", n + 1, clip(&line)),
            ),
        };
        let v: Vec<f64> = line
            .split(',')
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|_| bad("is not t,dp"))?;
        if v.len() != 2 || !v.iter().all(|x| x.is_finite()) {
            return Err(bad("is not two finite numbers t,dp"));
        }
        if s.t.last().is_some_and(|&t| v[0] <= t) {
            return Err(bad("does not come after the row before it"));
        }
        s.t.push(v[0]);
        s.dp.push(v[1]);
    }
    Ok(s)
}

/// The named columns of a CSV log (`probes.csv`): the header's names and each column's
/// values; refuses a row of the wrong length or not numbers, by line.
pub fn read_columns(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), SimError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(String::from)
        .collect();
    let mut cols = vec![Vec::new(); names.len()];
    for (n, line) in lines.enumerate() {
        let v: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
        match v {
            Ok(v) if v.len() == names.len() => {
                cols.iter_mut().zip(v).for_each(|(c, x)| c.push(x));
            }
            _ => {
                return Err(SimError::Io {
                    path: path.display().to_string(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!(
                            "line {}: '{}' is not {} numbers",
                            n + 2,
                            clip(line),
                            names.len()
                        ),
                    ),
                });
            }
        }
    }
    Ok((names, cols))
}

/// Columns `t` (0) and `col` of a `diagnostics.csv`, skipping rows without that column.
pub fn read_diagnostics_column(path: &Path, col: usize) -> Result<Vec<(f64, f64)>, SimError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let v: Vec<f64> = l.split(',').filter_map(|x| x.parse().ok()).collect();
            (v.len() > col && v[0].is_finite() && v[col].is_finite()).then(|| (v[0], v[col]))
        })
        .collect())
}

/// The run's summary, written as `summary.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Mean pressure drop after the start-up (Pa).
    pub dp_mean_pa: f64,
    /// Its standard deviation (Pa).
    pub dp_std_pa: f64,
    /// Dominant fluctuation frequency (Hz), 0.5–20 Hz band; null if none (see
    /// `frequency_note`).
    pub frequency_hz: Option<f64>,
    /// Spectral resolution of the frequency (Hz): 1 / the Welch segment's length.
    pub frequency_resolution_hz: Option<f64>,
    /// Why there is no frequency, or what limits it.
    pub frequency_note: String,
    /// The autocorrelation's cross-check of the frequency (Hz), if periodic.
    pub frequency_autocorrelation_hz: Option<f64>,
    /// The average cycle frequency of Δp (Hz), a time-domain cross-check
    /// ([`crate::analysis::cycle_frequency`]); absent in summaries written before it.
    #[serde(default)]
    pub frequency_cycles_hz: Option<f64>,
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
    /// Where the packed bed came from (a prepared bed file, or `--bed FILE` with its
    /// hash).
    pub bed_source: String,
    /// The run's ledger: speed, where the wall time went, how close the run came to each
    /// stability limit, the parts of the model that were active, and warnings
    /// ([`crate::ledger`]). Absent in a summary written before the ledger existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ledger: Option<crate::ledger::Ledger>,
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
