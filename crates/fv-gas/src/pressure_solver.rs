//! The choice of linear solver for the pressure equation: faer's sparse Cholesky, or
//! faer's preconditioned conjugate gradient warm-started from the last pressure.

use crate::GasError;

/// Default relative tolerance of the conjugate gradient, `|b − A p| ≤ rel_tol |b|`.
pub const DEFAULT_CG_REL_TOL: f64 = 1e-10;
/// Default most conjugate-gradient iterations of one solve before the direct fallback.
pub const DEFAULT_CG_MAX_ITERS: usize = 500;
/// Default iteration count above which the lagged Cholesky preconditioner is
/// refactorised.
pub const DEFAULT_REFACTOR_AFTER: usize = 10;
/// Largest relative tolerance accepted: beyond it a corrector's pressure no longer
/// conserves mass to anything like the direct solver's precision.
pub const MAX_CG_REL_TOL: f64 = 1e-2;

/// How the pressure equation of each PISO corrector is solved (`GasSettings::pressure_solver`).
///
/// The matrix is symmetric positive definite on a pattern fixed per grid; its values
/// change whenever the porosity, density or momentum coefficients do (every step in a
/// fluidized bed).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(from = "table::SolverTable", into = "table::SolverTable")
)]
pub enum PressureSolver {
    /// faer's sparse Cholesky: the numeric factorisation redone whenever a coefficient
    /// changed (the symbolic one once per grid), then two triangular solves per
    /// corrector. Exact to round-off; its cost per cell grows with the grid (fill-in).
    #[default]
    Direct,
    /// faer's preconditioned conjugate gradient
    /// (`faer::matrix_free::conjugate_gradient`), started from the pressure of the
    /// previous corrector or step. A solve that does not reach the tolerance within
    /// `max_iters` iterations (or meets a breakdown) is redone by a fresh Cholesky
    /// factorisation, counted in [`PressureCounts::fallbacks`]: an unconverged pressure
    /// is never returned.
    Cg {
        /// Relative tolerance on the residual, `|b − A p|₂ ≤ rel_tol |b|₂`, in
        /// `(0, 1e-2]` (default [`DEFAULT_CG_REL_TOL`]).
        rel_tol: f64,
        /// Most iterations of one solve (≥ 1) before the direct fallback (default
        /// [`DEFAULT_CG_MAX_ITERS`]).
        max_iters: usize,
        /// The preconditioner (default Jacobi).
        preconditioner: Preconditioner,
    },
}

/// The conjugate gradient's preconditioner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(
        from = "table::PreconditionerTable",
        into = "table::PreconditionerTable"
    )
)]
pub enum Preconditioner {
    /// The inverse of the matrix diagonal, recomputed with every new matrix: cheap to
    /// build and apply, iterations grow with the grid (about as its width).
    #[default]
    Jacobi,
    /// The Cholesky factor of an earlier step's matrix: refactorised (on the current
    /// matrix, for the next solve) only when a solve needed more than
    /// `refactor_after` iterations, so while the matrix changes slowly most steps skip
    /// the factorisation and iterate a few times with the old factor. A solver
    /// restored from a checkpoint starts with a fresh factor, so it continues to within
    /// the tolerance, not bit for bit.
    LaggedCholesky {
        /// Iterations of a solve (≥ 1) above which the factor is renewed (default
        /// [`DEFAULT_REFACTOR_AFTER`]).
        refactor_after: usize,
    },
}

/// Counts of the pressure solver's work since the solver was built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PressureCounts {
    /// Numeric Cholesky factorisations (direct solves, lagged preconditioners and
    /// fallbacks).
    pub refactorizations: u64,
    /// Pressure solves (one per PISO corrector).
    pub solves: u64,
    /// Conjugate-gradient iterations over all solves (0 for the direct solver).
    pub cg_iterations: u64,
    /// Conjugate-gradient solves that did not converge within `max_iters` (or broke
    /// down) and were redone by a fresh direct factorisation.
    pub fallbacks: u64,
}

impl PressureSolver {
    /// The conjugate gradient with the given settings, checked
    /// ([`PressureSolver::validate`]).
    pub fn try_cg(
        rel_tol: f64,
        max_iters: usize,
        preconditioner: Preconditioner,
    ) -> Result<Self, GasError> {
        let solver = Self::Cg {
            rel_tol,
            max_iters,
            preconditioner,
        };
        solver.validate()?;
        Ok(solver)
    }

    /// The conjugate gradient with the Jacobi preconditioner and the default tolerance
    /// and iteration limit.
    #[must_use]
    pub fn cg_jacobi() -> Self {
        Self::Cg {
            rel_tol: DEFAULT_CG_REL_TOL,
            max_iters: DEFAULT_CG_MAX_ITERS,
            preconditioner: Preconditioner::Jacobi,
        }
    }

