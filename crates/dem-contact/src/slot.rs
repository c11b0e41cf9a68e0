//! Names of the slots of the packed arrays the step kernels read: a particle's contact
//! record (planar and 3D) and a contact's constants. Every index into these arrays goes
//! through these names.

/// A particle's planar contact record `[x, y, v_x, v_y, ω_z, R]` (m, m/s, rad/s, m); the
/// velocities are the predicted end-of-step ones for velocity Verlet.
pub(crate) mod planar {
    /// Centre x (m).
    pub const X: usize = 0;
    /// Centre y (m).
    pub const Y: usize = 1;
    /// Velocity x (m/s).
    pub const VX: usize = 2;
    /// Velocity y (m/s).
    pub const VY: usize = 3;
    /// Angular velocity about z (rad/s).
    pub const WZ: usize = 4;
    /// Radius (m).
    pub const R: usize = 5;
    /// Slots in a record.
    pub const LEN: usize = 6;

    /// A planar record.
    pub type Record = [f64; LEN];

    /// The record of a particle at `x` with velocity `v`, angular velocity `w` and
    /// radius `r`.
    #[inline(always)]
    pub fn record(x: [f64; 3], v: [f64; 3], w: [f64; 3], r: f64) -> Record {
        let mut rec = [0.0; LEN];
        rec[X] = x[0];
        rec[Y] = x[1];
        rec[VX] = v[0];
        rec[VY] = v[1];
        rec[WZ] = w[2];
        rec[R] = r;
        rec
    }
}

/// A particle's 3D contact record `[x, y, z, v_x, v_y, v_z, ω_x, ω_y, ω_z, R]` (m, m/s,
/// rad/s, m); the velocities are the predicted end-of-step ones for velocity Verlet.
pub(crate) mod spatial {
    /// Centre x (m).
    pub const X: usize = 0;
    /// Centre y (m).
    pub const Y: usize = 1;
    /// Centre z (m).
    pub const Z: usize = 2;
    /// Velocity x (m/s).
    pub const VX: usize = 3;
    /// Velocity y (m/s).
    pub const VY: usize = 4;
    /// Velocity z (m/s).
    pub const VZ: usize = 5;
    /// Angular velocity about x (rad/s).
    pub const WX: usize = 6;
    /// Angular velocity about y (rad/s).
    pub const WY: usize = 7;
    /// Angular velocity about z (rad/s).
    pub const WZ: usize = 8;
    /// Radius (m).
    pub const R: usize = 9;
    /// Slots in a record.
    pub const LEN: usize = 10;

    /// A 3D record.
    pub type Record = [f64; LEN];

    /// The record of a particle at `x` with velocity `v`, angular velocity `w` and
    /// radius `r`.
    #[inline(always)]
    pub fn record(x: [f64; 3], v: [f64; 3], w: [f64; 3], r: f64) -> Record {
        let mut rec = [0.0; LEN];
        rec[X] = x[0];
        rec[Y] = x[1];
        rec[Z] = x[2];
        rec[VX] = v[0];
        rec[VY] = v[1];
        rec[VZ] = v[2];
        rec[WX] = w[0];
        rec[WY] = w[1];
        rec[WZ] = w[2];
        rec[R] = r;
        rec
    }
}

/// A contact's constants from `ContactModel::pair_coefficients`, by effective mass and
/// radius: linear `[k_n, c_n, k_t, c_t]`; Hertz–Mindlin the factors that
/// `ContactModel::respond` multiplies by powers of the overlap,
/// `[k_hz, α √(m* k_hz), k_t0, α √(2/7 m* k_t0)]`.
pub(crate) mod coef {
    /// Normal stiffness (linear `k_n`, N/m; Hertz `k_hz = 4/3 E* √R*`, N/m^1.5).
    pub const K_N: usize = 0;
    /// Normal damping (linear `c_n`, N s/m; Hertz `α √(m* k_hz)`).
    pub const C_N: usize = 1;
    /// Tangential stiffness (linear `k_t`, N/m; Hertz `k_t0 = 8 G* √R*`).
    pub const K_T: usize = 2;
    /// Tangential damping (linear `c_t`, N s/m; Hertz `α √(2/7 m* k_t0)`).
    pub const C_T: usize = 3;
    /// Slots.
    pub const LEN: usize = 4;

    /// A contact's constants.
    pub type Coef = [f64; LEN];
}

/// Planar mode keeps a contact's scalar tangential history (along `t = (−n_y, n_x)`) in
/// this slot of its history 3-vector.
pub(crate) const PLANAR_SLIP: usize = 0;

/// Planar mode sums a particle's pair torques `Σ n × F_t` (z only) in this slot of its
/// pair-force sum, whose z force is always zero there.
pub(crate) const PLANAR_TORQUE: usize = 2;
