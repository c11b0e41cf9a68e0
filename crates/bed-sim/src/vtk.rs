//! ParaView output: particles as XML PolyData (`.vtp`), gas fields as XML ImageData
//! (`.vti`, cell data on the structured grid), and `.pvd` collections that open a whole
//! run as one time series. Data arrays are binary by default (VTK's raw appended data:
//! per array a UInt64 byte count and the little-endian values, exact and about 40 %
//! smaller than text) or ASCII with every f64 in its shortest round-trip form (exact, and
//! readable in a text editor), as `output.vtk_format` says. Each file is written to a
//! temporary name and renamed, so ParaView never reads half a file.

use crate::SimError;
use crate::io::write_atomic;
use dem_contact::Particles;
use fv_gas::{GasSolver, Grid};
use std::fmt::Write as _;
use std::path::Path;

/// How the data arrays of a VTK file are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VtkFormat {
    /// Raw little-endian values appended after the XML (VTK's `appended`, `raw`).
    #[default]
    Binary,
    /// Text, every number in its shortest exact form.
    Ascii,
}

/// A value of a data array: its VTK type and its bytes.
trait Value: Copy + std::fmt::Debug {
    const TYPE: &'static str;
    fn append_le(self, out: &mut Vec<u8>);
}

impl Value for f64 {
    const TYPE: &'static str = "Float64";
    fn append_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl Value for i32 {
    const TYPE: &'static str = "Int32";
    fn append_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

/// A VTK XML file being written: the XML text and, in binary, the appended block.
struct Doc {
    format: VtkFormat,
    xml: String,
    appended: Vec<u8>,
}

impl Doc {
    /// A file of dataset `kind` (`PolyData`, `ImageData`).
    fn new(format: VtkFormat, kind: &str, capacity: usize) -> Self {
        let mut xml = String::with_capacity(capacity);
        xml.push_str(HEADER);
        let _ = writeln!(
            xml,
            "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        );
        Self {
            format,
            xml,
            appended: Vec::new(),
        }
    }

    /// A data array of `comps` components per tuple.
    fn array<T: Value>(&mut self, name: &str, comps: usize, v: impl IntoIterator<Item = T>) {
        let head = format!(
            "<DataArray type=\"{}\" Name=\"{name}\" NumberOfComponents=\"{comps}\"",
            T::TYPE
        );
        self.xml.push_str(&head);
        match self.format {
            VtkFormat::Ascii => {
                self.xml.push_str(" format=\"ascii\">\n");
                for (k, x) in v.into_iter().enumerate() {
                    let sep = if (k + 1).is_multiple_of(comps) {
                        '\n'
                    } else {
                        ' '
                    };
                    let _ = write!(self.xml, "{x:?}{sep}");
                }
                self.xml.push_str("</DataArray>\n");
            }
            VtkFormat::Binary => {
                let offset = self.appended.len();
                let _ = writeln!(self.xml, " format=\"appended\" offset=\"{offset}\"/>");
                // The UInt64 byte count, then the values.
                self.appended.extend_from_slice(&[0; 8]);
                for x in v {
                    x.append_le(&mut self.appended);
                }
                let len = (self.appended.len() - offset - 8) as u64;
                self.appended[offset..offset + 8].copy_from_slice(&len.to_le_bytes());
            }
        }
    }

    fn push(&mut self, xml: &str) {
        self.xml.push_str(xml);
    }

    /// The file's bytes, closing the `VTKFile` element.
    fn finish(mut self) -> Vec<u8> {
        if self.format == VtkFormat::Binary {
            self.xml.push_str("<AppendedData encoding=\"raw\">\n_");
        }
        let mut bytes = self.xml.into_bytes();
        if self.format == VtkFormat::Binary {
            bytes.extend_from_slice(&self.appended);
            bytes.extend_from_slice(b"\n</AppendedData>\n");
        }
        bytes.extend_from_slice(b"</VTKFile>\n");
        bytes
    }
}

const HEADER: &str = "<?xml version=\"1.0\"?>\n";

/// Writes the particles as PolyData: points at the centres, one vertex cell each, point
/// data `velocity` (m/s), `angular_velocity` (rad/s), `radius` (m), `id`, and
/// `initial_height` (m; `initial_height[id]`, for colouring the mixing).
pub fn write_particles_vtp(
    path: &Path,
    p: &Particles,
    initial_height: &[f64],
    format: VtkFormat,
) -> Result<(), SimError> {
    let n = p.len();
    let mut d = Doc::new(format, "PolyData", n * 200);
    d.push("<PolyData>\n");
    d.push(&format!(
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\">\n"
    ));
    d.push("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    d.array("velocity", 3, p.vel.iter().flatten().copied());
    d.array("angular_velocity", 3, p.omega.iter().flatten().copied());
    d.array("radius", 1, p.radius.iter().copied());
    d.array("id", 1, p.id.iter().map(|&i| f64::from(i)));
    let h0 = |i: u32| initial_height.get(i as usize).copied().unwrap_or(f64::NAN);
    d.array("initial_height", 1, p.id.iter().map(|&i| h0(i)));
    d.push("</PointData>\n<Points>\n");
    d.array("Points", 3, p.pos.iter().flatten().copied());
    d.push("</Points>\n<Verts>\n");
    // Particle counts are bounded far below i32::MAX by the scene's limits.
    let count = i32::try_from(n).unwrap_or(i32::MAX);
    d.array("connectivity", 1, 0..count);
    d.array("offsets", 1, 1..=count);
    d.push("</Verts>\n</Piece>\n</PolyData>\n");
    write_atomic(path, d.finish())
}

/// A cell field of a grid: its name, components per cell and values (cell-major).
pub struct CellField<'a> {
    /// The array's name in the file.
    pub name: &'a str,
    /// Components per cell (1 for a scalar, 3 for a vector).
    pub comps: usize,
    /// `comps` values per cell, in the grid's cell order.
    pub values: &'a [f64],
}

/// Writes cell fields of `grid` as ImageData; the first scalar and the first vector
/// field are the active ones.
pub fn write_cell_fields_vti(
    path: &Path,
    grid: &Grid,
    fields: &[CellField<'_>],
    format: VtkFormat,
) -> Result<(), SimError> {
    let g = grid;
    let extent = format!("0 {} 0 {} 0 {}", g.n[0], g.n[1], g.n[2]);
    let mut d = Doc::new(format, "ImageData", g.cells() * 100);
    d.push(&format!(
        "<ImageData WholeExtent=\"{extent}\" Origin=\"0 0 0\" Spacing=\"{:?} {:?} {:?}\">\n<Piece Extent=\"{extent}\">\n",
        g.h[0], g.h[1], g.h[2]
    ));
    let active = |comps: usize| fields.iter().find(|f| f.comps == comps).map(|f| f.name);
    let mut cell_data = String::from("<CellData");
    if let Some(s) = active(1) {
        let _ = write!(cell_data, " Scalars=\"{s}\"");
    }
    if let Some(v) = active(3) {
        let _ = write!(cell_data, " Vectors=\"{v}\"");
    }
    cell_data.push_str(">\n");
    d.push(&cell_data);
    for f in fields {
        d.array(f.name, f.comps, f.values.iter().copied());
    }
    d.push("</CellData>\n</Piece>\n</ImageData>\n");
    write_atomic(path, d.finish())
}

/// Writes the gas as ImageData with cell data `eps_g` (-), `p` (Pa, gauge) and `u_g`
/// (m/s, the interstitial velocity at the cell centre: the mean of its two faces).
pub fn write_gas_vti(path: &Path, gas: &GasSolver, format: VtkFormat) -> Result<(), SimError> {
    let g = gas.grid();
    let u: Vec<f64> = (0..g.cells()).flat_map(|c| gas.cell_velocity(c)).collect();
    let fields = [
        CellField {
            name: "eps_g",
            comps: 1,
            values: gas.porosity(),
        },
        CellField {
            name: "p",
            comps: 1,
            values: gas.pressure(),
        },
        CellField {
            name: "u_g",
            comps: 3,
            values: &u,
        },
    ];
    write_cell_fields_vti(path, g, &fields, format)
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

/// The value of attribute `name` in the tag text `tag`.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let s = tag.find(&key)? + key.len();
    let e = tag[s..].find('"')?;
    Some(&tag[s..s + e])
}

/// Reads back the named Float64 array of a file this module wrote, in either format
/// (for plots of snapshots).
pub fn read_array(path: &Path, name: &str) -> Result<Vec<f64>, SimError> {
    let bytes = std::fs::read(path).map_err(crate::io::io_err(path))?;
    let bad = |what: &str| SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, what.to_string()),
    };
    // The XML ends where the raw block starts; the block follows its `_`.
    let marker = b"<AppendedData encoding=\"raw\">\n_";
    let split = bytes.windows(marker.len()).position(|w| w == marker);
    let xml_end = split.unwrap_or(bytes.len());
    let text = std::str::from_utf8(&bytes[..xml_end]).map_err(|_| bad("not text"))?;
    let tag_text = format!("Name=\"{name}\"");
    let start = text
        .find(&tag_text)
        .ok_or_else(|| bad(&format!("no array {name}")))?;
    let body = &text[start..];
    let open = body.find('>').ok_or_else(|| bad("unterminated tag"))? + 1;
    let tag = &body[..open];
    if attribute(tag, "format") != Some("appended") {
        let close = body
            .find("</DataArray>")
            .ok_or_else(|| bad("unclosed array"))?;
        return body[open..close]
            .split_ascii_whitespace()
            .map(|x| {
                x.parse()
                    .map_err(|_| bad(&format!("bad number '{x}' in {name}")))
            })
            .collect();
    }
    let block = &bytes[split.ok_or_else(|| bad("no appended data"))? + marker.len()..];
    let offset: usize = attribute(tag, "offset")
        .and_then(|o| o.parse().ok())
        .ok_or_else(|| bad(&format!("array {name} has no offset")))?;
    let head = block
        .get(offset..offset + 8)
        .ok_or_else(|| bad(&format!("array {name} lies beyond the file's end")))?;
    let len = u64::from_le_bytes(head.try_into().expect("8 bytes"));
    let values = usize::try_from(len)
        .ok()
        .filter(|n| n.is_multiple_of(8))
        .and_then(|n| block.get(offset + 8..offset + 8 + n))
        .ok_or_else(|| bad(&format!("array {name}: {len} bytes do not fit the file")))?;
    Ok(values
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect())
}

/// `(time, file)` entries of a `.pvd` collection written by [`write_pvd`].
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>, SimError> {
    let text = std::fs::read_to_string(path).map_err(crate::io::io_err(path))?;
    Ok(text
        .lines()
        .filter_map(|l| {
            let t = attribute(l, "timestep")?.parse().ok()?;
            Some((t, attribute(l, "file")?.to_string()))
        })
        .collect())
}
