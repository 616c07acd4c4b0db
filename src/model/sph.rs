//! The pair pass: SPH pressure and viscous forces, continuity (paper eq. 14) and the
//! internal-energy rate (`docs/lammps.md` §3–5), plus the elastic pair forces when the
//! model has them, in one loop over the half neighbour lists.

use super::elastic::PairPotential;
use super::eos::Tait;
use super::kernel::Kernel;
use super::neighbours::NeighbourList;
use super::parallel::{par_shares, Scatter};
use super::particles::Particles;
use super::viscosity::{SphPair, Viscosity};

/// What the pair loop reads of a particle, packed in one cache line.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct Hot {
    /// Position (m).
    pub x: [f64; 3],
    /// p/ρ² (Pa m⁶/kg²).
    pub pfac: f64,
    /// Extrapolated velocity (m/s).
    pub vest: [f64; 3],
    /// Density (kg/m³).
    pub rho: f64,
}

/// Overwrites f (N), ρ̇ (kg/(m³ s)) and Ė (W) of every particle with its pair sums: the SPH
/// terms over pairs within h, and the forces of `potential` over the pairs it acts on within
/// its cutoff. First gathers what the loop reads of each particle into `hot` (scratch, one
/// per particle), with the pressure from `eos`, in the same pass that clears the sums.
pub fn pair_forces<V: Viscosity, P: PairPotential>(
    kernel: &Kernel,
    eos: &Tait,
    viscosity: &V,
    potential: P,
    hot: &mut [Hot],
    list: &NeighbourList,
    p: &mut Particles,
) {
    let (x, vest, rho, mass, kind) = (&p.x, &p.vest, &p.rho, &p.mass, &p.kind);
    let n = list.particles();
    assert!(hot.len() == n && x.len() == n && vest.len() == n && rho.len() == n && mass.len() == n && kind.len() == n);
    assert!(p.f.len() == n && p.drho.len() == n && p.de.len() == n);
    let (f, drho, de) = (Scatter::new(&mut p.f), Scatter::new(&mut p.drho), Scatter::new(&mut p.de));
    let gather = Scatter::new(&mut *hot);
    par_shares(n, |share| {
        // SAFETY: the shares of par_shares are disjoint.
        unsafe {
            for (i, h) in share.clone().zip(gather.slice(share.clone())) {
                *h = Hot { x: x[i], pfac: eos.pressure_over_rho_sq(rho[i]), vest: vest[i], rho: rho[i] };
            }
            f.slice(share.clone()).fill([0.0; 3]);
            drho.slice(share.clone()).fill(0.0);
            de.slice(share).fill(0.0);
        }
    });
    let hot: &[Hot] = hot;

    let (hsq, csq) = (kernel.h * kernel.h, potential.cutoff_sq());
    list.par_blocks(|block| {
        for i in block {
            let a = &hot[i];
            let (mi, kind_i) = (mass[i], kind[i]);
            let mut acc = [0.0; 3];
            let mut rate = 0.0;
            let mut heat = 0.0;
            for &entry in list.neighbours(i) {
                let (j, shift) = list.decode(entry);
                // SAFETY: list entries are < list.particles(), asserted equal to the lengths.
                let (b, mj) = unsafe { (hot.get_unchecked(j), *mass.get_unchecked(j)) };
                let dx = [a.x[0] - b.x[0] - shift[0], a.x[1] - b.x[1] - shift[1], a.x[2] - b.x[2] - shift[2]];
                let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                if !(rsq < hsq || P::ACTIVE && rsq < csq) {
                    continue;
                }
                let r = rsq.sqrt();
                let (mut force, mut heating, mut s, mut wfd) = ([0.0; 3], 0.0, 0.0, 0.0);
                if rsq < hsq {
                    wfd = kernel.lucy_wfd(r);
                    let dv = [a.vest[0] - b.vest[0], a.vest[1] - b.vest[1], a.vest[2] - b.vest[2]];
                    s = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];
                    let pair =
                        SphPair { dx, dv, rsq, s, wfd, mm: mi * mj, pfac: a.pfac + b.pfac, rho_i: a.rho, rho_j: b.rho };
                    (force, heating) = viscosity.pair(&pair);
                }
                // SAFETY: as above, j < list.particles().
                if P::ACTIVE && rsq < csq && potential.acts_between(kind_i, unsafe { *kind.get_unchecked(j) }) {
                    let fpair = potential.fpair(rsq, r);
                    force = [force[0] + fpair * dx[0], force[1] + fpair * dx[1], force[2] + fpair * dx[2]];
                }
                acc[0] += force[0];
                acc[1] += force[1];
                acc[2] += force[2];
                rate += mj * s * wfd;
                heat += heating;
                // SAFETY: j is a listed neighbour of i, inside this block's write set.
                unsafe {
                    let fj = f.at(j);
                    fj[0] -= force[0];
                    fj[1] -= force[1];
                    fj[2] -= force[2];
                    *drho.at(j) += mi * s * wfd;
                    *de.at(j) += heating;
                }
            }
            // SAFETY: i belongs to this block.
            unsafe {
                let fi = f.at(i);
                fi[0] += acc[0];
                fi[1] += acc[1];
                fi[2] += acc[2];
                *drho.at(i) += rate;
                *de.at(i) += heat;
            }
        }
    });
}
