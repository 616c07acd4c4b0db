//! The order in which the pair passes take the blocks of cells, and how the threads share
//! them: blocks are coloured so that no two blocks of one colour touch the same particle, and
//! a block waits only for the blocks of earlier colours it shares particles with.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::particles::heap_bytes;

/// The blocks of a neighbour list (index ranges of particles) in the order the passes take
/// them.
#[derive(Clone, Debug, Default)]
pub struct BlockSchedule {
    /// Index ranges of the blocks of cells.
    blocks: Vec<Range<usize>>,
    /// The blocks in the order the passes take them: colour by colour.
    order: Vec<usize>,
    /// Where each colour starts in `order`, and its end.
    pub(super) colour_starts: Vec<usize>,
    /// For each place in `order`, the earlier places whose blocks share particles with its
    /// block (earlier colours within two blocks), in compressed-row form.
    after_offsets: Vec<u32>,
    after: Vec<u32>,
    /// Particles in all the blocks.
    particles: usize,
}

impl BlockSchedule {
    /// The schedule of `blocks`, block b of colour `colour_of(b)`; `within_two(b, f)` calls `f`
    /// on every block within two blocks of b along each axis (the blocks that may share
    /// particles with it).
    pub fn new(
        blocks: Vec<Range<usize>>,
        colour_of: impl Fn(usize) -> usize,
        within_two: impl Fn(usize, &mut dyn FnMut(usize)),
    ) -> Self {
        let mut order: Vec<usize> = (0..blocks.len()).collect();
        order.sort_by_key(|&b| (colour_of(b), b));
        let colour_starts = (0..=order.len())
            .filter(|&k| k == 0 || k == order.len() || colour_of(order[k]) != colour_of(order[k - 1]))
            .collect();
        let mut place = vec![0u32; blocks.len()];
        for (k, &b) in order.iter().enumerate() {
            place[b] = k as u32;
        }
        let (mut after_offsets, mut after) = (vec![0], Vec::new());
        for (k, &b) in order.iter().enumerate() {
            let from = after.len();
            within_two(b, &mut |other| {
                if place[other] < k as u32 {
                    after.push(place[other]);
                }
            });
            after[from..].sort_unstable();
            after_offsets.push(after.len() as u32);
        }
        let particles = blocks.iter().map(|b| b.len()).sum();
        Self { blocks, order, colour_starts, after_offsets, after, particles }
    }

    /// Heap bytes of the schedule.
    pub fn heap_bytes(&self) -> usize {
        let Self { blocks, order, colour_starts, after_offsets, after, particles: _ } = self;
        heap_bytes(blocks)
            + heap_bytes(order)
            + heap_bytes(colour_starts)
            + heap_bytes(after_offsets)
            + heap_bytes(after)
    }

    /// Calls `body` on the index range of every block: colour by colour, blocks of one colour
    /// in parallel. Blocks of one colour are at least three blocks apart (a block is at least
    /// cutoff + skin wide), so the particles of a block and their listed neighbours are touched
    /// by no other block of its colour.
    ///
    /// A schedule of fewer than [`SERIAL_BELOW`](super::parallel::SERIAL_BELOW) particles runs
    /// on the calling thread. Otherwise each thread of the current rayon pool has a share of
    /// every colour: a contiguous run of blocks holding 1/T of its particles. Blocks are
    /// ordered z-major, so a thread keeps to one slab of the box in every colour and the
    /// arrays it writes stay in its own cache. A thread done with its share takes blocks left
    /// in the others' (from their far end), so a thread the machine slows down simply does
    /// fewer. There is no barrier between colours: a block starts once the blocks of earlier
    /// colours within two blocks of it (those that share particles with it) are done.
    /// Contributions still reach every particle in colour order, so the sums are bitwise those
    /// of one thread.
    pub fn par_blocks(&self, body: impl Fn(Range<usize>) + Sync + Send) {
        let threads = super::parallel::threads_for(self.particles);
        if threads == 1 || self.blocks.len() < 2 {
            for &b in &self.order {
                body(self.blocks[b].clone());
            }
            return;
        }
        let shares = self.shares(threads);
        let done: Vec<AtomicBool> = self.order.iter().map(|_| AtomicBool::new(false)).collect();
        rayon::broadcast(|ctx| {
            let t = ctx.index();
            for colour in shares.chunks(threads) {
                // A colour is left once all its blocks are taken, so every block waited for
                // below has been taken by a thread that is working on it.
                while let Some(k) =
                    colour[t].take_front().or_else(|| (1..threads).find_map(|d| colour[(t + d) % threads].take_back()))
                {
                    for &before in &self.after[self.after_offsets[k] as usize..self.after_offsets[k + 1] as usize] {
                        wait_for(&done[before as usize]);
                    }
                    body(self.blocks[self.order[k]].clone());
                    done[k].store(true, Ordering::Release);
                }
            }
        });
    }

