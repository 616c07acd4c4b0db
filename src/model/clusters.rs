//! Clusters of four particles and the cluster-pair lists the SPH pair pass runs on: the
//! scheme of Páll & Hess (2013), "A flexible algorithm for calculating pair interactions on
//! SIMD architectures" (GROMACS's nbnxm), on the cells of [`NeighbourList`](super::NeighbourList).
//!
//! At every list build the particles of a cell are sorted along a Morton curve of its
//! eighths, so that four consecutive particles of a cell lie close together; each run of four
//! is a cluster (a cell's last cluster may have empty lanes). A cluster pair whose bounding
//! boxes come within cutoff + skin is listed if any of its 16 lane pairs is within cutoff +
//! skin, with a mask of those lane pairs: so the masks hold exactly the pairs the particle
//! lists hold. Between builds the masks are pruned ([`Clusters::prune`]) to the lane pairs
//! within a shorter reach, as GROMACS's dynamic pruning does. After every build and pruning
//! each cluster's pairs are indexed by vector (the pass's SIMD width of lane pairs), so that
//! the pass runs down one list per vector of an i cluster, without a test per vector: it
//! computes each listed vector whole and zeroes the lanes beyond the cutoff. Pairs are listed once: with the
//! cluster that sees the other in a forward cell of the half stencil, or, within one cell,
//! with the lower cluster (a cluster with itself takes only its lane pairs (a, b) with b > a).

use super::lanes;
use super::parallel::{par_rows, par_shares, Scatter};
use super::particles::{heap_bytes, Kind};

/// Particles per cluster: the SIMD width the pair pass takes the j cluster at (AVX2's 4 × f64).
pub const CLUSTER: usize = 4;

/// Bits of a cluster-pair entry that hold the j cluster; the top 5 hold the image shift, with
/// the codes of the particle lists.
const INDEX_BITS: u32 = 27;
const INDEX_MASK: u32 = (1 << INDEX_BITS) - 1;
/// The shift code of no shift: (0, 0, 0).
const NO_SHIFT: u32 = 13;

/// The clusters of a list build and their cluster-pair lists, in compressed-row form.
#[derive(Clone, Debug, Default)]
pub struct Clusters {
    /// For each slot 4c + l, the particle in lane l of cluster c, or [`EMPTY`].
    particle_of_slot: Vec<u32>,
    /// For each particle, its slot.
    slot_of_particle: Vec<u32>,
    offsets: Vec<u32>,
    /// The j cluster and shift code of each listed pair; the lane pairs (bit 4a + b) that
    /// count: within cutoff + skin at the build, not two walls, not an empty lane, and b > a
    /// in a cluster with itself; and those of them within the pruning reach at the last build
    /// or [`Clusters::prune`].
    entries: Vec<(u32, u16, u16)>,
    /// The f64 lanes of the pair pass's vectors ([`lanes::width`]); a cluster pair's 16 lane
    /// pairs are `CLUSTER * CLUSTER / width` vectors.
    width: usize,
    /// The pair pass's lists, in compressed-row form, row `ci * vectors + k` for vector k of
    /// cluster ci: the cluster pairs whose pruned mask holds any lane pair of that vector, as
    /// their entry (j cluster and shift code) and the vector's bits of the mask.
    vector_offsets: Vec<u32>,
    vector_entries: Vec<(u32, u8)>,
}

/// A j cluster of one vector of lane pairs of the pair pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VectorPair {
    /// The j cluster.
    pub j: usize,
    /// The periodic shift code of j's image (an index into the list's shift table).
    pub code: u32,
    /// The vector's lane pairs that may interact until the next pruning: bit l for lane l.
    pub bits: u8,
}

/// The particle index of an empty lane.
pub const EMPTY: u32 = u32::MAX;

/// A j cluster of a cluster pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterPair {
    /// The j cluster.
    pub j: usize,
    /// The periodic shift code of j's image (an index into the list's shift table).
    pub code: u32,
    /// The lane pairs (bit 4a + b) listed: within cutoff + skin at the build.
    pub listed: u16,
}

impl Clusters {
    /// Number of clusters.
    pub fn len(&self) -> usize {
        self.particle_of_slot.len() / CLUSTER
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.particle_of_slot.is_empty()
    }

    /// The particle in each slot (4c + l), [`EMPTY`] for an empty lane.
    pub fn particles_of_slots(&self) -> &[u32] {
        &self.particle_of_slot
    }

