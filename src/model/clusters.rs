//! Clusters of four particles and the cluster-pair lists the SPH pair pass runs on: the
//! scheme of Páll & Hess (2013), "A flexible algorithm for calculating pair interactions on
//! SIMD architectures" (GROMACS's nbnxm), on the cells of [`NeighbourList`](super::NeighbourList).
//!
//! At every list build the particles of a cell are sorted along a Morton curve of its eighths,
//! so that four consecutive particles of a cell lie close together; each run of four is a
//! cluster (a cell's last cluster may have empty lanes). A cluster pair whose bounding boxes
//! come within cutoff + skin is listed if any of its 16 lane pairs is within cutoff + skin,
//! with a mask of those lane pairs: so the masks hold exactly the pairs the particle lists
//! hold. The search runs on f32 SIMD lanes ([`Lanes32`], twice as many as the pass's f64
//! ones): the boxes of a vector of j clusters are tested against the i cluster's at once,
//! then the lane pairs of each j cluster in reach a vector at a time, the tests read as bits.
//! Its reach is widened by a bound on the f32 round-off ([`limit_sq`]), so that it lists
//! every pair within cutoff + skin, and may list a few beyond it by that bound (about 1e-6 of
//! the box), which the pass zeroes as it zeroes every pair beyond the cutoff. Between builds
//! the masks are pruned (`Clusters::prune`) to the lane pairs within a shorter reach, as
//! GROMACS's dynamic pruning does. After every build and pruning each cluster's pairs are
//! indexed by vector (the pass's SIMD width of lane pairs), so that the pass runs down one
//! list per vector of an i cluster, without a test per vector: it computes each listed vector
//! whole and zeroes the lanes beyond the cutoff. Pairs are listed once: with the cluster that
//! sees the other in a forward cell of the half stencil, or, within one cell, with the lower
//! cluster (a cluster with itself takes only its lane pairs (a, b) with b > a).

use rayon::prelude::*;

