//! The particle sizes a coupler sees in each cell: whether the particles are all of one
//! diameter (decided again only when the radii change), and per cell the moments
//! `Σ w d²` and `Σ w d³` of the Sauter mean diameter, deposited with the porosity's
//! weights once per set of positions and radii.

/// The size state of a particle set, kept in [`crate::Stencils`].
#[derive(Debug, Clone, Default)]
pub(crate) struct CellSizes {
    /// The radii the state is for (m); `None` before the first look.
    radius: Option<Vec<f64>>,
    /// Whether every radius has the same bits.
    uniform: bool,
    /// Per gas cell, `Σ_i w_ic d_i²` (m²) and `Σ_i w_ic d_i³` (m³).
    pub m2: Vec<f64>,
    pub m3: Vec<f64>,
    /// Whether `m2`, `m3` are those of the current positions and radii.
    pub deposited: bool,
}

impl CellSizes {
    /// Whether the particles of `radius` are all of one size. Compares the radii with
    /// those of the last call bit for bit and decides again (dropping the moments) only
    /// if they changed.
    pub fn uniform(&mut self, radius: &[f64]) -> bool {
        let same = self.radius.as_deref().is_some_and(|r| same_bits(r, radius));
        if !same {
            self.uniform = radius.iter().all(|r| r.to_bits() == radius[0].to_bits());
            let kept = self.radius.get_or_insert_with(Vec::new);
            kept.clear();
            kept.extend_from_slice(radius);
            self.deposited = false;
        }
        self.uniform
    }

    /// The moments no longer match the particles (they moved).
    pub fn moved(&mut self) {
        self.deposited = false;
    }
}

/// Whether two lists are the same bit for bit.
pub(crate) fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniformity_is_decided_again_only_when_the_radii_change() {
        let mut s = CellSizes::default();
        assert!(s.uniform(&[1e-3, 1e-3, 1e-3]));
        s.deposited = true;
        assert!(s.uniform(&[1e-3, 1e-3, 1e-3]));
        assert!(s.deposited, "unchanged radii keep the moments");
        assert!(!s.uniform(&[1e-3, 2e-3, 1e-3]));
        assert!(!s.deposited, "changed radii drop the moments");
        assert!(s.uniform(&[]));
    }
}