    /// The slot of each particle.
    pub fn slots_of_particles(&self) -> &[u32] {
        &self.slot_of_particle
    }

    /// The clusters of the particles `particles` (a range of whole cells).
    pub fn of_particles(&self, particles: std::ops::Range<usize>) -> std::ops::Range<usize> {
        if particles.is_empty() {
            return 0..0;
        }
        let first = self.slot_of_particle[particles.start] as usize / CLUSTER;
        first..self.slot_of_particle[particles.end - 1] as usize / CLUSTER + 1
    }

    /// The cluster pairs listed with cluster `i`.
    #[inline(always)]
    pub fn pairs_of(&self, i: usize) -> impl Iterator<Item = ClusterPair> + '_ {
        let range = self.offsets[i] as usize..self.offsets[i + 1] as usize;
        self.entries[range].iter().map(|&(entry, listed, _)| ClusterPair {
            j: (entry & INDEX_MASK) as usize,
            code: entry >> INDEX_BITS,
            listed,
        })
    }

    /// The f64 lanes of the pair pass's vectors the lists are for.
    pub fn width(&self) -> usize {
        self.width
    }

    /// The cluster pairs of cluster `i` whose vector `k` (lane pairs k·width to
    /// (k + 1)·width − 1) the pair pass evaluates, in list order.
    #[inline(always)]
    pub fn vector_pairs(&self, i: usize, k: usize) -> impl Iterator<Item = VectorPair> + '_ {
        let row = i * (CLUSTER * CLUSTER / self.width) + k;
        let range = self.vector_offsets[row] as usize..self.vector_offsets[row + 1] as usize;
        self.vector_entries[range].iter().map(|&(entry, bits)| VectorPair {
            j: (entry & INDEX_MASK) as usize,
            code: entry >> INDEX_BITS,
            bits,
        })
    }

    /// Lane pairs the pair pass evaluates: the vectors of lane pairs the pruned masks hold any
    /// of, [`Clusters::width`] lanes each.
    pub fn lane_pairs_evaluated(&self) -> usize {
        self.vector_entries.len() * self.width
    }

    /// Fills the pair pass's lists from the cluster pairs' pruned masks, for vectors of the
    /// width `pulp::Arch` dispatches to: counts each list's length, then places the entries
    /// of each cluster. Placing writes every pair to the next slot of every list of its cluster
    /// and moves on only where the pair has bits, since a test per list and pair is a branch
    /// the CPU mispredicts half the time; the slot past a finished list is never written.
    fn index_vectors(&mut self) {
        self.width = lanes::width();
        let (width, vectors) = (self.width, CLUSTER * CLUSTER / self.width);
        let bits_of = |pruned: u16, k: usize| (u32::from(pruned) >> (k * width) & ((1 << width) - 1)) as u8;
        let pairs = |ci: usize| &self.entries[self.offsets[ci] as usize..self.offsets[ci + 1] as usize];
        let mut offsets = std::mem::take(&mut self.vector_offsets);
        offsets.resize(self.len() * vectors + 1, 0);
        offsets[0] = 0;
        let rows = Scatter::new(&mut offsets);
        par_shares(self.len(), |share| {
            for ci in share {
                for k in 0..vectors {
                    let n = pairs(ci).iter().filter(|&&(_, _, pruned)| bits_of(pruned, k) != 0).count();
                    // SAFETY: the shares of par_shares are disjoint, and so are their rows.
                    unsafe { *rows.at(ci * vectors + k + 1) = n as u32 };
                }
            }
        });
        let mut total = 0;
        for end in &mut offsets {
            total += *end;
            *end = total;
        }
        let mut entries = std::mem::take(&mut self.vector_entries);
        entries.resize(total as usize, (0, 0));
        let out = Scatter::new(&mut entries);
        par_shares(self.len(), |share| {
            for ci in share {
                let rows = &offsets[ci * vectors..(ci + 1) * vectors + 1];
                let mut next: [usize; CLUSTER * CLUSTER] = std::array::from_fn(|k| rows[k.min(vectors)] as usize);
                for &(entry, _, pruned) in pairs(ci) {
                    for k in 0..vectors {
                        let bits = bits_of(pruned, k);
                        if next[k] < rows[k + 1] as usize {
                            // SAFETY: slot next[k] is in cluster ci's list k, and the shares
                            // of par_shares are disjoint.
                            unsafe { *out.at(next[k]) = (entry, bits) };
                        }
                        next[k] += usize::from(bits != 0);
                    }
                }
            }
        });
        (self.vector_offsets, self.vector_entries) = (offsets, entries);
    }

    /// Heap bytes of the clusters and their lists.
    pub fn heap_bytes(&self) -> usize {
        heap_bytes(&self.particle_of_slot)
            + heap_bytes(&self.slot_of_particle)
            + heap_bytes(&self.offsets)
            + heap_bytes(&self.entries)
            + heap_bytes(&self.vector_offsets)
            + heap_bytes(&self.vector_entries)
    }

    /// Prunes the masks to the lane pairs within `reach` (m) at positions `x` (m): the pair
    /// pass then evaluates only those until the next pruning, which must come before any
    /// particle has moved half of `reach` − cutoff. `shifts` is the list's table of image
    /// shifts (m).
    pub(super) fn prune(&mut self, x: &[[f64; 3]], shifts: &[[f64; 3]; 32], reach: f64) {
        let pos = positions(&self.particle_of_slot, x);
        let reach_sq = reach * reach;
        let (clusters, offsets) = (self.len(), &self.offsets);
        let entries = Scatter::new(&mut self.entries);
        par_shares(clusters, |share| {
            let first = offsets[share.start] as usize;
            // SAFETY: the shares of par_shares are disjoint, and so are their clusters' rows.
            let rows = unsafe { entries.slice(first..offsets[share.end] as usize) };
            for ci in share {
                for (entry, listed, pruned) in &mut rows[offsets[ci] as usize - first..offsets[ci + 1] as usize - first]
                {
                    let (j, code) = ((*entry & INDEX_MASK) as usize, *entry >> INDEX_BITS);
                    *pruned = *listed & below(&distances(&pos[ci], &pos[j], &shifts[code as usize]), reach_sq);
                }
            }
        });
        self.index_vectors();
    }

    /// Builds the clusters of particles sorted by cell, cell of rank r holding the particles
    /// `cell_start[r]..cell_start[r + 1]`, and lists the cluster pairs with a lane pair within
    /// `reach` (m), with the mask of those lane pairs. `neighbour_cells(r, f)` calls `f(rank, shift code, forward)` for the
    /// cells around cell r as [`NeighbourList`](super::NeighbourList)'s grid does; `shifts` is
    /// its table of image shifts (m). Two walls never count (walls do not interact with walls).
    /// The masks come pruned to `prune_reach` (m, at most `reach`): see [`Clusters::prune`].
    pub(super) fn build(
        x: &[[f64; 3]],
        kind: &[Kind],
        cell_start: &[u32],
        neighbour_cells: impl Fn(usize, &mut dyn FnMut(usize, u32, Option<bool>)) + Sync,
        shifts: &[[f64; 3]; 32],
        reach: f64,
        prune_reach: f64,
    ) -> Self {
        let cells = cell_start.len() - 1;
        let mut first_cluster = Vec::with_capacity(cells + 1);
        first_cluster.push(0usize);
        for r in 0..cells {
            let len = (cell_start[r + 1] - cell_start[r]) as usize;
            first_cluster.push(first_cluster[r] + len.div_ceil(CLUSTER));
        }
        let clusters = first_cluster[cells];
        let mut particle_of_slot = vec![EMPTY; clusters * CLUSTER];
        let mut slot_of_particle = vec![0u32; x.len()];
        let mut cell_of_cluster = vec![0u32; clusters];
        for r in 0..cells {
            for (k, i) in (cell_start[r]..cell_start[r + 1]).enumerate() {
                let slot = first_cluster[r] * CLUSTER + k;
                particle_of_slot[slot] = i;
                slot_of_particle[i as usize] = slot as u32;
            }
            cell_of_cluster[first_cluster[r]..first_cluster[r + 1]].fill(r as u32);
        }
        // Each cluster's positions, the lanes that hold a particle, the lanes that hold a wall,
        // and its bounding box.
        let slots = particle_of_slot.as_slice();
        let lanes = |c: usize| (0..CLUSTER).map(move |l| slots[c * CLUSTER + l]);
        let pos = positions(slots, x);
        let lane_bits = |c: usize, holds: &dyn Fn(u32) -> bool| -> u8 {
            lanes(c).enumerate().map(|(l, i)| u8::from(holds(i)) << l).fold(0, |m, b| m | b)
        };
        let occupied: Vec<u8> = (0..clusters).map(|c| lane_bits(c, &|i| i != EMPTY)).collect();
        let walls: Vec<u8> =
            (0..clusters).map(|c| lane_bits(c, &|i| i != EMPTY && kind[i as usize].is_wall())).collect();
        let boxes: Vec<([f64; 3], [f64; 3])> = (0..clusters)
            .map(|c| {
                let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                for l in (0..CLUSTER).filter(|l| occupied[c] >> l & 1 == 1) {
                    for a in 0..3 {
                        lo[a] = lo[a].min(pos[c][a][l]);
                        hi[a] = hi[a].max(pos[c][a][l]);
                    }
                }
                (lo, hi)
            })
            .collect();
        let (reach_sq, prune_sq) = (reach * reach, prune_reach * prune_reach);
        // The lane pairs of clusters i and j (j's image by shift code `code`) that count,
        // whatever their distance.
        let counts = |ci: usize, cj: usize, code: u32| -> u16 {
            let mut counts = 0;
            for a in (0..CLUSTER).filter(|a| occupied[ci] >> a & 1 == 1) {
                let mut row = occupied[cj];
                if walls[ci] >> a & 1 == 1 {
                    row &= !walls[cj];
                }
                if ci == cj && code == NO_SHIFT {
                    row &= !((2u8 << a) - 1);
                }
                counts |= u16::from(row) << (a * CLUSTER);
            }
            counts
        };
        let (mut offsets, mut entries) = (Vec::with_capacity(clusters + 1), Vec::new());
        par_rows(clusters, 256, &mut offsets, &mut entries, |ci, entries| {
            let (lo_i, hi_i) = boxes[ci];
            neighbour_cells(cell_of_cluster[ci] as usize, &mut |r, code, forward| {
                let s = &shifts[code as usize];
                let from = match forward {
                    Some(false) => return,
                    Some(true) => first_cluster[r],
                    None => ci,
                };
                for (cj, &(lo_j, hi_j)) in boxes.iter().enumerate().take(first_cluster[r + 1]).skip(from) {
                    // The gap between the boxes along each axis, j's box at x_j + shift.
                    let mut gap_sq = 0.0;
                    for a in 0..3 {
                        let gap = (lo_i[a] - hi_j[a] - s[a]).max(lo_j[a] + s[a] - hi_i[a]).max(0.0);
                        gap_sq += gap * gap;
                    }
                    if gap_sq >= reach_sq {
                        continue;
                    }
                    let d = distances(&pos[ci], &pos[cj], s);
                    let listed = counts(ci, cj, code) & below(&d, reach_sq);
                    if listed != 0 {
                        entries.push((cj as u32 | (code << INDEX_BITS), listed, listed & below(&d, prune_sq)));
                    }
                }
            });
        });
        let mut built = Self { particle_of_slot, slot_of_particle, offsets, entries, ..Self::default() };
        built.index_vectors();
        built
    }
}