use super::lanes::{self, Lanes32};
use super::parallel::{par_shares, Rows, Scatter};
use super::particles::{heap_bytes, Kind, Particles};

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
    /// For each cluster, the j cluster and shift code of each listed pair; the lane pairs
    /// (bit 4a + b) that count: within cutoff + skin at the build, not two walls, not an
    /// empty lane, and b > a in a cluster with itself; and those of them within the pruning
    /// reach at the last build or [`Clusters::prune`].
    pairs: Rows<(u32, u16, u16)>,
    /// The f64 lanes of the pair pass's vectors ([`lanes::width`]); a cluster pair's 16 lane
    /// pairs are `CLUSTER * CLUSTER / width` vectors.
    width: usize,
    /// The pair pass's lists, in compressed-row form, row `ci * vectors + k` for vector k of
    /// cluster ci: the cluster pairs whose pruned mask holds any lane pair of that vector, as
    /// their entry (j cluster and shift code) and, at the same index of `vector_bits`, the
    /// vector's bits of the mask (two arrays, since a pair of them would pad to 8 bytes). Each
    /// row ends in one spare slot, which is not the row's ([`Clusters::index_vectors_of`]).
    vector_offsets: Vec<u32>,
    vector_entries: Vec<u32>,
    vector_bits: Vec<u8>,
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
        self.pairs.row(i).iter().map(|&(entry, listed, _)| ClusterPair {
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
        // Less the row's spare slot.
        let range = self.vector_offsets[row] as usize..self.vector_offsets[row + 1] as usize - 1;
        let (entries, bits) = (&self.vector_entries[range.clone()], &self.vector_bits[range]);
        entries.iter().zip(bits).map(|(&entry, &bits)| VectorPair {
            j: (entry & INDEX_MASK) as usize,
            code: entry >> INDEX_BITS,
            bits,
        })
    }

    /// Lane pairs the pair pass evaluates: the vectors of lane pairs the pruned masks hold any
    /// of, [`Clusters::width`] lanes each.
    pub fn lane_pairs_evaluated(&self) -> usize {
        // Less a spare slot per list.
        (self.vector_entries.len() - self.vector_offsets.len().saturating_sub(1)) * self.width
    }

    /// Fills the pair pass's lists from the cluster pairs' pruned masks, for vectors of the
    /// width `pulp::Arch` dispatches to.
    fn index_vectors(&mut self) {
        self.width = lanes::width();
        match self.width {
            1 => self.index_vectors_of::<1>(),
            2 => self.index_vectors_of::<2>(),
            4 => self.index_vectors_of::<4>(),
            8 => self.index_vectors_of::<8>(),
            w => unreachable!("vectors of {w} lanes"),
        }
    }

    /// [`Clusters::index_vectors`] for vectors of `W` lanes (a constant, so that the loops
    /// over a cluster pair's vectors unroll): counts each cluster's lists in one sweep over its
    /// pairs, then places the entries. Placing writes every pair to the next slot of every
    /// list of its cluster and moves on only where the pair has bits, since a test per list
    /// and pair is a branch the CPU mispredicts half the time; so each list is given one slot
    /// more than it holds, which the pairs after its last are written to.
    fn index_vectors_of<const W: usize>(&mut self) {
        let vectors = CLUSTER * CLUSTER / W;
        let bits_of = |pruned: u16, k: usize| (u32::from(pruned) >> (k * W) & ((1 << W) - 1)) as u8;
        let pairs = |ci: usize| self.pairs.row(ci);
        let mut offsets = std::mem::take(&mut self.vector_offsets);
        offsets.resize(self.len() * vectors + 1, 0);
        offsets[0] = 0;
        let rows = Scatter::new(&mut offsets[1..]);
        par_shares(self.len(), |share| {
            // Within the closure, so that it is a constant there.
            let vectors = CLUSTER * CLUSTER / W;
            for ci in share {
                // Each list's spare slot.
                let mut counts = [1u32; CLUSTER * CLUSTER];
                for &(_, _, pruned) in pairs(ci) {
                    for (k, count) in counts.iter_mut().enumerate().take(vectors) {
                        *count += u32::from(bits_of(pruned, k) != 0);
                    }
                }
                // SAFETY: the shares of par_shares are disjoint, and so are their rows.
                unsafe { rows.slice(ci * vectors..(ci + 1) * vectors) }.copy_from_slice(&counts[..vectors]);
            }
        });
        let mut total = 0;
        for end in &mut offsets {
            total += *end;
            *end = total;
        }
        let (mut entries, mut vector_bits) =
            (std::mem::take(&mut self.vector_entries), std::mem::take(&mut self.vector_bits));
        entries.resize(total as usize, 0);
        vector_bits.resize(total as usize, 0);
        let (out, out_bits) = (Scatter::new(&mut entries), Scatter::new(&mut vector_bits));
        par_shares(self.len(), |share| {
            let vectors = CLUSTER * CLUSTER / W;
            for ci in share {
                let starts = &offsets[ci * vectors..(ci + 1) * vectors];
                let mut next = [0usize; CLUSTER * CLUSTER];
                for (next, &start) in next.iter_mut().zip(starts) {
                    *next = start as usize;
                }
                for &(entry, _, pruned) in pairs(ci) {
                    for k in 0..vectors {
                        let bits = bits_of(pruned, k);
                        // SAFETY: slot next[k] is in cluster ci's list k or is its spare slot,
                        // and the shares of par_shares are disjoint.
                        unsafe { (*out.at(next[k]), *out_bits.at(next[k])) = (entry, bits) };
                        next[k] += usize::from(bits != 0);
                    }
                }
            }
        });
        (self.vector_offsets, self.vector_entries, self.vector_bits) = (offsets, entries, vector_bits);
    }

    /// Heap bytes of the clusters and their lists.
    pub fn heap_bytes(&self) -> usize {
        heap_bytes(&self.particle_of_slot)
            + heap_bytes(&self.slot_of_particle)
            + self.pairs.heap_bytes()
            + heap_bytes(&self.vector_offsets)
            + heap_bytes(&self.vector_entries)
            + heap_bytes(&self.vector_bits)
    }

    /// Prunes the masks to the lane pairs within `reach` (m) at positions `x` (m): the pair
    /// pass then evaluates only those until the next pruning, which must come before any
    /// particle has moved half of `reach` − cutoff. `shifts` is the list's table of image
    /// shifts (m).
    pub(super) fn prune(&mut self, x: &[[f64; 3]], shifts: &[[f64; 3]; 32], reach: f64) {
        let pos = LanePositions::of(&self.particle_of_slot, x, shifts);
        let (limit_sq, arch) = (limit_sq(reach, pos.extent), pulp::Arch::new());
        let shifts = in_f32(shifts);
        self.pairs.par_rows_mut(|ci, pairs| arch.dispatch(Prune { pos: &pos, shifts: &shifts, limit_sq, ci, pairs }));
        self.index_vectors();
    }

    /// Builds the clusters of the particles `p`, sorted by cell, cell of rank r holding the
    /// particles `cell_start[r]..cell_start[r + 1]`, into the last build's buffers, and lists
    /// the cluster pairs with a lane pair within `reach` (m), with the mask of those lane pairs.
    /// `neighbour_cells(r, f)` calls `f(rank, shift code, forward)` for the cells around cell
    /// r as [`NeighbourList`](super::NeighbourList)'s grid does; `shifts` is its table of image
    /// shifts (m). Two walls never count (walls do not interact with walls). The masks come
    /// pruned to `prune_reach` (m, at most `reach`): see [`Clusters::prune`].
    pub(super) fn rebuild(
        &mut self,
        p: &Particles,
        cell_start: &[u32],
        neighbour_cells: impl Fn(usize, &mut dyn FnMut(usize, u32, Option<bool>)),
        shifts: &[[f64; 3]; 32],
        reach: f64,
        prune_reach: f64,
    ) {
        let cells = cell_start.len() - 1;
        let mut first_cluster = Vec::with_capacity(cells + 1);
        first_cluster.push(0u32);
        for r in 0..cells {
            let len = cell_start[r + 1] - cell_start[r];
            first_cluster.push(first_cluster[r] + len.div_ceil(CLUSTER as u32));
        }
        let clusters = first_cluster[cells] as usize;
        self.particle_of_slot.clear();
        self.particle_of_slot.resize(clusters * CLUSTER, EMPTY);
        self.slot_of_particle.resize(p.len(), 0);
        let mut cell_of_cluster = vec![0u32; clusters];
        for r in 0..cells {
            let first = first_cluster[r] as usize;
            for (k, i) in (cell_start[r]..cell_start[r + 1]).enumerate() {
                self.particle_of_slot[first * CLUSTER + k] = i;
                self.slot_of_particle[i as usize] = (first * CLUSTER + k) as u32;
            }
            cell_of_cluster[first..first_cluster[r + 1] as usize].fill(r as u32);
        }
        // Each cell's stencil: the j clusters of its own cell and of its forward cells, with
        // their image shift codes, in the grid's order. A cell that follows the last one in
        // cluster order, at the same shift, extends its run: the same clusters in the same
        // order, in longer runs of vectors.
        let (mut stencil_start, mut stencil) =
            (Vec::with_capacity(cells + 1), Vec::<Stencil>::with_capacity(14 * cells));
        stencil_start.push(0u32);
        for r in 0..cells {
            let first = stencil.len();
            neighbour_cells(r, &mut |n, code, forward| {
                let from = match forward {
                    Some(false) => return,
                    Some(true) => first_cluster[n],
                    None => OWN_CELL,
                };
                let (to, len) = (first_cluster[n + 1], stencil.len());
                match stencil.last_mut() {
                    Some(last) if len > first && last.to == from && last.code == code => last.to = to,
                    _ => stencil.push(Stencil { from, to, code }),
                }
            });
            stencil_start.push(stencil.len() as u32);
        }
        let search = Search::new(&self.particle_of_slot, &p.x, &p.kind, shifts, reach, prune_reach);
        let arch = pulp::Arch::new();
        self.pairs.fill(clusters, |ci, entries| {
            let rank = cell_of_cluster[ci] as usize;
            let stencil = &stencil[stencil_start[rank] as usize..stencil_start[rank + 1] as usize];
            arch.dispatch(SearchCluster { search: &search, ci, stencil, entries });
        });
        self.index_vectors();
    }
}

