//! Tait equation of state of `sph/taitwater` (`docs/lammps.md` §2; the paper writes none):
//! p = B((ρ/ρ0)⁷ − 1) + p_b, B = c0² ρ0 / 7, with an optional background pressure p_b
//! (Morris, Fox & Zhu 1997, who ran low-Reynolds SPH with one; LAMMPS has none: p_b = 0).

/// The weakly compressible Tait equation of state with γ = 7.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tait {
    /// Reference density ρ0 (kg/m³).
    pub rho0: f64,
    /// Numerical speed of sound c0 (m/s).
    pub c0: f64,
    /// Pressure scale B = c0² ρ0 / 7 (Pa).
    pub b: f64,
    /// Background pressure p_b (Pa) added to every pressure: the pressure at rest.
    pub background: f64,
}

impl Tait {
    /// The equation of state for reference density `rho0` (kg/m³) and sound speed `c0` (m/s).
    pub fn new(rho0: f64, c0: f64) -> Self {
        Self { rho0, c0, b: c0 * c0 * rho0 / 7.0, background: 0.0 }
    }

    /// This equation of state with the background pressure `background` (Pa).
    pub fn with_background(self, background: f64) -> Self {
        Self { background, ..self }
    }

    /// Pressure p(ρ) (Pa).
    pub fn pressure(&self, rho: f64) -> f64 {
        self.pressure_over_rho_sq(rho) * rho * rho
    }

    /// p/ρ² (Pa m⁶/kg²), evaluated in LAMMPS's order.
    #[inline(always)]
    pub fn pressure_over_rho_sq(&self, rho: f64) -> f64 {
        let t = rho / self.rho0;
        let t3 = t * t * t;
        let t7 = t3 * t3 * t;
        // + 0.0 leaves LAMMPS's value bitwise as it is.
        (self.b * (t7 - 1.0) + self.background) / (rho * rho)
    }

    /// The density at which the pressure is `p` (kg/m³): the inverse of [`Tait::pressure`].
    pub fn density_at(&self, p: f64) -> f64 {
        self.rho0 * ((p - self.background) / self.b + 1.0).powf(1.0 / 7.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressure_is_zero_at_rest_density_and_inverts() {
        let eos = Tait::new(1000.0, 10.0);
        assert_eq!(eos.pressure(1000.0), 0.0);
        let rho = eos.density_at(1234.5);
        // One pow and one division: a few ulp.
        assert!((eos.pressure(rho) - 1234.5).abs() < 1e-9);
        // Linearised: dp/dρ = c0² at ρ0. With d = 1e-3 the central difference is off by
        // p'''d²/6 ≈ 5e-10 and round-off in p (B·1e-16) adds ≈ 7e-10: 1e-8 bounds both.
        let d = 1e-3;
        let slope = (eos.pressure(1000.0 + d) - eos.pressure(1000.0 - d)) / (2.0 * d);
        assert!((slope - 100.0).abs() < 1e-8, "{slope}");
    }
}
