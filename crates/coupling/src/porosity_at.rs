//! The porosity at each particle, kept between the particle fluid state calls of one
//! fluid step: the positions and the cell porosity are the same before and after the
//! gas step, so the second call reads the first call's values instead of
//! interpolating again.

use crate::sizes::same_bits;

/// The porosity at each particle (before the floor `eps_min`) and the cell porosity it
/// was read from, kept in [`crate::Stencils`].
#[derive(Debug, Clone, Default)]
pub(crate) struct PorosityAt {
    /// Per particle, the porosity the coupler's scheme reads at its centre.
    pub at: Vec<f64>,
    /// The cell porosity `at` was read from.
    from: Vec<f64>,
    /// Whether `at` is that of the stencils' current positions.
    read: bool,
}

impl PorosityAt {
    /// Whether `at` holds the porosity read from `eps` at the current positions. If
    /// not, `at` is sized for `n` particles and taken as read from `eps`: the caller
    /// fills every entry.
    pub fn kept(&mut self, eps: &[f64], n: usize) -> bool {
        if self.read && same_bits(&self.from, eps) {
            return true;
        }
        self.from.clear();
        self.from.extend_from_slice(eps);
        self.at.resize(n, 0.0);
        self.read = true;
        false
    }

    /// The values no longer match the particles (they moved).
    pub fn moved(&mut self) {
        self.read = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_only_for_the_same_cell_porosity_and_positions() {
        let mut a = PorosityAt::default();
        assert!(!a.kept(&[0.5, 0.6], 3));
        assert_eq!(a.at.len(), 3);
        assert!(a.kept(&[0.5, 0.6], 3));
        assert!(!a.kept(&[0.5, 0.7], 3), "another cell porosity");
        a.moved();
        assert!(!a.kept(&[0.5, 0.7], 3), "moved particles");
        assert!(a.kept(&[0.5, 0.7], 3));
    }
}