    /// The shares of `threads` threads in every colour, colour by colour: thread t takes the
    /// blocks whose middle particle falls in the t-th 1/T of the colour's particles. (Not the
    /// first particle: with blocks of nearly equal size, one particle more or less in the
    /// blocks before would then move a whole block to the other thread.)
    pub(super) fn shares(&self, threads: usize) -> Vec<Share> {
        let mut shares = Vec::with_capacity((self.colour_starts.len() - 1) * threads);
        for w in self.colour_starts.windows(2) {
            let places = w[0]..w[1];
            let len = |k: usize| self.blocks[self.order[k]].len();
            let total: usize = places.clone().map(len).sum::<usize>().max(1);
            let mut owner = Vec::with_capacity(places.len());
            let mut before = 0;
            for k in places.clone() {
                owner.push(((before + len(k) / 2) * threads / total).min(threads - 1));
                before += len(k);
            }
            for t in 0..threads {
                let from = w[0] + owner.partition_point(|&o| o < t);
                let to = w[0] + owner.partition_point(|&o| o <= t);
                shares.push(Share::new(from..to));
            }
        }
        shares
    }
}

/// A thread's share of a colour: places [front, back) in the schedule, in one word so that
/// its owner (from the front) and other threads (from the back) take blocks with one
/// compare-and-swap. One cache line each, so that a thread taking from its own share does not
/// take the line of another's from that thread's core.
#[repr(align(64))]
pub(super) struct Share(pub(super) AtomicU64);

impl Share {
    fn new(places: Range<usize>) -> Self {
        Self(AtomicU64::new(((places.start as u64) << 32) | places.end as u64))
    }

    fn take_front(&self) -> Option<usize> {
        self.take(|front, back| (front, (front + 1, back)))
    }

    fn take_back(&self) -> Option<usize> {
        self.take(|front, back| (back - 1, (front, back - 1)))
    }

    /// Takes a place as `step(front, back)` says (the place and the new range), if any is left.
    fn take(&self, step: impl Fn(u64, u64) -> (u64, (u64, u64))) -> Option<usize> {
        let mut word = self.0.load(Ordering::Relaxed);
        loop {
            let (front, back) = (word >> 32, word & u64::from(u32::MAX));
            if front >= back {
                return None;
            }
            let (place, (front, back)) = step(front, back);
            match self.0.compare_exchange_weak(word, (front << 32) | back, Ordering::Relaxed, Ordering::Relaxed) {
                Ok(_) => return Some(place as usize),
                Err(now) => word = now,
            }
        }
    }
}

/// Waits until `flag` is set (with release ordering, so what was written before it is seen):
/// spinning briefly, since blocks are short and there is one thread per core, then yielding.
fn wait_for(flag: &AtomicBool) {
    let mut spins = 0u32;
    while !flag.load(Ordering::Acquire) {
        if spins < 10_000 {
            std::hint::spin_loop();
            spins += 1;
        } else {
            std::thread::yield_now();
        }
    }
}
