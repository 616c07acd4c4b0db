//! The pair pass: SPH pressure and viscous forces, continuity (paper eq. 14) and the
//! internal-energy rate (`docs/lammps.md` §3–5), plus the elastic pair forces when the
//! model has them, in one loop over the half neighbour lists.

use std::ops::Range;

use pulp::{Arch, Simd, WithSimd};

use super::elastic::PairPotential;
use super::eos::Tait;
use super::kernel::Kernel;
use super::lanes::{Lanes, MAX_LANES};
use super::neighbours::NeighbourList;
use super::parallel::{par_shares, Scatter};
use super::particles::{Kind, Particles};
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
    let pass = Pass { kernel, viscosity, potential, hot, mass, kind, list, f, drho, de };
    let arch = Arch::new();
    list.par_blocks(|block| arch.dispatch(Block { pass: &pass, block }));
}

/// What the pair loop reads and writes, shared by the blocks.
struct Pass<'a, V, P> {
    kernel: &'a Kernel,
    viscosity: &'a V,
    potential: P,
    hot: &'a [Hot],
    mass: &'a [f64],
    kind: &'a [Kind],
    list: &'a NeighbourList,
    f: Scatter<'a, [f64; 3]>,
    drho: Scatter<'a, f64>,
    de: Scatter<'a, f64>,
}

/// One block of the pair loop, run on the widest SIMD lanes `pulp::Arch` finds.
///
/// For each particle i its neighbours are taken a vector of lanes at a time: gathered (x_ij,
/// v_ij and j's density, pressure factor and mass, one neighbour per lane), the SPH pair law
/// evaluated on the lanes, and the results added to i and j one lane after the other, in list
/// order. The elastic force, nonzero for the few pairs within its cutoff (the nearest shell of
/// the lattice), is added in that last loop. So every sum takes its terms in the order of
/// the scalar loop, and the forces are bitwise those of one pair at a time, on any width.
struct Block<'a, V, P> {
    pass: &'a Pass<'a, V, P>,
    block: Range<usize>,
}

impl<V: Viscosity, P: PairPotential> WithSimd for Block<'_, V, P> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let Pass { kernel, viscosity, potential, hot, mass, kind, list, f, drho, de } = self.pass;
        let (hsq, csq) = (kernel.h * kernel.h, potential.cutoff_sq());
        // Lanes past a short last chunk hold an earlier chunk's values (zeros at first, which
        // may divide to infinities): their results are never read.
        let mut dx = [[0.0; MAX_LANES]; 3];
        let mut dv = [[0.0; MAX_LANES]; 3];
        let (mut pfac, mut rho, mut mj) = ([0.0; MAX_LANES], [0.0; MAX_LANES], [0.0; MAX_LANES]);
        // The pair law's results, lane by lane, for the loop that adds them up.
        let mut force_out = [[0.0; MAX_LANES]; 3];
        let (mut heat_out, mut rate_i, mut rate_j) = ([0.0; MAX_LANES], [0.0; MAX_LANES], [0.0; MAX_LANES]);
        let (mut rsq_out, mut r_out) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
        for i in self.block {
            let a = &hot[i];
            let (mi, kind_i) = (mass[i], kind[i]);
            let mut acc = [0.0; 3];
            let mut rate = 0.0;
            let mut heat = 0.0;
            for chunk in list.neighbours(i).chunks(S::F64_LANES) {
                for (l, &entry) in chunk.iter().enumerate() {
                    let (j, shift) = list.decode(entry);
                    // SAFETY: list entries are < list.particles(), asserted equal to the lengths.
                    let (b, m) = unsafe { (hot.get_unchecked(j), *mass.get_unchecked(j)) };
                    for c in 0..3 {
                        dx[c][l] = a.x[c] - b.x[c] - shift[c];
                        dv[c][l] = a.vest[c] - b.vest[c];
                    }
                    (pfac[l], rho[l], mj[l]) = (b.pfac, b.rho, m);
                }
                let x = dx.map(|d| Lanes::load(simd, &d));
                let v = dv.map(|d| Lanes::load(simd, &d));
                let m = Lanes::load(simd, &mj);
                let rsq = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
                let r = rsq.sqrt();
                // Zero beyond h: those lanes add nothing but their elastic force.
                let wfd = kernel.lucy_wfd(r).where_below(rsq, hsq);
                let s = (v[0] * x[0] + v[1] * x[1] + v[2] * x[2]).where_below(rsq, hsq);
                let pair = SphPair {
                    dx: x,
                    dv: v,
                    rsq,
                    s,
                    wfd,
                    mm: mi * m,
                    pfac: a.pfac + Lanes::load(simd, &pfac),
                    rho_i: Lanes::splat(simd, a.rho),
                    rho_j: Lanes::load(simd, &rho),
                };
                let (force, heating) = viscosity.pair(&pair);
                for (lanes, to) in force.into_iter().zip(&mut force_out) {
                    lanes.where_below(rsq, hsq).store(to);
                }
                heating.where_below(rsq, hsq).store(&mut heat_out);
                (m * s * wfd).store(&mut rate_i);
                (mi * s * wfd).store(&mut rate_j);
                rsq.store(&mut rsq_out);
                r.store(&mut r_out);
                for (l, &entry) in chunk.iter().enumerate() {
                    let (rsq, r) = (rsq_out[l], r_out[l]);
                    if !(rsq < hsq || P::ACTIVE && rsq < csq) {
                        continue;
                    }
                    let j = list.decode(entry).0;
                    let mut force = force_out.map(|c| c[l]);
                    // SAFETY: as above, j < list.particles().
                    if P::ACTIVE && rsq < csq && potential.acts_between(kind_i, unsafe { *kind.get_unchecked(j) }) {
                        let fpair = potential.fpair(rsq, r);
                        force = [force[0] + fpair * dx[0][l], force[1] + fpair * dx[1][l], force[2] + fpair * dx[2][l]];
                    }
                    acc[0] += force[0];
                    acc[1] += force[1];
                    acc[2] += force[2];
                    rate += rate_i[l];
                    heat += heat_out[l];
                    // SAFETY: j is a listed neighbour of i, inside this block's write set.
                    unsafe {
                        let fj = f.at(j);
                        fj[0] -= force[0];
                        fj[1] -= force[1];
                        fj[2] -= force[2];
                        *drho.at(j) += rate_j[l];
                        *de.at(j) += heat_out[l];
                    }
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
    }
}
