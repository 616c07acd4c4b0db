//! Verlet neighbour lists built from a cell list, with periodic images along any subset of axes.
//!
//! Lists are *half* lists: each pair once, and the pair loops update both particles (Newton's
//! third law, as LAMMPS with `newton on`). A pair is stored with the particle that sees the
//! other in one of the 13 forward cells of its 26 neighbour cells (a half stencil), or with
//! the lower index of the two when they share a cell, so every particle carries about half of
//! its pairs wherever it sits. They run in parallel over blocks of cells coloured so that no
//! two blocks of one colour touch the same particle ([`BlockSchedule`]); the order
//! of every sum is fixed by the blocks, so results are bitwise the same on any number of
//! threads. Lists hold every pair within cutoff + skin and are rebuilt when some particle has
//! moved more than half the skin since the last build (LAMMPS `neigh_modify check yes`), so
//! no pair inside the cutoff is ever missed. At each build the particles are wrapped into the
//! periodic box and sorted by cell, and within a cell along a Morton curve, so that neighbours
//! are close in memory. The build searches pairs by [`Clusters`] of four, which the SPH pair
//! pass runs on; each particle's list is read off its cluster's masks when a pass first asks
//! for it after a build (the density summation, the no-slip walls, the stability monitor).
//!
//! Wall–wall pairs are never listed (LAMMPS `neigh_modify exclude`): walls only need density,
//! pressure and the force the fluid exerts on them.

use rayon::prelude::*;
use std::ops::Range;
use std::sync::OnceLock;

use super::clusters::{Clusters, CLUSTER, EMPTY};
use super::parallel::threads_for;
use super::particles::{heap_bytes, Particles};
use super::schedule::BlockSchedule;

/// The simulation box: its bounds (m) and which axes are periodic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    /// Lower corner (m).
    pub lo: [f64; 3],
    /// Upper corner (m).
    pub hi: [f64; 3],
    /// Periodic axes. Along the others the box only bounds the sample (particles may leave it).
    pub periodic: [bool; 3],
    /// Lees–Edwards boundaries: periodic along all three axes, with the images along y
    /// sliding along x by the list's [`Slide`] (Lees & Edwards 1972; `docs/model.md`).
    pub sliding: bool,
}

impl Domain {
    /// Edge lengths (m).
    pub fn length(&self) -> [f64; 3] {
        std::array::from_fn(|a| self.hi[a] - self.lo[a])
    }

    /// The unwrapped position of a particle (m).
    pub fn unwrap(&self, x: [f64; 3], image: [i32; 3]) -> [f64; 3] {
        let l = self.length();
        std::array::from_fn(|a| x[a] + image[a] as f64 * l[a])
    }
}

/// How far the image one box length up along y has slid along x, at one instant, in a
/// [`Domain`] with `sliding`: γ(t) L_y and γ̇(t) L_y for a box sheared at strain γ(t).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Slide {
    /// Offset along x of the image above (m), unwrapped.
    pub offset: f64,
    /// Its velocity along x (m/s): the jump of the velocity across the boundary.
    pub velocity: f64,
}

/// Which pairs the lists hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ListSpec {
    /// The longest cutoff of the pair terms (m): of SPH's h and the elastic potential's.
    pub cutoff: f64,
    /// Verlet skin (m).
    pub skin: f64,
}

/// The pruning margin, as a fraction of the skin: the SPH pair pass evaluates the lane pairs
/// within cutoff + margin at the last pruning (GROMACS's dynamic pruning), and the masks are
/// pruned again once a particle has moved half the margin, so no pair within the cutoff is
/// ever left out. Half the skin: the bench case (`rheolab bench`) then evaluates 1.80 lane
/// pairs per pair within h against 2.09 unpruned; a quarter (1.76) or a tenth (1.74) saves
/// few more lanes than it costs in prunings.
const PRUNE_MARGIN: f64 = 0.5;

/// Bits of a list entry that hold the neighbour index; the top 5 bits hold the image shift.
const INDEX_BITS: u32 = 27;
const INDEX_MASK: u32 = (1 << INDEX_BITS) - 1;

/// Neighbour lists in compressed-row form.
#[derive(Clone, Debug)]
pub struct NeighbourList {
    spec: ListSpec,
    /// The particle lists, read off the cluster masks the first time a pass asks for them
    /// after a build: the SPH pair pass runs on the clusters alone.
    particle_lists: OnceLock<ParticleLists>,
    /// Image shift (m) for each of the 27 shift codes (32 entries, so that any 5-bit code
    /// indexes it without a bounds check).
    shifts: [[f64; 3]; 32],
    /// The x velocity (m/s) of each shift code's image relative to the particle itself: the
    /// slide's velocity times the code's y image; 0 without sliding.
    velocity_shifts: [f64; 32],
    /// Box edge lengths (m) and whether its y images slide.
    lengths: [f64; 3],
    sliding: bool,
    /// The slide now, its offset (m) at the last build and at the last pruning, and that
    /// offset wrapped into [−L_x/2, L_x/2) (m): the one the build searched and coded with.
    slide: Slide,
    built_offset: f64,
    pruned_offset: f64,
    wrapped_offset: f64,
    x_at_build: Vec<[f64; 3]>,
    x_at_prune: Vec<[f64; 3]>,
    /// The blocks of cells and the order the pair passes take them in.
    schedule: BlockSchedule,
    /// The same pairs by clusters of four, for the SPH pair pass.
    clusters: Clusters,
}

