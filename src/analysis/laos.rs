//! Large-amplitude oscillatory shear (LAOS): the odd Fourier harmonics of a stress signal
//! under γ(t) = γ0 sin ωt and the measures of Ewoldt, Hosoi & McKinley, J. Rheol. 52, 1427
//! (2008).
//!
//! Conventions (theirs): the stress over whole periods is
//! σ(t) = γ0 Σ_{n odd} (G′_n sin nωt + G″_n cos nωt); its elastic part as a function of
//! x = γ/γ0 is σ′ = γ0 Σ e_n T_n(x) and its viscous part as a function of y = γ̇/γ̇0 is
//! σ″ = γ̇0 Σ v_n T_n(y), T_n the Chebyshev polynomials of the first kind. Since
//! sin nθ = (−1)^((n−1)/2) T_n(sin θ) and cos nθ = T_n(cos θ) for odd n,
//! e_n = (−1)^((n−1)/2) G′_n and v_n = G″_n/ω: e1 = G′_1, e3 = −G′_3, v1 = G″_1/ω,
//! v3 = G″_3/ω. A positive e3 is intra-cycle strain stiffening, a positive v3 shear
//! thickening. The minimum- and large-strain moduli are G′_M = dσ′/dγ at γ = 0
//! = Σ n G′_n = e1 − 3e3 + 5e5 and G′_L = σ′/γ at γ = γ0 = Σ (−1)^((n−1)/2) G′_n = e1 + e3 + e5;
//! the viscosities η′_M = dσ″/dγ̇ at γ̇ = 0 = v1 − 3v3 + 5v5 and η′_L = σ″/γ̇ at γ̇ = γ̇0
//! = v1 + v3 + v5; the stiffening ratio S = (G′_L − G′_M)/G′_L and the thickening ratio
//! T = (η′_L − η′_M)/η′_L.

use nalgebra::{SMatrix, SVector};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use super::numbers::number;

/// The odd harmonics fitted, n = 1, 3, 5.
pub const ORDERS: [u32; 3] = [1, 3, 5];

/// Coefficients of the basis: sin nωt and cos nωt for each odd n, and a constant offset.
const BASIS: usize = 2 * ORDERS.len() + 1;

/// The odd harmonics of a stress signal, σ = γ0 Σ (G′_n sin nωt + G″_n cos nωt), n = 1, 3, 5.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonics {
    /// G′_1, G′_3, G′_5 (Pa).
    pub g_storage: [f64; 3],
    /// G″_1, G″_3, G″_5 (Pa).
    pub g_loss: [f64; 3],
}

/// Least-squares fit of the odd harmonics n = 1, 3, 5 (and a constant offset, dropped) to the
/// samples `tau` (Pa) at times `t` (s) of a strain γ0 sin ωt (γ0 dimensionless, ω in rad/s);
/// the caller passes whole periods. `None` with unequal lengths, fewer samples than
/// coefficients, γ0 = 0 or a singular system (too few samples a period to tell the fifth
/// harmonic apart).
pub fn harmonics(t: &[f64], tau: &[f64], gamma0: f64, omega: f64) -> Option<Harmonics> {
    if t.len() != tau.len() || t.len() < BASIS || gamma0 == 0.0 {
        return None;
    }
    let basis = |ti: f64| {
        let mut phi = SVector::<f64, BASIS>::zeros();
        for (k, &n) in ORDERS.iter().enumerate() {
            let (s, c) = (n as f64 * omega * ti).sin_cos();
            phi[2 * k] = s;
            phi[2 * k + 1] = c;
        }
        phi[BASIS - 1] = 1.0;
        phi
    };
    let (mut normal, mut rhs) = (SMatrix::<f64, BASIS, BASIS>::zeros(), SVector::<f64, BASIS>::zeros());
    for (&ti, &yi) in t.iter().zip(tau) {
        let phi = basis(ti);
        normal += phi * phi.transpose();
        rhs += phi * yi;
    }
    let svd = normal.svd(true, true);
    // As in `oscillation::fit_moduli`: a singular value 1e-14 of the largest is round-off of
    // a rank-deficient system, not information. Over whole periods the normal matrix is
    // close to diagonal, so forming it costs no accuracy.
    let (largest, smallest) = (svd.singular_values.max(), svd.singular_values.min());
    if smallest.is_nan() || smallest <= 1e-14 * largest {
        return None;
    }
    let x = svd.solve(&rhs, 0.0).ok()?;
    Some(Harmonics {
        g_storage: [x[0] / gamma0, x[2] / gamma0, x[4] / gamma0],
        g_loss: [x[1] / gamma0, x[3] / gamma0, x[5] / gamma0],
    })
}