/// The first cluster of a cell's own stencil entry: the i cluster itself.
const OWN_CELL: u32 = u32::MAX;

/// One cell of a stencil: its clusters `from..to` (from the i cluster on if `from` is
/// [`OWN_CELL`]) at the image of shift code `code`.
#[derive(Clone, Copy, Debug)]
struct Stencil {
    from: u32,
    to: u32,
    code: u32,
}

/// Lane pairs of a cluster pair: bit 4a + b pairs lane a of the i cluster with lane b of the
/// j cluster.
const LANE_PAIRS: usize = CLUSTER * CLUSTER;

/// The most f32 lanes of any instruction set pulp dispatches to (AVX-512's 16).
const MAX_F32_LANES: usize = 2 * lanes::MAX_LANES;

/// What the pair search reads of the clusters, laid out for SIMD across the j clusters: the
/// positions, the bounding boxes axis by axis, and the lane bits.
struct Search {
    pos: LanePositions,
    /// The lower and upper corners (m) of each cluster's bounding box by axis, in f32, with
    /// [`MAX_F32_LANES`] NaN boxes after the last cluster, so that a vector of them can be
    /// loaded from any cluster on.
    lo: [Vec<f32>; 3],
    hi: [Vec<f32>; 3],
    occupancy: Vec<Occupancy>,
    /// The list's image shifts (m), in f32.
    shifts: [[f32; 3]; 32],
    /// The f32 squared distances (m²) the search tests the reach and the pruning reach by
    /// ([`limit_sq`]).
    reach_sq: f32,
    prune_sq: f32,
}

