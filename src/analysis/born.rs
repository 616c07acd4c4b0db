//! The affine (Born) shear modulus of a perfect lattice with pair potential U(r)
//! (`docs/validation.md` §4.8): shear it affinely, x → x + γ y, sum the pair energy per particle
//! E(γ) = ½ Σ_j U(|r_j(γ)|) and take G = (1/V_p) d²E/dγ² at γ = 0.

use crate::model::{Elastic, Lattice};

/// Shear step of the central second difference. U_CS is flat below σ, where the nearest
/// FCC neighbours sit, so U has a curvature kink there; the symmetric difference averages the
/// stretched and compressed sides, as in `docs/validation.md` §4.8. 1e-3 is small enough that the
/// result no longer changes in its third digit.
const STEP: f64 = 1e-3;

/// Largest affine strain of the yield scan (–): a lattice that has not yielded by a strain of 1
/// is taken to have no yield point.
const YIELD_SCAN_TO: f64 = 1.0;
/// Strain step of the yield scan (–): the stress maximum to 0.005 in strain.
const YIELD_SCAN_STEP: f64 = 0.005;

/// The pair energy per particle E(γ) (J) of `lattice` sheared affinely by γ, for the pair
/// energy `energy(r)` (J), zero beyond `cutoff` (m); for |γ| ≤ 1.
fn energy_curve(lattice: &Lattice, energy: impl Fn(f64) -> f64, cutoff: f64) -> impl Fn(f64) -> f64 {
    // x → x + γy shortens no vector by more than a factor 0.618 for |γ| ≤ 1: pairs up to
    // cutoff/0.618 may shear into the cutoff.
    let neighbours = lattice.vectors_within(1.7 * cutoff);
    move |gamma: f64| -> f64 {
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
    }
}

/// G (Pa) of `lattice` (its origin is irrelevant) for the pair energy `energy(r)` (J), zero
/// beyond `cutoff` (m).
pub fn affine_shear_modulus(lattice: &Lattice, energy: impl Fn(f64) -> f64, cutoff: f64) -> f64 {
    let e = energy_curve(lattice, energy, cutoff);
    let curvature = (e(STEP) - 2.0 * e(0.0) + e(-STEP)) / (STEP * STEP);
    curvature / lattice.site_volume()
}

/// U_CS + U_Soft (J) of `elastic` at distance `r` (m), each zero beyond its own cutoff.
fn pair_energy(elastic: &Elastic, r: f64) -> f64 {
    let cs = if r < elastic.cs.rc { elastic.cs.energy(r) } else { 0.0 };
    cs + if r < elastic.soft.rc { elastic.soft.energy(r) } else { 0.0 }
}

/// G_el (Pa): the affine shear modulus of the elastic pair potential on `lattice`.
pub fn elastic_modulus(lattice: &Lattice, elastic: &Elastic) -> f64 {
    affine_shear_modulus(lattice, |r| pair_energy(elastic, r), elastic.cutoff())
}

/// The stress tensor (Pa, `[a][b]` the force along b across a plane of normal a, tension
/// positive) of the elastic pairs of `lattice` sheared affinely by γ (x → x + γ y):
/// σ_ab = −(1/(2V_p)) Σ_j f(d) r_a r_b / d over its neighbours r at distance d, f = −dU/dr
/// (`docs/model.md` §"The stress tensor"). Its σ_yx is (1/V_p) dE/dγ, and σ_xx − σ_yy the
/// lattice's own first normal stress difference at that strain; for |γ| ≤ 1.
pub fn affine_stress(lattice: &Lattice, elastic: &Elastic, gamma: f64) -> [[f64; 3]; 3] {
    let cutoff = elastic.cutoff();
    let mut sigma = [[0.0; 3]; 3];
    for r in lattice.vectors_within(1.7 * cutoff) {
        let r = [r[0] + gamma * r[1], r[1], r[2]];
        let d = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let f = if d < elastic.cs.rc { elastic.cs.force(d) } else { 0.0 }
            + if d < elastic.soft.rc { elastic.soft.force(d) } else { 0.0 };
        for a in 0..3 {
            for b in 0..3 {
                sigma[a][b] -= 0.5 * f * r[a] * r[b] / d / lattice.site_volume();
            }
        }
    }
    sigma
}

