//! The correlations. Each returns `beta / eps_p` in the seed's convention; see the crate
//! documentation for the convention and `docs/drag-correlations.md` for derivations.

use crate::{DragCorrelation, DragState};

/// Wen–Yu switch from Schiller–Naumann to Newton's `C_d = 0.44`.
const RE_NEWTON: f64 = 1000.0;

/// `C_d · |u_g − v_p|` of the Wen–Yu correlation, written so that it is finite at zero
/// slip: for `Re_p < 1000`, `C_d |u| = 24 mu_g/(eps_g rho_g d_p) (1 + 0.15 Re_p^0.687)`.
#[inline]
fn wen_yu_cd_slip(s: &DragState, re: f64) -> f64 {
    if re < RE_NEWTON {
        24.0 * s.mu_g / (s.eps_g * s.rho_g * s.d_p) * (1.0 + 0.15 * re.powf(0.687))
    } else {
        0.44 * s.slip
    }
}

/// Ergun part of the seed's Table 1 divided by `eps_p`:
/// `beta/eps_p = 150 eps_p mu_g/(eps_g² d_p²) + 1.75 rho_g |u|/(eps_g d_p)`.
#[inline]
fn ergun_b(s: &DragState) -> f64 {
    let (eg, d) = (s.eps_g, s.d_p);
    150.0 * s.eps_p() * s.mu_g / (eg * eg * d * d) + 1.75 * s.rho_g * s.slip / (eg * d)
}

/// Wen–Yu part of the seed's Table 1 divided by `eps_p`:
/// `beta/eps_p = 3/4 C_d rho_g |u| eps_g^−2.65 / d_p`.
#[inline]
fn wen_yu_b(s: &DragState) -> f64 {
    0.75 * wen_yu_cd_slip(s, s.re_p()) * s.rho_g / s.d_p * s.eps_g.powf(-2.65)
}

/// Gidaspow (1994) exactly as the seed's Table 1 prints it: Ergun (1952) for
/// `eps_g < 0.8`, Wen & Yu (1966) for `eps_g ≥ 0.8`.
///
/// ```text
/// beta = 150 eps_p² mu_g/(eps_g² d_p²) + 1.75 eps_p rho_g |u|/(eps_g d_p)     eps_g < 0.8
/// beta = 3/4 C_d eps_p rho_g |u| eps_g^−2.65 / d_p                          eps_g ≥ 0.8
/// C_d  = 24/Re_p (1 + 0.15 Re_p^0.687)  (Re_p < 1000),  0.44  (Re_p ≥ 1000)
/// ```
///
/// Discontinuous at `eps_g = 0.8` (the force roughly halves there at 1 m/s for 4 mm
/// particles in air). The usual Gidaspow beta (with `−eps_g ∇p`) is `eps_g` times this.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Gidaspow;

impl DragCorrelation for Gidaspow {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        if s.eps_g < 0.8 {
            ergun_b(s)
        } else {
            wen_yu_b(s)
        }
    }
    fn name(&self) -> &'static str {
        "gidaspow"
    }
}

/// The continuous Gidaspow model of the seed's eq. 9 (after Leboreiro et al. 2008):
/// Ergun below `eps_g = 0.7`, Wen–Yu above 0.8, and in between
///
/// ```text
/// beta = beta_E (0.8 − eps_g)/0.1 + beta_WY (eps_g − 0.7)/0.1
/// ```
///
/// Continuous in `eps_g`. (MFIX's `GIDASPOW_BLEND` uses an arctan switch instead; this is
/// the seed's linear blend.)
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GidaspowBlend;

impl DragCorrelation for GidaspowBlend {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        let eg = s.eps_g;
        if eg <= 0.7 {
            ergun_b(s)
        } else if eg >= 0.8 {
            wen_yu_b(s)
        } else {
            ergun_b(s) * (0.8 - eg) / 0.1 + wen_yu_b(s) * (eg - 0.7) / 0.1
        }
    }
    fn name(&self) -> &'static str {
        "gidaspow-blend"
    }
}

/// Di Felice (1994) as in the seed's Table 1:
///
/// ```text
/// beta = 3/4 C_d eps_p eps_g rho_g |u| eps_g^−chi / d_p
/// C_d  = (0.63 + 4.8/√Re_p)²        (Dallavalle)
/// chi  = 3.7 − 0.65 exp(−(1.5 − log10 Re_p)²/2)
/// ```
///
/// Evaluated as `beta/eps_p = 3/4 mu_g/d_p² (0.63 √Re_p + 4.8)² eps_g^−chi`, which is
/// finite at zero slip (where `chi → 3.7`). Continuous. MFIX's Di Felice uses the
/// Schiller–Naumann `C_d` instead of Dallavalle's; this follows the paper.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DiFelice;

