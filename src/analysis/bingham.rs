//! Bingham pipe flow (`docs/validation.md` §4.5): the exact profile, the Buckingham–Reiner
//! flow rate, and the fit of (τy, μp) to a measured radial profile with the driving known.
//! The driving G = ρ·f (Pa/m) is the pressure gradient or body force per volume along the axis.

use nalgebra::{Matrix2, Vector2};
use std::f64::consts::PI;

/// A Bingham fit of a pipe profile.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BinghamFit {
    /// Yield stress τy (Pa).
    pub yield_stress: f64,
    /// Plastic viscosity μp (Pa s).
    pub plastic_viscosity: f64,
    /// Plug radius r_p = 2τy/G (m).
    pub plug_radius: f64,
    /// Relative (weighted) L2 error of the fitted profile, ‖u − û‖/‖u‖ (–).
    pub fit_error: f64,
    /// Standard error of τy (Pa), from the linearised covariance (see [`fit_pipe`]); `None`
    /// when the fit has no residual degrees of freedom or a singular Jacobian.
    pub yield_stress_se: Option<f64>,
    /// Standard error of μp (Pa s), as `yield_stress_se`.
    pub plastic_viscosity_se: Option<f64>,
}

/// u(r) (m/s) of Bingham pipe flow, radius R (m), driving G (Pa/m), yield stress τy (Pa),
/// plastic viscosity μp (Pa s); plug (r < r_p = 2τy/G) moves at G(R−r_p)²/(4μp); τy ≥ GR/2
/// gives 0.
///
/// Sheared zone r_p ≤ r ≤ R: u = (G/(4μp))(R² − r²) − (τy/μp)(R − r). The profile is even in r
/// and 0 for |r| ≥ R; a negative G gives the mirrored (negative) flow.
pub fn pipe_profile(r: f64, radius: f64, g_drive: f64, yield_stress: f64, plastic_viscosity: f64) -> f64 {
    if g_drive < 0.0 {
        return -pipe_profile(r, radius, -g_drive, yield_stress, plastic_viscosity);
    }
    let r = r.abs();
    if yield_stress >= g_drive * radius / 2.0 || r >= radius {
        return 0.0;
    }
    let r = r.max(2.0 * yield_stress / g_drive);
    (g_drive / 4.0 * (radius * radius - r * r) - yield_stress * (radius - r)) / plastic_viscosity
}

/// Trial yield stresses in the coarse scan before the golden-section refinement.
const SCAN_POINTS: usize = 200;

/// The weighted samples of a profile, and the residual of a trial yield stress.
struct Samples {
    r: Vec<f64>,
    u: Vec<f64>,
    w: Vec<f64>,
    radius: f64,
    g_drive: f64,
}

impl Samples {
    /// Best 1/μp (1/(Pa s)) for yield stress `tau` (Pa), and the weighted sum of squared
    /// residuals (m²/s²). The fluidity is held ≥ 0 (no negative viscosity).
    fn residual(&self, tau: f64) -> (f64, f64) {
        let h: Vec<f64> = self.r.iter().map(|&r| pipe_profile(r, self.radius, self.g_drive, tau, 1.0)).collect();
        let (mut hh, mut hu) = (0.0, 0.0);
        for i in 0..h.len() {
            hh += self.w[i] * h[i] * h[i];
            hu += self.w[i] * h[i] * self.u[i];
        }
        let fluidity = if hh > 0.0 { (hu / hh).max(0.0) } else { 0.0 };
        // Residuals one by one, not Σu² − (Σhu)²/Σh², which cancels catastrophically near
        // a perfect fit and would blur the minimum.
        let ss = (0..h.len()).map(|i| self.w[i] * (self.u[i] - fluidity * h[i]).powi(2)).sum();
        (fluidity, ss)
    }

