//! Scene validation as tables of rules: each row is a key, its value and its allowed
//! range, with the reason where the range is not obvious. Every number must also be
//! finite. The geometric checks that relate several keys follow the tables.

use crate::{Scene, SceneError};
use dem_contact::ContactLaw;
use std::fmt::Write as _;

mod particles;
pub use particles::MAX_SPECIES;

/// One bound of a range.
#[derive(Debug, Clone, Copy)]
enum Bound {
    None,
    Open(f64),
    Closed(f64),
}

/// A row of a validation table: `key = value` must lie within `[lo, hi]` (each bound
/// open or closed), with `unit` and an optional reason.
#[derive(Debug, Clone, Copy)]
struct Rule {
    key: &'static str,
    value: f64,
    lo: Bound,
    hi: Bound,
    unit: &'static str,
    why: &'static str,
}

impl Rule {
    fn new(key: &'static str, value: f64, unit: &'static str) -> Self {
        Self {
            key,
            value,
            lo: Bound::None,
            hi: Bound::None,
            unit,
            why: "",
        }
    }
    fn gt(mut self, lo: f64) -> Self {
        self.lo = Bound::Open(lo);
        self
    }
    fn ge(mut self, lo: f64) -> Self {
        self.lo = Bound::Closed(lo);
        self
    }
    fn lt(mut self, hi: f64) -> Self {
        self.hi = Bound::Open(hi);
        self
    }
    fn le(mut self, hi: f64) -> Self {
        self.hi = Bound::Closed(hi);
        self
    }
    fn why(mut self, why: &'static str) -> Self {
        self.why = why;
        self
    }

    fn holds(&self) -> bool {
        let v = self.value;
        let lo = match self.lo {
            Bound::None => true,
            Bound::Open(a) => v > a,
            Bound::Closed(a) => v >= a,
        };
        let hi = match self.hi {
            Bound::None => true,
            Bound::Open(b) => v < b,
            Bound::Closed(b) => v <= b,
        };
        v.is_finite() && lo && hi
    }

    fn allowed(&self) -> String {
        let mut s = match (self.lo, self.hi) {
            (Bound::None, Bound::None) => "finite".to_string(),
            (Bound::Open(a), Bound::None) => format!("> {a}"),
            (Bound::Closed(a), Bound::None) => format!(">= {a}"),
            (Bound::None, Bound::Open(b)) => format!("< {b}"),
            (Bound::None, Bound::Closed(b)) => format!("<= {b}"),
            (lo, hi) => {
                let (l, a) = match lo {
                    Bound::Open(a) => ('(', a),
                    Bound::Closed(a) => ('[', a),
                    Bound::None => ('(', f64::NEG_INFINITY),
                };
                let (r, b) = match hi {
                    Bound::Open(b) => (')', b),
                    Bound::Closed(b) => (']', b),
                    Bound::None => (')', f64::INFINITY),
                };
                format!("{l}{a}, {b}{r}")
            }
        };
        if !self.unit.is_empty() {
            let _ = write!(s, " {}", self.unit);
        }
        if !self.why.is_empty() {
            let _ = write!(s, " ({})", self.why);
        }
        s
    }

    fn check(&self) -> Result<(), SceneError> {
        if self.holds() {
            Ok(())
        } else {
            Err(SceneError::Range {
                key: self.key,
                value: self.value.to_string(),
                allowed: self.allowed(),
            })
        }
    }
}

fn all(rules: &[Rule]) -> Result<(), SceneError> {
    rules.iter().try_for_each(Rule::check)
}

/// A consistency check between keys: `Err` naming `key` unless `ok`.
fn require(
    ok: bool,
    key: &'static str,
    value: impl std::fmt::Display,
    allowed: impl Into<String>,
) -> Result<(), SceneError> {
    if ok {
        Ok(())
    } else {
        Err(SceneError::Range {
            key,
            value: value.to_string(),
            allowed: allowed.into(),
        })
    }
}

