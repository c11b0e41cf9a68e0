//! The pressure equation `Σ_f c_f (p_P − p_nb) = r_P` on the cell grid: a symmetric
//! positive definite sparse matrix (a Dirichlet outlet or a pinned reference cell makes
//! it definite), solved as [`PressureSolver`] says: factorised by faer's sparse
//! Cholesky, or by faer's preconditioned conjugate gradient (`cg`). The sparsity
//! pattern is fixed per grid: the symbolic factorisation (approximate minimum degree
//! ordering, elimination tree) is computed once, a numeric one only when a coefficient
//! changed (direct) or when the conjugate gradient asks for it (a lagged
//! preconditioner, a fallback). The factor's values, the preconditioner and faer's
//! scratch are held here, sized once, so a refactorisation or a solve allocates
//! nothing.

mod cg;

use crate::{GasError, Preconditioner, PressureCounts, PressureSolver};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Par, Side};
use std::sync::Arc;

/// Cell-to-cell coupling of a structured grid, with the positions of each coefficient in
/// the matrix's value array.
#[derive(Debug)]
pub(crate) struct PressureSystem {
    a: SparseColMat<usize, f64>,
    /// For link `l` between cells `(lo, hi)`: value positions of (lo,hi), (hi,lo).
    link_pos: Vec<[usize; 2]>,
    /// Value position of each diagonal entry.
    diag_pos: Vec<usize>,
    pub links: Vec<[usize; 2]>,
    /// Shared by clones: the pattern never changes.
    symbolic: Arc<SymbolicCholesky<usize>>,
    /// The numeric factor `L` in the layout of `symbolic`.
    l_values: Vec<f64>,
    /// Whether `l_values` holds the factor of the current coefficients.
    factored_ok: bool,
    /// Whether `l_values` holds the factor of some earlier coefficients (the lagged
    /// preconditioner).
    has_factor: bool,
    /// faer's scratch for a numeric factorisation, a solve and a conjugate gradient.
    scratch: Scratch,
    /// Coefficients the matrix values were filled from.
    filled: Vec<f64>,
    /// Whether the matrix values (and the factor, for the direct solver) are those of
    /// `filled`.
    filled_ok: bool,
    /// `1 / A_PP` per cell: the Jacobi preconditioner.
    inv_diag: Vec<f64>,
    /// The matrix values `l_values` was factorised from (the lagged preconditioner only:
    /// a restored solver refactorises them, so that it continues bit for bit).
    factor_values: Vec<f64>,
    method: PressureSolver,
    pub counts: PressureCounts,
    /// Whether to reuse the symbolic factorisation (the default; off only to measure).
    pub reuse_symbolic: bool,
}

fn position(a: &SparseColMat<usize, f64>, row: usize, col: usize) -> usize {
    let cp = a.symbolic().col_ptr();
    let ri = a.symbolic().row_idx();
    let (s, e) = (cp[col], cp[col + 1]);
    s + ri[s..e].binary_search(&row).expect("entry in the pattern")
}

/// The symbolic Cholesky factorisation of the pattern of `a` (lower triangle read).
fn symbolic_of(a: &SparseColMat<usize, f64>) -> Result<SymbolicCholesky<usize>, GasError> {
    factorize_symbolic_cholesky(
        a.symbolic(),
        Side::Lower,
        SymmetricOrdering::Amd,
        CholeskySymbolicParams::default(),
    )
    .map_err(|e| GasError::Solver(format!("symbolic Cholesky: {e:?}")))
}

/// Scratch for one numeric factorisation, one solve with `symbolic` or one conjugate
/// gradient of `method` on `a`, on one thread.
fn scratch_of(
    symbolic: &SymbolicCholesky<usize>,
    a: &SparseColMat<usize, f64>,
    method: &PressureSolver,
) -> Scratch {
    let direct = StackReq::any_of(&[
        symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
    ]);
    let iterative = match method {
        PressureSolver::Direct => StackReq::EMPTY,
        PressureSolver::Cg { preconditioner, .. } => cg::scratch(symbolic, a, preconditioner),
    };
    Scratch(MemBuffer::new(StackReq::any_of(&[direct, iterative])))
}