/// An error in how the box and the cutoffs fit together.
#[derive(Debug, Clone, PartialEq)]
pub struct DomainTooSmall {
    pub axis: usize,
    pub length: f64,
    pub needed: f64,
}

impl std::fmt::Display for DomainTooSmall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "periodic box length along axis {} is {:.4e} m, below cutoff + skin = {:.4e} m",
            self.axis, self.length, self.needed
        )
    }
}

impl std::error::Error for DomainTooSmall {}

impl NeighbourList {
    /// Wraps and sorts `particles` and builds the lists.
    pub fn new(spec: ListSpec, domain: &Domain, particles: &mut Particles) -> Result<Self, DomainTooSmall> {
        let reach = spec.cutoff + spec.skin;
        let l = domain.length();
        for a in 0..3 {
            if domain.periodic[a] && l[a] < reach {
                return Err(DomainTooSmall { axis: a, length: l[a], needed: reach });
            }
        }
        // A sliding image must be found among the x images −1, 0, +1 of a cell's window.
        if domain.sliding && l[0] < 2.0 * reach {
            return Err(DomainTooSmall { axis: 0, length: l[0], needed: 2.0 * reach });
        }
        assert!(!domain.sliding || domain.periodic == [true; 3], "a sliding box is periodic along every axis");
        let mut list = Self {
            spec,
            particle_lists: OnceLock::new(),
            shifts: shift_table(l, 0.0),
            velocity_shifts: [0.0; 32],
            lengths: l,
            sliding: domain.sliding,
            slide: Slide::default(),
            built_offset: 0.0,
            pruned_offset: 0.0,
            wrapped_offset: 0.0,
            x_at_build: Vec::new(),
            x_at_prune: Vec::new(),
            schedule: BlockSchedule::default(),
            clusters: Clusters::default(),
        };
        list.rebuild(domain, particles);
        Ok(list)
    }

    /// Brings the lists up to date with the particles: rebuilds them (see
    /// [`NeighbourList::rebuild`]) if some particle moved more than half the skin since the
    /// last build, else prunes the cluster masks again if some particle moved more than half
    /// the pruning margin since the last pruning. Returns whether it rebuilt.
    pub fn update(&mut self, domain: &Domain, p: &mut Particles) -> bool {
        // The largest squared displacements (m²) since the build and since the pruning.
        let (x, at_build, at_prune) = (&p.x, &self.x_at_build, &self.x_at_prune);
        let moved = |x0: &[f64; 3], x: &[f64; 3]| (0..3).map(|a| (x[a] - x0[a]).powi(2)).sum::<f64>();
        let most =
            |(b, q): (f64, f64), i: usize| (b.max(moved(&at_build[i], &x[i])), q.max(moved(&at_prune[i], &x[i])));
        let (since_build, since_prune) = if threads_for(x.len()) == 1 {
            (0..x.len()).fold((0.0, 0.0), most)
        } else {
            (0..x.len())
                .into_par_iter()
                .fold(|| (0.0, 0.0), most)
                .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
        };
        // Two particles, or a particle and a sliding image, come closer by at most twice the
        // largest displacement plus how far the images slid.
        let within = |moved_sq: f64, slid: f64, margin: f64| {
            let room = 0.5 * (margin - slid.abs());
            room > 0.0 && moved_sq <= room * room
        };
        if !within(since_build, self.slide.offset - self.built_offset, self.spec.skin) {
            self.rebuild(domain, p);
            return true;
        }
        if !within(since_prune, self.slide.offset - self.pruned_offset, PRUNE_MARGIN * self.spec.skin) {
            self.clusters.prune(&p.x, &self.shifts, self.prune_reach());
            self.x_at_prune.clone_from(&p.x);
            self.pruned_offset = self.slide.offset;
        }
        false
    }

    /// Slides the y images of a sliding box to `slide`: the shifts and velocity jumps the
    /// passes read from now on. The next [`NeighbourList::update`] rebuilds or prunes if the
    /// images slid too far since.
    pub fn slide_to(&mut self, slide: Slide) {
        assert!(self.sliding, "only the images of a sliding box slide");
        self.slide = slide;
        self.shifts = shift_table(self.lengths, self.wrapped_offset + (slide.offset - self.built_offset));
        self.velocity_shifts = std::array::from_fn(|code| if code < 27 { (code / 3 % 3) as f64 - 1.0 } else { 0.0 });
        for v in &mut self.velocity_shifts {
            *v *= slide.velocity;
        }
    }

    /// The slide of the y images now (zero in a box that does not slide).
    pub fn slide(&self) -> Slide {
        self.slide
    }

    /// Number of particles the lists were built for.
    pub fn particles(&self) -> usize {
        self.clusters.slots_of_particles().len()
    }