impl Harmonics {
    /// The same harmonics with the first replaced by G′_1 + iG″_1 = `g` (Pa).
    pub fn with_first(self, g: Complex64) -> Harmonics {
        let mut h = self;
        h.g_storage[0] = g.re;
        h.g_loss[0] = g.im;
        h
    }
}

/// The LAOS measures of one oscillatory run (Ewoldt, Hosoi & McKinley 2008; conventions in the
/// module's documentation).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Laos {
    /// First elastic Chebyshev coefficient e1 = G′_1 (Pa).
    #[serde(deserialize_with = "number")]
    pub e1: f64,
    /// Third elastic Chebyshev coefficient e3 = −G′_3 (Pa); > 0 is strain stiffening.
    #[serde(deserialize_with = "number")]
    pub e3: f64,
    /// First viscous Chebyshev coefficient v1 = G″_1/ω (Pa s).
    #[serde(deserialize_with = "number")]
    pub v1: f64,
    /// Third viscous Chebyshev coefficient v3 = G″_3/ω (Pa s); > 0 is shear thickening.
    #[serde(deserialize_with = "number")]
    pub v3: f64,
    /// Minimum-strain modulus G′_M = dσ/dγ at γ = 0, e1 − 3e3 + 5e5 (Pa).
    #[serde(deserialize_with = "number")]
    pub g_m: f64,
    /// Large-strain modulus G′_L = σ/γ at γ = γ0, e1 + e3 + e5 (Pa).
    #[serde(deserialize_with = "number")]
    pub g_l: f64,
    /// Minimum-rate dynamic viscosity η′_M = dσ/dγ̇ at γ̇ = 0, v1 − 3v3 + 5v5 (Pa s).
    #[serde(deserialize_with = "number")]
    pub eta_m: f64,
    /// Large-rate dynamic viscosity η′_L = σ/γ̇ at γ̇ = γ̇0, v1 + v3 + v5 (Pa s).
    #[serde(deserialize_with = "number")]
    pub eta_l: f64,
    /// Stiffening ratio S = (G′_L − G′_M)/G′_L (–); null (NaN) where G′_L = 0.
    #[serde(deserialize_with = "number")]
    pub s: f64,
    /// Thickening ratio T = (η′_L − η′_M)/η′_L (–); null (NaN) where η′_L = 0.
    #[serde(deserialize_with = "number")]
    pub t: f64,
    /// Whether the first harmonic (e1, v1) is the inertia-corrected one (see the scene).
    #[serde(default)]
    pub first_harmonic_corrected: bool,
}

impl Laos {
    /// The measures of the harmonics `h` (Pa) at ω (rad/s); `first_harmonic_corrected` false.
    pub fn of(h: &Harmonics, omega: f64) -> Laos {
        // e_n = (−1)^((n−1)/2) G′_n, v_n = G″_n/ω.
        let e = [h.g_storage[0], -h.g_storage[1], h.g_storage[2]];
        let v = h.g_loss.map(|g| g / omega);
        let minimum = |c: [f64; 3]| c[0] - 3.0 * c[1] + 5.0 * c[2];
        let large = |c: [f64; 3]| c[0] + c[1] + c[2];
        let (g_m, g_l, eta_m, eta_l) = (minimum(e), large(e), minimum(v), large(v));
        Laos {
            e1: e[0],
            e3: e[1],
            v1: v[0],
            v3: v[1],
            g_m,
            g_l,
            eta_m,
            eta_l,
            s: (g_l - g_m) / g_l,
            t: (eta_l - eta_m) / eta_l,
            first_harmonic_corrected: false,
        }
    }
}