impl Search {
    fn new(
        particle_of_slot: &[u32],
        x: &[[f64; 3]],
        kind: &[Kind],
        shifts: &[[f64; 3]; 32],
        reach: f64,
        prune_reach: f64,
    ) -> Self {
        let clusters = particle_of_slot.len() / CLUSTER;
        let lane_bits = |c: usize, holds: &dyn Fn(u32) -> bool| -> u16 {
            (0..CLUSTER).filter(|&l| holds(particle_of_slot[c * CLUSTER + l])).fold(0, |m, l| m | 1 << l)
        };
        let spread = |bits: u16| (0..CLUSTER).filter(|a| bits >> a & 1 == 1).fold(0, |m, a| m | 0xf << (CLUSTER * a));
        let pos = LanePositions::of(particle_of_slot, x, shifts);
        let mut occupancy = Vec::with_capacity(clusters);
        let empty = || vec![f32::NAN; clusters + MAX_F32_LANES];
        let (mut lo, mut hi) = ([empty(), empty(), empty()], [empty(), empty(), empty()]);
        for c in 0..clusters {
            let occupied = lane_bits(c, &|i| i != EMPTY);
            let walls = lane_bits(c, &|i| i != EMPTY && kind[i as usize].is_wall());
            occupancy.push(Occupancy {
                rows: spread(occupied),
                columns: occupied * 0x1111,
                wall_rows: spread(walls),
                wall_columns: walls * 0x1111,
            });
            // From the f32 positions: rounding to f32 keeps the order, so their extremes are
            // those of the f64 positions, rounded.
            for a in 0..3 {
                let coords = (0..CLUSTER).filter(|l| occupied >> l & 1 == 1).map(|l| pos.of[c][a][l]);
                lo[a][c] = coords.clone().fold(f32::INFINITY, f32::min);
                hi[a][c] = coords.fold(f32::NEG_INFINITY, f32::max);
            }
        }
        let (reach_sq, prune_sq) = (limit_sq(reach, pos.extent), limit_sq(prune_reach, pos.extent));
        let shifts = in_f32(shifts);
        Self { pos, lo, hi, occupancy, shifts, reach_sq, prune_sq }
    }
}

/// Which lane pairs (bit 4a + b) a cluster holds a particle in, as either cluster of a pair:
/// its occupied lanes spread over rows (lane a, as the i cluster) and repeated over columns
/// (lane b, as the j cluster); and the same for its walls.
#[derive(Clone, Copy, Debug)]
struct Occupancy {
    rows: u16,
    columns: u16,
    wall_rows: u16,
    wall_columns: u16,
}

impl Occupancy {
    /// The lane pairs of this cluster, as the i cluster, and `j` that count, whatever their
    /// distance: both lanes hold a particle, not both a wall, and b > a if `j` is this
    /// cluster itself (unshifted).
    #[inline(always)]
    fn counts(self, j: Occupancy, itself: bool) -> u16 {
        // Bit 4a + b for every b > a.
        const ABOVE_DIAGONAL: u16 = {
            let (mut bits, mut k) = (0, 0);
            while k < LANE_PAIRS {
                if k % CLUSTER > k / CLUSTER {
                    bits |= 1 << k;
                }
                k += 1;
            }
            bits
        };
        let both = self.rows & j.columns & !(self.wall_rows & j.wall_columns);
        if itself {
            both & ABOVE_DIAGONAL
        } else {
            both
        }
    }
}