/// Each cluster's positions (m) by axis and lane, from the particles' `x` (m); an empty lane
/// at the origin.
fn positions(particle_of_slot: &[u32], x: &[[f64; 3]]) -> Vec<[[f64; CLUSTER]; 3]> {
    particle_of_slot
        .chunks(CLUSTER)
        .map(|slots| {
            let mut pos = [[0.0; CLUSTER]; 3];
            for (l, &i) in slots.iter().enumerate().filter(|&(_, &i)| i != EMPTY) {
                for (axis, p) in pos.iter_mut().enumerate() {
                    p[l] = x[i as usize][axis];
                }
            }
            pos
        })
        .collect()
}

/// The squared distances (m²) of the lane pairs 4a + b of clusters at positions `pi` and
/// `pj` (m, j's at x_j + `shift`).
#[inline(always)]
fn distances(pi: &[[f64; CLUSTER]; 3], pj: &[[f64; CLUSTER]; 3], shift: &[f64; 3]) -> [f64; CLUSTER * CLUSTER] {
    std::array::from_fn(|k| {
        let d: [f64; 3] = std::array::from_fn(|c| pi[c][k / CLUSTER] - pj[c][k % CLUSTER] - shift[c]);
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    })
}

/// The lane pairs (bit k) whose squared distance `d[k]` (m²) is below `limit` (m²).
#[inline(always)]
fn below(d: &[f64; CLUSTER * CLUSTER], limit: f64) -> u16 {
    (0..CLUSTER * CLUSTER).fold(0, |bits, k| bits | u16::from(d[k] < limit) << k)
}
