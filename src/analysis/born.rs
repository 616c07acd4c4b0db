//! The affine (Born) shear modulus of a perfect lattice with pair potential U(r)
//! (`docs/validation.md` §4.8): shear it affinely, x → x + γ y, sum the pair energy per particle
//! E(γ) = ½ Σ_j U(|r_j(γ)|) and take G = (1/V_p) d²E/dγ² at γ = 0.

use crate::model::Lattice;

/// Shear step of the central second difference. U_CS is flat below σ, where the nearest
/// FCC neighbours sit, so U has a curvature kink there; the symmetric difference averages the
/// stretched and compressed sides, as in `docs/validation.md` §4.8. 1e-3 is small enough that the
/// result no longer changes in its third digit.
const STEP: f64 = 1e-3;

/// G (Pa) of `lattice` (its origin is irrelevant) for the pair energy `energy(r)` (J), zero
/// beyond `cutoff` (m).
pub fn affine_shear_modulus(lattice: &Lattice, energy: impl Fn(f64) -> f64, cutoff: f64) -> f64 {
    let dl = lattice.dl;
    let reach = (cutoff / dl).ceil() as i64 + 1;
    let mut neighbours = Vec::new();
    for k in -reach..=reach {
        for j in -reach..=reach {
            for i in -reach..=reach {
                for b in lattice.kind.basis() {
                    let r = [(i as f64 + b[0]) * dl, (j as f64 + b[1]) * dl, (k as f64 + b[2]) * dl];
                    let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                    // Slightly beyond the cutoff: sheared pairs may cross it.
                    if d > 0.0 && d < 1.5 * cutoff {
                        neighbours.push(r);
                    }
                }
            }
        }
    }
    let e = |gamma: f64| -> f64 {
        neighbours
            .iter()
            .map(|r| {
                let x = r[0] + gamma * r[1];
                let d = (x * x + r[1] * r[1] + r[2] * r[2]).sqrt();
                if d < cutoff {
                    energy(d)
                } else {
                    0.0
                }
            })
            .sum::<f64>()
            * 0.5
    };
    let curvature = (e(STEP) - 2.0 * e(0.0) + e(-STEP)) / (STEP * STEP);
    curvature / lattice.site_volume()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Elastic, LatticeKind};

    #[test]
    fn the_fcc_table_1_lattice_has_the_affine_modulus_of_validation_md() {
        let dl = 2.5e-4;
        let lattice = Lattice { kind: LatticeKind::Fcc, dl, origin: [0.0; 3] };
        let eps = 1e-15;
        let e = Elastic::paper_fcc(eps, dl, true);
        let u = |r: f64| {
            let cs = if r < e.cs.rc { e.cs.energy(r) } else { 0.0 };
            let soft = if r < e.soft.rc { e.soft.energy(r) } else { 0.0 };
            cs + soft
        };
        let g = affine_shear_modulus(&lattice, u, e.cutoff());
        // `docs/validation.md` §4.8: C ≈ 27.7 for ε_Soft = 0.4 ε_CS (given to 3 digits: 0.5 %).
        let c = g * dl.powi(3) / eps;
        assert!((c / 27.7 - 1.0).abs() < 5e-3, "C = {c}");
    }
}
