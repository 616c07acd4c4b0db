//! The pair pass: SPH pressure and viscous forces, continuity (paper eq. 14) and the
//! internal-energy rate (`docs/lammps.md` §3–5), plus the elastic pair forces when the
//! model has them, in one loop over the cluster pairs of the neighbour list
//! ([`Clusters`]).

use std::ops::Range;

use pulp::{Arch, Simd, WithSimd};

use super::clusters::{Clusters, VectorPair, CLUSTER, EMPTY};
use super::elastic::PairPotential;
use super::eos::Tait;
use super::kernel::{Kernel, Shape};
use super::lanes::{Lanes, MAX_LANES};
use super::neighbours::NeighbourList;
use super::parallel::{par_shares, Scatter};
use super::particles::{heap_bytes, Kind, Particles};
use super::viscosity::{SphPair, Viscosity};

/// Lane pairs of a cluster pair: each of the four i lanes with each of the four j lanes.
const LANE_PAIRS: usize = CLUSTER * CLUSTER;

/// Added to r² (m²) of a lane pair that does not count, so that it falls beyond every cutoff.
const EXCLUDED: f64 = 1e300;
/// Where an empty lane sits (m): beyond every cutoff from any particle.
const FAR: f64 = 1e100;

/// What the pair loop reads of the four particles of a cluster, lane by lane. An empty lane
/// sits `FAR` away, with no mass and unit density.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct ClusterHot {
    /// Position (m).
    x: [[f64; CLUSTER]; 3],
    /// Extrapolated velocity (m/s).
    v: [[f64; CLUSTER]; 3],
    /// p/ρ² (Pa m⁶/kg²).
    pfac: [f64; CLUSTER],
    /// Density (kg/m³).
    rho: [f64; CLUSTER],
    /// 1/ρ (m³/kg): the pass multiplies by it instead of dividing by ρ, a division per lane
    /// pair being as slow as the rest of the pair law on some cores (Zen 1's divider is also
    /// its square root's).
    inv_rho: [f64; CLUSTER],
    /// Mass (kg).
    mass: [f64; CLUSTER],
    /// 0 for a fluid particle, [`EXCLUDED`] for any other and an empty lane: the sum of two
    /// lanes' is 0 for two fluid particles only.
    solid: [f64; CLUSTER],
}

/// The pair sums of the four particles of a cluster.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct ClusterSums {
    /// Force (N).
    f: [[f64; CLUSTER]; 3],
    /// Density rate (kg/(m³ s)).
    drho: [f64; CLUSTER],
    /// Work rate of the SPH pair forces on the relative motions (W): the internal-energy
    /// rate is −½ of it ([`Viscosity::pair`]), a factor applied once per particle, exactly.
    work: [f64; CLUSTER],
}

/// The pair pass's scratch, one of each per cluster: what it reads and what it sums.
#[derive(Clone, Debug, Default)]
pub struct PairScratch {
    hot: Vec<ClusterHot>,
    sums: Vec<ClusterSums>,
}

impl PairScratch {
    /// Heap bytes.
    pub fn heap_bytes(&self) -> usize {
        heap_bytes(&self.hot) + heap_bytes(&self.sums)
    }
}

/// The density diffusion of δ-SPH in the continuity equation (Molteni & Colagrossi 2009):
/// ρ̇_i += 2δ h c Σ_j (m_j/ρ_j)(ρ_j − ρ_i)(−(1/r) dW/dr), which relaxes density differences
/// between neighbours and damps the acoustic noise that seeds the lattice's modes. The form
/// without Antuono's (2010) correction of the hydrostatic gradient: under gravity it diffuses
/// the hydrostatic density profile too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DensityDiffusion {
    /// 2δ h c (m²/s).
    pub kappa: f64,
}

impl DensityDiffusion {
    /// δ (–) at support radius `h` (m) and sound speed `c` (m/s); `None` for δ = 0.
    pub fn new(delta: f64, h: f64, c: f64) -> Option<Self> {
        (delta > 0.0).then_some(Self { kappa: 2.0 * delta * h * c })
    }
}

