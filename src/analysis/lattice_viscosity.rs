//! The viscosity an SPH viscous term has on a perfect lattice in homogeneous shear
//! v = γ̇ y e_x: the lattice sums that replace the continuum integrals of the terms' derivations
//! (`docs/model.md` §"The stress tensor"). They are the exact answers of the discrete model
//! that a bulk (Lees–Edwards) run measures, beside the continuum μ it approximates.

use crate::model::{Kernel, Lattice};

/// σ_yx / (μ γ̇) (–) of the Morris viscosity on `lattice` with `kernel`:
/// S = Σ_j V_p y_j² (−(1/r) dW/dr), which is ∫ W d³r = 1 in the continuum.
pub fn morris_factor(lattice: &Lattice, kernel: &Kernel) -> f64 {
    lattice
        .vectors_within(kernel.h)
        .iter()
        .map(|r| {
            let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            r[1] * r[1] * -kernel.wfd(d)
        })
        .sum::<f64>()
        * lattice.site_volume()
}

/// σ_yx / (μ_eq17 γ̇) (–) of Monaghan's artificial viscosity on `lattice` with `kernel`,
/// μ_eq17 = α c h ρ / 10: A = 10 · ½ Σ_j V_p x_j² y_j² (−(1/r) dW/dr) / (r² + 0.01 h²) over
/// the pairs that approach in the shear (x_j y_j < 0), which is ½ in the continuum (only
/// approaching pairs dissipate) less the 0.01 h² softening.
pub fn artificial_factor(lattice: &Lattice, kernel: &Kernel) -> f64 {
    let h_sq = kernel.h * kernel.h;
    lattice
        .vectors_within(kernel.h)
        .iter()
        .filter(|r| r[0] * r[1] < 0.0)
        .map(|r| {
            let rsq = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            (r[0] * r[1]).powi(2) * -kernel.wfd(rsq.sqrt()) / (rsq + 0.01 * h_sq)
        })
        .sum::<f64>()
        * lattice.site_volume()
        * 5.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::LatticeKind;

    /// The sums tend to their continuum values as the kernel spans more sites: on FCC at
    /// h = 1.95 dL (the paper's) they are 0.9911 and 0.478, at 4 dL within 0.1 % of 1 and
    /// 1 % of the softened continuum integral (2π/3) ∫ r⁵ |W'| / (r² + 0.01 h²) dr.
    #[test]
    fn the_lattice_sums_tend_to_their_continuum_values() {
        let dl = 1e-3;
        let lattice = Lattice { kind: LatticeKind::Fcc, dl, origin: [0.0; 3] };
        let paper = Kernel::new(1.95 * dl);
        // The values a Lees–Edwards run of that lattice measures (tests/integration/bulk.rs).
        assert!((morris_factor(&lattice, &paper) - 0.99107).abs() < 1e-5);
        assert!((artificial_factor(&lattice, &paper) - 0.47833).abs() < 1e-5);
        let wide = Kernel::new(4.0 * dl);
        assert!((morris_factor(&lattice, &wide) - 1.0).abs() < 1e-3, "{}", morris_factor(&lattice, &wide));
        // Midpoint rule over 10⁴ steps: error far below the lattice's.
        let n = 10_000;
        let continuum: f64 = (0..n)
            .map(|k| {
                let r = (k as f64 + 0.5) / n as f64 * wide.h;
                r.powi(6) * -wide.wfd(r) / (r * r + 0.01 * wide.h * wide.h) * wide.h / n as f64
            })
            .sum::<f64>()
            * 2.0
            * std::f64::consts::PI
            / 3.0;
        let a = artificial_factor(&lattice, &wide);
        assert!(continuum < 0.5 && (a / continuum - 1.0).abs() < 1e-2, "{a} against {continuum}");
    }
}