impl DragCorrelation for DiFelice {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        let re = s.re_p();
        let chi = if re > 0.0 {
            let l = 1.5 - re.log10();
            3.7 - 0.65 * (-0.5 * l * l).exp()
        } else {
            3.7
        };
        let a = 0.63 * re.sqrt() + 4.8;
        0.75 * s.mu_g / (s.d_p * s.d_p) * a * a * s.eps_g.powf(-chi)
    }
    fn name(&self) -> &'static str {
        "di-felice"
    }
}

/// The extended Hill–Koch–Ladd correlation of Benyahia, Syamlal & O'Brien (2006), as in
/// the seed's Table 1, with `Re = eps_g rho_g d_p |u| / (2 mu_g)` (particle radius) and
/// `phi = eps_p`:
///
/// ```text
/// beta = 18 mu_g eps_g eps_p F / d_p²
/// F = 1 + 3/8 Re          phi ≤ 0.01 and Re ≤ (F2 − 1)/(3/8 − F3)
/// F = F0 + F1 Re²         phi > 0.01 and Re ≤ (F3 + √(F3² − 4 F1 (F0 − F2)))/(2 F1)
/// F = F2 + F3 Re          otherwise
/// ```
///
/// with `F0..F3` and the weight `w = exp(−10 (0.4 − phi)/phi)` of the seed's Table 1.
/// Where the seed leaves a point undefined it follows Benyahia et al. (2006): `F2` uses
/// the dense form `10 phi/eps_g³` for `phi ≥ 0.4` (the seed prints `> 0.4`), and the
/// second transition Reynolds number (which needs `F1`) is never evaluated for
/// `phi ≤ 0.01`. Benyahia's usual beta is `18 mu eps_g² eps_p F/d_p²`; the seed's is that
/// over `eps_g`.
///
/// Known discontinuities of the published blend: at `phi = 0.01` for `Re` below about 1
/// (`F` jumps from about 1.02 to 1.28); at `phi = 0.1` (`F1`'s two forms differ by
/// 1.6e-3 relative) and `phi = 0.0953` (`F3`'s differ by about 1e-5).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ehkl;

impl Ehkl {
    /// `(F0, F1, F2, F3)` of the seed's Table 1 at `phi = eps_p`. `F0` and `F1` are only
    /// defined (and only computed) for `phi > 0.01`; they are 0 otherwise.
    fn coefficients(phi: f64) -> [f64; 4] {
        let eg = 1.0 - phi;
        let dense = 10.0 * phi / (eg * eg * eg);
        let w = if phi > 0.0 {
            (-10.0 * (0.4 - phi) / phi).exp()
        } else {
            0.0
        };
        // phi ln phi -> 0 as phi -> 0; IEEE gives 0 * -inf = NaN.
        let phi_ln_phi = if phi > 0.0 { phi * phi.ln() } else { 0.0 };
        let head = 1.0 + 3.0 * (phi / 2.0).sqrt() + 135.0 / 64.0 * phi_ln_phi;
        let f2 = if phi < 0.4 {
            (1.0 - w) * (head + 17.89 * phi)
                / (1.0 + 0.681 * phi - 11.03 * phi * phi + 15.41 * phi.powi(3))
                + w * dense
        } else {
            dense
        };
        let f3 = if phi < 0.0953 {
            0.9351 * phi + 0.03667
        } else {
            0.0673 + 0.212 * phi + 0.0232 / eg.powi(5)
        };
        if phi <= 0.01 {
            return [0.0, 0.0, f2, f3];
        }
        let f0 = if phi < 0.4 {
            (1.0 - w) * (head + 17.14 * phi)
                / (1.0 + 0.681 * phi - 8.48 * phi * phi + 8.16 * phi.powi(3))
                + w * dense
        } else {
            dense
        };
        let f1 = if phi <= 0.1 {
            (2.0 / phi).sqrt() / 40.0
        } else {
            0.11 + 0.00051 * (11.6 * phi).exp()
        };
        [f0, f1, f2, f3]
    }

    fn transition_from(phi: f64, [f0, f1, f2, f3]: [f64; 4]) -> f64 {
        if phi <= 0.01 {
            (f2 - 1.0) / (3.0 / 8.0 - f3)
        } else {
            (f3 + (f3 * f3 - 4.0 * f1 * (f0 - f2)).sqrt()) / (2.0 * f1)
        }
    }