/// Overwrites f (N), ρ̇ (kg/(m³ s)) and Ė (W) of every particle with its pair sums: the SPH
/// terms over pairs within h, and the forces of `potential` over the pairs it acts on within
/// its cutoff. First gathers what the loop reads of each cluster into `scratch`, with the
/// pressure from `eos`. `DIFFUSE` compiles in the density diffusion `diffusion` (ignored
/// without it), and `WENDLAND` the Wendland C2 kernel's gradient in place of Lucy's, so that
/// the default pass has none of their cost.
#[allow(clippy::too_many_arguments)]
pub fn pair_forces<V: Viscosity, P: PairPotential, const DIFFUSE: bool, const WENDLAND: bool>(
    kernel: &Kernel,
    eos: &Tait,
    viscosity: &V,
    potential: P,
    diffusion: DensityDiffusion,
    scratch: &mut PairScratch,
    list: &NeighbourList,
    p: &mut Particles,
) {
    let clusters = list.clusters();
    let n = list.particles();
    assert!(p.len() == n && p.f.len() == n && p.drho.len() == n && p.de.len() == n);
    assert!(clusters.slots_of_particles().len() == n, "the clusters are of this list's particles");
    scratch.hot.resize(clusters.len(), ClusterHot::default());
    scratch.sums.resize(clusters.len(), ClusterSums::default());
    gather(eos, clusters, p, scratch);
    assert!((kernel.shape == Shape::WendlandC2) == WENDLAND, "the pass is compiled for the kernel's shape");
    let pass = Pass::<V, P, DIFFUSE, WENDLAND> {
        kernel,
        viscosity,
        potential,
        kappa: diffusion.kappa,
        hot: &scratch.hot,
        list,
        clusters,
        sums: Scatter::new(&mut scratch.sums),
    };
    let arch = Arch::new();
    list.par_blocks(|block| arch.dispatch(Block { pass: &pass, clusters: clusters.of_particles(block) }));
    let (sums, slots) = (&scratch.sums, clusters.slots_of_particles());
    let (f, drho, de) = (Scatter::new(&mut p.f), Scatter::new(&mut p.drho), Scatter::new(&mut p.de));
    par_shares(n, |share| {
        for i in share {
            let (c, l) = (slots[i] as usize / CLUSTER, slots[i] as usize % CLUSTER);
            let s = &sums[c];
            // SAFETY: the shares of par_shares are disjoint.
            unsafe {
                *f.at(i) = [s.f[0][l], s.f[1][l], s.f[2][l]];
                *drho.at(i) = s.drho[l];
                *de.at(i) = -0.5 * s.work[l];
            }
        }
    });
}

/// Fills the clusters' [`ClusterHot`] from the particles and clears their sums.
fn gather(eos: &Tait, clusters: &Clusters, p: &Particles, scratch: &mut PairScratch) {
    let slots = clusters.particles_of_slots();
    let (hot, sums) = (Scatter::new(&mut scratch.hot), Scatter::new(&mut scratch.sums));
    par_shares(clusters.len(), |share| {
        // SAFETY: the shares of par_shares are disjoint.
        let (hot, sums) = unsafe { (hot.slice(share.clone()), sums.slice(share.clone())) };
        sums.fill(ClusterSums::default());
        for (c, h) in share.zip(hot) {
            for l in 0..CLUSTER {
                let i = slots[c * CLUSTER + l];
                if i == EMPTY {
                    for a in 0..3 {
                        (h.x[a][l], h.v[a][l]) = (FAR, 0.0);
                    }
                    (h.pfac[l], h.rho[l], h.inv_rho[l], h.mass[l], h.solid[l]) = (0.0, 1.0, 1.0, 0.0, EXCLUDED);
                    continue;
                }
                let i = i as usize;
                for a in 0..3 {
                    (h.x[a][l], h.v[a][l]) = (p.x[i][a], p.vest[i][a]);
                }
                h.pfac[l] = eos.pressure_over_rho_sq(p.rho[i]);
                (h.rho[l], h.inv_rho[l], h.mass[l]) = (p.rho[i], 1.0 / p.rho[i], p.mass[i]);
                h.solid[l] = if p.kind[i] == Kind::Fluid { 0.0 } else { EXCLUDED };
            }
        }
    });
}

