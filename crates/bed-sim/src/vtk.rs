//! ParaView output: particles as XML PolyData (`.vtp`), the gas as XML ImageData
//! (`.vti`, cell data on the structured grid), and `.pvd` collections that open a whole
//! run as one time series. ASCII data arrays with every f64 in its shortest round-trip
//! form (exact, and readable in a text editor); each file is written to a temporary name
//! and renamed, so ParaView never reads half a file.

use crate::SimError;
use crate::io::write_atomic;
use dem_contact::Particles;
use fv_gas::GasSolver;
use std::fmt::Write as _;
use std::path::Path;

fn array<I: IntoIterator<Item = f64>>(out: &mut String, name: &str, comps: usize, v: I) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    );
    for (k, x) in v.into_iter().enumerate() {
        let _ = write!(
            out,
            "{x:?}{}",
            if (k + 1).is_multiple_of(comps) {
                '\n'
            } else {
                ' '
            }
        );
    }
    out.push_str("</DataArray>\n");
}

const HEADER: &str = "<?xml version=\"1.0\"?>\n";

/// Writes the particles as PolyData: points at the centres, one vertex cell each, point
/// data `velocity` (m/s), `angular_velocity` (rad/s), `radius` (m), `id`, and
/// `initial_height` (m; `initial_height[id]`, for colouring the mixing).
pub fn write_particles_vtp(
    path: &Path,
    p: &Particles,
    initial_height: &[f64],
) -> Result<(), SimError> {
    let n = p.len();
    let mut s = String::with_capacity(n * 200);
    s.push_str(HEADER);
    s.push_str("<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\">");
    s.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    array(&mut s, "velocity", 3, p.vel.iter().flatten().copied());
    array(
        &mut s,
        "angular_velocity",
        3,
        p.omega.iter().flatten().copied(),
    );
    array(&mut s, "radius", 1, p.radius.iter().copied());
    array(&mut s, "id", 1, p.id.iter().map(|&i| f64::from(i)));
    array(
        &mut s,
        "initial_height",
        1,
        p.id.iter()
            .map(|&i| initial_height.get(i as usize).copied().unwrap_or(f64::NAN)),
    );
    s.push_str("</PointData>\n<Points>\n");
    array(&mut s, "Points", 3, p.pos.iter().flatten().copied());
    s.push_str(
        "</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n",
    );
    for i in 0..n {
        let _ = write!(s, "{i} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 1..=n {
        let _ = write!(s, "{i} ");
    }
    s.push_str("\n</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    write_atomic(path, &s)
}

/// Writes the gas as ImageData with cell data `eps_g` (-), `p` (Pa, gauge) and `u_g`
/// (m/s, the interstitial velocity at the cell centre: the mean of its two faces).
pub fn write_gas_vti(path: &Path, gas: &GasSolver) -> Result<(), SimError> {
    let g = gas.grid();
    let extent = format!("0 {} 0 {} 0 {}", g.n[0], g.n[1], g.n[2]);
    let mut s = String::with_capacity(g.cells() * 100);
    s.push_str(HEADER);
    s.push_str("<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    let _ = writeln!(
        s,
        "<ImageData WholeExtent=\"{extent}\" Origin=\"0 0 0\" Spacing=\"{:?} {:?} {:?}\">",
        g.h[0], g.h[1], g.h[2]
    );
    let _ = writeln!(s, "<Piece Extent=\"{extent}\">");
    s.push_str("<CellData Scalars=\"eps_g\" Vectors=\"u_g\">\n");
    array(&mut s, "eps_g", 1, gas.porosity().iter().copied());
    array(&mut s, "p", 1, gas.pressure().iter().copied());
    array(
        &mut s,
        "u_g",
        3,
        (0..g.cells()).flat_map(|c| gas.cell_velocity(c)),
    );
    s.push_str("</CellData>\n</Piece>\n</ImageData>\n</VTKFile>\n");
    write_atomic(path, &s)
}

/// Writes a `.pvd` collection of `(time, file)` entries, file names relative to the
/// collection's folder.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<(), SimError> {
    let mut s = String::from(HEADER);
    s.push_str(
        "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in entries {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    write_atomic(path, &s)
}

/// Reads back the named Float64 array of a file this module wrote (for plots of
/// snapshots): the whitespace-separated numbers between its tags.
pub fn read_array(path: &Path, name: &str) -> Result<Vec<f64>, SimError> {
    let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let bad = |what: &str| SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, what.to_string()),
    };
    let tag = format!("Name=\"{name}\"");
    let start = text
        .find(&tag)
        .ok_or_else(|| bad(&format!("no array {name}")))?;
    let body = &text[start..];
    let open = body.find('>').ok_or_else(|| bad("unterminated tag"))? + 1;
    let close = body
        .find("</DataArray>")
        .ok_or_else(|| bad("unclosed array"))?;
    body[open..close]
        .split_ascii_whitespace()
        .map(|x| {
            x.parse()
                .map_err(|_| bad(&format!("bad number '{x}' in {name}")))
        })
        .collect()
}

/// `(time, file)` entries of a `.pvd` collection written by [`write_pvd`].
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>, SimError> {
    let text = std::fs::read_to_string(path).map_err(crate::io::io_err(path))?;
    let attr = |line: &str, name: &str| -> Option<String> {
        let key = format!("{name}=\"");
        let s = line.find(&key)? + key.len();
        let e = line[s..].find('"')?;
        Some(line[s..s + e].to_string())
    };
    Ok(text
        .lines()
        .filter_map(|l| Some((attr(l, "timestep")?.parse().ok()?, attr(l, "file")?)))
        .collect())
}
