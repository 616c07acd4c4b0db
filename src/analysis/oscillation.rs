//! Small-amplitude oscillatory shear (`docs/validation.md` §4.4, §4.8): reduction of a
//! stress signal to G′, G″ under the strain γ(t) = γ0 sin(ωt), the third-harmonic measure of
//! nonlinearity, and the finite-gap (fluid-inertia) relation between the true complex
//! modulus and the apparent one a wall stress shows, with its inverse.

use nalgebra::{Matrix3, Vector3};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Storage and loss moduli fitted to a stress signal, with their standard errors.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Moduli {
    /// Storage modulus G′ (Pa).
    pub g_storage: f64,
    /// Loss modulus G″ (Pa).
    pub g_loss: f64,
    /// Standard error of G′ (Pa), by batch means: the spread of the one-period fits over √N
    /// (see [`fit_moduli`]); `None` with fewer than two whole periods.
    pub g_storage_se: Option<f64>,
    /// Standard error of G″ (Pa), as `g_storage_se`.
    pub g_loss_se: Option<f64>,
    /// Coefficient of determination of the fit, 1 − SS_res/SS_tot (–).
    pub fit_r2: f64,
}

/// Least-squares fit of tau(t) = γ0 (G' sin ωt + G'' cos ωt) + c (a constant offset c is
/// fitted too and dropped) over the samples; the caller passes whole periods.
///
/// `t` in s, `tau` in Pa, `gamma0` (–), `omega` in rad/s; G′, G″ in Pa. `fit_r2` counts the
/// offset as explained (it is 1 for a constant signal). With fewer than three samples, unequal
/// lengths, γ0 = 0 or a singular system the moduli and `fit_r2` are NaN.
///
/// The standard errors come from batch means, one batch per period: the samples (one per time
/// step) are serially correlated over many steps, so the textbook σ²(XᵀX)⁻¹ of independent
/// residuals would understate the uncertainty by orders of magnitude, and its AR(1) repair
/// would take a deterministic higher harmonic (orthogonal to the fit on whole periods, so
/// harmless) for noise. Each whole period is fitted alone; the standard error of G′ is the
/// sample standard deviation of the N one-period G′ over √N. A drift from period to period (a
/// state not yet steady) shows in it, as it should.
pub fn fit_moduli(t: &[f64], tau: &[f64], gamma0: f64, omega: f64) -> Moduli {
    let nan = Moduli { g_storage: f64::NAN, g_loss: f64::NAN, g_storage_se: None, g_loss_se: None, fit_r2: f64::NAN };
    if t.len() != tau.len() || t.len() < 3 || gamma0 == 0.0 {
        return nan;
    }
    let Some((x, ss_res)) = harmonic_fit(t, tau, omega) else { return nan };
    let n = tau.len() as f64;
    let mean = tau.iter().sum::<f64>() / n;
    let ss_tot: f64 = tau.iter().map(|y| (y - mean).powi(2)).sum();
    let fit_r2 = if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 1.0 };
    let (g_storage_se, g_loss_se) = batch_errors(t, tau, omega)
        .map_or((None, None), |(storage, loss)| (Some(storage / gamma0.abs()), Some(loss / gamma0.abs())));
    Moduli { g_storage: x[0] / gamma0, g_loss: x[1] / gamma0, g_storage_se, g_loss_se, fit_r2 }
}

/// Least squares of tau on the basis (sin ωt, cos ωt, 1): the coefficients and the residual sum
/// of squares (tau's unit squared); None if the system is singular. Over whole periods the
/// normal matrix is close to diagonal, so forming it costs no accuracy.
fn harmonic_fit(t: &[f64], tau: &[f64], omega: f64) -> Option<(Vector3<f64>, f64)> {
    let basis = |ti: f64| {
        let (s, c) = (omega * ti).sin_cos();
        Vector3::new(s, c, 1.0)
    };
    let (mut normal, mut rhs) = (Matrix3::zeros(), Vector3::zeros());
    for (&ti, &yi) in t.iter().zip(tau) {
        let phi = basis(ti);
        normal += phi * phi.transpose();
        rhs += phi * yi;
    }
    let svd = normal.svd(true, true);
    let largest = svd.singular_values.max();
    // A singular value 1e-14 of the largest is round-off of a rank-deficient system (all
    // samples at one phase, say), not information.
    let smallest = svd.singular_values.min();
    if smallest.is_nan() || smallest <= 1e-14 * largest {
        return None;
    }
    let x = svd.solve(&rhs, 0.0).ok()?;
    let ss_res = t.iter().zip(tau).map(|(&ti, &yi)| (yi - basis(ti).dot(&x)).powi(2)).sum();
    Some((x, ss_res))
}

