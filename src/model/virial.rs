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