    /// The conjugate gradient with the lagged Cholesky preconditioner and the default
    /// tolerance, iteration limit and refactorisation threshold.
    #[must_use]
    pub fn cg_lagged_cholesky() -> Self {
        Self::Cg {
            rel_tol: DEFAULT_CG_REL_TOL,
            max_iters: DEFAULT_CG_MAX_ITERS,
            preconditioner: Preconditioner::LaggedCholesky {
                refactor_after: DEFAULT_REFACTOR_AFTER,
            },
        }
    }

    /// Refuses settings out of range, naming the field (`pressure_solver.rel_tol`,
    /// `pressure_solver.max_iters`, `pressure_solver.refactor_after`), its value and
    /// the allowed range.
    pub fn validate(&self) -> Result<(), GasError> {
        let Self::Cg {
            rel_tol,
            max_iters,
            preconditioner,
        } = *self
        else {
            return Ok(());
        };
        let refuse = |field, value, allowed| {
            Err(GasError::Parameter {
                field,
                value,
                allowed,
            })
        };
        if !(rel_tol > 0.0 && rel_tol <= MAX_CG_REL_TOL) {
            return refuse("pressure_solver.rel_tol", rel_tol, "(0, 1e-2]");
        }
        if max_iters == 0 {
            return refuse("pressure_solver.max_iters", 0.0, ">= 1");
        }
        if let Preconditioner::LaggedCholesky { refactor_after: 0 } = preconditioner {
            return refuse("pressure_solver.refactor_after", 0.0, ">= 1");
        }
        Ok(())
    }
}

#[cfg(feature = "serde")]
mod table {
    //! The scene-file tables, `kind = "direct"` or `kind = "cg"` with optional
    //! `rel_tol`, `max_iters` and a `[preconditioner]` table (`kind = "jacobi"` or
    //! `"lagged-cholesky"` with an optional `refactor_after`): every key but `kind`
    //! optional, an unknown key refused, and the keys of another kind (left over when
    //! a scene changes only the `kind`) not applied.

    use super::{
        DEFAULT_CG_MAX_ITERS, DEFAULT_CG_REL_TOL, DEFAULT_REFACTOR_AFTER, Preconditioner,
        PressureSolver,
    };
    use serde::{Deserialize, Serialize};

    #[derive(Clone, Copy, Serialize, Deserialize)]
    #[serde(rename_all = "kebab-case")]
    pub(super) enum SolverKind {
        Direct,
        Cg,
    }

    #[derive(Clone, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(super) struct SolverTable {
        kind: SolverKind,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rel_tol: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_iters: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        preconditioner: Option<Preconditioner>,
    }

    #[derive(Clone, Copy, Serialize, Deserialize)]
    #[serde(rename_all = "kebab-case")]
    pub(super) enum PreconditionerKind {
        Jacobi,
        LaggedCholesky,
    }

    #[derive(Clone, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(super) struct PreconditionerTable {
        kind: PreconditionerKind,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        refactor_after: Option<usize>,
    }

    impl From<SolverTable> for PressureSolver {
        fn from(t: SolverTable) -> Self {
            match t.kind {
                SolverKind::Cg => Self::Cg {
                    rel_tol: t.rel_tol.unwrap_or(DEFAULT_CG_REL_TOL),
                    max_iters: t.max_iters.unwrap_or(DEFAULT_CG_MAX_ITERS),
                    preconditioner: t.preconditioner.unwrap_or_default(),
                },
                // The conjugate gradient's keys are left over when a scene switches
                // back by its `kind` alone: they do not apply.
                SolverKind::Direct => Self::Direct,
            }
        }
    }

    impl From<PressureSolver> for SolverTable {
        fn from(s: PressureSolver) -> Self {
            match s {
                PressureSolver::Direct => Self {
                    kind: SolverKind::Direct,
                    rel_tol: None,
                    max_iters: None,
                    preconditioner: None,
                },
                PressureSolver::Cg {
                    rel_tol,
                    max_iters,
                    preconditioner,
                } => Self {
                    kind: SolverKind::Cg,
                    rel_tol: Some(rel_tol),
                    max_iters: Some(max_iters),
                    preconditioner: Some(preconditioner),
                },
            }
        }
    }

    impl From<PreconditionerTable> for Preconditioner {
        fn from(t: PreconditionerTable) -> Self {
            match t.kind {
                // As for the solver's kind: a left-over `refactor_after` does not apply.
                PreconditionerKind::Jacobi => Self::Jacobi,
                PreconditionerKind::LaggedCholesky => Self::LaggedCholesky {
                    refactor_after: t.refactor_after.unwrap_or(DEFAULT_REFACTOR_AFTER),
                },
            }
        }
    }

    impl From<Preconditioner> for PreconditionerTable {
        fn from(p: Preconditioner) -> Self {
            match p {
                Preconditioner::Jacobi => Self {
                    kind: PreconditionerKind::Jacobi,
                    refactor_after: None,
                },
                Preconditioner::LaggedCholesky { refactor_after } => Self {
                    kind: PreconditionerKind::LaggedCholesky,
                    refactor_after: Some(refactor_after),
                },
            }
        }
    }
}
