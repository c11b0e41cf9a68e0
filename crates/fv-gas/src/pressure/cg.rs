//! The pressure equation by faer's preconditioned conjugate gradient: the preconditioners
//! (faer's diagonal operator for Jacobi; the sparse Cholesky factor wrapped as a faer
//! preconditioner) and one warm-started solve.

use super::PressureSystem;
use crate::Preconditioner;
use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::conjugate_gradient::{
    CgError, CgParams, conjugate_gradient, conjugate_gradient_scratch,
};
use faer::matrix_free::{InitialGuessStatus, LinOp, Precond};
use faer::sparse::SparseColMat;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky};
use faer::{ColRef, Conj, MatMut, MatRef, Par};

/// A Cholesky factor `L Lᵀ` of some matrix as the conjugate gradient's preconditioner:
/// `z = (L Lᵀ)⁻¹ r` by faer's two triangular solves.
#[derive(Debug)]
struct CholeskyPrecond<'a> {
    llt: LltRef<'a, usize, f64>,
}

impl LinOp<f64> for CholeskyPrecond<'_> {
    fn apply_scratch(&self, rhs_ncols: usize, par: Par) -> StackReq {
        self.llt
            .symbolic()
            .solve_in_place_scratch::<f64>(rhs_ncols, par)
    }

    fn nrows(&self) -> usize {
        self.llt.symbolic().nrows()
    }

    fn ncols(&self) -> usize {
        self.llt.symbolic().ncols()
    }

    fn apply(
        &self,
        mut out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        out.copy_from(rhs);
        self.apply_in_place(out, par, stack);
    }

    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        // Real: its conjugate is itself.
        self.apply(out, rhs, par, stack);
    }
}

impl Precond<f64> for CholeskyPrecond<'_> {
    fn apply_in_place_scratch(&self, rhs_ncols: usize, par: Par) -> StackReq {
        self.apply_scratch(rhs_ncols, par)
    }

    fn apply_in_place(&self, rhs: MatMut<'_, f64>, par: Par, stack: &mut MemStack) {
        self.llt.solve_in_place_with_conj(Conj::No, rhs, par, stack);
    }

    fn conj_apply_in_place(&self, rhs: MatMut<'_, f64>, par: Par, stack: &mut MemStack) {
        self.apply_in_place(rhs, par, stack);
    }
}

/// The work memory of one conjugate gradient on `a` with `preconditioner` (the Cholesky
/// one in the layout of `symbolic`), one right-hand side, one thread.
pub(super) fn scratch(
    symbolic: &SymbolicCholesky<usize>,
    a: &SparseColMat<usize, f64>,
    preconditioner: &Preconditioner,
) -> StackReq {
    let n = a.nrows();
    match preconditioner {
        Preconditioner::Jacobi => {
            let ones = vec![1.0; n];
            let jacobi = ColRef::from_slice(&ones).as_diagonal();
            conjugate_gradient_scratch(jacobi, a.as_ref(), 1, Par::Seq)
        }
        Preconditioner::LaggedCholesky { .. } => {
            let l_values = vec![0.0; symbolic.len_val()];
            let llt = LltRef::new(symbolic, &l_values);
            conjugate_gradient_scratch(CholeskyPrecond { llt }, a.as_ref(), 1, Par::Seq)
        }
    }
}

impl PressureSystem {
    /// One conjugate gradient from the guess in `p` to `|rhs − A p| ≤ rel_tol |rhs|`:
    /// its iterations; or, when it did not converge within `max_iters` or broke down
    /// (`p` then holds no answer), `Err` with the iterations spent (`max_iters`, or 0
    /// for a breakdown, whose count faer does not report).
    pub(super) fn iterate(
        &mut self,
        rhs: &[f64],
        p: &mut [f64],
        rel_tol: f64,
        max_iters: usize,
        preconditioner: Preconditioner,
    ) -> Result<usize, usize> {
        let n = rhs.len();
        let params = CgParams {
            initial_guess: InitialGuessStatus::MaybeNonZero,
            abs_tolerance: 0.0,
            rel_tolerance: rel_tol,
            max_iters,
            ..Default::default()
        };
        let (x, b) = (
            MatMut::from_column_major_slice_mut(p, n, 1),
            MatRef::from_column_major_slice(rhs, n, 1),
        );
        let stack = MemStack::new(&mut self.scratch.0);
        let a = self.a.as_ref();
        let info = match preconditioner {
            Preconditioner::Jacobi => {
                let jacobi = ColRef::from_slice(&self.inv_diag).as_diagonal();
                conjugate_gradient(x, jacobi, a, b, params, |_| {}, Par::Seq, stack)
            }
            Preconditioner::LaggedCholesky { .. } => {
                assert!(self.has_factor, "set() before solve()");
                let llt = LltRef::new(&self.symbolic, &self.l_values);
                let cholesky = CholeskyPrecond { llt };
                conjugate_gradient(x, cholesky, a, b, params, |_| {}, Par::Seq, stack)
            }
        };
        match info {
            Ok(info) => Ok(info.iter_count),
            Err(CgError::NoConvergence { .. }) => Err(max_iters),
            Err(_) => Err(0),
        }
    }
}
