//! The SPH pair pass: pressure and viscous forces, continuity (paper eq. 14) and the
//! internal-energy rate, over the full neighbour lists (`lammps-formulas.md` §3–5).

use rayon::prelude::*;

use super::kernel::Kernel;
use super::neighbours::NeighbourList;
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

/// Overwrites f (N), ρ̇ (kg/(m³ s)) and Ė (W) of every particle with its SPH pair sums.
#[allow(clippy::too_many_arguments)]
pub fn pair_forces<V: Viscosity>(
    kernel: &Kernel,
    viscosity: &V,
    hot: &[Hot],
    mass: &[f64],
    list: &NeighbourList,
    f: &mut [[f64; 3]],
    drho: &mut [f64],
    de: &mut [f64],
) {
    let hsq = kernel.h * kernel.h;
    (f, drho, de)
        .into_par_iter()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, (fi, drho_i, de_i))| {
            let a = &hot[i];
            let mi = mass[i];
            let mut acc = [0.0; 3];
            let mut rate = 0.0;
            let mut heat = 0.0;
            for &entry in list.neighbours(i) {
                let (j, shift) = list.decode(entry);
                let b = &hot[j];
                let dx = [
                    a.x[0] - b.x[0] - shift[0],
                    a.x[1] - b.x[1] - shift[1],
                    a.x[2] - b.x[2] - shift[2],
                ];
                let rsq = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                if rsq >= hsq {
                    continue;
                }
                let wfd = kernel.lucy_wfd(rsq.sqrt());
                let dv = [
                    a.vest[0] - b.vest[0],
                    a.vest[1] - b.vest[1],
                    a.vest[2] - b.vest[2],
                ];
                let s = dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2];
                let mj = mass[j];
                let pair = SphPair {
                    dx,
                    dv,
                    rsq,
                    s,
                    wfd,
                    mm: mi * mj,
                    pfac: a.pfac + b.pfac,
                    rho_i: a.rho,
                    rho_j: b.rho,
                };
                let (force, heating) = viscosity.pair(&pair);
                acc[0] += force[0];
                acc[1] += force[1];
                acc[2] += force[2];
                rate += mj * s * wfd;
                heat += heating;
            }
            *fi = acc;
            *drho_i = rate;
            *de_i = heat;
        });
}
