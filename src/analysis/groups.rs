//! The dimensionless groups of the paper's phase map (`docs/validation.md` §4.7), and the
//! [`Groups`] a run's report carries.

use serde::{Deserialize, Serialize};

/// The paper's dimensionless groups and the viscosity they use.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Groups {
    /// π1 = g ρ² h⁷ / μ² as the paper defines it (pipe): m⁴ with μ in Pa s, see `pi1_units`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pi1: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pi1_units: Option<String>,
    /// Galileo number g h³ / ν² (–): the dimensionless form of π1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ga: Option<f64>,
    /// π2 = μ h c³ / (g ε_CS) (–) (collapse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pi2: Option<f64>,
    /// Dynamic viscosity used (Pa s), the effective one: the Morris μ, or for the artificial
    /// viscosity eq. 17's μ times the calibrated μ_eff/μ_eq17 (`docs/model.md`, eq. 17).
    pub mu: f64,
    /// Eq. 17's μ = α c h ρ0 / 10 (Pa s) beside it, for the artificial viscosity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_eq17: Option<f64>,
    /// The artificial-viscosity α (–), when that is the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
}

/// π₁ = g ρ² h⁷ / μ², as the paper defines it; g in m/s², ρ in kg/m³, h in m, μ in Pa s.
///
/// With μ in Pa s (the unit the SPH code actually uses) π₁ has units of **m⁴**: it equals
/// Ga·h⁴ and is not dimensionless. It would be dimensionless only with μ in kg·m/s (the unit
/// the LAMMPS SPH doc page states). Use [`galileo`] as the dimensionless axis.
pub fn pi1(g: f64, rho: f64, h: f64, mu: f64) -> f64 {
    g * rho * rho * h.powi(7) / (mu * mu)
}

/// Galileo number Ga = g h³ / ν² (–); g in m/s², h in m, ν in m²/s.
pub fn galileo(g: f64, h: f64, nu: f64) -> f64 {
    g * h.powi(3) / (nu * nu)
}

/// π₂ = μ h c³ / (g ε_CS) (–); μ in Pa s, h in m, c (speed of sound) in m/s, g in m/s², ε_CS
/// (cosine-squared well depth) in J. +∞ when ε_CS = 0 (no elasticity).
pub fn pi2(mu: f64, h: f64, c: f64, g: f64, eps_cs: f64) -> f64 {
    if eps_cs == 0.0 {
        return f64::INFINITY;
    }
    mu * h * c.powi(3) / (g * eps_cs)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Water-like SPH values: g, ρ, h, μ, c, ε_CS in SI.
    const G: f64 = 9.81;
    const RHO: f64 = 1000.0;
    const H: f64 = 2.5e-4;
    const MU: f64 = 1e-3;
    const C: f64 = 10.0;
    const EPS: f64 = 1e-15;

    /// Values in a unit system with length unit `l` m, mass unit `m` kg, time unit `t` s.
    fn in_units(l: f64, m: f64, t: f64) -> (f64, f64, f64, f64, f64, f64) {
        (G / (l / (t * t)), RHO / (m / l.powi(3)), H / l, MU / (m / (l * t)), C / (l / t), EPS / (m * l * l / (t * t)))
    }

    #[test]
    fn only_pi1_depends_on_the_units() {
        // Millimetres, grams, milliseconds; and an arbitrary odd system.
        for &(l, m, t) in &[(1e-3, 1e-3, 1e-3), (2.5e-4, 7.0e-9, 3.0e-2)] {
            let (g, rho, h, mu, c, eps) = in_units(l, m, t);
            // Each group is a product of ~10 roundings in either system: 1e-13 relative.
            assert!((pi2(mu, h, c, g, eps) / pi2(MU, H, C, G, EPS) - 1.0).abs() < 1e-13);
            assert!((galileo(g, h, mu / rho) / galileo(G, H, MU / RHO) - 1.0).abs() < 1e-13);
            // π₁ changes as length⁴: the value in the new units is π₁ / l⁴.
            let ratio = pi1(g, rho, h, mu) / pi1(G, RHO, H, MU);
            assert!((ratio * l.powi(4) - 1.0).abs() < 1e-13, "{ratio}");
            assert!((ratio - 1.0).abs() > 0.5);
        }
    }

    #[test]
    fn pi1_is_galileo_times_h4() {
        // ν = μ/ρ; a few roundings.
        assert!((pi1(G, RHO, H, MU) / (galileo(G, H, MU / RHO) * H.powi(4)) - 1.0).abs() < 1e-14);
        assert_eq!(pi2(MU, H, C, G, 0.0), f64::INFINITY);
    }
}
