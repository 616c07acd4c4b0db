//! Reductions of amplitude and frequency sweeps: the end of the linear-viscoelastic region and
//! the G′ = G″ crossover.

/// How far G′ may leave its plateau inside the linear-viscoelastic region (–): 5 %, the usual
/// rheometer criterion for the end of the LVE region.
pub const LINEAR_TOLERANCE: f64 = 0.05;

/// The axis a moduli sweep runs along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Strain amplitude γ0 varies at a fixed ω.
    Amplitude,
    /// Angular frequency ω varies at a fixed γ0.
    Frequency,
}

/// The axis along which the (γ0, ω) points of a sweep vary while the other stays fixed; `None`
/// when both vary, or neither.
pub fn axis(points: &[(f64, f64)]) -> Option<Axis> {
    let varies = |f: fn(&(f64, f64)) -> f64| points.windows(2).any(|w| f(&w[0]) != f(&w[1]));
    match (varies(|p| p.0), varies(|p| p.1)) {
        (true, false) => Some(Axis::Amplitude),
        (false, true) => Some(Axis::Frequency),
        _ => None,
    }
}

/// Interpolates y at `x` between (x0, y0) and (x1, y1) on log-log axes (linear when a value
/// is ≤ 0, where logarithms do not exist).
fn interpolate_x_for_y(x0: f64, y0: f64, x1: f64, y1: f64, y: f64) -> f64 {
    if x0 > 0.0 && x1 > 0.0 && y0 > 0.0 && y1 > 0.0 && y > 0.0 {
        let f = (y.ln() - y0.ln()) / (y1.ln() - y0.ln());
        (x0.ln() + f * (x1.ln() - x0.ln())).exp()
    } else {
        x0 + (y - y0) / (y1 - y0) * (x1 - x0)
    }
}

/// The linear-viscoelastic limit: the first γ0 (same unit as input) at which G' leaves its
/// plateau by more than `tolerance` (e.g. 0.05 = 5 %), log-log interpolated between the last
/// point inside and the first outside; None if it never leaves. Input sorted by x ascending.
///
/// `x` is the amplitude γ0 (–) or any positive abscissa, `g_storage` G′ in Pa, `tolerance` a
/// fraction (–). The plateau is the mean of the first two G′ values (the first alone if there
/// is only one). The returned x is where the interpolant crosses plateau·(1 ± tolerance), the
/// sign being the side the first outside point is on (softening or stiffening). If already the
/// first point is outside (the first two differ by more than 2·tolerance) the answer is x[0]:
/// no linear region was resolved. None also for empty or unequal inputs or a zero plateau.
/// Interpolation is linear when a value is ≤ 0.
pub fn linear_limit(x: &[f64], g_storage: &[f64], tolerance: f64) -> Option<f64> {
    if x.is_empty() || x.len() != g_storage.len() {
        return None;
    }
    let plateau = if g_storage.len() >= 2 { 0.5 * (g_storage[0] + g_storage[1]) } else { g_storage[0] };
    if plateau == 0.0 || !plateau.is_finite() {
        return None;
    }
    let outside = |g: f64| ((g - plateau) / plateau).abs() > tolerance;
    let i = (0..x.len()).find(|&i| outside(g_storage[i]))?;
    if i == 0 {
        return Some(x[0]);
    }
    let side = if g_storage[i] > plateau { 1.0 } else { -1.0 };
    let level = plateau * (1.0 + side * tolerance);
    Some(interpolate_x_for_y(x[i - 1], g_storage[i - 1], x[i], g_storage[i], level))
}

