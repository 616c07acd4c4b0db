//! What a spec predicts before it runs, from the model's parameters: the Kelvin–Voigt moduli
//! G_el + iωμ (G_el the lattice's affine modulus, μ the effective viscosity), the yield-free
//! flow rate and Bingham number of a pipe, the elastic-to-gravity ratio of a collapse, and when
//! the drive strains the lattice past its affine yield point; with the linear stability of the
//! lattice and its step.

use serde::{Deserialize, Serialize};

use super::linear_stability::Stability;

/// The pre-flight's predictions for a spec. The scene-specific ones are null for other scenes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Predicted {
    /// G_el, the affine (Born) shear modulus of the lattice (Pa); 0 without elastic pairs.
    pub elastic_modulus: f64,
    /// ε_CS of the cosine-squared pairs (J): `fluid.eps_cs`, or the one derived from
    /// `fluid.modulus`; 0 without elastic pairs.
    #[serde(default)]
    pub eps_cs: f64,
    /// The effective dynamic viscosity μ (Pa s).
    pub mu: f64,
    /// The affine yield strain γ_y (–): where the affine shear stress peaks; null without
    /// elastic pairs or without a peak up to γ = 1.
    #[serde(default)]
    pub yield_strain: Option<f64>,
    /// The affine yield stress τ_y (Pa) at γ_y: an upper bound of the yield stress.
    #[serde(default)]
    pub yield_stress: Option<f64>,
    /// Oscillatory shear: G′ = G_el at the drive's ω (Pa), Kelvin–Voigt.
    #[serde(default)]
    pub g_storage: Option<f64>,
    /// Oscillatory shear: G″ = ωμ at the drive's ω (Pa), Kelvin–Voigt.
    #[serde(default)]
    pub g_loss: Option<f64>,
    /// Pipe: the Newtonian flow rate π R⁴ ρ f / (8μ) without a yield stress (m³/s).
    #[serde(default)]
    pub newtonian_flow_rate: Option<f64>,
    /// Pipe: the Bingham number τ_y R / (μ U) with U the yield-free mean speed, i.e.
    /// 8 τ_y / (ρ f R) (–), from the affine τ_y; the plug fills the pipe from 4 on.
    #[serde(default)]
    pub bingham_number: Option<f64>,
    /// Collapse: the elastic-to-gravity ratio G_el / (ρ g H) (–).
    #[serde(default)]
    pub elastic_to_gravity: Option<f64>,
    /// When the drive strains the lattice past γ_y, the lattice breaking up (s): Kelvin–Voigt
    /// creep under the drive's stress (pipe: the wall stress ρ f R/2; collapse: ρ g H), the
    /// imposed strain for oscillatory shear; null where the elastic part is off or the strain
    /// never gets there.
    #[serde(default)]
    pub break_up_time: Option<f64>,
    /// The linear stability of the lattice at rest and of its time step
    /// ([`linear_stability`](super::linear_stability)): the fastest growing mode, its nature
    /// and when it breaks the lattice; null where the pre-flight did not compute it.
    #[serde(default)]
    pub stability: Option<Stability>,
}

/// The Kelvin–Voigt moduli (G′, G″) (Pa) of a modulus `g_el` (Pa) and viscosity `mu` (Pa s) at
/// `omega` (rad/s): G_el + iωμ (paper eq. 3).
pub fn kelvin_voigt(g_el: f64, mu: f64, omega: f64) -> (f64, f64) {
    (g_el, omega * mu)
}

/// The Newtonian (Hagen–Poiseuille) flow rate (m³/s) of a pipe of radius `radius` (m) under
/// the driving gradient `g` = ρ f (Pa/m) at viscosity `mu` (Pa s): π R⁴ G / (8μ).
pub fn newtonian_pipe_flow_rate(radius: f64, g: f64, mu: f64) -> f64 {
    std::f64::consts::PI * radius.powi(4) * g / (8.0 * mu)
}

/// The Bingham number τ_y R / (μ U) (–) with U = G R² / (8μ) the yield-free mean speed:
/// 8 τ_y / (G R), `yield_stress` in Pa, `radius` in m, `g` = ρ f in Pa/m.
pub fn bingham_number(yield_stress: f64, radius: f64, g: f64) -> f64 {
    8.0 * yield_stress / (g.abs() * radius)
}

/// The time (s) a Kelvin–Voigt solid of modulus `g_el` (Pa) and viscosity `mu` (Pa s) under a
/// constant `stress` (Pa) takes to reach the strain `yield_strain` (–): from
/// γ(t) = (τ/G)(1 − e^{−G t/μ}), t = −(μ/G) ln(1 − G γ_y/τ) (for G = 0, γ_y μ/τ);
/// `None` if the creep strain τ/G stays below γ_y.
pub fn creep_break_up_time(stress: f64, g_el: f64, mu: f64, yield_strain: f64) -> Option<f64> {
    let stress = stress.abs();
    if g_el <= 0.0 {
        return (stress > 0.0).then(|| yield_strain * mu / stress);
    }
    let x = g_el * yield_strain / stress;
    (x < 1.0).then(|| -(mu / g_el) * (1.0 - x).ln())
}

/// The time (s) the imposed strain γ0 sin ωt first reaches `yield_strain` (–), `omega` in rad/s;
/// `None` for γ0 ≤ γ_y.
pub fn oscillatory_break_up_time(strain_amplitude: f64, omega: f64, yield_strain: f64) -> Option<f64> {
    (strain_amplitude > yield_strain).then(|| (yield_strain / strain_amplitude).asin() / omega)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_formulas() {
        assert_eq!(kelvin_voigt(2.0, 1e-3, 10.0), (2.0, 1e-2));
        // Water in a 1 mm pipe at G = 10 Pa/m: π 1e-12 · 10 / 8e-3 (a few roundings).
        let q = newtonian_pipe_flow_rate(1e-3, 10.0, 1e-3);
        assert!((q / (std::f64::consts::PI * 1.25e-9) - 1.0).abs() < 1e-15);
        assert_eq!(bingham_number(0.5, 1e-3, 1e4), 0.4);
        // Kelvin–Voigt creep to half the final strain takes (μ/G) ln 2.
        let t = creep_break_up_time(2.0, 4.0, 1.0, 0.25).unwrap();
        assert!((t - 0.25 * 2f64.ln()).abs() < 1e-15);
        assert_eq!(creep_break_up_time(1.0, 4.0, 1.0, 0.25), None);
        assert_eq!(creep_break_up_time(2.0, 0.0, 1.0, 0.25), Some(0.125));
        // sin ωt = 1/2 first at ωt = π/6.
        let t = oscillatory_break_up_time(0.2, 2.0, 0.1).unwrap();
        assert!((t - std::f64::consts::PI / 12.0).abs() < 1e-15);
        assert_eq!(oscillatory_break_up_time(0.05, 2.0, 0.1), None);
    }
}
