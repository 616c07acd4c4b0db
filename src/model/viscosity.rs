//! The two SPH viscosities of the paper, as LAMMPS computes them.
//!
//! * [`Morris`]: `pair sph/taitwater/morris` (`docs/lammps.md` §4), the laminar viscosity
//!   of Morris, Fox & Zhu (1997) with dynamic viscosity μ; the viscous force acts along v_ij.
//! * [`Artificial`]: `pair sph/taitwater` (§3), Monaghan's artificial viscosity, paper eq. 16,
//!   with the dissipation factor α; paper eq. 17 relates it to μ = α c h ρ / (2(n + 2)).
//!
//! Both include the symmetric pressure term −m_i m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W, so one call
//! gives the whole SPH pair force. The pair loop is generic over this trait, so the choice
//! costs nothing in the inner loop; it runs on SIMD lanes ([`Lanes`]), a pair per lane.

use pulp::Simd;

use super::lanes::Lanes;

/// Everything a viscosity needs to know about pairs (i, j), seen from i, one pair per lane.
#[derive(Clone, Copy, Debug)]
pub struct SphPair<S: Simd> {
    /// x_i − x_j (m).
    pub dx: [Lanes<S>; 3],
    /// vest_i − vest_j (m/s).
    pub dv: [Lanes<S>; 3],
    /// |x_i − x_j|² (m²).
    pub rsq: Lanes<S>,
    /// dv · dx (m²/s).
    pub s: Lanes<S>,
    /// m_i m_j (1/r) dW/dr: the mass product times the Lucy kernel's gradient factor
    /// (kg²/m⁵), 0 beyond h. Every SPH pair term is a multiple of it.
    pub mmw: Lanes<S>,
    /// p_i/ρ_i² + p_j/ρ_j² (Pa m⁶/kg²).
    pub pfac: Lanes<S>,
    /// ρ_i, ρ_j (kg/m³).
    pub rho_i: Lanes<S>,
    pub rho_j: Lanes<S>,
    /// 1/ρ_i, 1/ρ_j (m³/kg).
    pub inv_rho_i: Lanes<S>,
    pub inv_rho_j: Lanes<S>,
}

/// A viscous SPH pair law.
pub trait Viscosity: Sync + Send {
    /// The pressure + viscous force on i from j (N) and its work rate on the pair's relative
    /// motion, f · (vest_i − vest_j) (W), lane by lane. The pair's energy rate is −½ of the
    /// work rate for i and for j alike (LAMMPS's deltaE, `docs/lammps.md` §3–4).
    fn pair<S: Simd>(&self, p: &SphPair<S>) -> ([Lanes<S>; 3], Lanes<S>);
}

/// Morris laminar viscosity, dynamic viscosity `mu` (Pa s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Morris {
    pub mu: f64,
}

impl Viscosity for Morris {
    #[inline(always)]
    fn pair<S: Simd>(&self, p: &SphPair<S>) -> ([Lanes<S>; 3], Lanes<S>) {
        // LAMMPS divides 2μ by ρ_i ρ_j; the product of the inverses differs in round-off.
        let fvisc = 2.0 * self.mu * (p.inv_rho_i * p.inv_rho_j) * p.mmw;
        let fpair = -p.pfac * p.mmw;
        // Written out: a closure (std::array::from_fn) would not take the dispatch's target
        // features if it were left out of line.
        let f =
            [fpair * p.dx[0] + fvisc * p.dv[0], fpair * p.dx[1] + fvisc * p.dv[1], fpair * p.dx[2] + fvisc * p.dv[2]];
        // f · dv = fpair s + fvisc |dv|², LAMMPS's form, with three products fewer.
        (f, f[0] * p.dv[0] + f[1] * p.dv[1] + f[2] * p.dv[2])
    }
}

/// Monaghan artificial viscosity with dissipation factor `alpha` (–), reference sound speed
/// `c0` (m/s) and LAMMPS cutoff `h` (m); it acts only on approaching pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Artificial {
    pub alpha: f64,
    pub c0: f64,
    pub h: f64,
}

impl Viscosity for Artificial {
    #[inline(always)]
    fn pair<S: Simd>(&self, p: &SphPair<S>) -> ([Lanes<S>; 3], Lanes<S>) {
        let mu = self.h * p.s / (p.rsq + 0.01 * self.h * self.h);
        let pi_ij = (-self.alpha * (self.c0 + self.c0) * mu / (p.rho_i + p.rho_j)).where_below(p.s, 0.0);
        let fpair = -(p.pfac + pi_ij) * p.mmw;
        ([fpair * p.dx[0], fpair * p.dx[1], fpair * p.dx[2]], fpair * p.s)
    }
}