/// The wall-normal stress of an oscillation at ω over whole periods: its mean (Pa) and the
/// amplitude of its 2ω harmonic (Pa). Normal stresses are even in the strain, so a material's
/// response under γ = γ0 sin ωt has no part at ω to lowest order: a mean and a part at 2ω
/// (N ∝ γ² = γ0² (1 − cos 2ωt)/2). `t` in s, `sigma` in Pa, `omega` in rad/s; None for fewer
/// than three samples, unequal lengths or a singular fit.
pub fn mean_and_second_harmonic(t: &[f64], sigma: &[f64], omega: f64) -> Option<(f64, f64)> {
    if t.len() != sigma.len() || t.len() < 3 {
        return None;
    }
    harmonic_fit(t, sigma, 2.0 * omega).map(|(x, _)| (x[2], x[0].hypot(x[1])))
}

/// Standard errors of the sin and cos coefficients (tau's unit) by batch means over the whole
/// periods the samples span; None with fewer than two periods or a period of under three
/// samples.
fn batch_errors(t: &[f64], tau: &[f64], omega: f64) -> Option<(f64, f64)> {
    let n = t.len();
    let step = (t[n - 1] - t[0]) / (n - 1) as f64;
    // The samples end on or one step before a whole period (see `third_harmonic_ratio`).
    let periods = ((t[n - 1] - t[0] + step) * omega / (2.0 * PI)).round() as usize;
    if periods < 2 || n / periods < 3 {
        return None;
    }
    let fits: Vec<Vector3<f64>> = (0..periods)
        .map(|k| {
            let range = k * n / periods..(k + 1) * n / periods;
            harmonic_fit(&t[range.clone()], &tau[range], omega).map(|(x, _)| x)
        })
        .collect::<Option<_>>()?;
    let spread = |i: usize| {
        let mean = fits.iter().map(|x| x[i]).sum::<f64>() / periods as f64;
        let var = fits.iter().map(|x| (x[i] - mean).powi(2)).sum::<f64>() / (periods - 1) as f64;
        (var / periods as f64).sqrt()
    };
    Some((spread(0), spread(1)))
}

/// |τ̂3| / |τ̂1|: ratio of the third to the first Fourier harmonic of tau over the samples
/// (whole periods, uniformly spaced in time).
///
/// `t` in s, `tau` in any unit (Pa), `omega` in rad/s; the ratio is dimensionless. The samples
/// may either end one step before a whole number of periods (t_end = t0 + N·T − Δt, the usual
/// FFT convention) or on it (t_end = t0 + N·T); whichever of the two spans is closer to a whole
/// number of periods is taken, with the trapezoidal rule in the second case, so either way the
/// discrete transform is exact for harmonics below the Nyquist limit. NaN with fewer than two
/// samples or unequal lengths; ∞ or NaN if the first harmonic vanishes.
pub fn third_harmonic_ratio(t: &[f64], tau: &[f64], omega: f64) -> f64 {
    let n = t.len();
    if n != tau.len() || n < 2 {
        return f64::NAN;
    }
    let span = t[n - 1] - t[0];
    let dt = span / (n - 1) as f64;
    let off_whole = |s: f64| {
        let periods = omega * s / (2.0 * PI);
        (periods - periods.round()).abs()
    };
    // Endpoint included (trapezoid: half weight at both ends) or excluded (plain sum).
    let end_weight = if off_whole(span) < off_whole(span + dt) { 0.5 } else { 1.0 };
    let weight = |i: usize| if i == 0 || i == n - 1 { end_weight } else { 1.0 };
    let w_sum: f64 = (0..n).map(weight).sum();
    let mean: f64 = (0..n).map(|i| weight(i) * tau[i]).sum::<f64>() / w_sum;
    let harmonic = |k: f64| -> Complex64 {
        (0..n).map(|i| weight(i) * (tau[i] - mean) * Complex64::from_polar(1.0, -k * omega * t[i])).sum()
    };
    harmonic(3.0).norm() / harmonic(1.0).norm()
}

/// Quantities derived from G′ and G″.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Derived {
    /// Loss tangent tan δ = G″/G′ (–).
    pub tan_delta: f64,
    /// Phase angle δ = atan2(G″, G′) (degrees).
    pub phase_angle_deg: f64,
    /// Magnitude of the complex modulus |G*| = √(G′² + G″²) (Pa).
    pub g_complex_abs: f64,
    /// Magnitude of the complex viscosity |η*| = |G*|/ω (Pa s).
    pub eta_complex_abs: f64,
}