    /// The neighbours of particle `i` within cutoff + skin (entries to
    /// [`NeighbourList::decode`]).
    #[inline(always)]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        let lists = self.particle_lists.get_or_init(|| ParticleLists::of(&self.clusters));
        &lists.entries[lists.offsets[i] as usize..lists.offsets[i + 1] as usize]
    }

    /// The neighbour index and the periodic shift (m) to subtract from x_i − x_j.
    #[inline(always)]
    pub fn decode(&self, entry: u32) -> (usize, &[f64; 3]) {
        ((entry & INDEX_MASK) as usize, &self.shifts[(entry >> INDEX_BITS) as usize])
    }

    /// The x velocity jump (m/s) of a list entry's image ([`NeighbourList::velocity_shift`]).
    #[inline(always)]
    pub fn velocity_shift_of(&self, entry: u32) -> f64 {
        self.velocity_shift(entry >> INDEX_BITS)
    }

    /// The image shift (m) of a shift code, to subtract from x_i − x_j.
    #[inline(always)]
    pub fn shift(&self, code: u32) -> &[f64; 3] {
        &self.shifts[code as usize & 31]
    }

    /// The x velocity (m/s) of a shift code's image over the particle's own, to subtract from
    /// v_i − v_j: the velocity jump across a sliding boundary, 0 for every other image.
    #[inline(always)]
    pub fn velocity_shift(&self, code: u32) -> f64 {
        self.velocity_shifts[code as usize & 31]
    }

    /// The clusters of four particles and their cluster-pair lists.
    pub fn clusters(&self) -> &Clusters {
        &self.clusters
    }

    /// Heap bytes of the particle lists (if a pass has asked for them since the last build),
    /// the clusters, the positions at the last build and the block schedule.
    pub fn heap_bytes(&self) -> usize {
        self.particle_lists.get().map_or(0, |lists| heap_bytes(&lists.offsets) + heap_bytes(&lists.entries))
            + heap_bytes(&self.x_at_build)
            + heap_bytes(&self.x_at_prune)
            + self.schedule.heap_bytes()
            + self.clusters.heap_bytes()
    }

    /// Listed pairs per particle: each pair once, within cutoff + skin (LAMMPS's "Ave
    /// neighs/atom" of a half list), and the few the search lists beyond it by its f32 margin
    /// (a relative 1e-4 of the pairs in the bench's sph+elastic box).
    pub fn pairs_per_particle(&self) -> f64 {
        let pairs: usize = (0..self.clusters.len())
            .flat_map(|c| self.clusters.pairs_of(c))
            .map(|pair| pair.listed.count_ones() as usize)
            .sum();
        pairs as f64 / self.particles().max(1) as f64
    }

    /// Wraps positions into the periodic box, sorts particles by block and cell and rebuilds
    /// the lists.
    pub fn rebuild(&mut self, domain: &Domain, p: &mut Particles) {
        assert!(p.len() < INDEX_MASK as usize, "too many particles for 27-bit neighbour indices");
        wrap(domain, p, self.slide);
        if self.sliding {
            let lx = self.lengths[0];
            self.built_offset = self.slide.offset;
            self.pruned_offset = self.slide.offset;
            self.wrapped_offset = (self.slide.offset + 0.5 * lx).rem_euclid(lx) - 0.5 * lx;
            self.slide_to(self.slide);
        }
        let reach = self.spec.cutoff + self.spec.skin;
        let grid = Grid::new(domain, &p.x, reach, self.wrapped_offset);
        // Cells ordered block by block, so that every block is one contiguous index range.
        let mut cells_by_rank: Vec<usize> = (0..grid.cells()).collect();
        cells_by_rank.sort_by_key(|&c| (grid.block_of(c), c));
        let mut rank = vec![0usize; grid.cells()];
        for (r, &c) in cells_by_rank.iter().enumerate() {
            rank[c] = r;
        }
        // Each particle's cell rank, and its key within the cell: where it lies along the
        // Morton curve of the cell's eighths, then its index (ties in index order).
        let placed: Vec<(u32, u64)> =
            p.x.par_iter()
                .enumerate()
                .map(|(i, x)| {
                    let (cell, key) = grid.place(x);
                    (rank[cell] as u32, u64::from(key) << 32 | i as u64)
                })
                .collect();
        let mut start = vec![0u32; grid.cells() + 1];
        for &(r, _) in &placed {
            start[r as usize + 1] += 1;
        }
        for r in 0..grid.cells() {
            start[r + 1] += start[r];
        }
        let mut fill = start.clone();
        let mut keys = vec![0u64; p.len()];
        for &(r, key) in &placed {
            keys[fill[r as usize] as usize] = key;
            fill[r as usize] += 1;
        }
        // Within a cell by key, so that each run of four particles is a compact cluster.
        let mut cells: Vec<&mut [u64]> = Vec::with_capacity(grid.cells());
        let mut rest = keys.as_mut_slice();
        for r in 0..grid.cells() {
            let (this, next) = rest.split_at_mut((start[r + 1] - start[r]) as usize);
            cells.push(this);
            rest = next;
        }
        cells.par_iter_mut().for_each(|cell| cell.sort_unstable());
        let order: Vec<u32> = keys.iter().map(|&key| key as u32).collect();
        p.permute(&order);
        // Every block has a cell, so blocks[b] is the index range of the grid's block b.
        let mut blocks: Vec<Range<usize>> = Vec::new();
        for (r, &c) in cells_by_rank.iter().enumerate() {
            if r == 0 || grid.block_of(cells_by_rank[r - 1]) != grid.block_of(c) {
                blocks.push(start[r] as usize..start[r] as usize);
            }
            blocks.last_mut().expect("a block").end = start[r + 1] as usize;
        }
        self.schedule =
            BlockSchedule::new(blocks, |b| grid.colour_of_block(b), |b, f| grid.for_each_block_within_two(b, f));

        let prune_reach = self.prune_reach();
        self.clusters.rebuild(
            p,
            &start,
            |r, f| grid.for_each_neighbour_cell(cells_by_rank[r], |nc, code, forward| f(rank[nc], code, forward)),
            &self.shifts,
            reach,
            prune_reach,
        );
        self.particle_lists = OnceLock::new();
        self.x_at_build.clone_from(&p.x);
        self.x_at_prune.clone_from(&p.x);
    }

    /// Where the cluster masks are pruned to (m): cutoff + [`PRUNE_MARGIN`] × skin.
    fn prune_reach(&self) -> f64 {
        self.spec.cutoff + PRUNE_MARGIN * self.spec.skin
    }

    /// Calls `body` on the index range of every block of cells, in parallel where no two
    /// blocks share a particle: see [`BlockSchedule::par_blocks`].
    pub fn par_blocks(&self, body: impl Fn(Range<usize>) + Sync + Send) {
        self.schedule.par_blocks(body);
    }
}

