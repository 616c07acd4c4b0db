//! Start-up pipe Poiseuille flow of a Newtonian fluid (`docs/validation.md` §4.2b):
//! u(r,t) = (gR²/(4ν))·[1 − ξ² − 8 Σ J0(λn ξ)/(λn³ J1(λn))·exp(−λn² ν t/R²)], ξ = r/R,
//! λn the positive zeros of J0.

use puruspe::Jn;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// The most modes summed. With 5000 the tail of the series at t → 0 is below ~1e-8 of the
/// steady centre-line speed (terms fall like 8/λn³ off the axis, and alternate on it).
pub const MAX_MODES: usize = 5000;

/// Terms are dropped once exp(−λn² ν t/R²) falls below this (–).
const CUTOFF: f64 = 1e-18;

/// The first [`MAX_MODES`] zeros λn of J0 (–) with J1(λn) (–), computed once.
fn zeros() -> &'static [(f64, f64)] {
    static ZEROS: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    ZEROS.get_or_init(|| {
        (1..=MAX_MODES)
            .map(|n| {
                let lambda = bessel_j0_zero(n);
                (lambda, Jn(1, lambda))
            })
            .collect()
    })
}

/// The n-th positive zero of J0 (n ≥ 1, –): McMahon's asymptotic expansion in β = (n − ¼)π,
/// refined by Newton on J0 (J0′ = −J1).
pub fn bessel_j0_zero(n: usize) -> f64 {
    let beta = (n as f64 - 0.25) * PI;
    let b8 = 8.0 * beta;
    let mut x = beta + 1.0 / b8 - 124.0 / (3.0 * b8.powi(3)) + 120_928.0 / (15.0 * b8.powi(5));
    for _ in 0..8 {
        let step = Jn(0, x) / Jn(1, x);
        x += step;
        if step.abs() <= 1e-16 * x {
            break;
        }
    }
    x
}