/// faer's work memory, opaque.
struct Scratch(MemBuffer);

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}

impl Clone for PressureSystem {
    fn clone(&self) -> Self {
        Self {
            a: self.a.clone(),
            link_pos: self.link_pos.clone(),
            diag_pos: self.diag_pos.clone(),
            links: self.links.clone(),
            symbolic: Arc::clone(&self.symbolic),
            l_values: self.l_values.clone(),
            factored_ok: self.factored_ok,
            has_factor: self.has_factor,
            scratch: scratch_of(&self.symbolic, &self.a, &self.method),
            filled: self.filled.clone(),
            filled_ok: self.filled_ok,
            inv_diag: self.inv_diag.clone(),
            factor_values: self.factor_values.clone(),
            method: self.method,
            counts: self.counts,
            reuse_symbolic: self.reuse_symbolic,
        }
    }
}

impl PressureSystem {
    /// A system over `n` cells coupled by `links` (each `[lo, hi]`, `lo < hi`), solved
    /// by `method`.
    pub fn new(n: usize, links: Vec<[usize; 2]>, method: PressureSolver) -> Result<Self, GasError> {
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
        let symbolic = Arc::new(symbolic_of(&a)?);
        let scratch = scratch_of(&symbolic, &a, &method);
        Ok(Self {
            l_values: vec![0.0; symbolic.len_val()],
            a,
            link_pos,
            diag_pos,
            links,
            symbolic,
            factored_ok: false,
            has_factor: false,
            scratch,
            filled: Vec::new(),
            filled_ok: false,
            inv_diag: vec![0.0; n],
            factor_values: Vec::new(),
            method,
            counts: PressureCounts::default(),
            reuse_symbolic: true,
        })
    }

    /// Sets the link coefficients `c_l` and the extra diagonal `d_P` (Dirichlet links to
    /// boundaries), if anything changed: the direct solver refactorises, the conjugate
    /// gradient renews its Jacobi preconditioner (or factorises for its lagged one when
    /// it has none yet).
    pub fn set(&mut self, link_coef: &[f64], diag_extra: &[f64]) -> Result<(), GasError> {
        let unchanged = self.filled_ok
            && self.filled.len() == link_coef.len() + diag_extra.len()
            && self.filled[..link_coef.len()] == *link_coef
            && self.filled[link_coef.len()..] == *diag_extra;
        if unchanged {
            return Ok(());
        }
        self.fill_values(link_coef, diag_extra);
        self.filled_ok = false;
        self.factored_ok = false;
        match self.method {
            PressureSolver::Direct => self.factorize()?,
            PressureSolver::Cg {
                preconditioner: Preconditioner::Jacobi,
                ..
            } => self.fill_inv_diag(),
            PressureSolver::Cg {
                preconditioner: Preconditioner::LaggedCholesky { .. },
                ..
            } => {
                if !self.has_factor {
                    self.factorize()?;
                }
            }
        }
        self.filled_ok = true;
        self.filled.clear();
        self.filled.extend_from_slice(link_coef);
        self.filled.extend_from_slice(diag_extra);
        Ok(())
    }