/// What the pair loop reads and writes, shared by the blocks.
struct Pass<'a, V, P, const DIFFUSE: bool, const WENDLAND: bool> {
    kernel: &'a Kernel,
    viscosity: &'a V,
    potential: P,
    /// 2δ h c (m²/s) of the density diffusion, read when `DIFFUSE`.
    kappa: f64,
    hot: &'a [ClusterHot],
    list: &'a NeighbourList,
    clusters: &'a Clusters,
    sums: Scatter<'a, ClusterSums>,
}

/// The clusters of one block of the pair loop, run on the widest SIMD lanes `pulp::Arch`
/// finds.
///
/// The 16 lane pairs (a, b) of a cluster pair are laid out as k = 4a + b and taken a vector
/// at a time: the i values repeated over four lanes (on up to four lanes, broadcast),
/// the j values tiled. For each vector of the i cluster the pass runs down that vector's list
/// ([`Clusters::vector_pairs`]): the cluster pairs whose pruned mask holds any of its lane
/// pairs. Each gets the SPH pair law, zeroed beyond h and where the mask says the lane pair
/// does not count; the elastic force is added for the lanes within its cutoff. The i sums
/// stay in registers over the vector's list, the j sums go to the j cluster's sums at once;
/// lane pairs are added up lane by lane at the end. The order of every sum is fixed by the
/// lists and the vector width, so the results are bitwise the same on any number of threads.
/// Per lane pair the Morris law takes 26 products (Zen 1 issues one 4-lane product a cycle):
/// heat and the density rate share the products of the force, and the −½ of the heat is
/// applied once per particle.
struct Block<'a, V, P, const DIFFUSE: bool, const WENDLAND: bool> {
    pass: &'a Pass<'a, V, P, DIFFUSE, WENDLAND>,
    clusters: Range<usize>,
}

/// What is added to r² of four lane pairs by their mask bits (bit l for lane pair l): 0 where
/// the bit is set, [`EXCLUDED`] where it is not.
const EXCLUSION: [[f64; CLUSTER]; 1 << CLUSTER] = {
    let mut table = [[0.0; CLUSTER]; 1 << CLUSTER];
    let mut bits = 0;
    while bits < 1 << CLUSTER {
        let mut l = 0;
        while l < CLUSTER {
            if bits >> l & 1 == 0 {
                table[bits][l] = EXCLUDED;
            }
            l += 1;
        }
        bits += 1;
    }
    table
};

/// What is added to r² of the lanes of a vector: 0 where `bits` (bit l for lane l) holds them,
/// [`EXCLUDED`] where it does not.
#[inline(always)]
fn exclusion<S: Simd>(simd: S, bits: u8) -> Lanes<S> {
    let nibble = |n: usize| &EXCLUSION[usize::from(bits) >> (n * CLUSTER) & ((1 << CLUSTER) - 1)];
    if S::F64_LANES <= CLUSTER {
        Lanes::load_at(simd, nibble(0), 0)
    } else {
        let lanes: [f64; MAX_LANES] = std::array::from_fn(|l| nibble(l / CLUSTER)[l % CLUSTER]);
        Lanes::load(simd, &lanes)
    }
}

/// A vector of lane pairs of a cluster pair, with its j cluster and distances: the first
/// half of its work, see [`Row::near`].
struct Near<S: Simd> {
    pair: VectorPair,
    /// x_i − x_j (m).
    x: [Lanes<S>; 3],
    /// r² (m²) and r (m).
    rsq: Lanes<S>,
    r: Lanes<S>,
}