/// The pair search of one i cluster over its cell's stencil: pushes its listed cluster pairs
/// to `entries`. A `pulp::WithSimd` body, so that the loops run on the CPU's vectors; written
/// as plain loops, since a closure would not take the dispatch's target features.
struct SearchCluster<'a> {
    search: &'a Search,
    ci: usize,
    stencil: &'a [Stencil],
    entries: &'a mut Vec<(u32, u16, u16)>,
}

impl pulp::WithSimd for SearchCluster<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Self { search: t, ci, stencil, entries } = self;
        let (width, zero) = (S::F32_LANES, Lanes32::splat(simd, 0.0));
        let (pi_at_origin, own) = (t.pos.as_i(ci), t.occupancy[ci]);
        for cell in stencil {
            let s = &t.shifts[cell.code as usize];
            // The i cluster (box and lanes) moved by −s rather than the j clusters by +s: the
            // same gaps and distances, to round-off, which limit_sq bounds.
            let (mut lo_i, mut hi_i) = ([0.0; 3], [0.0; 3]);
            for a in 0..3 {
                lo_i[a] = t.lo[a][ci] - s[a];
                hi_i[a] = t.hi[a][ci] - s[a];
            }
            let pi = shifted(&pi_at_origin, s);
            let from = if cell.from == OWN_CELL { ci } else { cell.from as usize };
            let to = cell.to as usize;
            // Room for every j cluster of the run, so that each is written to the next slot
            // and kept only if listed: a test per cluster pair is a branch the CPU
            // mispredicts, as a fifth of the pairs in reach are not listed.
            entries.reserve(to - from);
            let (len, mut kept) = (entries.len(), 0);
            let spare = entries.spare_capacity_mut();
            let mut run = from;
            while run < to {
                // The gaps between the i box and the boxes of `width` j clusters from `run`
                // on, the ones past `to` masked off.
                let mut gap_sq = zero;
                for a in 0..3 {
                    let (lo, hi) = (Lanes32::load_at(simd, &t.lo[a], run), Lanes32::load_at(simd, &t.hi[a], run));
                    let gap = (lo_i[a] - hi).max(lo - hi_i[a]).max(zero);
                    gap_sq = gap_sq + gap * gap;
                }
                let mut near = gap_sq.bits_below(t.reach_sq) & ((1 << (to - run).min(width)) - 1);
                while near != 0 {
                    let cj = run + near.trailing_zeros() as usize;
                    near &= near - 1;
                    let [within, pruned] = within(simd, &pi, &t.pos.of[cj], [t.reach_sq, t.prune_sq]);
                    let listed = own.counts(t.occupancy[cj], cj == ci && cell.code == NO_SHIFT) & within;
                    spare[kept].write((cj as u32 | (cell.code << INDEX_BITS), listed, listed & pruned));
                    kept += usize::from(listed != 0);
                }
                run += width;
            }
            // SAFETY: each of the `kept` slots past the length was written before `kept`
            // passed it.
            unsafe { entries.set_len(len + kept) };
        }
    }
}

/// The pruning of cluster ci's pairs `pairs`: see [`Clusters::prune`]. A `pulp::WithSimd`
/// body, as [`SearchCluster`].
struct Prune<'a> {
    pos: &'a LanePositions,
    /// The list's image shifts (m), in f32.
    shifts: &'a [[f32; 3]; 32],
    /// The f32 squared distance (m²) the pruning reach is tested by ([`limit_sq`]).
    limit_sq: f32,
    ci: usize,
    pairs: &'a mut [(u32, u16, u16)],
}

impl pulp::WithSimd for Prune<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let pi_at_origin = self.pos.as_i(self.ci);
        for (entry, listed, pruned) in self.pairs {
            let (j, code) = ((*entry & INDEX_MASK) as usize, *entry >> INDEX_BITS);
            let pi = shifted(&pi_at_origin, &self.shifts[code as usize]);
            *pruned = *listed & within(simd, &pi, &self.pos.of[j], [self.limit_sq; 2])[0];
        }
    }
}

/// Each cluster's positions (m) in f32, by axis and lane; an empty lane at the origin.
struct LanePositions {
    of: Vec<[[f32; CLUSTER]; 3]>,
    /// A bound (m) on the magnitude of every coordinate and image shift.
    extent: f64,
}