/// Every particle's list of the pairs within cutoff + skin at the last build, in
/// compressed-row form.
#[derive(Clone, Debug)]
struct ParticleLists {
    offsets: Vec<u32>,
    entries: Vec<u32>,
}

impl ParticleLists {
    /// The lists the cluster pairs' masks hold, row by row. A cluster's lanes are consecutive
    /// particles of its cell and its pairs come in stencil order, so each list runs as the
    /// cells do: the particle's own cell from the next index on (the same rule), then the
    /// forward cells, each in index order. Serial, with no rayon task: a pass's threads may
    /// ask for the lists at once, and the one that fills them must not take up another
    /// thread's task of that pass, which would ask again on the same thread.
    fn of(clusters: &Clusters) -> Self {
        let (slots, slot_of) = (clusters.particles_of_slots(), clusters.slots_of_particles());
        let row = |listed: u16, a: usize| listed >> (a * CLUSTER) & ((1 << CLUSTER) - 1);
        let mut offsets = vec![0u32; slot_of.len() + 1];
        for ci in 0..clusters.len() {
            let mut counts = [0; CLUSTER];
            for pair in clusters.pairs_of(ci) {
                for (a, count) in counts.iter_mut().enumerate() {
                    *count += row(pair.listed, a).count_ones();
                }
            }
            for (a, &count) in counts.iter().enumerate() {
                let i = slots[ci * CLUSTER + a];
                if i != EMPTY {
                    offsets[i as usize + 1] = count;
                }
            }
        }
        for i in 0..slot_of.len() {
            offsets[i + 1] += offsets[i];
        }
        let mut entries = vec![0; offsets[slot_of.len()] as usize];
        let mut next = offsets.clone();
        for ci in 0..clusters.len() {
            for pair in clusters.pairs_of(ci) {
                for a in (0..CLUSTER).filter(|&a| slots[ci * CLUSTER + a] != EMPTY) {
                    let next = &mut next[slots[ci * CLUSTER + a] as usize];
                    let mut row = row(pair.listed, a);
                    while row != 0 {
                        let b = row.trailing_zeros() as usize;
                        entries[*next as usize] = slots[pair.j * CLUSTER + b] | (pair.code << INDEX_BITS);
                        *next += 1;
                        row &= row - 1;
                    }
                }
            }
        }
        Self { offsets, entries }
    }
}

/// The image shift (m) of each shift code in a box of edges `l` (m) whose image above along
/// y has slid `slid` (m) along x (0 in a box that does not slide); NaN for codes past 26.
fn shift_table(l: [f64; 3], slid: f64) -> [[f64; 3]; 32] {
    std::array::from_fn(|code| {
        let s = [code % 3, code / 3 % 3, code / 9].map(|c| c as f64 - 1.0);
        if code < 27 {
            [s[0] * l[0] + s[1] * slid, s[1] * l[1], s[2] * l[2]]
        } else {
            [f64::NAN; 3]
        }
    })
}

/// Moves periodic coordinates into [lo, hi) and counts the images crossed. In a sliding box a
/// particle that crosses y first moves back along x by the slide's offset and takes its
/// velocity jump, in v and vest alike, so that its velocity relative to the streaming flow is
/// unchanged.
fn wrap(domain: &Domain, p: &mut Particles, slide: Slide) {
    let l = domain.length();
    if domain.sliding {
        let (lo, hi) = (domain.lo[1], domain.hi[1]);
        for i in 0..p.len() {
            let y = p.x[i][1];
            if !(lo..hi).contains(&y) {
                let mut k = ((y - lo) / l[1]).floor();
                if y - k * l[1] >= hi {
                    k += 1.0;
                }
                p.x[i][1] -= k * l[1];
                p.x[i][0] -= k * slide.offset;
                p.v[i][0] -= k * slide.velocity;
                p.vest[i][0] -= k * slide.velocity;
                p.image[i][1] += k as i32;
            }
        }
    }
    for (x, image) in p.x.iter_mut().zip(p.image.iter_mut()) {
        for a in 0..3 {
            // Most particles are inside: floor is a libm call on baseline x86-64.
            if domain.periodic[a] && !(domain.lo[a]..domain.hi[a]).contains(&x[a]) {
                let k = ((x[a] - domain.lo[a]) / l[a]).floor();
                if k != 0.0 {
                    x[a] -= k * l[a];
                    image[a] += k as i32;
                }
                // Round-off can leave x exactly at hi after subtracting.
                if x[a] >= domain.hi[a] {
                    x[a] -= l[a];
                    image[a] += 1;
                }
            }
        }
    }
}