/// The sums of one vector of an i cluster's lane pairs over its list, lane by lane.
struct Sums<S: Simd> {
    /// Force (N), density rate (kg/(m³ s)) and pair work rate (W), as in [`ClusterSums`].
    f: [Lanes<S>; 3],
    drho: Lanes<S>,
    work: Lanes<S>,
}

/// One vector of an i cluster's lane pairs (from lane pair `oi` on, its j lanes from `oj`)
/// and what its list needs. Its methods are functions rather than closures so that they
/// take the SIMD target features of the dispatch.
struct Row<'a, S: Simd, V, P, const DIFFUSE: bool, const WENDLAND: bool> {
    simd: S,
    pass: &'a Pass<'a, V, P, DIFFUSE, WENDLAND>,
    i: &'a ClusterHot,
    oi: usize,
    oj: usize,
}

impl<S: Simd, V: Viscosity, P: PairPotential, const DIFFUSE: bool, const WENDLAND: bool>
    Row<'_, S, V, P, DIFFUSE, WENDLAND>
{
    #[inline(always)]
    fn at_i(&self, q: &[f64; CLUSTER]) -> Lanes<S> {
        Lanes::load_repeated(self.simd, q, self.oi)
    }

    #[inline(always)]
    fn at_j(&self, q: &[f64; CLUSTER]) -> Lanes<S> {
        Lanes::load_tiled(self.simd, q, self.oj)
    }

    /// The distances of the vector's lane pairs with cluster pair `pair`'s j lanes, whose
    /// square root is slow to come: the list's loop starts the next pair's before it finishes
    /// this one's ([`Row::interact`]), so that the two overlap.
    #[inline(always)]
    fn near(&self, pair: VectorPair) -> Near<S> {
        let (a, b, shift) = (self.i, &self.pass.hot[pair.j], self.pass.list.shift(pair.code));
        // Arrays written out, not std::array::from_fn: a closure does not take the dispatch's
        // target features, and one left out of line costs a call per SIMD operation.
        let x = [
            self.at_i(&a.x[0]) - self.at_j(&b.x[0]) - shift[0],
            self.at_i(&a.x[1]) - self.at_j(&b.x[1]) - shift[1],
            self.at_i(&a.x[2]) - self.at_j(&b.x[2]) - shift[2],
        ];
        let rsq = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
        Near { pair, x, rsq, r: rsq.sqrt() }
    }

    /// The pair terms of `near`'s lane pairs: added to `sums` for i and to the j cluster's sums.
    #[inline(always)]
    fn interact(&self, Near { pair, x, rsq, r }: Near<S>, sums: &mut Sums<S>) {
        let Pass { kernel, viscosity, potential, hot, .. } = self.pass;
        let (a, b) = (self.i, &hot[pair.j]);
        // The image's velocity jump across a sliding boundary (0 for every other image).
        let v = [
            self.at_i(&a.v[0]) - self.at_j(&b.v[0]) - self.pass.list.velocity_shift(pair.code),
            self.at_i(&a.v[1]) - self.at_j(&b.v[1]),
            self.at_i(&a.v[2]) - self.at_j(&b.v[2]),
        ];
        // r² where the lane pair counts, beyond every cutoff where it does not.
        let counted = rsq + exclusion(self.simd, pair.bits);
        // Every SPH term is a multiple of ∇W, so zeroing it beyond h zeroes them.
        let wfd = if WENDLAND { kernel.wendland_wfd(r) } else { kernel.lucy_wfd(r) };
        let wfd = wfd.where_below(counted, kernel.h * kernel.h);
        let s = v[0] * x[0] + v[1] * x[1] + v[2] * x[2];
        let (mi, mj) = (self.at_i(&a.mass), self.at_j(&b.mass));
        let law = SphPair {
            dx: x,
            dv: v,
            rsq,
            s,
            mmw: mi * mj * wfd,
            pfac: self.at_i(&a.pfac) + self.at_j(&b.pfac),
            rho_i: self.at_i(&a.rho),
            rho_j: self.at_j(&b.rho),
            inv_rho_i: self.at_i(&a.inv_rho),
            inv_rho_j: self.at_j(&b.inv_rho),
        };
        let (mut force, work) = viscosity.pair(&law);
        if P::ACTIVE {
            let acting =
                if potential.acts_on_walls() { counted } else { counted + self.at_i(&a.solid) + self.at_j(&b.solid) };
            // Most lane pairs are beyond the elastic cutoff (the nearest shell).
            let csq = potential.cutoff_sq();
            if acting.any_below(csq) {
                let fpair = potential.fpair(rsq, r).where_below(acting, csq);
                force = [force[0] + fpair * x[0], force[1] + fpair * x[1], force[2] + fpair * x[2]];
            }
        }
        let sw = s * wfd;
        // SAFETY: the j cluster's particles are listed neighbours of this block's.
        let out = unsafe { self.pass.sums.at(pair.j) };
        for c in 0..3 {
            sums.f[c] = sums.f[c] + force[c];
            force[c].sub_folded_from(&mut out.f[c], self.oj);
        }
        if DIFFUSE {
            // (ρ_i − ρ_j) wfd: wfd < 0, so a denser i loses density to j and j gains it.
            let (rho_i, rho_j) = (self.at_i(&a.rho), self.at_j(&b.rho));
            let d = (rho_i - rho_j) * wfd * self.pass.kappa;
            sums.drho = sums.drho + mj * (sw + d * self.at_j(&b.inv_rho));
            (mi * (sw - d * self.at_i(&a.inv_rho))).add_folded_to(&mut out.drho, self.oj);
        } else {
            sums.drho = sums.drho + mj * sw;
            (mi * sw).add_folded_to(&mut out.drho, self.oj);
        }
        sums.work = sums.work + work;
        work.add_folded_to(&mut out.work, self.oj);
    }
}