    /// The numeric Cholesky factorisation of the current matrix values into `l_values`.
    fn factorize(&mut self) -> Result<(), GasError> {
        if !self.reuse_symbolic {
            self.symbolic = Arc::new(symbolic_of(&self.a)?);
            self.scratch = scratch_of(&self.symbolic, &self.a, &self.method);
            self.l_values.resize(self.symbolic.len_val(), 0.0);
        }
        self.factored_ok = false;
        self.has_factor = false;
        self.symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                self.a.as_ref(),
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut self.scratch.0),
                Default::default(),
            )
            .map_err(|e| {
                GasError::Solver(format!(
                    "pressure matrix not positive definite ({e:?}): is the domain closed with no pressure reference?"
                ))
            })?;
        self.factored_ok = true;
        self.has_factor = true;
        self.counts.refactorizations += 1;
        if self.is_lagged() {
            self.factor_values.clear();
            self.factor_values.extend_from_slice(self.a.val());
        }
        Ok(())
    }

    fn is_lagged(&self) -> bool {
        matches!(
            self.method,
            PressureSolver::Cg {
                preconditioner: Preconditioner::LaggedCholesky { .. },
                ..
            }
        )
    }

    /// The matrix values of the lagged preconditioner's factor (empty for the other
    /// solvers, or before the first factorisation), for a checkpoint.
    pub fn lagged_factor_values(&self) -> &[f64] {
        if self.is_lagged() && self.has_factor {
            &self.factor_values
        } else {
            &[]
        }
    }

    /// Refactorises the lagged preconditioner from `values` (as
    /// [`PressureSystem::lagged_factor_values`] gave them), which gives the same factor;
    /// the matrix is refilled by the next [`PressureSystem::set`]. Refuses values of
    /// another pattern, and any values for a solver without a lagged factor.
    pub fn restore_lagged_factor(&mut self, values: &[f64]) -> Result<(), GasError> {
        if !self.is_lagged() {
            return Err(GasError::Solver(format!(
                "the state holds a lagged Cholesky factor ({} values) but the pressure solver is {:?}",
                values.len(),
                self.method
            )));
        }
        if values.len() != self.a.val().len() {
            return Err(GasError::Solver(format!(
                "the state's lagged factor has {} matrix values, the pressure matrix {}",
                values.len(),
                self.a.val().len()
            )));
        }
        self.a.val_mut().copy_from_slice(values);
        self.factorize()?;
        // The matrix values are the factor's, not those of any coefficients `set` saw.
        self.filled_ok = false;
        self.factored_ok = false;
        Ok(())
    }

    /// Writes the matrix values: `−c_l` off the diagonal, `d_P + Σ c_l` on it.
    fn fill_values(&mut self, link_coef: &[f64], diag_extra: &[f64]) {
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

    /// The Jacobi preconditioner of the current matrix values.
    fn fill_inv_diag(&mut self) {
        let val = self.a.val();
        for (inv, &p) in self.inv_diag.iter_mut().zip(&self.diag_pos) {
            *inv = 1.0 / val[p];
        }
    }

    /// Solves `A p = rhs` into `p`, which on entry holds the conjugate gradient's
    /// starting guess (the last pressure; the direct solver ignores it).
    pub fn solve(&mut self, rhs: &[f64], p: &mut [f64]) -> Result<(), GasError> {
        self.counts.solves += 1;
        let PressureSolver::Cg {
            rel_tol,
            max_iters,
            preconditioner,
        } = self.method
        else {
            p.copy_from_slice(rhs);
            self.solve_direct(p);
            return Ok(());
        };
        match self.iterate(rhs, p, rel_tol, max_iters, preconditioner) {
            Ok(iters) => {
                self.counts.cg_iterations += iters as u64;
                if let Preconditioner::LaggedCholesky { refactor_after } = preconditioner
                    && iters > refactor_after
                {
                    // The next solve with the factor of this matrix.
                    self.factorize()?;
                }
            }
            Err(spent) => {
                self.counts.cg_iterations += spent as u64;
                self.counts.fallbacks += 1;
                self.factorize()?;
                p.copy_from_slice(rhs);
                self.solve_direct(p);
            }
        }
        Ok(())
    }

    /// The two triangular solves with the factor of the current matrix, in place:
    /// `rhs` becomes the pressure.
    fn solve_direct(&mut self, rhs: &mut [f64]) {
        assert!(self.factored_ok, "set() before solve()");
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        llt.solve_in_place_with_conj(
            Conj::No,
            faer::MatMut::from_column_major_slice_mut(rhs, self.symbolic.nrows(), 1),
            Par::Seq,
            MemStack::new(&mut self.scratch.0),
        );
    }
}