    /// The radius-based Reynolds number at which `F` switches to `F2 + F3 Re`:
    /// `(F2 − 1)/(3/8 − F3)` for `phi ≤ 0.01`, else
    /// `(F3 + √(F3² − 4 F1 (F0 − F2)))/(2 F1)`. `F` is continuous across it.
    #[must_use]
    pub fn transition_re(phi: f64) -> f64 {
        Self::transition_from(phi, Self::coefficients(phi))
    }

    /// The dimensionless drag `F(phi, Re)` of Benyahia et al. (2006), `Re` radius-based.
    #[must_use]
    pub fn f(phi: f64, re: f64) -> f64 {
        let c = Self::coefficients(phi);
        let [f0, f1, f2, f3] = c;
        if re > Self::transition_from(phi, c) {
            f2 + f3 * re
        } else if phi <= 0.01 {
            1.0 + 3.0 / 8.0 * re
        } else {
            f0 + f1 * re * re
        }
    }
}

impl DragCorrelation for Ehkl {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        let re = 0.5 * s.re_p();
        18.0 * s.mu_g * s.eps_g * Self::f(s.eps_p(), re) / (s.d_p * s.d_p)
    }
    fn name(&self) -> &'static str {
        "ehkl"
    }
}

/// Ergun (1952) for every porosity: the dense branch of [`Gidaspow`],
/// `beta = 150 eps_p² mu_g/(eps_g² d_p²) + 1.75 eps_p rho_g |u|/(eps_g d_p)`.
/// Meant for packed beds; at `eps_g → 1` it keeps a finite inertial force, not an
/// isolated-sphere drag.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ergun;

impl DragCorrelation for Ergun {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        ergun_b(s)
    }
    fn name(&self) -> &'static str {
        "ergun"
    }
}

/// Wen & Yu (1966) for every porosity: the dilute branch of [`Gidaspow`],
/// `beta = 3/4 C_d eps_p rho_g |u| eps_g^−2.65 / d_p` with the Schiller–Naumann `C_d`
/// (0.44 above `Re_p = 1000`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WenYu;

impl DragCorrelation for WenYu {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        wen_yu_b(s)
    }
    fn name(&self) -> &'static str {
        "wen-yu"
    }
}

/// Beetstra, van der Hoef & Kuipers (2007), from lattice-Boltzmann simulations of
/// monodisperse arrays, with `phi = eps_p`, `Re = eps_g rho_g d_p |u|/mu_g`:
///
/// ```text
/// F = 10 phi/eps_g² + eps_g² (1 + 1.5 √phi)
///   + 0.413 Re/(24 eps_g²) · (1/eps_g + 3 eps_g phi + 8.4 Re^−0.343)
///                          / (1 + 10^(3 phi) Re^−(1 + 4 phi)/2)
/// ```
///
/// Their `F` is the drag alone (the mean pressure-gradient share excluded), normalised
/// by the Stokes drag at the superficial slip, `3 π mu_g d_p eps_g |u|`. The total fluid
/// force is the drag over `eps_g`, so the seed-convention coefficient is
/// `beta = 18 mu_g eps_p F / d_p²` (the usual one, `18 mu_g eps_g eps_p F/d_p²`, is
/// MFIX's `DRAG_BVK`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Beetstra;

impl Beetstra {
    /// The normalised drag `F(phi, Re)`, written to be finite at `Re = 0`.
    #[must_use]
    pub fn f(phi: f64, re: f64) -> f64 {
        let eg = 1.0 - phi;
        let a = 0.5 + 2.0 * phi;
        let re_a = re.powf(a);
        let inertial = 0.413 / (24.0 * eg * eg)
            * (re / eg + 3.0 * eg * phi * re + 8.4 * re.powf(0.657))
            * (re_a / (re_a + 10f64.powf(3.0 * phi)));
        10.0 * phi / (eg * eg) + eg * eg * (1.0 + 1.5 * phi.sqrt()) + inertial
    }
}

impl DragCorrelation for Beetstra {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        18.0 * s.mu_g * Self::f(s.eps_p(), s.re_p()) / (s.d_p * s.d_p)
    }
    fn name(&self) -> &'static str {
        "beetstra"
    }
}

/// Tenneti, Garg & Subramaniam (2011), from particle-resolved DNS of fixed random arrays,
/// `phi = eps_p`, `Re = eps_g rho_g d_p |u|/mu_g`:
///
/// ```text
/// F = (1 + 0.15 Re^0.687)/eps_g³ + 5.81 phi/eps_g³ + 0.48 phi^(1/3)/eps_g⁴
///   + phi³ Re (0.95 + 0.61 phi³/eps_g²)
/// ```
///
/// normalised by `3 π mu_g d_p eps_g |u|`. Tenneti et al. report the *total* fluid force
/// (mean pressure gradient included), so the seed-convention coefficient is
/// `beta = 18 mu_g eps_g eps_p F / d_p²`. Codes that read `F` as drag alone use `1/eps_g`
/// times this; see `docs/drag-correlations.md`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tenneti;

