//! Density summation of `pair sph/rhosum` (`docs/lammps.md` §6): every N steps the fluid
//! density is overwritten by ρ_i = m_i W_Q(0) + Σ_j m_j W_Q(r_ij) over fluid neighbours, with
//! the quartic kernel. Walls keep their continuity density.

use super::kernel::Kernel;
use super::neighbours::NeighbourList;
use super::parallel::Scatter;
use super::particles::{Kind, Particles};

/// Replaces ρ of every fluid particle with its kernel sum over fluid neighbours.
pub fn apply(kernel: &Kernel, list: &NeighbourList, p: &mut Particles) {
    let hsq = kernel.h * kernel.h;
    let (x, mass, kind) = (&p.x, &p.mass, &p.kind);
    for (i, rho) in p.rho.iter_mut().enumerate() {
        if kind[i] == Kind::Fluid {
            *rho = mass[i] * kernel.summation_self();
        }
    }
    let rho = Scatter::new(&mut p.rho);
    list.par_blocks(|block| {
        for i in block {
            if kind[i] != Kind::Fluid {
                continue;
            }
            for &entry in list.neighbours(i) {
                let (j, shift) = list.decode(entry);
                if kind[j] != Kind::Fluid {
                    continue;
                }
                let dx: [f64; 3] = std::array::from_fn(|a| x[i][a] - x[j][a] - shift[a]);
                let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                if rsq < hsq {
                    let w = kernel.summation(rsq);
                    // SAFETY: i is in this block, j a listed neighbour of it.
                    unsafe {
                        *rho.at(i) += mass[j] * w;
                        *rho.at(j) += mass[i] * w;
                    }
                }
            }
        }
    });
}