/// tan δ, δ, |G*| and |η*| = |G*|/ω from G′ (Pa), G″ (Pa) and ω (rad/s).
pub fn derived(g_storage: f64, g_loss: f64, omega: f64) -> Derived {
    let g_abs = g_storage.hypot(g_loss);
    Derived {
        tan_delta: g_loss / g_storage,
        phase_angle_deg: g_loss.atan2(g_storage).to_degrees(),
        g_complex_abs: g_abs,
        eta_complex_abs: g_abs / omega,
    }
}

/// The wall at which the shear stress is read in oscillatory Couette flow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wall {
    /// The stationary wall (y = 0).
    Fixed,
    /// The driven wall (y = L), displaced by γ0 L sin ωt.
    Moving,
}

/// P = q/sinh q and M = q·coth q as functions of s = q² (both are even in q, so the branch of
/// the root does not matter): power series in s for |s| < 1, where q/sinh q → 1 would cancel,
/// and otherwise the forms in e^{−2q} with Re q ≥ 0, which neither overflow nor cancel.
fn p_and_m(s: Complex64) -> (Complex64, Complex64) {
    if s.norm() < 1.0 {
        // sinh q / q = Σ sⁿ/(2n+1)!, cosh q = Σ sⁿ/(2n)!; with |s| < 1 the term n = 12 is
        // below 1/24! ≈ 1.6e-24, far under round-off.
        let (mut sh, mut ch) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
        let mut term = Complex64::new(1.0, 0.0); // sⁿ/(2n)!
        for n in 0..13 {
            ch += term;
            let odd = term / (2 * n + 1) as f64; // sⁿ/(2n+1)!
            sh += odd;
            term = odd * s / (2 * n + 2) as f64;
        }
        (sh.inv(), ch / sh)
    } else {
        let q = s.sqrt(); // principal root: Re q ≥ 0
        let e2 = (-2.0 * q).exp();
        let denom = Complex64::new(1.0, 0.0) - e2;
        (2.0 * q * (-q).exp() / denom, q * (Complex64::new(1.0, 0.0) + e2) / denom)
    }
}

/// s = q² = −ω²H²ρ/G* (–), with q = iωH√(ρ/G*).
fn q_squared(g: Complex64, rho: f64, omega: f64, gap: f64) -> Complex64 {
    -(omega * omega * gap * gap * rho) / g
}

/// The apparent modulus (Pa) and its derivative with respect to G* (–), at density `rho`.
fn apparent_and_slope(g: Complex64, rho: f64, omega: f64, gap: f64, wall: Wall) -> (Complex64, Complex64) {
    let (p, m) = p_and_m(q_squared(g, rho, omega, gap));
    // With q ∝ G^{−1/2}: d(G·F)/dG = F − q F′(q)/2, where q P′ = P(1 − M), q M′ = M − P².
    match wall {
        Wall::Fixed => (g * p, p * (1.0 + m) / 2.0),
        Wall::Moving => (g * m, (m + p * p) / 2.0),
    }
}

/// Standard errors (Pa) of the corrected G′ and G″ from those of the apparent ones (Pa),
/// `se_apparent`, taken as independent: near the correction the map G*_apparent → G* is
/// multiplication of small changes by w = 1/(dG*_apparent/dG*), evaluated at the corrected
/// `g` (Pa), so var G′ = (Re w)² s′² + (Im w)² s″² and var G″ = (Im w)² s′² + (Re w)² s″².
pub fn corrected_errors(
    g: Complex64,
    se_apparent: (f64, f64),
    rho: f64,
    omega: f64,
    gap: f64,
    wall: Wall,
) -> (f64, f64) {
    let w = 1.0 / apparent_and_slope(g, rho, omega, gap, wall).1;
    let (s1, s2) = (se_apparent.0.powi(2), se_apparent.1.powi(2));
    ((w.re * w.re * s1 + w.im * w.im * s2).sqrt(), (w.im * w.im * s1 + w.re * w.re * s2).sqrt())
}

/// Apparent complex modulus that the stress at `wall` divided by γ0 shows for a material of
/// true modulus `g` (Pa) in a gap `gap` (m), density `rho` (kg/m³), at ω (rad/s):
/// G*·q/sinh(q) at the fixed wall, G*·q·coth(q) at the moving wall, q = iωH√(ρ/G*)
/// (`docs/validation.md` §4.4). Returned in Pa.
pub fn apparent_modulus(g: Complex64, rho: f64, omega: f64, gap: f64, wall: Wall) -> Complex64 {
    apparent_and_slope(g, rho, omega, gap, wall).0
}

