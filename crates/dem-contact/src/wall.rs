/// A massive, fixed plane wall: the half-space behind `point` along `−normal` is solid.
/// Particles touch it with the same contact law as each other, with `m* = m` and
/// `R* = R` (seed §2.1).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Wall {
    /// A point on the plane (m).
    pub point: [f64; 3],
    /// Unit normal pointing into the domain.
    pub normal: [f64; 3],
}

impl Wall {
    /// A general plane through `point`; `normal` (pointing into the domain) is
    /// normalised here. Returns `None` for a zero or non-finite normal.
    #[must_use]
    pub fn plane(point: [f64; 3], normal: [f64; 3]) -> Option<Self> {
        let n = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        Some(Self {
            point,
            normal: [normal[0] / n, normal[1] / n, normal[2] / n],
        })
    }

    /// The six walls of the axis-aligned box `lo`–`hi` (x-, x+, y-, y+, z-, z+). In
    /// planar mode the two z walls are inactive.
    #[must_use]
    pub fn boxed(lo: [f64; 3], hi: [f64; 3]) -> Vec<Self> {
        let mut w = Vec::with_capacity(6);
        for k in 0..3 {
            let mut n = [0.0; 3];
            n[k] = 1.0;
            w.push(Self {
                point: lo,
                normal: n,
            });
            n[k] = -1.0;
            w.push(Self {
                point: hi,
                normal: n,
            });
        }
        w
    }

    /// Signed distance of `x` from the plane, positive inside the domain.
    #[inline(always)]
    #[must_use]
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        (x[0] - self.point[0]) * self.normal[0]
            + (x[1] - self.point[1]) * self.normal[1]
            + (x[2] - self.point[2]) * self.normal[2]
    }

    /// Whether the wall acts in planar mode (its normal lies in the x–y plane).
    #[must_use]
    pub fn is_in_plane(&self) -> bool {
        self.normal[2].abs() < 1e-12
    }
}