impl Tenneti {
    /// The normalised total force `F(phi, Re)`.
    #[must_use]
    pub fn f(phi: f64, re: f64) -> f64 {
        let eg = 1.0 - phi;
        let eg3 = eg * eg * eg;
        let phi3 = phi * phi * phi;
        (1.0 + 0.15 * re.powf(0.687)) / eg3
            + 5.81 * phi / eg3
            + 0.48 * phi.cbrt() / (eg3 * eg)
            + phi3 * re * (0.95 + 0.61 * phi3 / (eg * eg))
    }
}

impl DragCorrelation for Tenneti {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        18.0 * s.mu_g * s.eps_g * Self::f(s.eps_p(), s.re_p()) / (s.d_p * s.d_p)
    }
    fn name(&self) -> &'static str {
        "tenneti"
    }
}

/// The run-time choice of a drag correlation; a scene file names it, e.g.
/// `[drag]` / `model = "di-felice"`. Dispatch is a `match`, so a loop over particles
/// pays no virtual call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum DragModel {
    /// [`Gidaspow`]
    #[default]
    Gidaspow,
    /// [`GidaspowBlend`]
    GidaspowBlend,
    /// [`DiFelice`]
    DiFelice,
    /// [`Ehkl`]
    Ehkl,
    /// [`Ergun`]
    Ergun,
    /// [`WenYu`]
    WenYu,
    /// [`Beetstra`]
    Beetstra,
    /// [`Tenneti`]
    Tenneti,
}

/// A drag model name that is not one of [`DragModel::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown drag model '{name}'; valid names: {}", DragModel::names().join(", "))]
pub struct UnknownModelError {
    /// The name that was given.
    pub name: String,
}

impl DragModel {
    /// Every model, in documentation order.
    pub const ALL: [DragModel; 8] = [
        DragModel::Gidaspow,
        DragModel::GidaspowBlend,
        DragModel::DiFelice,
        DragModel::Ehkl,
        DragModel::Ergun,
        DragModel::WenYu,
        DragModel::Beetstra,
        DragModel::Tenneti,
    ];

    /// The three models the seed paper compares.
    pub const SEED: [DragModel; 3] = [DragModel::Gidaspow, DragModel::DiFelice, DragModel::Ehkl];

    /// The names accepted by [`str::parse`].
    #[must_use]
    pub fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|m| m.name()).collect()
    }

    /// Whether `beta` is documented as continuous in `eps_g` (away from the Wen–Yu
    /// `Re_p = 1000` switch and EHKL's small published-coefficient jumps).
    #[must_use]
    pub fn is_continuous_in_porosity(self) -> bool {
        !matches!(self, DragModel::Gidaspow | DragModel::Ehkl)
    }
}

impl DragCorrelation for DragModel {
    #[inline]
    fn beta_per_solid_fraction(&self, s: &DragState) -> f64 {
        match self {
            DragModel::Gidaspow => Gidaspow.beta_per_solid_fraction(s),
            DragModel::GidaspowBlend => GidaspowBlend.beta_per_solid_fraction(s),
            DragModel::DiFelice => DiFelice.beta_per_solid_fraction(s),
            DragModel::Ehkl => Ehkl.beta_per_solid_fraction(s),
            DragModel::Ergun => Ergun.beta_per_solid_fraction(s),
            DragModel::WenYu => WenYu.beta_per_solid_fraction(s),
            DragModel::Beetstra => Beetstra.beta_per_solid_fraction(s),
            DragModel::Tenneti => Tenneti.beta_per_solid_fraction(s),
        }
    }
    fn name(&self) -> &'static str {
        match self {
            DragModel::Gidaspow => Gidaspow.name(),
            DragModel::GidaspowBlend => GidaspowBlend.name(),
            DragModel::DiFelice => DiFelice.name(),
            DragModel::Ehkl => Ehkl.name(),
            DragModel::Ergun => Ergun.name(),
            DragModel::WenYu => WenYu.name(),
            DragModel::Beetstra => Beetstra.name(),
            DragModel::Tenneti => Tenneti.name(),
        }
    }
}

impl std::fmt::Display for DragModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for DragModel {
    type Err = UnknownModelError;
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| UnknownModelError {
                name: name.to_owned(),
            })
    }
}
