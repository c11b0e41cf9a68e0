use std::f64::consts::PI;

/// The local state a drag correlation is evaluated at.
///
/// Fields are public so that a hot loop can fill a state from pre-validated data;
/// [`DragState::try_new`] checks every field and is the constructor for untrusted input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragState {
    /// Gas volume fraction (porosity) `eps_g`, in (0, 1].
    pub eps_g: f64,
    /// Slip speed `|u_g − v_p|` in m/s, ≥ 0.
    pub slip: f64,
    /// Particle diameter `d_p` in m, > 0.
    pub d_p: f64,
    /// Gas density `rho_g` in kg/m³, > 0.
    pub rho_g: f64,
    /// Gas dynamic viscosity `mu_g` in Pa s, > 0.
    pub mu_g: f64,
}

/// Why a [`DragState`] was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DragStateError {
    /// `eps_g` outside (0, 1] or not finite.
    #[error("eps_g = {0} is outside the allowed range (0, 1]")]
    Porosity(f64),
    /// Negative or non-finite slip speed.
    #[error("slip = {0} m/s must be finite and >= 0")]
    Slip(f64),
    /// Non-positive or non-finite particle diameter.
    #[error("d_p = {0} m must be finite and > 0")]
    Diameter(f64),
    /// Non-positive or non-finite gas density.
    #[error("rho_g = {0} kg/m^3 must be finite and > 0")]
    Density(f64),
    /// Non-positive or non-finite gas viscosity.
    #[error("mu_g = {0} Pa s must be finite and > 0")]
    Viscosity(f64),
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

impl DragState {
    /// A validated state: `eps_g` in (0, 1], `slip` ≥ 0, `d_p`, `rho_g`, `mu_g` > 0,
    /// all finite.
    pub fn try_new(
        eps_g: f64,
        slip: f64,
        d_p: f64,
        rho_g: f64,
        mu_g: f64,
    ) -> Result<Self, DragStateError> {
        let s = Self {
            eps_g,
            slip,
            d_p,
            rho_g,
            mu_g,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks the ranges documented on [`DragState::try_new`].
    pub fn validate(&self) -> Result<(), DragStateError> {
        if !(self.eps_g.is_finite() && self.eps_g > 0.0 && self.eps_g <= 1.0) {
            return Err(DragStateError::Porosity(self.eps_g));
        }
        if !(self.slip.is_finite() && self.slip >= 0.0) {
            return Err(DragStateError::Slip(self.slip));
        }
        if !positive(self.d_p) {
            return Err(DragStateError::Diameter(self.d_p));
        }
        if !positive(self.rho_g) {
            return Err(DragStateError::Density(self.rho_g));
        }
        if !positive(self.mu_g) {
            return Err(DragStateError::Viscosity(self.mu_g));
        }
        Ok(())
    }

    /// Solid volume fraction `eps_p = 1 − eps_g`.
    #[inline]
    #[must_use]
    pub fn eps_p(&self) -> f64 {
        1.0 - self.eps_g
    }

    /// Particle Reynolds number of the seed, `Re_p = eps_g rho_g d_p |u_g − v_p| / mu_g`
    /// (diameter based, superficial slip).
    #[inline]
    #[must_use]
    pub fn re_p(&self) -> f64 {
        self.eps_g * self.rho_g * self.d_p * self.slip / self.mu_g
    }

    /// Particle volume `V_p = π d_p³ / 6` in m³.
    #[inline]
    #[must_use]
    pub fn particle_volume(&self) -> f64 {
        PI * self.d_p.powi(3) / 6.0
    }

    /// The state with slip chosen so that [`DragState::re_p`] equals `re_p`.
    #[must_use]
    pub fn with_re_p(mut self, re_p: f64) -> Self {
        self.slip = re_p * self.mu_g / (self.eps_g * self.rho_g * self.d_p);
        self
    }
}
