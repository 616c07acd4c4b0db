//! Exact solutions (`docs/validation.md`): start-up plane Couette and Poiseuille flow
//! (Morris, Fox & Zhu 1997, §4.1–4.2) and the hydrostatic pressure of a column at rest, and a
//! run's error against one ([`Reference`]).

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::numbers::number;

/// The error of a run against an exact solution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Reference {
    /// Which exact solution.
    pub name: String,
    /// Relative error (–): L2 for profiles, |ΔG*|/|G*| for moduli.
    #[serde(deserialize_with = "number")]
    pub error: f64,
}

/// The most series terms summed; the exponential factor cuts them off long before at any t > 0.
const MAX_TERMS: usize = 100_000;

/// Start-up plane Couette flow: u(y, t) (m/s) at height `y` (m) in a gap `gap` (m) whose top
/// wall starts moving at `u_wall` (m/s) at t = 0, kinematic viscosity `nu` (m²/s), time `t` (s).
pub fn couette_startup(y: f64, t: f64, gap: f64, u_wall: f64, nu: f64) -> f64 {
    let mut u = u_wall * y / gap;
    for n in 1..=MAX_TERMS {
        let k = n as f64 * PI / gap;
        let decay = (-nu * k * k * t).exp();
        if decay < 1e-18 {
            break;
        }
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        u += 2.0 * u_wall / (n as f64 * PI) * sign * (k * y).sin() * decay;
    }
    u
}

/// Start-up plane Couette flow: the shear stress (Pa) the fluid puts on the *fixed* wall at
/// time `t` (s), μ ∂u/∂y at y = 0 of [`couette_startup`]: μ (U/L) [1 + 2 Σ (−1)ⁿ exp(−ν κₙ² t)],
/// for viscosity `mu` (Pa s), `nu` (m²/s), wall speed `u_wall` (m/s) and gap `gap` (m). It
/// rises monotonically from 0 (at t = 0 the wall still feels nothing) to μ U/L.
pub fn couette_startup_wall_stress(t: f64, gap: f64, u_wall: f64, mu: f64, nu: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let mut sum = 1.0;
    for n in 1..=MAX_TERMS {
        let k = n as f64 * PI / gap;
        let decay = (-nu * k * k * t).exp();
        if decay < 1e-18 {
            break;
        }
        sum += if n % 2 == 0 { 2.0 } else { -2.0 } * decay;
    }
    mu * u_wall / gap * sum.max(0.0)
}

/// Start-up plane Poiseuille flow: u(y, t) (m/s) at height `y` (m) in a gap `gap` (m) with a
/// body force per unit mass `f` (m/s²) switched on at t = 0, kinematic viscosity `nu` (m²/s).
pub fn poiseuille_startup(y: f64, t: f64, gap: f64, f: f64, nu: f64) -> f64 {
    let mut u = f / (2.0 * nu) * y * (gap - y);
    for n in (1..=MAX_TERMS).step_by(2) {
        let k = n as f64 * PI / gap;
        let decay = (-nu * k * k * t).exp();
        if decay < 1e-18 {
            break;
        }
        u -= 4.0 * f * gap * gap / (nu * PI.powi(3) * (n as f64).powi(3)) * (k * y).sin() * decay;
    }
    u
}

/// Hydrostatic pressure (Pa) at depth `depth` (m) below a free surface: ρ0 g depth.
pub fn hydrostatic_pressure(rho0: f64, g: f64, depth: f64) -> f64 {
    rho0 * g * depth
}

/// Relative L2 error of `measured` against `exact`: ‖m − e‖₂ / ‖e‖₂.
pub fn relative_l2(measured: &[f64], exact: &[f64]) -> f64 {
    let num: f64 = measured.iter().zip(exact).map(|(m, e)| (m - e).powi(2)).sum();
    let den: f64 = exact.iter().map(|e| e * e).sum();
    (num / den).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fixed_wall_stress_rises_from_zero_to_mu_u_over_l() {
        let (gap, nu, mu, u) = (1e-3, 1e-6, 1e-3, 1e-3);
        let steady = mu * u / gap;
        // Early the signal has not crossed the gap: e^{-L²/(4νt)} = e^{-25} at t = 0.01 L²/ν.
        assert!(couette_startup_wall_stress(0.01, gap, u, mu, nu) < 1e-9 * steady);
        // One slowest mode left at t = L²/ν: 1 − 2e^{−π²} of the steady stress, to e^{−4π²}.
        let late = couette_startup_wall_stress(1.0, gap, u, mu, nu);
        assert!((late / steady - (1.0 - 2.0 * (-PI * PI).exp())).abs() < 1e-12, "{late}");
        // The derivative of the velocity series at y = 0 agrees (central difference).
        let dy = 1e-9;
        let du = (couette_startup(dy, 0.2, gap, u, nu) - couette_startup(-dy, 0.2, gap, u, nu)) / (2.0 * dy);
        let tau = couette_startup_wall_stress(0.2, gap, u, mu, nu);
        assert!((mu * du / tau - 1.0).abs() < 1e-6, "{} {tau}", mu * du);
        let series: Vec<f64> = (0..50).map(|k| couette_startup_wall_stress(k as f64 * 0.02, gap, u, mu, nu)).collect();
        assert!(series.windows(2).all(|w| w[1] >= w[0]));
    }

    #[test]
    fn series_start_at_rest_and_reach_the_steady_profiles() {
        let (gap, nu) = (1e-3, 1e-6);
        for &y in &[1e-4, 5e-4, 9e-4] {
            // At t → 0 the series cancels the linear / parabolic part to its truncation:
            // with the t = 1e-7 s cutoff (~ 3000 terms), the residual is below 1e-3 of it.
            assert!(couette_startup(y, 1e-7, gap, 1.0, nu).abs() < 1e-3);
            assert!(poiseuille_startup(y, 1e-7, gap, 1.0, nu).abs() < 1e-3 * y * (gap - y) / (2.0 * nu));
            // Many viscous times later: the steady profiles to round-off.
            let late = 100.0 * gap * gap / nu;
            assert!((couette_startup(y, late, gap, 1.0, nu) - y / gap).abs() < 1e-12);
            let steady = y * (gap - y) / (2.0 * nu);
            assert!((poiseuille_startup(y, late, gap, 1.0, nu) / steady - 1.0).abs() < 1e-12);
        }
        // The centre line at ν t / L² = 0.1: the slowest mode is e^{−π²·0.1} of its start.
        let t = 0.1 * gap * gap / nu;
        let centre = poiseuille_startup(gap / 2.0, t, gap, 1.0, nu) / (gap * gap / (8.0 * nu));
        let one_mode = 1.0 - 32.0 / PI.powi(3) * (-PI * PI * 0.1f64).exp();
        // Higher modes at ν t/L² = 0.1 are < e^{−9π²·0.1}/27 ≈ 5e-4 of the first.
        assert!((centre - one_mode).abs() < 1e-3, "{centre} vs {one_mode}");
    }
}
