//! The pressure equation `Σ_f c_f (p_P − p_nb) = r_P` on the cell grid: a symmetric
//! positive definite sparse matrix (a Dirichlet outlet or a pinned reference cell makes
//! it definite), factorised by faer's sparse Cholesky. The sparsity pattern is fixed per
//! grid: the symbolic factorisation is computed once, each step only redoes the numeric
//! one, and only when a coefficient changed.

use crate::GasError;
use faer::Side;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, Triplet};

/// Cell-to-cell coupling of a structured grid, with the positions of each coefficient in
/// the matrix's value array.
#[derive(Debug, Clone)]
pub(crate) struct PressureSystem {
    a: SparseColMat<usize, f64>,
    /// For link `l` between cells `(lo, hi)`: value positions of (lo,hi), (hi,lo).
    link_pos: Vec<[usize; 2]>,
    /// Value position of each diagonal entry.
    diag_pos: Vec<usize>,
    pub links: Vec<[usize; 2]>,
    symbolic: SymbolicLlt<usize>,
    numeric: Option<Llt<usize, f64>>,
    /// Coefficients of the current numeric factorisation.
    factored: Vec<f64>,
    pub refactorizations: u64,
    /// Whether to reuse the symbolic factorisation (the default; off only to measure).
    pub reuse_symbolic: bool,
}

fn position(a: &SparseColMat<usize, f64>, row: usize, col: usize) -> usize {
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let (s, e) = (cp[col], cp[col + 1]);
    s + ri[s..e].binary_search(&row).expect("entry in the pattern")
}

impl PressureSystem {
    /// A system over `n` cells coupled by `links` (each `[lo, hi]`, `lo < hi`).
    pub fn new(n: usize, links: Vec<[usize; 2]>) -> Result<Self, GasError> {
        let mut t = Vec::with_capacity(n + 2 * links.len());
        for c in 0..n {
            t.push(Triplet::new(c, c, 1.0));
        }
        for &[lo, hi] in &links {
            t.push(Triplet::new(lo, hi, 0.0));
            t.push(Triplet::new(hi, lo, 0.0));
        }
        let a = SparseColMat::try_new_from_triplets(n, n, &t)
            .map_err(|e| GasError::Solver(format!("pressure matrix: {e:?}")))?;
        let diag_pos = (0..n).map(|c| position(&a, c, c)).collect();
        let link_pos = links
            .iter()
            .map(|&[lo, hi]| [position(&a, lo, hi), position(&a, hi, lo)])
            .collect();
        let symbolic = SymbolicLlt::try_new(a.symbolic(), Side::Lower)
            .map_err(|e| GasError::Solver(format!("symbolic Cholesky: {e:?}")))?;
        Ok(Self {
            a,
            link_pos,
            diag_pos,
            links,
            symbolic,
            numeric: None,
            factored: Vec::new(),
            refactorizations: 0,
            reuse_symbolic: true,
        })
    }

    /// Sets the link coefficients `c_l` and the extra diagonal `d_P` (Dirichlet links to
    /// boundaries), and refactorises if anything changed.
    pub fn set(&mut self, link_coef: &[f64], diag_extra: &[f64]) -> Result<(), GasError> {
        let unchanged = self.numeric.is_some()
            && self.factored.len() == link_coef.len() + diag_extra.len()
            && self.factored[..link_coef.len()] == *link_coef
            && self.factored[link_coef.len()..] == *diag_extra;
        if unchanged {
            return Ok(());
        }
        {
            let val = self.a.val_mut();
            for (c, &p) in self.diag_pos.iter().enumerate() {
                val[p] = diag_extra[c];
            }
            for (l, &[p_lh, p_hl]) in self.link_pos.iter().enumerate() {
                val[p_lh] = -link_coef[l];
                val[p_hl] = -link_coef[l];
            }
            for (l, &[lo, hi]) in self.links.iter().enumerate() {
                val[self.diag_pos[lo]] += link_coef[l];
                val[self.diag_pos[hi]] += link_coef[l];
            }
        }
        let symbolic = if self.reuse_symbolic {
            self.symbolic.clone()
        } else {
            SymbolicLlt::try_new(self.a.symbolic(), Side::Lower)
                .map_err(|e| GasError::Solver(format!("symbolic Cholesky: {e:?}")))?
        };
        let llt = Llt::try_new_with_symbolic(symbolic, self.a.as_ref(), Side::Lower).map_err(|e| {
            GasError::Solver(format!(
                "pressure matrix not positive definite ({e:?}): is the domain closed with no pressure reference?"
            ))
        })?;
        self.numeric = Some(llt);
        self.factored.clear();
        self.factored.extend_from_slice(link_coef);
        self.factored.extend_from_slice(diag_extra);
        self.refactorizations += 1;
        Ok(())
    }

    /// Solves in place: `rhs` becomes the pressure.
    pub fn solve(&self, rhs: &mut [f64]) {
        let llt = self.numeric.as_ref().expect("set() before solve()");
        llt.solve_in_place(faer::ColMut::from_slice_mut(rhs));
    }
}