/// The errors of the first harmonics e1 = G′_1 (Pa) and v1 = G″_1/ω (Pa s) of a run at ω
/// (rad/s): twice the standard errors `se` of G′_1 and G″_1 (Pa), or, where larger, the run's
/// relative error against an exact solution (–) times its |G*| (Pa); NaN where neither is known.
/// The standard errors measure the scatter from period to period only, which a steady
/// deterministic run hardly has; its bias shows against the exact solution alone (water's
/// corrected G′ is 7.3e-8 Pa, 600 standard errors, but 0.08 of the 9e-7 Pa its 0.72 % error
/// in G* allows).
pub fn first_harmonic_errors(
    se: (Option<f64>, Option<f64>),
    g_abs: f64,
    relative_error: Option<f64>,
    omega: f64,
) -> (f64, f64) {
    let bias = relative_error.map_or(f64::NAN, |e| e * g_abs);
    let error = |se: Option<f64>| se.map_or(f64::NAN, |s| 2.0 * s).max(bias);
    (error(se.0), error(se.1) / omega)
}

/// The ratio e3/e1 or v3/v1 of two Chebyshev coefficients, `numerator / denominator`, or `None`
/// where the denominator is not known to differ from zero: zero, not finite, or within
/// `error` of zero (the denominator's error, in its unit: a ratio over noise is no measure).
pub fn ratio(numerator: f64, denominator: f64, error: f64) -> Option<f64> {
    let defined = denominator.is_finite() && denominator != 0.0 && (denominator.abs() > error || error.is_nan());
    defined.then_some(numerator / denominator)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `periods` whole periods of `per_period` samples from `t0`, the end point left out.
    fn times(t0: f64, omega: f64, periods: usize, per_period: usize) -> Vec<f64> {
        let dt = 2.0 * PI / omega / per_period as f64;
        (0..periods * per_period).map(|i| t0 + i as f64 * dt).collect()
    }

    #[test]
    fn the_first_harmonics_error_is_the_larger_of_two_standard_errors_and_the_bias() {
        // Water (cases/newtonian_oscillatory.json): the bias of 0.72 % of |G*| wins.
        let (e1, v1) = first_harmonic_errors((Some(8.4e-11), Some(1.2e-11)), 1.241e-4, Some(0.0072), 0.125);
        assert!((e1 - 0.0072 * 1.241e-4).abs() < 1e-15 && (v1 - e1 / 0.125).abs() < 1e-15, "{e1} {v1}");
        // No exact solution: twice the standard errors.
        assert_eq!(first_harmonic_errors((Some(0.5), Some(0.25)), 10.0, None, 2.0), (1.0, 0.25));
        let (e1, v1) = first_harmonic_errors((None, None), 10.0, None, 2.0);
        assert!(e1.is_nan() && v1.is_nan());
    }

    #[test]
    fn a_ratio_over_a_denominator_within_its_error_of_zero_is_not_defined() {
        assert_eq!(ratio(0.4, 2.0, 0.1), Some(0.2));
        assert_eq!(ratio(0.4, -2.0, 0.0), Some(-0.2));
        // Water: e1 = 7.3e-8 Pa against an error of 9e-7 Pa.
        assert_eq!(ratio(1.8e-8, 7.3e-8, 9e-7), None);
        assert_eq!(ratio(1.0, 0.0, 0.0), None);
        assert_eq!(ratio(1.0, f64::NAN, 0.0), None);
        // An error not known (NaN) does not make a non-zero denominator undefined.
        assert_eq!(ratio(1.0, 2.0, f64::NAN), Some(0.5));
    }

    #[test]
    fn harmonics_of_a_known_signal_come_back_to_round_off() {
        let (gamma0, omega) = (0.3, 1.7);
        let (g1, g2) = ([2.0, -0.4, 0.05], [1.5, 0.2, -0.03]);
        let t = times(11.0, omega, 3, 128);
        // The odd harmonics, an offset and an even harmonic (orthogonal to the basis on whole
        // uniform periods, so it must not leak into the fit).
        let tau: Vec<f64> = t
            .iter()
            .map(|&t| {
                let odd: f64 = (0..3)
                    .map(|k| {
                        let n = ORDERS[k] as f64;
                        g1[k] * (n * omega * t).sin() + g2[k] * (n * omega * t).cos()
                    })
                    .sum();
                gamma0 * odd + 0.7 + 0.1 * (2.0 * omega * t).sin()
            })
            .collect();
        let h = harmonics(&t, &tau, gamma0, omega).expect("a regular fit");
        for k in 0..3 {
            // Noise-free: round-off of 384-term sums and of sin(nωt) at nωt ≈ 200, ~1e-13.
            assert!((h.g_storage[k] - g1[k]).abs() < 1e-11 && (h.g_loss[k] - g2[k]).abs() < 1e-11, "{h:?}");
        }
        let l = Laos::of(&h, omega);
        // The same round-off carried through sums of three terms and a division by ω.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-10;
        assert!(close(l.e1, 2.0) && close(l.e3, 0.4) && close(l.v1, 1.5 / omega) && close(l.v3, 0.2 / omega), "{l:?}");
        assert!(close(l.g_m, 2.0 + 3.0 * -0.4 + 5.0 * 0.05) && close(l.g_l, 2.0 + 0.4 + 0.05), "{l:?}");
        // Too few samples a period for the fifth harmonic: nothing is fitted.
        assert!(harmonics(&t[..5], &tau[..5], gamma0, omega).is_none());
        assert!(harmonics(&t, &tau, 0.0, omega).is_none());
    }

    #[test]
    fn the_moduli_and_viscosities_at_small_and_large_strain_of_a_cubic_material() {
        // σ = k1 γ + k3 γ³ + η1 γ̇ + η3 γ̇³ (γ = γ0 sin ωt): dσ′/dγ at 0 is k1 and σ′/γ at γ0 is
        // k1 + k3 γ0², and likewise for the viscous part at γ̇0 = γ0 ω. An independent check of
        // the sums over the Chebyshev coefficients (a cube has harmonics 1 and 3 only).
        let (gamma0, omega) = (0.5, 2.0);
        let (k1, k3, eta1, eta3) = (10.0, 8.0, 3.0, -0.5);
        let t = times(0.0, omega, 2, 200);
        let tau: Vec<f64> = t
            .iter()
            .map(|&t| {
                let (g, rate) = (gamma0 * (omega * t).sin(), gamma0 * omega * (omega * t).cos());
                k1 * g + k3 * g.powi(3) + eta1 * rate + eta3 * rate.powi(3)
            })
            .collect();
        let l = Laos::of(&harmonics(&t, &tau, gamma0, omega).unwrap(), omega);
        let rate0 = gamma0 * omega;
        // Round-off only (400-term sums); 1e-10 relative to moduli of order 10.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-10 * b.abs().max(1.0);
        assert!(close(l.g_m, k1) && close(l.g_l, k1 + k3 * gamma0 * gamma0), "{l:?}");
        assert!(close(l.eta_m, eta1) && close(l.eta_l, eta1 + eta3 * rate0 * rate0), "{l:?}");
        let s = k3 * gamma0 * gamma0 / (k1 + k3 * gamma0 * gamma0);
        let tt = eta3 * rate0 * rate0 / (eta1 + eta3 * rate0 * rate0);
        assert!(close(l.s, s) && close(l.t, tt), "{l:?} vs S = {s}, T = {tt}");
        // Stiffening and thinning show in the signs of e3 and v3: γ0³ sin³ = γ0³(3 sin − sin 3θ)/4.
        assert!(close(l.e3, k3 * gamma0.powi(2) / 4.0) && close(l.v3, eta3 * rate0.powi(2) / 4.0), "{l:?}");
    }

    #[test]
    fn a_newtonian_signal_has_no_third_harmonic() {
        let (mu, gamma0, omega) = (1e-3, 0.05, 0.125);
        let t = times(50.0, omega, 2, 300);
        let tau: Vec<f64> = t.iter().map(|&t| mu * gamma0 * omega * (omega * t).cos()).collect();
        let l = Laos::of(&harmonics(&t, &tau, gamma0, omega).unwrap(), omega);
        // Round-off relative to v1 = µ (600-term sums).
        let tiny = 1e-12 * mu;
        assert!((l.v1 - mu).abs() < tiny && l.v3.abs() < tiny && (l.eta_m - mu).abs() < tiny, "{l:?}");
        // No elastic part: e1, e3 vanish to the same round-off in Pa s × ω.
        assert!(l.e1.abs() < tiny * omega && l.e3.abs() < tiny * omega, "{l:?}");
        // T = 4v3/(v1 + v3): four times v3's round-off relative to µ.
        assert!(l.t.abs() < 1e-11, "{l:?}");
    }
}