    /// Standard errors of τy (Pa) and μp (Pa s) at the optimum (`tau`, `fluidity`) with weighted
    /// residual sum `ss` (see [`fit_pipe`]).
    fn standard_errors(&self, tau: f64, fluidity: f64, ss: f64) -> Option<(f64, f64)> {
        let m = self.r.len();
        if m <= 2 {
            return None;
        }
        let plug = 2.0 * tau / self.g_drive;
        let mut normal = Matrix2::zeros();
        for i in 0..m {
            let r = self.r[i].abs();
            // u = φ h(r; τy): ∂u/∂τy = −φ (R − max(r, r_p)) inside the pipe (in the plug the terms
            // from r_p's own motion cancel, since h is stationary in r_p there), ∂u/∂φ = h.
            let d_tau = if r < self.radius { -fluidity * (self.radius - r.max(plug)) } else { 0.0 };
            let d_fluidity = pipe_profile(r, self.radius, self.g_drive, tau, 1.0);
            let j = Vector2::new(d_tau, d_fluidity);
            normal += self.w[i] * j * j.transpose();
        }
        let covariance = normal.try_inverse()? * (ss / (m - 2) as f64);
        let (var_tau, var_fluidity) = (covariance[(0, 0)], covariance[(1, 1)]);
        (var_tau >= 0.0 && var_fluidity >= 0.0).then(|| (var_tau.sqrt(), var_fluidity.sqrt() / (fluidity * fluidity)))
    }
}

/// Fits (τy, μp) to a measured radial profile (samples r, u; optional weights = counts) with G
/// known: for each trial τy the profile is linear in 1/μp, so do a robust 1D minimisation over τy
/// in [0, GR/2) (golden section on the residual, plus a coarse scan first to avoid local
/// minima) with the closed-form best μp; returns τy = 0 for a Newtonian parabola. None if the
/// data cannot be fitted (empty, all zero, or negative flow).
///
/// `r` in m (radial distance, |r| used), `u` axial speed in m/s, `weights` (–) either empty
/// (all 1) or one per sample; samples with non-finite values or weight ≤ 0 are skipped.
/// `radius` in m, `g_drive` = ρ f in Pa/m, must be > 0. The scan takes 200 trial τy evenly in
/// [0, GR/2); the golden section then refines between the neighbours of the best one, and
/// τy = 0 is kept when it fits as well up to round-off. None also for mismatched lengths, or when no
/// positive viscosity fits (the weighted mean flow is ≤ 0).
///
/// Standard errors: the weights are taken as inverse variances up to one factor σ0² (a bin
/// mean of n particles has variance σ²/n), estimated from the residuals as Σw e²/(m − 2) over
/// the m bins; the covariance of (τy, 1/μp) is σ0² (JᵀWJ)⁻¹ with the Jacobian at the optimum
/// (nalgebra), and d μp = μp² d(1/μp). It treats the bin residuals as independent and the
/// radius as exact: a radius fitted too (the pipe scene's no-slip radius) adds uncertainty not
/// counted here.
pub fn fit_pipe(r: &[f64], u: &[f64], weights: &[f64], radius: f64, g_drive: f64) -> Option<BinghamFit> {
    if r.len() != u.len() || !(weights.is_empty() || weights.len() == r.len()) {
        return None;
    }
    if !(radius > 0.0 && g_drive > 0.0 && radius.is_finite() && g_drive.is_finite()) {
        return None;
    }
    let mut s = Samples { r: vec![], u: vec![], w: vec![], radius, g_drive };
    for i in 0..r.len() {
        let w = if weights.is_empty() { 1.0 } else { weights[i] };
        if r[i].is_finite() && u[i].is_finite() && w.is_finite() && w > 0.0 {
            s.r.push(r[i]);
            s.u.push(u[i]);
            s.w.push(w);
        }
    }
    let uu: f64 = (0..s.u.len()).map(|i| s.w[i] * s.u[i] * s.u[i]).sum();
    let mean_flow: f64 = (0..s.u.len()).map(|i| s.w[i] * s.u[i]).sum();
    if s.u.is_empty() || uu == 0.0 || mean_flow <= 0.0 {
        return None;
    }

    // Coarse scan over [0, GR/2): at GR/2 itself the whole pipe is plug and u ≡ 0.
    let tau_max = g_drive * radius / 2.0;
    let trial = |j: usize| tau_max * j as f64 / SCAN_POINTS as f64;
    let scan: Vec<f64> = (0..SCAN_POINTS).map(|j| s.residual(trial(j)).1).collect();
    let best = (0..SCAN_POINTS).min_by(|&a, &b| scan[a].total_cmp(&scan[b]))?;

    // Golden section between the neighbours of the best scan point.
    let (mut lo, mut hi) = (trial(best.saturating_sub(1)), trial(best + 1).min(tau_max * (1.0 - 1e-12)));
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - inv_phi * (hi - lo);
    let mut x2 = lo + inv_phi * (hi - lo);
    let (mut f1, mut f2) = (s.residual(x1).1, s.residual(x2).1);
    while hi - lo > 1e-15 * tau_max {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - inv_phi * (hi - lo);
            f1 = s.residual(x1).1;
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + inv_phi * (hi - lo);
            f2 = s.residual(x2).1;
        }
    }
    let mut tau = if f1 <= f2 { x1 } else { x2 };
    let (mut fluidity, mut ss) = s.residual(tau);
    for candidate in [lo, hi, trial(best)] {
        let (fl, sc) = s.residual(candidate);
        if sc < ss {
            (tau, fluidity, ss) = (candidate, fl, sc);
        }
    }
    // τy = 0 when it fits as well up to round-off, so a parabola gives exactly 0 rather than
    // ~1e-15 Pa: the sum of squares carries ~n·eps of itself, and ~eps² of Σu² at a perfect fit.
    let (fl0, ss0) = s.residual(0.0);
    if ss0 <= ss * (1.0 + 1e-12) + 1e-24 * uu {
        (tau, fluidity, ss) = (0.0, fl0, ss0);
    }
    if fluidity <= 0.0 {
        return None;
    }
    let (yield_stress_se, plastic_viscosity_se) = s.standard_errors(tau, fluidity, ss).unzip();
    Some(BinghamFit {
        yield_stress: tau,
        plastic_viscosity: 1.0 / fluidity,
        plug_radius: 2.0 * tau / g_drive,
        fit_error: (ss / uu).sqrt(),
        yield_stress_se,
        plastic_viscosity_se,
    })
}