/// Gap loading |q| below which the finite-gap map G* ↦ apparent value is one-to-one: it folds
/// (dA/dG* = 0) first at q = 2.029i at the fixed wall (tanh q = −q) and at |q| = 2.388 at the
/// moving wall (sinh 2q = −2q), so below 2 there is a single root (–).
pub const UNIQUE_GAP_LOADING: f64 = 2.0;

/// Inverts apparent_modulus: the true G* (Pa) whose apparent value is `apparent` (Pa); None
/// if the complex Newton iteration does not converge (start from the apparent value; use a
/// numerically robust evaluation for small |q| where q/sinh q → 1).
///
/// `rho` in kg/m³, `omega` in rad/s, `gap` in m. Damped Newton starts from the apparent value;
/// if the root it finds has |q| ≥ [`UNIQUE_GAP_LOADING`], Newton is also started from a fixed
/// set of points covering |q| ≤ 3, and the root of smallest gap loading |q| is returned. Below
/// |q| = 2 that is the only root; above it several materials show the same stress at one wall
/// (e.g. a non-passive one at lower loading), so there the result is the least-inertia reading,
/// not necessarily the true material: keep the gap loading of a measurement below 2.
pub fn correct_for_inertia(apparent: Complex64, rho: f64, omega: f64, gap: f64, wall: Wall) -> Option<Complex64> {
    if !(apparent.re.is_finite() && apparent.im.is_finite()) || apparent.norm() == 0.0 {
        return None;
    }
    let inertia = omega * omega * gap * gap * rho; // ρω²H² (Pa)
    if !inertia.is_finite() {
        return None;
    }
    if inertia == 0.0 {
        return Some(apparent);
    }
    let loading = |g: Complex64| (inertia / g.norm()).sqrt(); // |q|
    let mut best = newton(apparent, apparent, rho, omega, gap, wall);
    if best.is_some_and(|g| loading(g) < UNIQUE_GAP_LOADING) {
        return best;
    }
    // Starts q = r e^{iθ}, i.e. G = −ρω²H²/q²; θ ∈ [0, π) covers every q² once.
    for i in 1..=12 {
        for j in 0..16 {
            let q = Complex64::from_polar(0.25 * i as f64, PI * j as f64 / 16.0);
            let start = -inertia / (q * q);
            if let Some(g) = newton(apparent, start, rho, omega, gap, wall) {
                if best.is_none_or(|b| loading(g) < loading(b)) {
                    best = Some(g);
                }
            }
        }
    }
    best
}

/// Damped complex Newton for G with apparent_modulus(G) = `target` (Pa), from `start` (Pa);
/// None unless it ends on a root (residual below 1e-10 of |target|).
fn newton(target: Complex64, start: Complex64, rho: f64, omega: f64, gap: f64, wall: Wall) -> Option<Complex64> {
    let finite = |z: Complex64| z.re.is_finite() && z.im.is_finite();
    let residual = |g: Complex64| apparent_modulus(g, rho, omega, gap, wall) - target;
    let root = |g: Complex64| (finite(g) && residual(g).norm() <= 1e-10 * target.norm()).then_some(g);
    let mut g = start;
    let (a, mut slope) = apparent_and_slope(g, rho, omega, gap, wall);
    let mut f = a - target;
    for _ in 0..100 {
        if !finite(f) || !finite(slope) || slope.norm() == 0.0 {
            return None;
        }
        let delta = f / slope;
        if delta.norm() <= 1e-14 * g.norm() {
            return root(g - delta);
        }
        // Backtrack until the residual decreases.
        let mut lambda = 1.0;
        loop {
            let next = g - lambda * delta;
            if next.norm() > 0.0 {
                let (a_next, s_next) = apparent_and_slope(next, rho, omega, gap, wall);
                let f_next = a_next - target;
                if finite(f_next) && f_next.norm() < f.norm() {
                    g = next;
                    f = f_next;
                    slope = s_next;
                    break;
                }
            }
            lambda /= 2.0;
            if lambda < 1e-6 {
                // No decrease any more: a root at round-off level, or stuck.
                return root(g);
            }
        }
    }
    None
}

/// Gap loading |q| = ω H √(ρ/|G*|) (–), from |G*| (Pa), ρ (kg/m³), ω (rad/s) and the gap H (m).
pub fn gap_loading(g_complex_abs: f64, rho: f64, omega: f64, gap: f64) -> f64 {
    omega * gap * (rho / g_complex_abs).sqrt()
}

