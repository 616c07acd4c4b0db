//! The box-averaged stress tensor of a sample, term by term (Irving & Kirkwood 1950, averaged
//! over the box; `docs/model.md` §"The stress tensor"):
//!
//! σ_ab = −(1/V) [ Σ_i m_i c_i,a c_i,b + Σ_pairs x_ij,a F_ij,b ]
//!
//! with c the velocity relative to the streaming flow γ̇ (y − y_c) e_x of a sliding box (the
//! lab velocity elsewhere), x_ij = x_i − x_j of the pair's nearest image and F_ij the force
//! on i from j. σ_ab is the force along b per unit area across a plane of normal a, positive
//! in tension: a fluid at rest has σ = −p I, and a sheared one the shear stress σ_yx = μ γ̇
//! that a plate normal to y would feel along x. The Morris viscous force acts along the
//! relative velocity, not along the pair, so its part is not symmetric (σ_xy = 0 while
//! σ_yx = μ γ̇ in simple shear); the others are.

use pulp::Scalar;

use super::elastic::{Elastic, PairPotential};
use super::eos::Tait;
use super::kernel::Kernel;
use super::lanes::{Lanes, MAX_LANES};
use super::neighbours::NeighbourList;
use super::particles::{Kind, Particles};
use super::viscosity::{SphPair, Viscosity};

/// A stress tensor: `[a][b]` the force along b per area across a plane of normal a (Pa).
pub type Tensor = [[f64; 3]; 3];

/// The stress of a sample by term (Pa each).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stress {
    /// −(1/V) Σ m c c: the momentum the particles carry across a plane.
    pub kinetic: Tensor,
    /// The SPH pressure term's pair virial.
    pub pressure: Tensor,
    /// The SPH viscosity's pair virial (Morris or artificial).
    pub viscous: Tensor,
    /// The elastic pair potential's virial (U_CS + U_Soft).
    pub elastic: Tensor,
}

impl Stress {
    /// The sum of the terms (Pa).
    pub fn total(&self) -> Tensor {
        std::array::from_fn(|a| {
            std::array::from_fn(|b| self.kinetic[a][b] + self.pressure[a][b] + self.viscous[a][b] + self.elastic[a][b])
        })
    }

    fn add(&mut self, other: &Stress) {
        for a in 0..3 {
            for b in 0..3 {
                self.kinetic[a][b] += other.kinetic[a][b];
                self.pressure[a][b] += other.pressure[a][b];
                self.viscous[a][b] += other.viscous[a][b];
                self.elastic[a][b] += other.elastic[a][b];
            }
        }
    }
}

/// What [`stress`] needs of the model besides the particles and their lists.
pub struct Terms<'a, V> {
    pub kernel: &'a Kernel,
    pub eos: &'a Tait,
    pub viscosity: &'a V,
    pub elastic: Option<&'a Elastic>,
}

/// Particles summed in one run before their sum is added to the others': a fixed size, so
/// that the order of every sum, and the result, is the same on any number of threads.
const CHUNK: usize = 2048;

/// The stress (Pa) of particles `p` with lists `list` in a box of volume `volume` (m³), whose
/// streaming flow is γ̇ = `rate` (1/s) times y − `mid` (m) along x (0 outside a sliding box).
/// The viscous pairs see the velocities the last force call saw (vest), so that the tensor is
/// that of the forces which acted; the kinetic term sees v.
pub fn stress<V: Viscosity>(
    terms: &Terms<'_, V>,
    list: &NeighbourList,
    p: &Particles,
    volume: f64,
    rate: f64,
    mid: f64,
) -> Stress {
    use rayon::prelude::*;
    let chunks: Vec<Stress> = (0..p.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut s = Stress::default();
            for i in c * CHUNK..((c + 1) * CHUNK).min(p.len()) {
                particle_sums(terms, list, p, i, rate, mid, &mut s);
            }
            s
        })
        .collect();
    let mut total = Stress::default();
    for c in &chunks {
        total.add(c);
    }
    let scale = -1.0 / volume;
    for t in [&mut total.kinetic, &mut total.pressure, &mut total.viscous, &mut total.elastic] {
        for row in t.iter_mut() {
            for v in row.iter_mut() {
                *v *= scale;
            }
        }
    }
    total
}

/// One lane of a scalar vector.
fn lane(x: Lanes<Scalar>) -> f64 {
    let mut out = [0.0; MAX_LANES];
    x.store(&mut out);
    out[0]
}