/// Buckingham–Reiner flow rate Q (m³/s) = πR⁴G/(8μp)(1 − 4φ/3 + φ⁴/3), φ = 2τy/(GR) (0 if
/// φ ≥ 1); radius R in m, driving G in Pa/m (> 0), τy in Pa, μp in Pa s.
pub fn buckingham_reiner_flow_rate(radius: f64, g_drive: f64, yield_stress: f64, plastic_viscosity: f64) -> f64 {
    let phi = 2.0 * yield_stress / (g_drive * radius);
    if phi >= 1.0 {
        return 0.0;
    }
    PI * radius.powi(4) * g_drive / (8.0 * plastic_viscosity) * (1.0 - 4.0 * phi / 3.0 + phi.powi(4) / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    // R = 1 mm, G = ρ f = 1000 kg/m³ · 10 m/s² = 1e4 Pa/m: wall stress GR/2 = 5 Pa.
    const R: f64 = 1e-3;
    const G: f64 = 1e4;

    /// 40 bin centres across the radius, with counts growing like r (particles per shell).
    fn bins() -> (Vec<f64>, Vec<f64>) {
        let r: Vec<f64> = (0..40).map(|i| (i as f64 + 0.5) * R / 40.0).collect();
        let n = r.iter().map(|&r| (r / R * 400.0).round().max(1.0)).collect();
        (r, n)
    }

    #[test]
    fn profile_limits() {
        let (tau, mu) = (1.5, 0.05);
        let rp = 2.0 * tau / G;
        let plug = G * (R - rp).powi(2) / (4.0 * mu);
        // The plug value, continuity at r_p, no slip, symmetry; each a few roundings.
        assert!((pipe_profile(0.0, R, G, tau, mu) - plug).abs() < 1e-15 * plug);
        assert!((pipe_profile(rp * (1.0 + 1e-9), R, G, tau, mu) - plug).abs() < 1e-12 * plug);
        assert_eq!(pipe_profile(R, R, G, tau, mu), 0.0);
        assert_eq!(pipe_profile(-0.3 * R, R, G, tau, mu), pipe_profile(0.3 * R, R, G, tau, mu));
        assert_eq!(pipe_profile(0.1 * R, R, G, G * R / 2.0, mu), 0.0);
        // τy = 0: the Poiseuille parabola G(R² − r²)/(4μ).
        let r = 0.37 * R;
        assert!((pipe_profile(r, R, G, 0.0, mu) - G * (R * R - r * r) / (4.0 * mu)).abs() < 1e-15 * plug);
        assert_eq!(pipe_profile(r, R, -G, tau, mu), -pipe_profile(r, R, G, tau, mu));
    }

    #[test]
    fn flow_rate_is_the_integral_of_the_profile() {
        for &(tau, mu) in &[(0.0, 1e-3), (1.5, 0.05), (4.0, 0.2), (5.0, 0.1)] {
            let rp = (2.0 * tau / G).min(R);
            // Simpson on [0, r_p] and [r_p, R] separately: r·u is linear on the first and cubic
            // on the second, so Simpson is exact and only round-off (~1e-15) is left.
            let simpson = |a: f64, b: f64| {
                let m = 64;
                let h = (b - a) / m as f64;
                let f = |r: f64| 2.0 * PI * r * pipe_profile(r, R, G, tau, mu);
                let mut s = f(a) + f(b);
                for k in 1..m {
                    s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
                }
                s * h / 3.0
            };
            let q = simpson(0.0, rp) + simpson(rp, R);
            let br = buckingham_reiner_flow_rate(R, G, tau, mu);
            let newtonian = PI * R.powi(4) * G / (8.0 * mu);
            assert!((q - br).abs() < 1e-13 * newtonian, "τy = {tau}: {q} vs {br}");
        }
    }

    #[test]
    fn fit_recovers_exact_profiles() {
        let (r, n) = bins();
        for &(tau, mu) in &[(1.5, 0.05), (0.2, 0.01), (3.9, 1.0), (0.0, 1e-3)] {
            let u: Vec<f64> = r.iter().map(|&r| pipe_profile(r, R, G, tau, mu)).collect();
            let fit = fit_pipe(&r, &u, &n, R, G).expect("fits");
            // Exact data: the residual is round-off (relative ~1e-16 per sample), so the golden
            // section pins τy to ~1e-13 of GR/2; 1e-9 of GR/2 and of μp leaves a wide margin.
            assert!((fit.yield_stress - tau).abs() < 1e-9 * G * R / 2.0, "{tau}: {fit:?}");
            assert!((fit.plastic_viscosity / mu - 1.0).abs() < 1e-9, "{mu}: {fit:?}");
            assert!((fit.plug_radius - 2.0 * tau / G).abs() < 1e-9 * R);
            assert!(fit.fit_error < 1e-9, "{fit:?}");
        }
        // A Newtonian parabola fits with τy = 0 exactly (the end point beats round-off).
        let u: Vec<f64> = r.iter().map(|&r| pipe_profile(r, R, G, 0.0, 1e-3)).collect();
        assert_eq!(fit_pipe(&r, &u, &[], R, G).expect("fits").yield_stress, 0.0);
    }

    /// Standard errors (τy in Pa, μp in Pa s) of a least-squares fit with noise σ (m/s) per
    /// sample, from the linearised covariance σ²(JᵀWJ)⁻¹ in (τy, 1/μp).
    fn standard_errors(r: &[f64], w: &[f64], tau: f64, mu: f64, sigma: f64) -> (f64, f64) {
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        let dtau = 1e-6 * G * R;
        for i in 0..r.len() {
            let h = pipe_profile(r[i], R, G, tau, 1.0);
            let dh =
                (pipe_profile(r[i], R, G, tau + dtau, 1.0) - pipe_profile(r[i], R, G, tau - dtau, 1.0)) / (2.0 * dtau);
            let (j_tau, j_fl) = (dh / mu, h);
            a += w[i] * j_tau * j_tau;
            b += w[i] * j_tau * j_fl;
            c += w[i] * j_fl * j_fl;
        }
        // With weights = counts the noise of a bin mean is σ/√n; σ² (JᵀWJ)⁻¹ with W = n.
        let det = a * c - b * b;
        let (var_tau, var_fl) = (sigma * sigma * c / det, sigma * sigma * a / det);
        (var_tau.sqrt(), var_fl.sqrt() * mu * mu) // d μp = μp² d(1/μp)
    }

    #[test]
    fn fit_with_one_percent_noise() {
        let (r, n) = bins();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20_261_214);
        for &(tau, mu) in &[(1.5, 0.05), (0.0, 1e-3)] {
            let u_max = pipe_profile(0.0, R, G, tau, mu);
            // Per-particle noise of 1 % of the centre-line speed, uniform with that std; a bin of
            // n particles has std σ/√n.
            let sigma = 0.01 * u_max;
            let u: Vec<f64> = r
                .iter()
                .zip(&n)
                .map(|(&r, &n)| {
                    let mean_noise: f64 = (0..n as usize).map(|_| rng.random_range(-1.0..1.0)).sum::<f64>() / n;
                    pipe_profile(r, R, G, tau, mu) + sigma * 3f64.sqrt() * mean_noise
                })
                .collect();
            let fit = fit_pipe(&r, &u, &n, R, G).expect("fits");
            let (se_tau, se_mu) = standard_errors(&r, &n, tau.max(1e-9), mu, sigma);
            // Five standard errors: a fixed seed fails this with probability ~1e-6 per parameter.
            // (τy = 0 is on the boundary; the fit can only err upwards there, still within 5σ.)
            assert!((fit.yield_stress - tau).abs() < 5.0 * se_tau, "{fit:?}, se {se_tau}");
            assert!((fit.plastic_viscosity - mu).abs() < 5.0 * se_mu, "{fit:?}, se {se_mu}");
            // The fit's own standard errors estimate σ from 38 degrees of freedom: σ̂/σ has a
            // relative spread of 1/√76 ≈ 11 %, so within 40 % of those of the true σ is 3.5
            // spreads (the Jacobians differ too: analytic here, central differences above).
            let (own_tau, own_mu) = (fit.yield_stress_se.unwrap(), fit.plastic_viscosity_se.unwrap());
            assert!((own_tau / se_tau - 1.0).abs() < 0.4, "{own_tau} vs {se_tau}");
            assert!((own_mu / se_mu - 1.0).abs() < 0.4, "{own_mu} vs {se_mu}");
            // The relative error is the noise: bins carry σ/√n with n up to 400, i.e. well
            // under 1 % of u_max; 2 % would flag a wrong fit.
            assert!(fit.fit_error < 0.02, "{fit:?}");
        }
    }

    #[test]
    fn unfittable_data() {
        let (r, n) = bins();
        assert_eq!(fit_pipe(&[], &[], &[], R, G), None);
        assert_eq!(fit_pipe(&r, &vec![0.0; r.len()], &n, R, G), None);
        let backwards: Vec<f64> = r.iter().map(|&r| -pipe_profile(r, R, G, 1.0, 0.05)).collect();
        assert_eq!(fit_pipe(&r, &backwards, &n, R, G), None);
        assert_eq!(fit_pipe(&r, &backwards[..3], &n, R, G), None);
        assert_eq!(fit_pipe(&r, &backwards, &n, R, 0.0), None);
    }
}