/// A regular grid of cells at least `reach` wide: periodic axes span the box, the others the
/// particles' current extent.
struct Grid {
    lo: [f64; 3],
    inv_size: [f64; 3],
    n: [usize; 3],
    periodic: [bool; 3],
    /// Blocks of whole cells per axis, each at least a cell wide: one per cell along the
    /// non-periodic axes; along the periodic ones a multiple of 3 (so that colours b mod 3
    /// stay three blocks apart across the wrap), or 1 if there are fewer than 3 cells. In a
    /// sliding box one along x: a cell at the top sees cells at the bottom as far along x as
    /// the images have slid, so the blocks span x and meet across y as in any periodic box.
    blocks: [usize; 3],
    /// In a sliding box, the offset of the image above along x, in cells along x (in
    /// [−n_x/2, n_x/2)).
    slid_cells: Option<f64>,
}

impl Grid {
    /// The grid of `domain` for positions `x` (m) and pairs within `reach` (m); `slid` (m) is
    /// the wrapped offset of a sliding box's image above (ignored in a box that does not slide).
    fn new(domain: &Domain, x: &[[f64; 3]], reach: f64, slid: f64) -> Self {
        let mut lo = domain.lo;
        let mut hi = domain.hi;
        for a in 0..3 {
            if !domain.periodic[a] {
                lo[a] = x.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min);
                hi[a] = x.iter().map(|p| p[a]).fold(f64::NEG_INFINITY, f64::max);
                if hi[a] <= lo[a] || !(hi[a] - lo[a]).is_finite() {
                    hi[a] = lo[a] + reach;
                }
            }
        }
        // A particle flung far away (or a non-finite one, which a stability monitor reports)
        // must not make the grid huge: at most 1024 cells along a non-periodic axis, and no
        // more cells in all than twice the particles (halving the longest non-periodic axis
        // until that holds; 1024³ cells of a blown-up run took 23 GB).
        let mut n: [usize; 3] = std::array::from_fn(|a| {
            let n = ((hi[a] - lo[a]) / reach).floor();
            if domain.periodic[a] {
                (n as usize).max(1)
            } else {
                (n.min(1024.0) as usize).max(1)
            }
        });
        let most = (2 * x.len()).max(27);
        while n.iter().product::<usize>() > most {
            let Some(a) = (0..3).filter(|&a| !domain.periodic[a] && n[a] > 1).max_by_key(|&a| n[a]) else { break };
            n[a] = n[a].div_ceil(2);
        }
        Self {
            lo,
            inv_size: std::array::from_fn(|a| n[a] as f64 / (hi[a] - lo[a])),
            n,
            periodic: domain.periodic,
            slid_cells: domain.sliding.then(|| slid * n[0] as f64 / (hi[0] - lo[0])),
            blocks: std::array::from_fn(|a| {
                if !domain.periodic[a] {
                    return n[a];
                }
                if domain.sliding && a == 0 {
                    return 1;
                }
                // Along a periodic axis the colours need a multiple of 3 blocks; a multiple
                // of 6 gives every colour an even number of blocks, so that two threads share
                // each colour evenly. Blocks are then one or two cells wide.
                match n[a] {
                    0..=2 => 1,
                    3..=5 => 3,
                    n => n / 6 * 6,
                }
            }),
        }
    }

    /// The block of a cell.
    fn block_of(&self, cell: usize) -> usize {
        let c = [cell % self.n[0], cell / self.n[0] % self.n[1], cell / (self.n[0] * self.n[1])];
        let b: [usize; 3] = std::array::from_fn(|a| c[a] * self.blocks[a] / self.n[a]);
        b[0] + self.blocks[0] * (b[1] + self.blocks[1] * b[2])
    }

    /// The colour (0..27) of a block.
    fn colour_of_block(&self, block: usize) -> usize {
        let b = self.block_coords(block);
        b[0] % 3 + 3 * (b[1] % 3) + 9 * (b[2] % 3)
    }

    /// The block's coordinates in blocks along each axis.
    fn block_coords(&self, block: usize) -> [usize; 3] {
        let n = self.blocks;
        [block % n[0], block / n[0] % n[1], block / (n[0] * n[1])]
    }

    /// Calls `f` once for every block within two blocks of `block` along each axis (itself
    /// included), across periodic edges.
    fn for_each_block_within_two(&self, block: usize, mut f: impl FnMut(usize)) {
        let (n, b) = (self.blocks, self.block_coords(block));
        // The distinct block coordinates within two of b along one axis.
        let near = |a: usize| -> Vec<usize> {
            let mut near: Vec<usize> = (-2i64..=2)
                .filter_map(|d| {
                    let k = b[a] as i64 + d;
                    if self.periodic[a] {
                        Some(k.rem_euclid(n[a] as i64) as usize)
                    } else {
                        (0..n[a] as i64).contains(&k).then_some(k as usize)
                    }
                })
                .collect();
            near.sort_unstable();
            near.dedup();
            near
        };
        let (x, y, z) = (near(0), near(1), near(2));
        for &k in &z {
            for &j in &y {
                for &i in &x {
                    f(i + n[0] * (j + n[1] * k));
                }
            }
        }
    }

    /// The cell of `x`, and where `x` lies within it in eighths along each axis, as a Morton
    /// key: the three bits of each axis interleaved.
    fn place(&self, x: &[f64; 3]) -> (usize, u32) {
        let (mut c, mut key) = ([0; 3], 0);
        for a in 0..3 {
            // Positions are wrapped into the box or bound it, so t ≥ 0 and the cast floors
            // (floor itself is a libm call on baseline x86-64). A non-finite position gives
            // cell 0: any cell and key will do, the stability monitor reports it.
            let t = (x[a] - self.lo[a]) * self.inv_size[a];
            let k = t.max(0.0) as usize;
            c[a] = k.min(self.n[a] - 1);
            let eighth = (((t - k as f64) * 8.0) as u32).min(7);
            for bit in 0..3 {
                key |= ((eighth >> bit) & 1) << (3 * bit + a);
            }
        }
        (c[0] + self.n[0] * (c[1] + self.n[1] * c[2]), key)
    }

    fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Calls `f(cell, shift code, forward)` for the 27 cells around `cell`, with the periodic
    /// image each one stands for; cells beyond a non-periodic edge are skipped. `forward` is
    /// whether the step (dz, dy, dx) to the cell is lexicographically positive, `None` for the
    /// cell itself: of the two steps between two cells (or images) exactly one is forward.
    /// Across the y boundary of a sliding box the cells of the image are those within one
    /// cell along x of the cell's place in it, three or four of them: their steps (dz, ±1)
    /// are forward as (dz, ±1, 0) is, and a pair seen from both sides is seen so.
    fn for_each_neighbour_cell(&self, cell: usize, mut f: impl FnMut(usize, u32, Option<bool>)) {
        let c = [cell % self.n[0], cell / self.n[0] % self.n[1], cell / (self.n[0] * self.n[1])];
        for dz in -1i64..=1 {
            let Some((z, sz)) = self.step(2, c[2], dz) else {
                continue;
            };
            for dy in -1i64..=1 {
                let Some((y, sy)) = self.step(1, c[1], dy) else {
                    continue;
                };
                if let (Some(slid), true) = (self.slid_cells, sy != 0) {
                    // The image's cell kx lies at kx + sy·slid cells along x: those within
                    // one cell of this one's.
                    let (at, n) = (c[0] as f64 - sy as f64 * slid, self.n[0] as i64);
                    for kx in (at - 2.0).floor() as i64 + 1..=(at + 2.0).ceil() as i64 - 1 {
                        let (x, sx) = (kx.rem_euclid(n) as usize, kx.div_euclid(n));
                        debug_assert!((-1..=1).contains(&sx), "a wrapped slide keeps the window within one image");
                        let code = (sx + 1) + 3 * (sy + 1) + 9 * (sz + 1);
                        f(x + self.n[0] * (y + self.n[1] * z), code as u32, Some((dz, dy) > (0, 0)));
                    }
                    continue;
                }
                for dx in -1i64..=1 {
                    let Some((x, sx)) = self.step(0, c[0], dx) else {
                        continue;
                    };
                    let code = (sx + 1) + 3 * (sy + 1) + 9 * (sz + 1);
                    let forward = match (dz, dy, dx) {
                        (0, 0, 0) => None,
                        step => Some(step > (0, 0, 0)),
                    };
                    f(x + self.n[0] * (y + self.n[1] * z), code as u32, forward);
                }
            }
        }
    }

    /// The neighbouring cell index along one axis and the image it lies in (−1, 0, +1).
    fn step(&self, axis: usize, c: usize, d: i64) -> Option<(usize, i64)> {
        let n = self.n[axis] as i64;
        let k = c as i64 + d;
        if (0..n).contains(&k) {
            Some((k as usize, 0))
        } else if self.periodic[axis] {
            // Passing the upper edge reaches the image one box length up: x_j + L.
            Some((k.rem_euclid(n) as usize, if k >= n { 1 } else { -1 }))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Kind;
    use proptest::prelude::*;
    use std::collections::BTreeSet;
    use std::sync::atomic::{AtomicU64, Ordering};

    /// All (i, id_j, image) pairs within `cut` by brute force over the images −1, 0, +1 (in a
    /// sliding box, the x images around where the y image has slid to).
    fn brute_force(domain: &Domain, p: &Particles, cut: f64, slid: f64) -> BTreeSet<(u32, u32, [i64; 3])> {
        let l = domain.length();
        let mut set = BTreeSet::new();
        for i in 0..p.len() {
            for j in 0..p.len() {
                if p.kind[i].is_wall() && p.kind[j].is_wall() {
                    continue;
                }
                for s in images(domain, slid) {
                    if i == j && s == [0, 0, 0] {
                        continue;
                    }
                    let shift = image_shift(l, s, slid);
                    let d: [f64; 3] = std::array::from_fn(|a| p.x[i][a] - p.x[j][a] - shift[a]);
                    if d.iter().map(|v| v * v).sum::<f64>() < cut * cut {
                        set.insert(canonical(p.id[i], p.id[j], s));
                    }
                }
            }
        }
        set
    }

    /// The shift (m) of image `s` in a box of edges `l` (m) whose image above slid `slid` (m).
    fn image_shift(l: [f64; 3], s: [i64; 3], slid: f64) -> [f64; 3] {
        [s[0] as f64 * l[0] + s[1] as f64 * slid, s[1] as f64 * l[1], s[2] as f64 * l[2]]
    }

    /// The image of a shift (m), as [`image_shift`] makes it.
    fn image_of(l: [f64; 3], shift: &[f64; 3], slid: f64) -> [i64; 3] {
        let sy = if l[1] > 0.0 { (shift[1] / l[1]).round() } else { 0.0 };
        let sz = if l[2] > 0.0 { (shift[2] / l[2]).round() } else { 0.0 };
        [((shift[0] - sy * slid) / l[0]).round() as i64, sy as i64, sz as i64]
    }

    /// A pair (i, j, image of j) and (j, i, −image) are the same pair.
    fn canonical(i: u32, j: u32, s: [i64; 3]) -> (u32, u32, [i64; 3]) {
        (i, j, s).min((j, i, s.map(|v| -v)))
    }

    fn images(domain: &Domain, slid: f64) -> Vec<[i64; 3]> {
        let r = |a: usize| if domain.periodic[a] { -1..=1 } else { 0..=0 };
        let mut v = Vec::new();
        for z in r(2) {
            for y in r(1) {
                let back = (y as f64 * slid / domain.length()[0]).round() as i64;
                for x in r(0) {
                    v.push([x - back, y, z]);
                }
            }
        }
        v
    }

    fn listed(list: &NeighbourList, domain: &Domain, p: &Particles, cut: f64) -> BTreeSet<(u32, u32, [i64; 3])> {
        let (l, slid) = (domain.length(), list.slide().offset);
        let mut set = BTreeSet::new();
        for i in 0..p.len() {
            for &e in list.neighbours(i) {
                let (j, s) = list.decode(e);
                let d: [f64; 3] = std::array::from_fn(|a| p.x[i][a] - p.x[j][a] - s[a]);
                if d.iter().map(|v| v * v).sum::<f64>() < cut * cut {
                    let img = image_of(l, s, slid);
                    assert!(set.insert(canonical(p.id[i], p.id[j], img)), "pair listed twice");
                    assert_eq!(list.velocity_shift_of(e), img[1] as f64 * list.slide().velocity);
                }
            }
        }
        set
    }

    /// The pairs within `cut` of the pair pass's vector lists (the cluster pairs' pruned
    /// masks, vector by vector), each asserted once.
    fn clustered(list: &NeighbourList, domain: &Domain, p: &Particles, cut: f64) -> BTreeSet<(u32, u32, [i64; 3])> {
        use crate::model::clusters::{CLUSTER, EMPTY};
        let (l, clusters, slid) = (domain.length(), list.clusters(), list.slide().offset);
        let (slots, width) = (clusters.particles_of_slots(), clusters.width());
        let vectors = (0..clusters.len()).flat_map(|ci| (0..CLUSTER * CLUSTER / width).map(move |v| (ci, v)));
        let mut set = BTreeSet::new();
        for (ci, v) in vectors {
            for pair in clusters.vector_pairs(ci, v) {
                let s = list.shift(pair.code);
                for k in (0..width).filter(|l| pair.bits >> l & 1 == 1).map(|l| v * width + l) {
                    let (i, j) = (slots[ci * CLUSTER + k / CLUSTER], slots[pair.j * CLUSTER + k % CLUSTER]);
                    assert!(i != EMPTY && j != EMPTY, "an empty lane in a mask");
                    let (i, j) = (i as usize, j as usize);
                    let d: [f64; 3] = std::array::from_fn(|a| p.x[i][a] - p.x[j][a] - s[a]);
                    if d.iter().map(|v| v * v).sum::<f64>() < cut * cut {
                        let img = image_of(l, s, slid);
                        assert!(set.insert(canonical(p.id[i], p.id[j], img)), "pair in two masks");
                    }
                }
            }
        }
        set
    }

    /// The search tests distances in f32 with a margin for its round-off: pairs at the very
    /// reach of the lists and of the pruning, among coordinates near 1000 m (where an f32 ulp
    /// is 6e-5 m, so that without the margin about half of them would be missed), are listed.
    #[test]
    fn lists_hold_the_pairs_at_their_very_reach_far_from_the_origin() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let domain = Domain { lo: [1e3; 3], hi: [1e3 + 4.0; 3], periodic: [true, false, true], sliding: false };
        let spec = ListSpec { cutoff: 0.5, skin: 0.1 };
        let (reach, prune_reach) = (spec.cutoff + spec.skin, spec.cutoff + PRUNE_MARGIN * spec.skin);
        let mut p = Particles::default();
        for k in 0..300 {
            let x: [f64; 3] = std::array::from_fn(|a| domain.lo[a] + rng.random_range(0.0..4.0));
            let n: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let norm = n.iter().map(|v| v * v).sum::<f64>().sqrt();
            // Within by a relative 1e-9: far beyond f64's round-off, far below f32's.
            let r = if k % 2 == 0 { reach } else { prune_reach } * (1.0 - 1e-9);
            p.push(Kind::Fluid, x, 1.0, 1.0);
            p.push(Kind::Fluid, std::array::from_fn(|a| x[a] + r * n[a] / norm), 1.0, 1.0);
        }
        let list = NeighbourList::new(spec, &domain, &mut p).unwrap();
        for (cut, held) in
            [(reach, listed(&list, &domain, &p, reach)), (prune_reach, clustered(&list, &domain, &p, prune_reach))]
        {
            let missing: Vec<_> = brute_force(&domain, &p, cut, 0.0).difference(&held).copied().collect();
            assert!(missing.is_empty(), "pairs within {cut} m left out: {missing:?}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// In a sliding box the lists and masks hold exactly the pairs with the slid images, at
        /// any offset, after a build and after the images slide on without one; a particle
        /// that crosses y takes the velocity jump.
        #[test]
        fn sliding_lists_hold_exactly_the_pairs_with_the_slid_images(
            seed in any::<u64>(),
            n in 2usize..160,
            lengths in prop::array::uniform3(2.2f64..4.0),
            strain in -3.0f64..3.0,
            cut in 0.3f64..0.9,
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let (lo, periodic) = ([-0.5, 0.0, 1.0], [true; 3]);
            let domain = Domain { lo, hi: std::array::from_fn(|a| lo[a] + lengths[a]), periodic, sliding: true };
            let mut p = Particles::default();
            for _ in 0..n {
                let x = std::array::from_fn(|a| domain.lo[a] + rng.random_range(-0.3..1.3) * lengths[a]);
                p.push(Kind::Fluid, x, 1.0, 1.0);
            }
            let spec = ListSpec { cutoff: cut, skin: 0.1 * cut };
            let mut list = NeighbourList::new(spec, &domain, &mut p).unwrap();
            let slide = Slide { offset: strain * lengths[1], velocity: 2.0 };
            list.slide_to(slide);
            // Some particles moved an image up or down along y since the build.
            let crossed: Vec<i64> = (0..p.len()).map(|_| rng.random_range(-1..=1)).collect();
            for (i, &k) in crossed.iter().enumerate() {
                p.x[i][1] += k as f64 * lengths[1];
            }
            let ids = p.id.clone();
            list.rebuild(&domain, &mut p);
            for i in 0..p.len() {
                let k = crossed[ids.iter().position(|&id| id == p.id[i]).unwrap()];
                prop_assert_eq!(p.v[i][0], -(k as f64) * slide.velocity, "the velocity jump of a crossing");
                prop_assert_eq!(p.vest[i][0], p.v[i][0]);
            }
            prop_assert_eq!(&listed(&list, &domain, &p, cut), &brute_force(&domain, &p, cut, slide.offset));
            prop_assert_eq!(&clustered(&list, &domain, &p, cut), &brute_force(&domain, &p, cut, slide.offset));
            // Slid on by less than the room the skin leaves, the lists hold the pairs still.
            list.slide_to(Slide { offset: slide.offset + 0.3 * spec.skin, velocity: 1.0 });
            prop_assert!(!list.update(&domain, &mut p), "slid within the skin: no rebuild");
            let slid = list.slide().offset;
            prop_assert_eq!(&listed(&list, &domain, &p, cut), &brute_force(&domain, &p, cut, slid));
            prop_assert_eq!(&clustered(&list, &domain, &p, cut), &brute_force(&domain, &p, cut, slid));
            list.slide_to(Slide { offset: slid + spec.skin, velocity: 1.0 });
            prop_assert!(list.update(&domain, &mut p), "slid a skin: rebuilt");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn lists_and_cluster_masks_hold_exactly_the_pairs_within_the_cutoff(
            seed in any::<u64>(),
            n in 2usize..160,
            periodic in any::<[bool; 3]>(),
            lengths in prop::array::uniform3(1.0f64..4.0),
            cut in 0.3f64..0.9,
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let domain = Domain { lo: [-0.5, 0.0, 1.0], hi: [-0.5 + lengths[0], lengths[1], 1.0 + lengths[2]], periodic, sliding: false };
            let mut p = Particles::default();
            for _ in 0..n {
                // Some particles start outside the box (they moved since the last build).
                let x = std::array::from_fn(|a| domain.lo[a] + rng.random_range(-0.3..1.3) * lengths[a]);
                let kind = if rng.random_bool(0.3) { Kind::Wall } else { Kind::Fluid };
                p.push(kind, x, 1.0, 1.0);
            }
            let spec = ListSpec { cutoff: cut, skin: 0.1 * cut };
            if let Ok(mut list) = NeighbourList::new(spec, &domain, &mut p) {
                let pairs = brute_force(&domain, &p, cut, 0.0);
                prop_assert_eq!(&listed(&list, &domain, &p, cut), &pairs);
                prop_assert_eq!(&clustered(&list, &domain, &p, cut), &pairs);
                // Moved by less than half the skin and more than half the pruning margin for
                // one particle, the lists are pruned, not rebuilt, and still hold every pair.
                let margin = PRUNE_MARGIN * spec.skin;
                let mut moved = p.clone();
                for (i, x) in moved.x.iter_mut().enumerate() {
                    let step = if i == 0 { 0.5 * (0.5 * margin + 0.5 * spec.skin) } else { rng.random_range(0.0..0.25 * margin) };
                    let axis = rng.random_range(0..3);
                    x[axis] += if rng.random_bool(0.5) { step } else { -step };
                }
                prop_assert!(!list.update(&domain, &mut moved), "pruned, not rebuilt");
                prop_assert_eq!(&clustered(&list, &domain, &moved, cut), &brute_force(&domain, &moved, cut, 0.0));
                // The threads' shares of each colour tile it, in order.
                let threads = 1 + (seed % 4) as usize;
                let shares = list.schedule.shares(threads);
                for (colour, w) in shares.chunks(threads).zip(list.schedule.colour_starts.windows(2)) {
                    let mut next = w[0];
                    for share in colour {
                        let word = share.0.load(Ordering::Relaxed) as usize;
                        prop_assert_eq!(word >> 32, next);
                        next = word & u32::MAX as usize;
                    }
                    prop_assert_eq!(next, w[1]);
                }
                // On a pool, par_blocks visits every particle once.
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let visits: Vec<AtomicU64> = (0..p.len()).map(|_| AtomicU64::new(0)).collect();
                pool.install(|| list.par_blocks(|block| block.for_each(|i| { visits[i].fetch_add(1, Ordering::Relaxed); })));
                prop_assert!(visits.iter().all(|v| v.load(Ordering::Relaxed) == 1));
            } else {
                prop_assert!((0..3).any(|a| periodic[a] && lengths[a] < 1.1 * cut));
            }
        }
    }
}
