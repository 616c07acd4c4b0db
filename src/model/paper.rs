//! The paper's constants and the defaults derived from them, in one place: Table 1 (σ, rc_CS,
//! rc_Soft by lattice), the default ε_Soft, eq. 17 (the dynamic viscosity of the artificial viscosity),
//! the support radius h = 1.95 dL, the wall thickness and the neighbour-list skin.

use super::LatticeKind;

/// The SPH support radius per lattice constant, h / dL (–): the paper's 1.95.
pub const H_PER_DL: f64 = 1.95;

/// The default ε_Soft / ε_CS (–): 0.4, the value of the paper's text. It is not Table 1's:
/// Table 1 gives 1.25–4.0 for FCC, and the collapse runs use 0.2 and 0.6 (`docs/model.md`).
pub const EPS_SOFT_PER_EPS_CS: f64 = 0.4;

/// The Verlet skin of the neighbour lists per support radius, skin / h (–).
pub const SKIN_PER_H: f64 = 0.1;

/// The elastic lengths of Table 1 for one lattice, per lattice constant (–).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticLengths {
    /// Activation distance σ / dL: √2/2 (FCC), √3/2 (BCC), 1 (SC): the nearest-neighbour
    /// distance.
    pub sigma: f64,
    /// Cosine-squared cutoff rc_CS / dL: 1 (FCC, BCC), 1.2 (SC, not in the paper: past its
    /// σ = dL).
    pub rc_cs: f64,
    /// Soft cutoff per cosine-squared cutoff, rc_Soft / rc_CS: 0.955 (FCC, SC), 1.05 (BCC).
    pub rc_soft_per_rc_cs: f64,
}

/// Table 1's elastic lengths for `kind`.
pub fn elastic_lengths(kind: LatticeKind) -> ElasticLengths {
    match kind {
        LatticeKind::Fcc => {
            ElasticLengths { sigma: std::f64::consts::SQRT_2 / 2.0, rc_cs: 1.0, rc_soft_per_rc_cs: 0.955 }
        }
        LatticeKind::Bcc => ElasticLengths { sigma: 3f64.sqrt() / 2.0, rc_cs: 1.0, rc_soft_per_rc_cs: 1.05 },
        LatticeKind::Sc => ElasticLengths { sigma: 1.0, rc_cs: 1.2, rc_soft_per_rc_cs: 0.955 },
    }
}

/// Paper eq. 17 in three dimensions: the dynamic viscosity (Pa s) of the artificial viscosity
/// α (–) at sound speed `c` (m/s), support radius `h` (m) and density `rho` (kg/m³),
/// μ = α c h ρ / (2(3 + 2)) = α c h ρ / 10.
pub fn artificial_mu(alpha: f64, c: f64, h: f64, rho: f64) -> f64 {
    alpha * c * h * rho / 10.0
}

/// The thickness (m) of a wall of particles: one support radius `h` (m) rounded up to whole
/// lattice cells of `dl` (m), so that no fluid particle near it misses neighbours.
pub fn wall_thickness(h: f64, dl: f64) -> f64 {
    (h / dl).ceil() * dl
}