impl LanePositions {
    /// The positions of the particles at `x` (m) in the clusters' slots, for the list's image
    /// shifts `shifts` (m).
    fn of(particle_of_slot: &[u32], x: &[[f64; 3]], shifts: &[[f64; 3]; 32]) -> Self {
        let of = particle_of_slot
            .par_chunks(CLUSTER)
            .map(|slots| {
                let mut pos = [[0.0; CLUSTER]; 3];
                for (l, &i) in slots.iter().enumerate().filter(|&(_, &i)| i != EMPTY) {
                    for (a, p) in pos.iter_mut().enumerate() {
                        p[l] = x[i as usize][a] as f32;
                    }
                }
                pos
            })
            .collect();
        let largest = |v: &[f64; 3]| v.iter().fold(0.0, |m: f64, c| m.max(c.abs()));
        let extent =
            x.par_iter().map(largest).reduce(|| 0.0, f64::max) + shifts.iter().map(largest).fold(0.0, f64::max);
        Self { of, extent }
    }

    /// Cluster c's positions over the 16 lane pairs of a cluster pair, as its i cluster: lane
    /// pair 4a + b holds lane a's coordinate.
    #[inline(always)]
    fn as_i(&self, c: usize) -> [[f32; LANE_PAIRS]; 3] {
        self.of[c].map(|lanes| std::array::from_fn(|k| lanes[k / CLUSTER]))
    }
}

/// The f32 squared distance (m²) that every lane pair within `reach` (m) tests below, when its
/// coordinates and image shift are at most `extent` (m) in magnitude: (reach + ε)² and then
/// some, where ε bounds the f32 round-off of a distance. The coordinates and the shift are
/// each rounded to f32 (by u·extent, u = 2⁻²⁴ the unit round-off) and two subtractions round
/// again, so each component of a distance is off by at most 5u·extent + u·reach, and the
/// distance by √3 times that; the squares and their sum add 3u relative. ε = 16u(extent +
/// reach) and the factor 1 + 8u bound these with room, and cover the limit's own rounding to
/// f32. The same ε bounds a gap between two bounding boxes, which is at most the distance of
/// any of their lane pairs.
fn limit_sq(reach: f64, extent: f64) -> f32 {
    let u = f64::from(f32::EPSILON) / 2.0;
    let eps = 16.0 * u * (extent + reach);
    ((reach + eps).powi(2) * (1.0 + 8.0 * u)) as f32
}

/// The list's image shifts `shifts` (m) in f32.
fn in_f32(shifts: &[[f64; 3]; 32]) -> [[f32; 3]; 32] {
    shifts.map(|s| s.map(|v| v as f32))
}

/// A cluster's lane positions `pos` (m) moved by −`shift` (m): where it sees a j cluster's
/// image at x_j + shift as the j cluster itself.
#[inline(always)]
fn shifted(pos: &[[f32; LANE_PAIRS]; 3], shift: &[f32; 3]) -> [[f32; LANE_PAIRS]; 3] {
    let mut moved = *pos;
    for a in 0..3 {
        for x in &mut moved[a] {
            *x -= shift[a];
        }
    }
    moved
}

/// The lane pairs (bit 4a + b) of an i cluster at lane positions `pi` ([`LanePositions::as_i`])
/// and a j cluster at positions `pj` (m) whose f32 squared distance is below each of `limits`
/// (m²), computed a vector at a time. Plain loops, no closure: see [`SearchCluster`].
#[inline(always)]
fn within<S: pulp::Simd>(simd: S, pi: &[[f32; LANE_PAIRS]; 3], pj: &[[f32; CLUSTER]; 3], limits: [f32; 2]) -> [u16; 2] {
    let mut bits = [0u32; 2];
    for k in 0..LANE_PAIRS / S::F32_LANES {
        let offset = k * S::F32_LANES;
        let mut rsq = Lanes32::splat(simd, 0.0);
        for a in 0..3 {
            let d = Lanes32::load_at(simd, &pi[a], offset) - Lanes32::load_tiled(simd, &pj[a], offset % CLUSTER);
            rsq = rsq + d * d;
        }
        bits[0] |= rsq.bits_below(limits[0]) << offset;
        bits[1] |= rsq.bits_below(limits[1]) << offset;
    }
    [bits[0] as u16, bits[1] as u16]
}