/// Most particles a scene may hold (memory: about 1 kB each with the neighbour list).
pub const MAX_PARTICLES: u64 = 10_000_000;
/// Most gas cells a scene may hold (the pressure factorisation's memory).
pub const MAX_CELLS: u64 = 4_000_000;
/// Most inlets.
pub const MAX_INLETS: usize = 64;
/// Most gas probes.
pub const MAX_PROBES: usize = 256;
/// Fastest inlet face velocity (m/s): the gas is solved at constant density, valid below
/// a Mach number of about 0.45.
pub const MAX_INLET_VELOCITY: f64 = 150.0;
/// Most points of an inlet schedule.
pub const MAX_SCHEDULE_POINTS: usize = 100_000;
/// Largest gravity component (m/s²).
pub const MAX_GRAVITY: f64 = 1000.0;

impl Scene {
    /// Checks every value's range and the consistency of the geometry; the error names
    /// the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), SceneError> {
        require(
            self.format == crate::SCENE_FORMAT,
            "format",
            self.format,
            format!(
                "{} (the scene format this build reads)",
                crate::SCENE_FORMAT
            ),
        )?;
        self.validate_scalars()?;
        self.validate_gas_density()?;
        self.validate_pressure_solver()?;
        self.validate_counts()?;
        self.validate_particles()?;
        self.validate_inlets()?;
        self.validate_gas_free()?;
        self.validate_relaxation()?;
        self.contact.law.prepare().map_err(|e| SceneError::Range {
            key: contact_key(&self.contact.law),
            value: format!("{:?}", self.contact.law),
            allowed: e.to_string(),
        })?;
        self.contact_pairs()?;
        self.validate_preparation_contact()?;
        self.validate_output()
    }

    /// `[preparation.contact]`: a valid law, not with species pairs (which the one
    /// preparation law would silently drop) nor with `keep_contacts` (springs built
    /// under another law).
    fn validate_preparation_contact(&self) -> Result<(), SceneError> {
        let Some(law) = self.preparation.contact else {
            return Ok(());
        };
        law.prepare().map_err(|e| SceneError::Range {
            key: "preparation.contact",
            value: format!("{law:?}"),
            allowed: e.to_string(),
        })?;
        require(
            self.contact.pairs.is_empty(),
            "preparation.contact",
            format!("{} [[contact.pairs]]", self.contact.pairs.len()),
            "not with [[contact.pairs]] (the preparation has one law for every pair)",
        )?;
        require(
            !self.preparation.keep_contacts,
            "preparation.contact",
            "with preparation.keep_contacts = true",
            "not with keep_contacts (the prepared springs belong to another law); positions only",
        )
    }

    fn validate_scalars(&self) -> Result<(), SceneError> {
        let (b, g) = (&self.bed, &self.gas);
        let (d, c, t, pr) = (&self.dem, &self.coupling, &self.time, &self.preparation);
        let gravity = |d: usize, key| {
            Rule::new(key, self.gravity[d], "m/s^2")
                .ge(-MAX_GRAVITY)
                .le(MAX_GRAVITY)
        };
        all(&[
            gravity(0, "gravity.0"),
            gravity(1, "gravity.1"),
            gravity(2, "gravity.2"),
            Rule::new("bed.width", b.width, "m").gt(0.0).le(100.0),
            Rule::new("bed.height", b.height, "m").gt(0.0).le(100.0),
            Rule::new("bed.thickness", b.thickness, "m")
                .gt(0.0)
                .le(100.0),
            Rule::new("gas.temperature", g.temperature, "K")
                .gt(0.0)
                .le(5000.0),
            Rule::new("gas.outlet_pressure", g.outlet_pressure, "Pa (absolute)")
                .gt(0.0)
                .le(1e8),
            Rule::new("gas.molar_mass", g.molar_mass, "kg/mol")
                .gt(0.0)
                .le(1.0),
            Rule::new("gas.viscosity", g.viscosity, "Pa s")
                .gt(0.0)
                .le(1.0),
            Rule::new("dem.steps_per_collision", d.steps_per_collision, "")
                .ge(5.0)
                .le(1000.0)
                .why("DEM steps per binary collision time; t_c/5 is the stability limit"),
            Rule::new("dem.skin_fraction", d.skin_fraction, "particle diameters")
                .gt(0.0)
                .le(2.0),
            Rule::new("coupling.eps_min", c.eps_min, "").gt(0.0).lt(1.0),
            Rule::new("time.fluid_dt", t.fluid_dt, "s")
                .ge(1e-8)
                .le(1e-3),
            Rule::new("time.t_end", t.t_end, "s").gt(0.0).le(1e5),
            Rule::new("time.t_startup", t.t_startup, "s")
                .ge(0.0)
                .lt(t.t_end)
                .why("the statistics window starts at t_startup and ends at time.t_end"),
            Rule::new("preparation.ke_threshold", pr.ke_threshold, "J").gt(0.0),
            Rule::new("preparation.t_min", pr.t_min, "s")
                .ge(0.0)
                .le(1e3),
            Rule::new("preparation.t_max", pr.t_max, "s")
                .gt(pr.t_min)
                .le(1e3)
                .why("after preparation.t_min"),
        ])
    }

    fn validate_gas_density(&self) -> Result<(), SceneError> {
        if let Some(rho) = self.gas.density {
            Rule::new("gas.density", rho, "kg/m^3")
                .ge(1e-3)
                .le(1e3)
                .check()?;
            return require(
                self.gas.density_model == crate::scene::GasDensityModel::Constant,
                "gas.density",
                rho,
                "only with density_model = \"constant\" (an ideal gas's density follows its pressure: give outlet_pressure, temperature and molar_mass instead)",
            );
        }
        let rho = self.gas_density();
        require(
            (1e-3..=1e3).contains(&rho),
            "gas.outlet_pressure/temperature/molar_mass",
            format!("a density of {rho:e} kg/m^3"),
            "a gas density (p M / R T) in [0.001, 1000] kg/m^3",
        )
    }

    /// `[gas.pressure_solver]`: the solver's own ranges (its only errors), under the
    /// scene's key.
    fn validate_pressure_solver(&self) -> Result<(), SceneError> {
        match self.gas.pressure_solver.validate() {
            Ok(()) => Ok(()),
            Err(fv_gas::GasError::Parameter {
                field,
                value,
                allowed,
            }) => {
                let key = match field {
                    "pressure_solver.rel_tol" => "gas.pressure_solver.rel_tol",
                    "pressure_solver.max_iters" => "gas.pressure_solver.max_iters",
                    "pressure_solver.refactor_after" => "gas.pressure_solver.refactor_after",
                    _ => "gas.pressure_solver",
                };
                require(false, key, value, allowed)
            }
            Err(e) => require(false, "gas.pressure_solver", e, "a valid pressure solver"),
        }
    }

    fn validate_counts(&self) -> Result<(), SceneError> {
        let g = &self.grid;
        for (key, n) in [("grid.nx", g.nx), ("grid.ny", g.ny), ("grid.nz", g.nz)] {
            require((1..=4096).contains(&n), key, n, "1 to 4096 cells")?;
        }
        if g.nz == 1 {
            require(
                self.gas_cells() <= MAX_CELLS,
                "grid.nx/ny",
                format!("{} x {}", g.nx, g.ny),
                format!("at most {MAX_CELLS} cells in all"),
            )?;
        } else {
            require(
                self.gas_cells() <= MAX_CELLS,
                "grid.nx/ny/nz",
                format!("{} x {} x {}", g.nx, g.ny, g.nz),
                format!("at most {MAX_CELLS} cells in all"),
            )?;
            require(
                self.dem.dimension == dem_contact::Dimension::Spatial,
                "grid.nz",
                g.nz,
                "1 for dem.dimension = \"planar\" (planar particles have no motion through the thickness for a 3D gas grid to resolve; several cells need \"spatial\")",
            )?;
        }
        require(
            (1..=10).contains(&self.gas.correctors),
            "gas.correctors",
            self.gas.correctors,
            "1 to 10",
        )
    }

    /// The bottom-face columns an inlet covers (face centres within its range).
    pub(crate) fn inlet_columns(&self, k: usize) -> std::ops::Range<usize> {
        let inlet = &self.inlets[k];
        let dx = self.bed.width / self.grid.nx as f64;
        let covered = |i: usize| {
            let x = (i as f64 + 0.5) * dx;
            x >= inlet.x_min && x <= inlet.x_max
        };
        let first = (0..self.grid.nx).find(|&i| covered(i));
        match first {
            Some(a) => {
                a..(a..self.grid.nx)
                    .find(|&i| !covered(i))
                    .unwrap_or(self.grid.nx)
            }
            None => 0..0,
        }
    }

    /// A scene without gas (`gas.enabled = false`) has nothing for inlets, probes or a
    /// pressure drop to act on: they are refused rather than ignored.
    fn validate_gas_free(&self) -> Result<(), SceneError> {
        if self.gas.enabled {
            return Ok(());
        }
        let without = "none in a scene without gas (gas.enabled = false)";
        require(
            self.inlets.is_empty(),
            "inlets",
            format!("{} inlets", self.inlets.len()),
            without,
        )?;
        require(
            self.output.probes.is_empty(),
            "output.probes",
            format!("{} probes", self.output.probes.len()),
            without,
        )?;
        require(
            self.output.dp_rows.is_none(),
            "output.dp_rows",
            format!("{:?}", self.output.dp_rows),
            without,
        )
    }

    /// The gas-cell layers through the depth an inlet covers (face centres within its
    /// z range; every layer without `z_min`/`z_max`).
    pub(crate) fn inlet_layers(&self, k: usize) -> std::ops::Range<usize> {
        let inlet = &self.inlets[k];
        let (nz, t) = (self.grid.nz, self.bed.thickness);
        let (lo, hi) = (inlet.z_min.unwrap_or(0.0), inlet.z_max.unwrap_or(t));
        let dz = t / nz as f64;
        let covered = |l: usize| {
            let z = (l as f64 + 0.5) * dz;
            z >= lo && z <= hi
        };
        match (0..nz).find(|&l| covered(l)) {
            Some(a) => a..(a..nz).find(|&l| !covered(l)).unwrap_or(nz),
            None => 0..0,
        }
    }

    /// `bed.thickness` over the depth of the bottom faces inlet `k` covers: exactly 1
    /// for an inlet through the whole depth (no `z_min`, `z_max`).
    pub(crate) fn inlet_depth_factor(&self, k: usize) -> f64 {
        let inlet = &self.inlets[k];
        if inlet.z_min.is_none() && inlet.z_max.is_none() {
            return 1.0;
        }
        let layers = self.inlet_layers(k).len() as f64;
        self.bed.thickness / (layers * (self.bed.thickness / self.grid.nz as f64))
    }

    /// An inlet's z keys: within `[0, bed.thickness]`, `z_min < z_max`, covering a
    /// layer's face centre; the whole thickness on a grid of one cell through it.
    fn validate_inlet_depth(&self, k: usize) -> Result<(), SceneError> {
        let (inlet, t) = (&self.inlets[k], self.bed.thickness);
        if inlet.z_min.is_none() && inlet.z_max.is_none() {
            return Ok(());
        }
        let (lo, hi) = (inlet.z_min.unwrap_or(0.0), inlet.z_max.unwrap_or(t));
        let on_wall = "the orifice must lie on the bottom wall, through bed.thickness";
        all(&[
            Rule::new("inlets.z_min", lo, "m").ge(0.0).why(on_wall),
            Rule::new("inlets.z_max", hi, "m").le(t).why(on_wall),
        ])?;
        let span = format!("[{lo}, {hi}]");
        require(
            lo < hi,
            "inlets.z_min/z_max",
            &span,
            format!("0 <= z_min < z_max <= bed.thickness = {t} m"),
        )?;
        require(
            self.grid.nz > 1 || (lo <= 0.0 && hi >= t),
            "inlets.z_min/z_max",
            &span,
            format!(
                "the whole thickness [0, {t}] m on a gas grid of one cell through it (grid.nz = 1): an inlet limited through the depth needs grid.nz > 1"
            ),
        )?;
        require(
            !self.inlet_layers(k).is_empty(),
            "inlets.z_min/z_max",
            &span,
            format!(
                "an inlet must cover at least one cell centre through the depth ({} m cells)",
                t / self.grid.nz as f64
            ),
        )
    }

    /// Whether inlets `j` and `k` share a bottom face: their columns and their layers
    /// overlap.
    fn inlets_share_a_face(&self, j: usize, k: usize) -> bool {
        let overlap = |a: std::ops::Range<usize>, c: std::ops::Range<usize>| {
            a.start < c.end && c.start < a.end
        };
        overlap(self.inlet_columns(j), self.inlet_columns(k))
            && overlap(self.inlet_layers(j), self.inlet_layers(k))
    }

    fn validate_inlets(&self) -> Result<(), SceneError> {
        let b = &self.bed;
        require(
            self.inlets.len() <= MAX_INLETS,
            "inlets",
            format!("{} inlets", self.inlets.len()),
            format!("at most {MAX_INLETS}"),
        )?;
        let dx = b.width / self.grid.nx as f64;
        for (k, inlet) in self.inlets.iter().enumerate() {
            all(&[
                Rule::new("inlets.x_min", inlet.x_min, "m")
                    .ge(0.0)
                    .why("the orifice must lie on the bottom wall"),
                Rule::new("inlets.x_max", inlet.x_max, "m")
                    .le(b.width)
                    .why("the orifice must lie on the bottom wall"),
            ])?;
            let span = format!("[{}, {}]", inlet.x_min, inlet.x_max);
            require(
                inlet.x_min < inlet.x_max,
                "inlets.x_min/x_max",
                &span,
                format!(
                    "0 <= x_min < x_max <= bed.width = {} m (the orifice must lie on the bottom wall)",
                    b.width
                ),
            )?;
            require(
                !self.inlet_columns(k).is_empty(),
                "inlets.x_min/x_max",
                &span,
                format!("an inlet must cover at least one cell centre ({dx} m cells)"),
            )?;
            self.validate_inlet_depth(k)?;
            for j in 0..k {
                require(
                    !self.inlets_share_a_face(j, k),
                    "inlets.x_min/x_max",
                    format!(
                        "inlet {} {span} and inlet {} [{}, {}]",
                        k + 1,
                        j + 1,
                        self.inlets[j].x_min,
                        self.inlets[j].x_max
                    ),
                    "inlets that do not share a bottom cell face (one velocity per face)",
                )?;
            }
            self.validate_inlet_speed(k)?;
        }
        Ok(())
    }

    /// The speed of inlet `k`, constant or at every schedule point: finite, within
    /// [0, MAX_INLET_VELOCITY] as a face velocity; a schedule's times finite, >= 0 and
    /// strictly increasing, with 1 to MAX_SCHEDULE_POINTS points.
    fn validate_inlet_speed(&self, k: usize) -> Result<(), SceneError> {
        use crate::{InletVelocity, VelocityProfile};
        let v = &self.inlets[k].velocity;
        let factor = v.face_factor(
            self.bed.width,
            self.inlet_covered_width(k),
            self.inlet_depth_factor(k),
        );
        let (key, t_key, why) = match v {
            InletVelocity::Face(_) => (
                "inlets.velocity",
                "inlets.velocity.points.t",
                "the face (jet) velocity; the gas is solved at constant density, valid below Mach 0.45",
            ),
            InletVelocity::Superficial(_) => (
                "inlets.superficial",
                "inlets.superficial.points.t",
                "the flow over the bed's cross-section: the face velocity superficial x cross-section / covered area must stay within 150 m/s (constant density, Mach 0.45)",
            ),
        };
        let at = |i: usize| match v.profile() {
            VelocityProfile::Constant(_) => format!("inlet {}", k + 1),
            VelocityProfile::Schedule(_) => format!("inlet {}, point {}", k + 1, i + 1),
        };
        for (i, &u) in v.profile().values().iter().enumerate() {
            Rule::new(key, u, "m/s")
                .ge(0.0)
                .le(MAX_INLET_VELOCITY / factor)
                .why(why)
                .check()
                .map_err(|e| located(e, &at(i)))?;
        }
        let VelocityProfile::Schedule(s) = v.profile() else {
            return Ok(());
        };
        require(
            (1..=MAX_SCHEDULE_POINTS).contains(&s.points.len()),
            key,
            format!("a schedule of {} points (inlet {})", s.points.len(), k + 1),
            format!("1 to {MAX_SCHEDULE_POINTS} points"),
        )?;
        for (i, p) in s.points.iter().enumerate() {
            let rule = Rule::new(t_key, p.t, "s").why("bed time; point times strictly increasing");
            let rule = if i == 0 {
                rule.ge(0.0)
            } else {
                rule.gt(s.points[i - 1].t)
            };
            rule.check().map_err(|e| located(e, &at(i)))?;
        }
        Ok(())
    }

    fn validate_output(&self) -> Result<(), SceneError> {
        let (o, dt) = (&self.output, self.time.fluid_dt);
        require(
            o.diagnostics_every >= 1,
            "output.diagnostics_every",
            o.diagnostics_every,
            ">= 1 fluid step",
        )?;
        require(
            o.flush_every >= 1,
            "output.flush_every",
            o.flush_every,
            ">= 1 fluid step",
        )?;
        require(
            o.probe_every >= 1,
            "output.probe_every",
            o.probe_every,
            ">= 1 fluid step",
        )?;
        require(
            o.probes.len() <= MAX_PROBES,
            "output.probes",
            format!("{} probes", o.probes.len()),
            format!("at most {MAX_PROBES}"),
        )?;
        let size = (self.bed.width, self.bed.height);
        for (k, pr) in o.probes.iter().enumerate() {
            if let Some(z) = pr.z {
                Rule::new("output.probes.z", z, "m")
                    .ge(0.0)
                    .le(self.bed.thickness)
                    .why("inside the bed")
                    .check()?;
            }
            let ok_name = !pr.name.is_empty()
                && pr.name.len() <= 64
                && pr
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            require(
                ok_name,
                "output.probes.name",
                &pr.name,
                "1 to 64 letters, digits, '_' or '-' (it prefixes the probe's CSV columns)",
            )?;
            require(
                !o.probes[..k].iter().any(|q| q.name == pr.name),
                "output.probes.name",
                &pr.name,
                "a name not used by another probe",
            )?;
            all(&[
                Rule::new("output.probes.x", pr.x, "m")
                    .ge(0.0)
                    .le(size.0)
                    .why("inside the bed"),
                Rule::new("output.probes.y", pr.y, "m")
                    .ge(0.0)
                    .le(size.1)
                    .why("inside the bed"),
            ])?;
        }
        if let Some([lower, upper]) = o.dp_rows {
            all(&[
                Rule::new("output.dp_rows.0", lower, "m")
                    .ge(0.0)
                    .le(size.1)
                    .why("inside the bed"),
                Rule::new("output.dp_rows.1", upper, "m")
                    .ge(0.0)
                    .le(size.1)
                    .why("inside the bed"),
            ])?;
            let row = |y: f64| {
                (y / (size.1 / self.grid.ny as f64))
                    .floor()
                    .min(self.grid.ny as f64 - 1.0)
            };
            require(
                row(lower) < row(upper),
                "output.dp_rows",
                format!("[{lower}, {upper}]"),
                "a lower height in a lower cell row than the upper height",
            )?;
        }
        for (key, every, none) in [
            ("output.vtk_every", o.vtk_every, "0: no snapshots"),
            (
                "output.checkpoint_every",
                o.checkpoint_every,
                "0: only at the start and the end",
            ),
        ] {
            require(
                every == 0.0 || (every.is_finite() && every >= dt),
                key,
                every,
                format!("0 or >= time.fluid_dt = {dt} s ({none})"),
            )?;
        }
        Ok(())
    }
}

/// `e` with `where_` (which inlet, which point) added to its value.
fn located(e: SceneError, where_: &str) -> SceneError {
    match e {
        SceneError::Range {
            key,
            value,
            allowed,
        } => SceneError::Range {
            key,
            value: format!("{value} ({where_})"),
            allowed,
        },
        other => other,
    }
}

fn contact_key(law: &ContactLaw) -> &'static str {
    match law {
        ContactLaw::Linear(_) => "contact (linear)",
        ContactLaw::HertzMindlin(_) => "contact (hertz-mindlin)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_print_their_range() {
        let r = Rule::new("time.fluid_dt", 0.0, "s").ge(1e-8).le(1e-3);
        assert_eq!(r.allowed(), "[0.00000001, 0.001] s");
        assert!(!r.holds());
        let r = Rule::new("k", f64::INFINITY, "").gt(0.0);
        assert!(!r.holds(), "infinity is refused");
        let r = Rule::new("k", f64::NAN, "").gt(0.0);
        assert!(!r.holds(), "NaN is refused");
        let r = Rule::new("k", 0.5, "").gt(0.0).lt(1.0).why("a fraction");
        assert!(r.holds());
        assert_eq!(r.allowed(), "(0, 1) (a fraction)");
    }
}