/// Adds particle i's kinetic term and the virials of the pairs in its list (each pair is in
/// one list) to `s`, unscaled: Σ m c c and Σ x F.
fn particle_sums<V: Viscosity>(
    terms: &Terms<'_, V>,
    list: &NeighbourList,
    p: &Particles,
    i: usize,
    rate: f64,
    mid: f64,
    s: &mut Stress,
) {
    let simd = Scalar::new();
    let one = |x: f64| Lanes::splat(simd, x);
    let c = [p.v[i][0] - rate * (p.x[i][1] - mid), p.v[i][1], p.v[i][2]];
    for a in 0..3 {
        for b in 0..3 {
            s.kinetic[a][b] += p.mass[i] * c[a] * c[b];
        }
    }
    let h_sq = terms.kernel.h * terms.kernel.h;
    for &entry in list.neighbours(i) {
        let (j, shift) = list.decode(entry);
        let dx: [f64; 3] = std::array::from_fn(|a| p.x[i][a] - p.x[j][a] - shift[a]);
        let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
        let add = |t: &mut Tensor, f: [f64; 3]| {
            for a in 0..3 {
                for b in 0..3 {
                    t[a][b] += dx[a] * f[b];
                }
            }
        };
        let fluid_pair = p.kind[i] == Kind::Fluid && p.kind[j] == Kind::Fluid;
        if let Some(e) = terms.elastic {
            if rsq < e.cutoff_sq() && rsq > 0.0 && (fluid_pair || e.acts_on_walls()) {
                let r = rsq.sqrt();
                let fpair = lane(e.fpair(one(rsq), one(r)));
                add(&mut s.elastic, dx.map(|x| fpair * x));
            }
        }
        if rsq >= h_sq || p.kind[i].is_wall() && p.kind[j].is_wall() {
            continue;
        }
        let r = rsq.sqrt();
        let jump = list.velocity_shift_of(entry);
        let dv = [p.vest[i][0] - p.vest[j][0] - jump, p.vest[i][1] - p.vest[j][1], p.vest[i][2] - p.vest[j][2]];
        let (rho_i, rho_j) = (p.rho[i], p.rho[j]);
        let pfac = terms.eos.pressure_over_rho_sq(rho_i) + terms.eos.pressure_over_rho_sq(rho_j);
        let law = |pfac: f64, dv: [f64; 3]| {
            let pair = SphPair {
                dx: dx.map(one),
                dv: dv.map(one),
                rsq: one(rsq),
                s: one(dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2]),
                mmw: one(p.mass[i] * p.mass[j] * terms.kernel.wfd(r)),
                pfac: one(pfac),
                rho_i: one(rho_i),
                rho_j: one(rho_j),
                inv_rho_i: one(1.0 / rho_i),
                inv_rho_j: one(1.0 / rho_j),
            };
            terms.viscosity.pair(&pair).0.map(lane)
        };
        // Every law is the pressure term plus a viscous term that vanishes with dv (and
        // does not depend on the pressure), so the two parts are the law at dv = 0 and the
        // law at zero pressure.
        add(&mut s.pressure, law(pfac, [0.0; 3]));
        add(&mut s.viscous, law(0.0, dv));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kernel::Shape;
    use crate::model::WallModel;
    use crate::model::{Domain, Elastic, Lattice, LatticeKind, Model, Motion, Region, System, Tait, ViscosityModel};
    use rand::{Rng, SeedableRng};

    const DL: f64 = 1e-3;

    /// A disordered FCC cluster of 4 × 3 × 3 cells in an open box, densities off ρ0 by up to
    /// 5 % (so that pressures differ), moving with the velocity `v(x)` (m/s), `strain(x)` the
    /// positions' affine map (m).
    fn cluster(
        viscosity: ViscosityModel,
        strain: impl Fn([f64; 3]) -> [f64; 3],
        v: impl Fn([f64; 3]) -> [f64; 3],
    ) -> System {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let lattice = Lattice { kind: LatticeKind::Fcc, dl: DL, origin: [0.25 * DL; 3] };
        let mut p = Particles::default();
        for x in lattice.fill(&Region::Box { lo: [0.0; 3], hi: [4.0 * DL, 3.0 * DL, 3.0 * DL] }) {
            let x: [f64; 3] = std::array::from_fn(|a| x[a] + rng.random_range(-0.05..0.05) * DL);
            p.push(Kind::Fluid, strain(x), 1e-6, 1000.0 * (1.0 + rng.random_range(-0.05..0.05)));
            let i = p.len() - 1;
            p.v[i] = v(x);
        }
        let model = Model {
            eos: Tait::new(1000.0, 1.0),
            h: 1.95 * DL,
            kernel: Shape::Lucy,
            viscosity,
            elastic: Some(Elastic::paper_fcc(1e-9, DL, false)),
            body_force: [0.0; 3],
            density_sum_every: 0,
            density_diffusion: 0.0,
            walls: WallModel::Lammps,
        };
        let domain = Domain { lo: [-DL; 3], hi: [5.0 * DL; 3], periodic: [false; 3], sliding: false };
        System::new(p, domain, model, Motion::Still, 1e-6, 0.2 * DL).unwrap()
    }

    const MORRIS: ViscosityModel = ViscosityModel::Morris { mu: 1e-3 };

    /// The elastic virial is the slope of the pair energy under an affine strain: for a shear
    /// x → x + γ y, dE/dγ = V σ_yx; for a stretch x → (1 + ε) x, dE/dε = V σ_xx (V any volume:
    /// the tensor's 1/V and the slope's V cancel; here the box's).
    #[test]
    fn the_elastic_virial_is_the_slope_of_the_energy_under_an_affine_strain() {
        let at_rest = |_: [f64; 3]| [0.0; 3];
        let volume = 6f64.powi(3) * DL.powi(3);
        let step = 1e-6;
        let shear = |g: f64| cluster(MORRIS, move |x| [x[0] + g * x[1], x[1], x[2]], at_rest).elastic_energy();
        let stretch = |e: f64| cluster(MORRIS, move |x| [(1.0 + e) * x[0], x[1], x[2]], at_rest).elastic_energy();
        let sigma = cluster(MORRIS, |x| x, at_rest).stress().elastic;
        let d_shear = (shear(step) - shear(-step)) / (2.0 * step);
        let d_stretch = (stretch(step) - stretch(-step)) / (2.0 * step);
        // The central difference at 1e-6 of a strain: error (step²/6) E'''/E' ≈ 1e-12 and
        // round-off 1e-16 E/(step E') ≈ 1e-9 relative; 1e-6 leaves a margin for the pairs
        // near the cutoffs.
        assert!((volume * sigma[1][0] / d_shear - 1.0).abs() < 1e-6, "{} against {d_shear}", volume * sigma[1][0]);
        assert!((volume * sigma[0][0] / d_stretch - 1.0).abs() < 1e-6, "{} against {d_stretch}", volume * sigma[0][0]);
    }

    /// Under the affine velocity field v = y e_x the pressure virial is the internal-energy
    /// rate the continuity equation gives, V σ^p_yx = Σ m (p/ρ²) ρ̇, and the pressure and
    /// viscous virials together are the pair pass's heating, V (σ^p + σ^v)_yx = Σ Ė: both
    /// against the SIMD pass's own ρ̇ and Ė, for both viscosities.
    #[test]
    fn the_sph_virials_are_the_energy_rates_of_the_pair_pass_under_an_affine_flow() {
        let volume = 6f64.powi(3) * DL.powi(3);
        for viscosity in [MORRIS, ViscosityModel::Artificial { alpha: 0.5 }] {
            let system = cluster(viscosity, |x| x, |x| [x[1] / DL * 1e-3, 0.0, 0.0]);
            let p = &system.particles;
            let s = system.stress();
            let rate = 1e-3 / DL;
            let work: f64 =
                (0..p.len()).map(|i| p.mass[i] * system.model.eos.pressure_over_rho_sq(p.rho[i]) * p.drho[i]).sum();
            let heat: f64 = p.de.iter().sum();
            // Sums of some 3,000 pair terms of both signs in a different order: 1e-9.
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
            assert!(
                close(volume * rate * s.pressure[1][0], work),
                "{viscosity:?}: {} against {work}",
                volume * rate * s.pressure[1][0]
            );
            let both = volume * rate * (s.pressure[1][0] + s.viscous[1][0]);
            assert!(close(both, heat), "{viscosity:?}: {both} against {heat}");
            assert!(s.viscous[1][0] > 0.0, "{viscosity:?}: the viscous shear stress is along the flow");
        }
    }
}