impl<V: Viscosity, P: PairPotential, const DIFFUSE: bool, const WENDLAND: bool> WithSimd
    for Block<'_, V, P, DIFFUSE, WENDLAND>
{
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let (pass, width) = (self.pass, S::F64_LANES);
        assert!(pass.clusters.width() == width, "the lists are for this vector width");
        let zero = Lanes::splat(simd, 0.0);
        for ci in self.clusters {
            let mut i_force = [[0.0; LANE_PAIRS]; 3];
            let (mut i_rate, mut i_work) = ([0.0; LANE_PAIRS], [0.0; LANE_PAIRS]);
            for k in 0..LANE_PAIRS / width {
                let oi = k * width;
                let row = Row { simd, pass, i: &pass.hot[ci], oi, oj: oi % CLUSTER };
                let mut sums = Sums { f: [zero; 3], drho: zero, work: zero };
                let mut pairs = pass.clusters.vector_pairs(ci, k);
                if let Some(first) = pairs.next() {
                    let mut pending = row.near(first);
                    for pair in pairs {
                        let next = row.near(pair);
                        row.interact(pending, &mut sums);
                        pending = next;
                    }
                    row.interact(pending, &mut sums);
                }
                for c in 0..3 {
                    sums.f[c].add_to(&mut i_force[c], oi);
                }
                sums.drho.add_to(&mut i_rate, oi);
                sums.work.add_to(&mut i_work, oi);
            }
            // SAFETY: cluster ci belongs to this block.
            let out = unsafe { pass.sums.at(ci) };
            for l in 0..CLUSTER {
                for k in l * CLUSTER..(l + 1) * CLUSTER {
                    for c in 0..3 {
                        out.f[c][l] += i_force[c][k];
                    }
                    out.drho[l] += i_rate[k];
                    out.work[l] += i_work[k];
                }
            }
        }
    }
}
