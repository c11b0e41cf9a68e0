use crate::GasError;

/// A uniform Cartesian grid of `n[0] × n[1] × n[2]` cells of size `h` (m), origin at 0.
/// x is the width, y the height (gravity along −y), z the thickness.
///
/// Pseudo-2D ([`Grid::planar`], `dims = 2`): one cell through the thickness, whose
/// size is the bed thickness, so cell volumes are those of the real bed; no velocity
/// through the thickness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Cells along x, y, z.
    pub n: [usize; 3],
    /// Cell sizes (m).
    pub h: [f64; 3],
    /// 2 (pseudo-2D) or 3.
    pub dims: usize,
}

impl Grid {
    /// A pseudo-2D grid: `nx × ny` cells over `width × height`, one cell of
    /// `thickness` through z.
    pub fn planar(
        nx: usize,
        ny: usize,
        width: f64,
        height: f64,
        thickness: f64,
    ) -> Result<Self, GasError> {
        Self::check(
            &[(nx, "nx"), (ny, "ny")],
            &[
                (width, "width"),
                (height, "height"),
                (thickness, "thickness"),
            ],
        )?;
        Ok(Self {
            n: [nx, ny, 1],
            h: [width / nx as f64, height / ny as f64, thickness],
            dims: 2,
        })
    }

    /// A 3D grid of `n` cells over `size` (m).
    pub fn spatial(n: [usize; 3], size: [f64; 3]) -> Result<Self, GasError> {
        Self::check(
            &[(n[0], "nx"), (n[1], "ny"), (n[2], "nz")],
            &[
                (size[0], "width"),
                (size[1], "height"),
                (size[2], "thickness"),
            ],
        )?;
        Ok(Self {
            n,
            h: [
                size[0] / n[0] as f64,
                size[1] / n[1] as f64,
                size[2] / n[2] as f64,
            ],
            dims: 3,
        })
    }

    fn check(
        counts: &[(usize, &'static str)],
        sizes: &[(f64, &'static str)],
    ) -> Result<(), GasError> {
        for &(c, field) in counts {
            if c == 0 || c > 1 << 14 {
                return Err(GasError::Parameter {
                    field,
                    value: c as f64,
                    allowed: "1 to 16384 cells",
                });
            }
        }
        for &(s, field) in sizes {
            if !(s.is_finite() && s > 0.0) {
                return Err(GasError::Parameter {
                    field,
                    value: s,
                    allowed: "> 0 m",
                });
            }
        }
        Ok(())
    }

    /// Number of cells.
    #[must_use]
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Cell index of `(i, j, k)`.
    ///
    /// # Panics
    /// If `(i, j, k)` lies outside the grid (see [`Grid::try_cell`]).
    #[inline]
    #[must_use]
    pub fn cell(&self, i: usize, j: usize, k: usize) -> usize {
        assert!(
            i < self.n[0] && j < self.n[1] && k < self.n[2],
            "Grid::cell(i = {i}, j = {j}, k = {k}) is outside the grid of {} x {} x {} cells",
            self.n[0],
            self.n[1],
            self.n[2]
        );
        self.index(i, j, k)
    }

    /// Cell index of `(i, j, k)`, or [`GasError::CellOutside`] if it lies outside.
    pub fn try_cell(&self, i: usize, j: usize, k: usize) -> Result<usize, GasError> {
        if i < self.n[0] && j < self.n[1] && k < self.n[2] {
            Ok(self.index(i, j, k))
        } else {
            Err(GasError::CellOutside {
                ijk: [i, j, k],
                n: self.n,
            })
        }
    }

    /// Cell index of `(i, j, k)` with no check, for the solver's loops, whose
    /// coordinates come from the grid itself.
    #[inline]
    pub(crate) fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.n[0] * (j + self.n[1] * k)
    }

    /// `(i, j, k)` of a cell index.
    #[inline]
    #[must_use]
    pub fn ijk(&self, c: usize) -> [usize; 3] {
        [
            c % self.n[0],
            (c / self.n[0]) % self.n[1],
            c / (self.n[0] * self.n[1]),
        ]
    }

    /// Cell volume (m³).
    #[must_use]
    pub fn cell_volume(&self) -> f64 {
        self.h[0] * self.h[1] * self.h[2]
    }

    /// Area of a face normal to direction `d` (m²).
    #[must_use]
    pub fn face_area(&self, d: usize) -> f64 {
        self.cell_volume() / self.h[d]
    }

    /// Dimensions of the lattice of faces normal to `d` (velocity component `d`).
    #[inline]
    #[must_use]
    pub fn face_dims(&self, d: usize) -> [usize; 3] {
        let mut f = self.n;
        f[d] += 1;
        f
    }

    /// Number of faces normal to `d`.
    #[must_use]
    pub fn faces(&self, d: usize) -> usize {
        let f = self.face_dims(d);
        f[0] * f[1] * f[2]
    }

    /// Index of the face normal to `d` at lattice position `(i, j, k)`.
    #[inline]
    #[must_use]
    pub fn face(&self, d: usize, i: usize, j: usize, k: usize) -> usize {
        // `face_dims(d)` without building the array: only the counts along x and y
        // enter the index.
        assert!(d < 3, "Grid::face(d = {d}, ..): expected d = 0, 1 or 2");
        let fx = self.n[0] + usize::from(d == 0);
        let fy = self.n[1] + usize::from(d == 1);
        i + fx * (j + fy * k)
    }

    /// Centre of cell `c` (m).
    #[must_use]
    pub fn cell_centre(&self, c: usize) -> [f64; 3] {
        let [i, j, k] = self.ijk(c);
        [
            (i as f64 + 0.5) * self.h[0],
            (j as f64 + 0.5) * self.h[1],
            (k as f64 + 0.5) * self.h[2],
        ]
    }

    /// The cell containing `x` (m); a point outside the grid is clamped to the nearest
    /// cell (see [`Grid::try_locate`] to refuse it).
    #[must_use]
    pub fn locate(&self, x: [f64; 3]) -> usize {
        let mut ijk = [0usize; 3];
        for d in 0..3 {
            let q = (x[d] / self.h[d]).floor();
            ijk[d] = if q < 0.0 {
                0
            } else {
                (q as usize).min(self.n[d] - 1)
            };
        }
        self.index(ijk[0], ijk[1], ijk[2])
    }

    /// The extent of the grid along x, y, z (m).
    #[must_use]
    pub fn size(&self) -> [f64; 3] {
        std::array::from_fn(|d| self.h[d] * self.n[d] as f64)
    }

    /// The cell containing `x` (m), or [`GasError::PointOutside`] for a point outside
    /// the closed box `[0, size]` per axis (or not finite). A point on the high end of
    /// an axis belongs to the last cell, as in [`Grid::locate`].
    pub fn try_locate(&self, x: [f64; 3]) -> Result<usize, GasError> {
        let size = self.size();
        if (0..3).all(|d| x[d] >= 0.0 && x[d] <= size[d]) {
            Ok(self.locate(x))
        } else {
            Err(GasError::PointOutside { x, size })
        }
    }
}