/// The G' = G'' crossover by log-log interpolation between the bracketing points: Some((x,
/// modulus)); None if no sign change of G' − G''.
///
/// `x` (ω in rad/s, or γ0) sorted ascending, G′ and G″ in Pa; returns (x, G′ = G″ in Pa) of the
/// first (lowest-x) crossover. On log-log axes ln G′ − ln G″ is interpolated linearly in ln x
/// (exact for a Maxwell fluid, where G′/G″ = λω); a point with G′ = G″ exactly is returned as
/// it is. Linear interpolation is used where a value is ≤ 0. None also for unequal lengths.
pub fn crossover(x: &[f64], g_storage: &[f64], g_loss: &[f64]) -> Option<(f64, f64)> {
    let n = x.len();
    if g_storage.len() != n || g_loss.len() != n {
        return None;
    }
    for i in 0..n {
        let d0 = g_storage[i] - g_loss[i];
        if d0 == 0.0 {
            return Some((x[i], g_storage[i]));
        }
        if i + 1 == n {
            break;
        }
        let d1 = g_storage[i + 1] - g_loss[i + 1];
        if d0 * d1 >= 0.0 {
            continue;
        }
        let (x0, x1) = (x[i], x[i + 1]);
        let positive = [x0, x1, g_storage[i], g_storage[i + 1], g_loss[i], g_loss[i + 1]].iter().all(|&v| v > 0.0);
        return Some(if positive {
            let (a0, a1) = ((g_storage[i] / g_loss[i]).ln(), (g_storage[i + 1] / g_loss[i + 1]).ln());
            let f = a0 / (a0 - a1);
            let lx = x0.ln() + f * (x1.ln() - x0.ln());
            let lg = g_storage[i].ln() + f * (g_storage[i + 1].ln() - g_storage[i].ln());
            (lx.exp(), lg.exp())
        } else {
            let f = d0 / (d0 - d1);
            (x0 + f * (x1 - x0), g_storage[i] + f * (g_storage[i + 1] - g_storage[i]))
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_limit_on_a_power_law() {
        // Plateau 100 Pa, then G′ = 100 (x/2)^−0.05 from x = 2: the bracketing points 4 and 8
        // both lie on the power law, so log-log interpolation is exact and G′ = 95 at
        // x = 2·(100/95)^20.
        let law = |x: f64| 100.0 * (x / 2.0f64).powf(-0.05);
        let x = [1.0, 2.0, 4.0, 8.0, 16.0];
        let g: Vec<f64> = x.iter().map(|&x| if x <= 2.0 { 100.0 } else { law(x) }).collect();
        let expected = 2.0 * (100.0f64 / 95.0).powi(20);
        // Round-off of logs and exponentials: 1e-12 relative.
        assert!((linear_limit(&x, &g, 0.05).unwrap() / expected - 1.0).abs() < 1e-12);
        // Tighter tolerance: 96.6 at x = 4 is now outside, crossing 98 at 2·(100/98)^20.
        let tight = 2.0 * (100.0f64 / 98.0).powi(20);
        assert!((linear_limit(&x, &g, 0.02).unwrap() / tight - 1.0).abs() < 1e-12);
        assert_eq!(linear_limit(&x, &g, 0.5), None);
    }

    #[test]
    fn linear_limit_edge_cases() {
        // Strain stiffening leaves upwards: 100 → 110 crosses 105 halfway on log-log axes.
        let x = [1.0, 2.0, 4.0];
        let up = [100.0, 100.0, 110.0];
        let expected = (2.0f64.ln() + (1.05f64.ln() / 1.1f64.ln()) * 2.0f64.ln()).exp();
        assert!((linear_limit(&x, &up, 0.05).unwrap() / expected - 1.0).abs() < 1e-12);
        // First points already far apart: no linear region, x[0].
        assert_eq!(linear_limit(&x, &[100.0, 50.0, 40.0], 0.05), Some(1.0));
        // One point is its own plateau.
        assert_eq!(linear_limit(&[1.0], &[3.0], 0.05), None);
        assert_eq!(linear_limit(&[], &[], 0.05), None);
    }

    #[test]
    fn maxwell_crossover() {
        // G′ = Gλ²ω²/(1+λ²ω²), G″ = Gλω/(1+λ²ω²): crossover at ω = 1/λ with G′ = G/2.
        let (g, lambda) = (50.0, 0.2);
        // Ten points per decade, the crossover half-way between two of them.
        let w: Vec<f64> = (-10..10).map(|k| 10f64.powf(0.1 * k as f64 + 0.05) / lambda).collect();
        let gs: Vec<f64> = w.iter().map(|&w| g * (lambda * w).powi(2) / (1.0 + (lambda * w).powi(2))).collect();
        let gl: Vec<f64> = w.iter().map(|&w| g * lambda * w / (1.0 + (lambda * w).powi(2))).collect();
        let (x, modulus) = crossover(&w, &gs, &gl).unwrap();
        // ln(G′/G″) = ln(λω) is linear in ln ω: x exact to round-off.
        assert!((x * lambda - 1.0).abs() < 1e-12, "{x}");
        // ln G′ has curvature −1 in ln ω at the crossover, so the chord misses by
        // Δ²/8 with Δ = 0.1 ln 10: 6.6e-3 relative; 1e-2 bounds it.
        assert!((modulus / (g / 2.0) - 1.0).abs() < 1e-2, "{modulus}");
        assert!((modulus / (g / 2.0) - 1.0).abs() > 1e-3); // and the bound is not slack by 10×
    }

    #[test]
    fn crossover_edge_cases() {
        assert_eq!(crossover(&[1.0, 2.0], &[1.0, 2.0], &[2.0, 3.0]), None);
        assert_eq!(crossover(&[1.0, 2.0], &[1.0, 2.0], &[3.0, 2.0]), Some((2.0, 2.0)));
        // Non-positive values: linear interpolation, −1 → 1 crossing halfway (exact in binary,
        // 1e-15 allows one rounding).
        let (x, m) = crossover(&[1.0, 3.0], &[-1.0, 1.0], &[0.0, 0.0]).unwrap();
        assert!((x - 2.0).abs() < 1e-15 && m.abs() < 1e-15);
        assert_eq!(crossover(&[1.0], &[1.0, 2.0], &[1.0]), None);
    }
}