/// The affine yield point of the elastic pair potential on `lattice`: the strain γ_y (–) and
/// stress τ_y (Pa) of the first maximum of the affine shear stress (1/V_p) dE/dγ, scanned to
/// γ = 1 in steps of 0.005; `None` if the stress still rises at γ = 1. It is an upper bound of
/// the yield stress a flowing network shows (the affine path has no rearrangements).
pub fn affine_yield(lattice: &Lattice, elastic: &Elastic) -> Option<(f64, f64)> {
    let e = energy_curve(lattice, |r| pair_energy(elastic, r), elastic.cutoff());
    let stress = |g: f64| (e(g + STEP) - e(g - STEP)) / (2.0 * STEP) / lattice.site_volume();
    let steps = (YIELD_SCAN_TO / YIELD_SCAN_STEP).round() as usize;
    let mut previous = (0.0, stress(0.0));
    for k in 1..=steps {
        let g = k as f64 * YIELD_SCAN_STEP;
        let s = stress(g);
        if s < previous.1 && previous.1 > 0.0 {
            return Some(previous);
        }
        previous = (g, s);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::LatticeKind;

    #[test]
    fn the_fcc_table_1_lattice_has_the_affine_modulus_of_validation_md() {
        let dl = 2.5e-4;
        let lattice = Lattice { kind: LatticeKind::Fcc, dl, origin: [0.0; 3] };
        let eps = 1e-15;
        let e = Elastic::paper_fcc(eps, dl, true);
        let g = elastic_modulus(&lattice, &e);
        // `docs/validation.md` §4.8: C ≈ 27.7 for ε_Soft = 0.4 ε_CS (given to 3 digits: 0.5 %).
        let c = g * dl.powi(3) / eps;
        assert!((c / 27.7 - 1.0).abs() < 5e-3, "C = {c}");
    }

    #[test]
    fn the_affine_shear_stress_is_the_slope_of_the_energy() {
        let dl = 2.5e-4;
        let lattice = Lattice { kind: LatticeKind::Fcc, dl, origin: [0.0; 3] };
        let e = Elastic::paper_fcc(1e-15, dl, true);
        let energy = energy_curve(&lattice, |r| pair_energy(&e, r), e.cutoff());
        // A step well inside the strain range where no pair crosses a kink of U_CS (the
        // nearest pairs sit on σ at γ = 0 and move off it by about γ/2 of it): the central
        // difference's error is then (step²/6) E'''/E' ≈ 1e-12, its round-off 1e-16/step.
        let step = 1e-6;
        for gamma in [0.01, 0.1, 0.3] {
            let slope = (energy(gamma + step) - energy(gamma - step)) / (2.0 * step) / lattice.site_volume();
            let sigma = affine_stress(&lattice, &e, gamma);
            assert!((sigma[1][0] / slope - 1.0).abs() < 1e-7, "γ = {gamma}: {} against {slope}", sigma[1][0]);
            assert!((sigma[0][1] - sigma[1][0]).abs() <= 1e-12 * sigma[1][0].abs(), "central forces: symmetric");
        }
        // The small-strain modulus is the Born modulus, and N1 is even in γ.
        let g = elastic_modulus(&lattice, &e);
        let s = affine_stress(&lattice, &e, 1e-4);
        assert!((s[1][0] / 1e-4 / g - 1.0).abs() < 1e-3, "{} against {g}", s[1][0] / 1e-4);
        let (plus, minus) = (affine_stress(&lattice, &e, 0.1), affine_stress(&lattice, &e, -0.1));
        assert!(((plus[0][0] - plus[1][1]) - (minus[0][0] - minus[1][1])).abs() < 1e-9 * g);
    }

    #[test]
    fn the_fcc_lattice_yields_where_its_pairs_leave_the_well() {
        let dl = 2.5e-4;
        let lattice = Lattice { kind: LatticeKind::Fcc, dl, origin: [0.0; 3] };
        let e = Elastic::paper_fcc(1e-15, dl, true);
        let (strain, stress) = affine_yield(&lattice, &e).expect("a yield point below γ = 1");
        let g = elastic_modulus(&lattice, &e);
        // The most stretched nearest pairs, (½, ½, 0) dL, become (½(1 + γ), ½, 0) dL: their
        // force peaks at the well's inflection (σ + rc_CS)/2 = 0.854 dL, γ = 0.384, and they
        // leave the well at rc_CS = dL, γ = 0.732; the lattice's stress peaks in between. τ_y is
        // below G γ_y: the stress–strain curve bends over before its maximum.
        assert!(strain > 0.384 && strain < 0.732, "γ_y = {strain}");
        assert!(stress > 0.0 && stress < g * strain, "τ_y = {stress} Pa, G = {g} Pa");
    }
}
