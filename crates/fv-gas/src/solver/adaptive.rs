//! Stepping under the convective stability limit: the Courant rate of the current flow
//! and the step that cuts an over-long step into equal sub-steps.

use super::{GasSolver, MAX_SUBSTEPS, StepReport, check, check_field};
use crate::{Exchange, GasError};

impl GasSolver {
    /// The largest step the explicit convection accepts now:
    /// `max_courant / max_cells Σ_d |u_d| / h_d` (infinite at rest).
    #[must_use]
    pub fn max_stable_dt(&self) -> f64 {
        let (rate, _, _) = self.courant_rate();
        if rate > 0.0 {
            self.settings.max_courant / rate
        } else {
            f64::INFINITY
        }
    }

    /// `max over cells of Σ_d max(|u_d| on its faces) / h_d`, the cell, and its speed.
    pub(super) fn courant_rate(&self) -> (f64, usize, f64) {
        let g = &self.grid;
        let mut best = (0.0, 0, 0.0);
        for (c, faces) in self.cell_faces.iter().enumerate() {
            let mut rate = 0.0;
            let mut speed2 = 0.0;
            for (d, &[lo, hi]) in faces.iter().enumerate().take(g.dims) {
                let a = self.u[d][lo].abs();
                let b = self.u[d][hi].abs();
                let m = a.max(b);
                rate += m / g.h[d];
                speed2 += m * m;
            }
            if rate > best.0 {
                best = (rate, c, speed2.sqrt());
            }
        }
        best
    }

    /// Advances `dt` (s) like [`step`](Self::step), but when `dt` breaks the Courant
    /// limit the step is cut into `m` equal sub-steps, `m = ceil(dt / (0.9 dt_max))`
    /// with `dt_max` = [`max_stable_dt`](Self::max_stable_dt), re-cut if the flow
    /// accelerates within the step. The porosity moves linearly from its current value to
    /// `eps_new` over the sub-steps (so `d eps/dt` and mass conservation are those of the
    /// whole step); the exchange is held. Equal pieces keep `dt` the same from one step
    /// to the next while `m` is unchanged, so the pressure matrix is refactorised only
    /// when `m` changes. At most [`MAX_SUBSTEPS`]; beyond that the Courant error of the
    /// last attempt is returned.
    pub fn step_adaptive(
        &mut self,
        dt: f64,
        eps_new: &[f64],
        ex: &Exchange,
    ) -> Result<StepReport, GasError> {
        check(dt.is_finite() && dt > 0.0, "dt", dt, "> 0 s")?;
        let limit = self.max_stable_dt();
        let mut left_pieces = (dt / (0.9 * limit)).ceil() as usize;
        if dt <= limit || left_pieces > MAX_SUBSTEPS {
            // Within the limit: the plain step, no scratch. Beyond MAX_SUBSTEPS:
            // refused whole, with the limit, as `step` does.
            return self.step(dt, eps_new, ex);
        }
        let n = self.grid.cells();
        check_field("eps_g", eps_new, n, |e| e > 0.0 && e <= 1.0, "in (0, 1]")?;
        let eps_start = self.por.eps.clone();
        let mut eps_sub = vec![0.0; n];
        let mut left = dt;
        let mut report = StepReport {
            mass_residual: 0.0,
            predictor_sweeps: 0,
            courant: 0.0,
            substeps: 0,
            boundary_outflow: 0.0,
            pressure_iterations: 0,
        };
        while left_pieces > 0 {
            let h = left / left_pieces as f64;
            let frac = 1.0 - (left - h) / dt;
            blend(&mut eps_sub, &eps_start, eps_new, frac, left_pieces == 1);
            match self.step(h, &eps_sub, ex) {
                Ok(r) => {
                    report.absorb(&r);
                    left -= h;
                    left_pieces -= 1;
                }
                // The flow accelerated within the step: cut what is left finer.
                Err(GasError::TimeStep { limit, .. })
                    if report.substeps + left_pieces < MAX_SUBSTEPS =>
                {
                    left_pieces = ((left / (0.9 * limit)).ceil() as usize).max(left_pieces + 1);
                }
                Err(e) => return Err(e),
            }
        }
        Ok(report)
    }
}

/// `out = start + frac (end − start)`, or exactly `end` on the `last` piece.
fn blend(out: &mut [f64], start: &[f64], end: &[f64], frac: f64, last: bool) {
    for ((e, &a), &b) in out.iter_mut().zip(start).zip(end) {
        *e = if last { b } else { a + frac * (b - a) };
    }
}

impl StepReport {
    /// Adds sub-step `r` to the report of a whole step.
    fn absorb(&mut self, r: &StepReport) {
        self.mass_residual = self.mass_residual.max(r.mass_residual);
        self.predictor_sweeps += r.predictor_sweeps;
        self.courant = self.courant.max(r.courant);
        self.substeps += 1;
        self.boundary_outflow += r.boundary_outflow;
        self.pressure_iterations += r.pressure_iterations;
    }
}