/// Exact apparent modulus (Pa) of a Newtonian fluid (G* = iωμ) of viscosity `mu` (Pa s) and
/// density `rho` (kg/m³) at ω (rad/s) in a gap `gap` (m), for the given wall: the reference of a
/// Newtonian run.
pub fn newtonian_apparent(mu: f64, rho: f64, omega: f64, gap: f64, wall: Wall) -> Complex64 {
    apparent_modulus(Complex64::new(0.0, omega * mu), rho, omega, gap, wall)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    /// `periods` whole periods of `per_period` samples from `t0`, the end point left out.
    fn times(t0: f64, omega: f64, periods: usize, per_period: usize) -> Vec<f64> {
        let n = periods * per_period;
        let dt = 2.0 * PI / omega / per_period as f64;
        (0..n).map(|i| t0 + i as f64 * dt).collect()
    }

    #[test]
    fn fit_recovers_the_moduli_with_an_offset() {
        let (g1, g2, gamma0, omega, offset) = (3.7, 1.2, 0.05, 2.3, 0.4);
        // Start far from t = 0: the caller passes whole periods after transients.
        let t = times(17.3, omega, 3, 200);
        let tau: Vec<f64> =
            t.iter().map(|&t| gamma0 * (g1 * (omega * t).sin() + g2 * (omega * t).cos()) + offset).collect();
        let m = fit_moduli(&t, &tau, gamma0, omega);
        // Noise-free data: only round-off in 600-term sums (~1e-15) and in sin(ωt) at ωt ≈ 60.
        assert!((m.g_storage - g1).abs() < 1e-12 * g1, "{m:?}");
        assert!((m.g_loss - g2).abs() < 1e-12 * g1, "{m:?}");
        // The residual is round-off, so R² is 1 to the same order.
        assert!((m.fit_r2 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn fit_ignores_a_third_harmonic_and_r2_counts_it() {
        let (gamma0, omega) = (0.1, 1.0);
        let t = times(0.0, omega, 4, 64);
        // A third harmonic is orthogonal to sin, cos and 1 on whole uniform periods.
        let tau: Vec<f64> =
            t.iter().map(|&t| gamma0 * 2.0 * (omega * t).sin() + 0.05 * (3.0 * omega * t).cos()).collect();
        let m = fit_moduli(&t, &tau, gamma0, omega);
        // Discrete orthogonality is exact; 1e-12 covers the sums' round-off.
        assert!((m.g_storage - 2.0).abs() < 1e-12 && m.g_loss.abs() < 1e-12, "{m:?}");
        // R² = 1 − (0.05²/2)/(0.2²/2 + 0.05²/2) = 1 − 0.0025/0.0425 exactly in the continuum,
        // and the discrete sums reproduce it (to round-off) on whole periods.
        assert!((m.fit_r2 - (1.0 - 0.0025 / 0.0425)).abs() < 1e-12, "{m:?}");
        // Degenerate input.
        assert!(fit_moduli(&t[..2], &tau[..2], gamma0, omega).g_storage.is_nan());
        assert!(fit_moduli(&t, &tau, 0.0, omega).g_loss.is_nan());
    }

    #[test]
    fn standard_errors_are_the_spread_of_the_periods() {
        let (gamma0, omega) = (0.1, 2.0);
        let t = times(3.0, omega, 4, 100);
        // Clean data, a third harmonic included: every period fits alike, so no spread.
        let clean: Vec<f64> = t
            .iter()
            .map(|&t| gamma0 * (2.0 * (omega * t).sin() + (omega * t).cos()) + 0.3 * (3.0 * omega * t).sin())
            .collect();
        let m = fit_moduli(&t, &clean, gamma0, omega);
        // Round-off of 100-term sums relative to G′ = 2.
        assert!(m.g_storage_se.unwrap() < 1e-12 && m.g_loss_se.unwrap() < 1e-12, "{m:?}");
        // G′ grows by 0.4 Pa a period (a state not yet steady): the one-period fits are
        // about 1.8, 2.2, 2.6, 3.0 (mean 2.4, sample sd 0.516), so the error is 0.516/√4.
        let drifting: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, &ti)| gamma0 * ((1.8 + 0.4 * (i / 100) as f64) * (omega * ti).sin() + (omega * ti).cos()))
            .collect();
        let m = fit_moduli(&t, &drifting, gamma0, omega);
        let expected = (0.4f64 * 0.4 * 20.0 / 12.0).sqrt() / 2.0;
        // Each period holds one G′ exactly, so the one-period fits are exact up to round-off;
        // 1e-9 covers the sums and sin(ωt) at ωt ≈ 30.
        assert!((m.g_storage_se.unwrap() - expected).abs() < 1e-9, "{m:?} vs {expected}");
        assert!(m.g_loss_se.unwrap() < 1e-9, "{m:?}");
        // One period: no batches, no standard error.
        let one = times(0.0, omega, 1, 100);
        let tau: Vec<f64> = one.iter().map(|&t| (omega * t).sin()).collect();
        assert_eq!(fit_moduli(&one, &tau, gamma0, omega).g_storage_se, None);
    }

    #[test]
    fn third_harmonic_ratio_of_a_known_signal() {
        let omega = 5.0;
        let signal = |t: f64| {
            2.0 * (omega * t + 0.3).sin() + 0.14 * (3.0 * omega * t - 1.1).sin() + 0.05 * (5.0 * omega * t).cos() + 0.7
        };
        // End point excluded (FFT convention) ...
        let t = times(1.0, omega, 5, 50);
        let tau: Vec<f64> = t.iter().map(|&t| signal(t)).collect();
        // The discrete transform is exact below Nyquist (25 per period); round-off only.
        assert!((third_harmonic_ratio(&t, &tau, omega) - 0.07).abs() < 1e-12);
        // ... or included (trapezoid weights).
        let mut t2 = t.clone();
        t2.push(t[0] + 5.0 * 2.0 * PI / omega);
        let tau2: Vec<f64> = t2.iter().map(|&t| signal(t)).collect();
        assert!((third_harmonic_ratio(&t2, &tau2, omega) - 0.07).abs() < 1e-12);
        // A pure sine has no third harmonic: round-off of a 250-term sum relative to |τ̂1| ≈ 250.
        let pure: Vec<f64> = t.iter().map(|&t| (omega * t).sin()).collect();
        assert!(third_harmonic_ratio(&t, &pure, omega) < 1e-13);
    }

    #[test]
    fn derived_quantities() {
        let d = derived(3.0, 4.0, 2.0);
        // Exact arithmetic up to one rounding each.
        assert!((d.g_complex_abs - 5.0).abs() < 1e-15);
        assert!((d.eta_complex_abs - 2.5).abs() < 1e-15);
        assert!((d.tan_delta - 4.0 / 3.0).abs() < 1e-15);
        // Degrees: atan2 vs atan differ by a rounding or two of ~1e-14°.
        assert!((d.phase_angle_deg - (4.0f64 / 3.0).atan().to_degrees()).abs() < 1e-12);
        // A Newtonian fluid is 90°; a Hookean solid 0° (same rounding bound).
        assert!((derived(0.0, 1.0, 1.0).phase_angle_deg - 90.0).abs() < 1e-12);
        assert_eq!(derived(1.0, 0.0, 1.0).phase_angle_deg, 0.0);
    }

    #[test]
    fn series_and_exponential_forms_agree_where_they_meet() {
        // Both forms are accurate near |s| = 1; they must agree to round-off there.
        for k in 0..12 {
            let s = Complex64::from_polar(1.0, k as f64 * PI / 6.0 + 0.1);
            let (p_series, m_series) = p_and_m(s * (1.0 - 1e-12));
            let (p_exp, m_exp) = p_and_m(s * (1.0 + 1e-12));
            // The 2e-12 change of s moves P and M by ~1e-12 · |dP/ds| ≲ 1e-12; round-off ~1e-15.
            assert!((p_series - p_exp).norm() < 1e-11, "{s}: {p_series} {p_exp}");
            assert!((m_series - m_exp).norm() < 1e-11, "{s}: {m_series} {m_exp}");
        }
    }

    #[test]
    fn small_gap_loading_limits() {
        // ρω²L² = 0.1 Pa against |G*| ≈ 1000 Pa: |q|² ≈ 1e-4.
        let (g, rho, omega, gap) = (c(1000.0, 10.0), 1000.0, 1.0, 1e-2);
        let inertia = rho * omega * omega * gap * gap;
        let fixed = apparent_modulus(g, rho, omega, gap, Wall::Fixed);
        let moving = apparent_modulus(g, rho, omega, gap, Wall::Moving);
        // Next terms: G·7q⁴/360 at the fixed wall, −G·q⁴/45 at the moving one, i.e.
        // 0.0194 and 0.0222 times (ρω²L²)²/|G|; the bound 0.025·(ρω²L²)²/|G| covers both.
        let next = 0.025 * inertia * inertia / g.norm();
        assert!((fixed - (g + inertia / 6.0)).norm() < next, "{fixed}");
        assert!((moving - (g - inertia / 3.0)).norm() < next, "{moving}");
        // And the corrections really are the leading effect (not hidden in the bound).
        assert!((fixed - g).norm() > 100.0 * next);
    }

    #[test]
    fn kelvin_voigt_check_of_validation_4_4_is_the_fixed_wall() {
        // G = 2, μ = 0.3, ω = 3, ρ = L = 1: G* = 2 + 0.9i, |q| ≈ 2.03.
        let (omega, g) = (3.0, c(2.0, 0.3 * 3.0));
        let fixed = apparent_modulus(g, 1.0, omega, 1.0, Wall::Fixed);
        // `docs/validation.md` §4.4 quotes 4 decimals: 4.3678, 0.1698 (exact 4.367756, 0.169772).
        assert!((fixed.re - 4.3678).abs() < 5e-5 && (fixed.im - 0.1698).abs() < 5e-5, "{fixed}");
        // The moving wall shows something else entirely (G′ < 0).
        let moving = apparent_modulus(g, 1.0, omega, 1.0, Wall::Moving);
        assert!(moving.re < 0.0, "{moving}");
    }

    #[test]
    fn correction_inverts_the_apparent_modulus() {
        let cases = [
            (c(2.0, 0.9), 1.0, 3.0, 1.0),               // Kelvin–Voigt of 4.4, |q| ≈ 2.03
            (c(1000.0, 10.0), 1000.0, 1.0, 1e-2),       // |q| ≈ 0.01: the series branch
            (c(0.0, 1e-3 * 10.0), 1000.0, 10.0, 5e-4),  // water, δ = 0.45 mm, H = 0.5 mm
            (c(1.77e-3, 1.25e-4), 1000.0, 0.125, 2e-3), // DMP scale of 4.8, |q| ≈ 0.19
        ];
        for &(g, rho, omega, gap) in &cases {
            for wall in [Wall::Fixed, Wall::Moving] {
                let apparent = apparent_modulus(g, rho, omega, gap, wall);
                let back = correct_for_inertia(apparent, rho, omega, gap, wall).expect("converges");
                // Newton ends at a step below 1e-14 |G|; the map's condition number is at most
                // O(10) here, so 1e-10 relative is a comfortable bound.
                assert!((back - g).norm() < 1e-10 * g.norm(), "{wall:?} {g} -> {apparent} -> {back}");
            }
        }
        // No inertia: nothing to correct; nothing to invert.
        assert_eq!(correct_for_inertia(c(1.0, 2.0), 0.0, 1.0, 1.0, Wall::Fixed), Some(c(1.0, 2.0)));
        assert_eq!(correct_for_inertia(c(0.0, 0.0), 1.0, 1.0, 1.0, Wall::Fixed), None);
    }

    #[test]
    fn corrected_errors_follow_the_correction() {
        let (rho, omega, gap) = (1000.0, 3.0, 2e-3);
        let g = c(0.5, 0.8);
        let se = (1e-3, 2e-3);
        let (s1, s2) = corrected_errors(g, se, rho, omega, gap, Wall::Fixed);
        // By finite differences of the correction itself: a change of the apparent G′ by its
        // error moves the corrected one by (Re w)·s′, and G″ by (Im w)·s′.
        let apparent = apparent_modulus(g, rho, omega, gap, Wall::Fixed);
        let moved = |d: Complex64| correct_for_inertia(apparent + d, rho, omega, gap, Wall::Fixed).unwrap() - g;
        let (d1, d2) = (moved(c(se.0, 0.0)), moved(c(0.0, se.1)));
        let fd = ((d1.re.powi(2) + d2.re.powi(2)).sqrt(), (d1.im.powi(2) + d2.im.powi(2)).sqrt());
        // The map is smooth on a scale of |G*| = 0.94 Pa and the steps are ~2e-3 of it, so the
        // linearisation is good to a few 1e-3 relative.
        assert!((s1 / fd.0 - 1.0).abs() < 1e-2 && (s2 / fd.1 - 1.0).abs() < 1e-2, "{s1} {s2} vs {fd:?}");
        // Where inertia is negligible the correction is the identity and so are the errors.
        let (t1, t2) = corrected_errors(c(1e6, 1e3), se, rho, 1e-3, 1e-6, Wall::Fixed);
        assert!((t1 / se.0 - 1.0).abs() < 1e-6 && (t2 / se.1 - 1.0).abs() < 1e-6, "{t1} {t2}");
    }

    #[test]
    fn correction_is_unique_below_the_fold() {
        // Phases from Hookean (0°) to Newtonian (90°), |q| up to 1.95 < UNIQUE_GAP_LOADING.
        let (rho, omega, gap) = (1.0, 1.0, 1.0);
        for i in 0..=6 {
            let phase = PI / 2.0 * i as f64 / 6.0;
            for k in 1..=13 {
                let q_abs = 0.15 * k as f64;
                let g = Complex64::from_polar((omega * gap / q_abs).powi(2) * rho, phase);
                for wall in [Wall::Fixed, Wall::Moving] {
                    let apparent = apparent_modulus(g, rho, omega, gap, wall);
                    let back = correct_for_inertia(apparent, rho, omega, gap, wall).expect("converges");
                    // Near the fold (|q| → 2.03 on the elastic axis) the map's condition number
                    // grows to ~1e3; 1e-9 relative covers it with the 1e-14 Newton step.
                    assert!((back - g).norm() < 1e-9 * g.norm(), "{wall:?} |q| = {q_abs}: {g} -> {back}");
                }
            }
        }
    }

    #[test]
    fn above_the_fold_the_correction_is_ambiguous() {
        // Maxwell-like G* = 0.8 + 0.4i with |q| ≈ 3.17 at the fixed wall: a non-passive material
        // at |q| ≈ 1.55 shows the same wall stress, and the least-inertia root is returned.
        let (g, rho, omega, gap) = (c(0.8, 0.4), 1.0, 2.0, 1.5);
        let apparent = apparent_modulus(g, rho, omega, gap, Wall::Fixed);
        let back = correct_for_inertia(apparent, rho, omega, gap, Wall::Fixed).expect("converges");
        // Both are roots to the Newton residual bound (1e-10 |A|, checked with margin).
        assert!((apparent_modulus(back, rho, omega, gap, Wall::Fixed) - apparent).norm() < 1e-9 * apparent.norm());
        assert!(gap_loading(back.norm(), rho, omega, gap) < UNIQUE_GAP_LOADING);
        assert!(gap_loading(g.norm(), rho, omega, gap) > 3.0);
        assert!(back.re < 0.0 && back.im < 0.0, "{back}");
    }

    #[test]
    fn newtonian_reference_matches_stokes_layer_form() {
        // k = (1 + i)/δ, δ = √(2ν/ω): an independent evaluation with complex sinh/cosh.
        let (mu, rho, omega, gap): (f64, f64, f64, f64) = (1e-3, 1000.0, 10.0, 1e-3);
        let delta = (2.0 * mu / rho / omega).sqrt();
        let q = c(1.0, 1.0) * (gap / delta);
        let g = c(0.0, omega * mu);
        let fixed = newtonian_apparent(mu, rho, omega, gap, Wall::Fixed);
        let moving = newtonian_apparent(mu, rho, omega, gap, Wall::Moving);
        // Same formula through different arithmetic: round-off only (|q| ≈ 2.2, no cancellation).
        assert!((fixed - g * q / q.sinh()).norm() < 1e-13 * g.norm(), "{fixed}");
        assert!((moving - g * q * q.cosh() / q.sinh()).norm() < 1e-13 * g.norm(), "{moving}");
        // Thin gap (H = 1 µm, |q|² = 2(H/δ)² = 1e-5): G″ = ωμ up to the q⁴/45 term (~2e-12
        // relative) and G′ = −ρω²H²/3 up to the q⁶ term (~1e-17 of ωμ); round-off ~1e-16.
        let thin_gap = 1e-3 * gap;
        let thin = newtonian_apparent(mu, rho, omega, thin_gap, Wall::Moving);
        assert!((thin.im / (omega * mu) - 1.0).abs() < 1e-11, "{thin}");
        assert!((thin.re + rho * (omega * thin_gap).powi(2) / 3.0).abs() < 1e-14 * omega * mu, "{thin}");
    }

    #[test]
    fn gap_loading_is_q() {
        let (g, rho, omega, gap) = (c(2.0, 0.9), 1.0, 3.0, 1.0);
        let q = Complex64::i() * omega * gap * (rho / g).sqrt();
        // |√z| = √|z|: one rounding apart.
        assert!((gap_loading(g.norm(), rho, omega, gap) - q.norm()).abs() < 1e-14);
    }
    #[test]
    fn a_normal_stress_at_twice_the_frequency_gives_its_mean_and_amplitude() {
        let omega = 3.0;
        let t: Vec<f64> = (0..600).map(|k| k as f64 * 4.0 * PI / omega / 600.0).collect();
        // σ = 2 − 0.5 cos 2ωt + 0.3 sin 2ωt, with a part at ω that the fit must leave out.
        let sigma: Vec<f64> = t
            .iter()
            .map(|&t| 2.0 - 0.5 * (2.0 * omega * t).cos() + 0.3 * (2.0 * omega * t).sin() + 0.1 * (omega * t).sin())
            .collect();
        let (mean, second) = mean_and_second_harmonic(&t, &sigma, omega).expect("a fit");
        // On two whole periods the harmonics are orthogonal: round-off only.
        assert!((mean - 2.0).abs() < 1e-9, "{mean}");
        assert!((second - 0.5f64.hypot(0.3)).abs() < 1e-9, "{second}");
        assert!(mean_and_second_harmonic(&t[..2], &sigma[..2], omega).is_none());
    }
}