/// u(r, t) (m/s) of Newtonian start-up flow in a pipe of radius R (m), body force per unit mass
/// g (m/s²) along the axis from t = 0, kinematic viscosity ν (m²/s), at radius r (m) and time
/// t (s): Fourier–Bessel series with the zeros of J0 (compute the zeros, e.g. McMahon
/// asymptotics refined by Newton on J0 using J1; cache them in a OnceLock, enough terms that
/// exp(−λn² ν t/R²) < 1e-18 or at most a few thousand).
///
/// Returns 0 for t ≤ 0 (fluid at rest) and for |r| ≥ R (no slip). At most [`MAX_MODES`] terms.
pub fn pipe_startup(r: f64, t: f64, radius: f64, g: f64, nu: f64) -> f64 {
    let xi = r.abs() / radius;
    if t <= 0.0 || xi >= 1.0 {
        return 0.0;
    }
    let tau = nu * t / (radius * radius);
    let mut series = 0.0;
    for &(lambda, j1) in zeros() {
        let decay = (-lambda * lambda * tau).exp();
        if decay < CUTOFF {
            break;
        }
        series += Jn(0, lambda * xi) / (lambda.powi(3) * j1) * decay;
    }
    g * radius * radius / (4.0 * nu) * (1.0 - xi * xi - 8.0 * series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_zeros_of_j0() {
        // Reference values to 16 digits; Newton ends at the round-off of J0 near its zero.
        let reference = [2.404825557695773, 5.520078110286311, 8.653727912911012];
        for (n, &z) in reference.iter().enumerate() {
            assert!((bessel_j0_zero(n + 1) - z).abs() < 4.0 * f64::EPSILON * z, "{n}: {}", bessel_j0_zero(n + 1));
        }
        // Far out the zeros are spaced by π (McMahon: β + 1/(8β) + O(β⁻³)).
        let (a, b) = (bessel_j0_zero(MAX_MODES - 1), bessel_j0_zero(MAX_MODES));
        // The spacing differs from π by ~1/(8β²) ≈ 5e-10 at β ≈ 1.6e4.
        assert!((b - a - PI).abs() < 1e-8);
        // J0 there has slope √(2/(πx)) ≈ 6e-3 and the argument carries round-off eps·x ≈ 3.5e-12,
        // so |J0| at the computed zero is ~2e-14; 1e-13 bounds it.
        assert!(Jn(0, b).abs() < 1e-13, "{}", Jn(0, b));
    }

    #[test]
    fn centre_line_at_half_a_viscous_time() {
        // `docs/validation.md` §4.2b: at ν t/R² = 0.5 the centre line is at 0.9385 of gR²/(4ν).
        let (radius, g, nu) = (1e-3, 9.81, 1e-6);
        let steady = g * radius * radius / (4.0 * nu);
        let t = 0.5 * radius * radius / nu;
        let u = pipe_startup(0.0, t, radius, g, nu) / steady;
        // Quoted to 4 decimals (exact 0.938495...): half a unit in the last place.
        assert!((u - 0.9385).abs() < 5e-5, "{u}");
        // One mode already gives it: the second decays by e^{−λ2²/2} ≈ 2e-7.
        let (l1, j1) = zeros()[0];
        let one_mode = 1.0 - 8.0 / (l1.powi(3) * j1) * (-l1 * l1 * 0.5).exp();
        assert!((u - one_mode).abs() < 1e-6);
    }

    #[test]
    fn starts_at_rest_and_ends_on_the_parabola() {
        let (radius, g, nu) = (2e-3, 1.0, 1e-6);
        let steady = g * radius * radius / (4.0 * nu);
        for &xi in &[0.0, 0.3, 0.7, 0.95] {
            let r = xi * radius;
            // t = 0+: the series cancels 1 − ξ² to its truncation after 5000 modes (tail < 1e-8)
            // plus the true early value g t (= 4e-9 of steady here); 1e-6 leaves room for the
            // round-off of summing 5000 terms of size up to 1.1.
            let early = 1e-9 * radius * radius / nu;
            assert!(pipe_startup(r, early, radius, g, nu).abs() < 1e-6 * steady, "{xi}");
            // 30 viscous times: e^{−λ1²·30} ≈ 1e-75, so the series has stopped: the parabola.
            let late = 30.0 * radius * radius / nu;
            let parabola = steady * (1.0 - xi * xi);
            assert!((pipe_startup(r, late, radius, g, nu) - parabola).abs() < 1e-15 * steady);
        }
        assert_eq!(pipe_startup(0.5 * radius, 0.0, radius, g, nu), 0.0);
        assert_eq!(pipe_startup(radius, 1.0, radius, g, nu), 0.0);
    }

    #[test]
    fn early_core_accelerates_freely() {
        // Before viscous diffusion from the wall reaches the axis (ν t/R² = 1e-3, diffusion
        // length √(νt) = 0.03 R), the core moves as u = g t; the wall's influence there is
        // ~erfc(R/(2√(νt))) ≈ e^{−250}. About 70 modes are summed, each exact to round-off, so
        // the relative error of the small result (4e-3 of steady) is ~1e-13; 1e-10 is the bound.
        let (radius, g, nu) = (1e-3, 2.0, 1e-6);
        let t = 1e-3 * radius * radius / nu;
        for &xi in &[0.0, 0.5] {
            let u = pipe_startup(xi * radius, t, radius, g, nu);
            assert!((u / (g * t) - 1.0).abs() < 1e-10, "{xi}: {u} vs {}", g * t);
        }
    }

    #[test]
    fn late_flow_rate_is_hagen_poiseuille() {
        // Q = π g R⁴/(8ν) once steady: Simpson over 2πr u (a cubic in r, so exact up to round-off).
        let (radius, g, nu) = (1e-3, 1.0, 1e-6);
        let t = 30.0 * radius * radius / nu;
        let m = 100;
        let h = radius / m as f64;
        let f = |r: f64| 2.0 * PI * r * pipe_startup(r, t, radius, g, nu);
        let mut q = f(0.0) + f(radius);
        for k in 1..m {
            q += f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        q *= h / 3.0;
        let exact = PI * g * radius.powi(4) / (8.0 * nu);
        // pipe_startup(R) is 0 by definition, equal to the parabola there; round-off ~1e-15.
        assert!((q / exact - 1.0).abs() < 1e-13, "{q} vs {exact}");
    }
}
