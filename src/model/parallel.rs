//! Parallel helpers. [`par_shares`] gives each thread of the rayon pool the same contiguous
//! share of the particles in every pass, so per-particle arrays stay in one core's cache;
//! [`Scatter`] gives the passes their disjoint writes; [`par_rows`] builds compressed-row
//! lists in parallel.

use std::marker::PhantomData;
use std::ops::Range;

/// Particles below which a pass runs on the calling thread alone. A parallel pass waits for
/// every thread of the pool to be scheduled, several times a step; a small system's pass is
/// shorter than that wait on a busy machine. A 288-particle creep ran 2.1 s on one thread and
/// 22 s on two, on two cores that were also building (load 7.5); the bench's 32,000 particles
/// gain from every thread.
pub const SERIAL_BELOW: usize = 2048;

/// The threads a pass over `n` particles runs on: one below [`SERIAL_BELOW`], else the current
/// rayon pool's.
pub fn threads_for(n: usize) -> usize {
    if n < SERIAL_BELOW {
        1
    } else {
        rayon::current_num_threads()
    }
}

/// Runs `body` on thread t's share [t·n/T, (t+1)·n/T) of 0..n, for every thread t of the
/// current rayon pool (T threads; one thread below [`SERIAL_BELOW`]).
pub fn par_shares(n: usize, body: impl Fn(Range<usize>) + Sync) {
    let threads = threads_for(n);
    if threads == 1 {
        body(0..n);
        return;
    }
    rayon::broadcast(|ctx| {
        let t = ctx.index();
        body(n * t / threads..n * (t + 1) / threads);
    });
}

/// Fills the compressed-row lists `offsets` and `entries` (cleared first) with `rows` rows,
/// `fill_row(r, entries)` pushing row r's entries. Rows are filled in parallel, `chunk` rows
/// to a task, and joined in row order.
pub fn par_rows<T: Copy + Send>(
    rows: usize,
    chunk: usize,
    offsets: &mut Vec<u32>,
    entries: &mut Vec<T>,
    fill_row: impl Fn(usize, &mut Vec<T>) + Sync,
) {
    use rayon::prelude::*;
    let parts: Vec<(Vec<u32>, Vec<T>)> = (0..rows.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            let (mut ends, mut part) = (Vec::new(), Vec::new());
            for r in c * chunk..((c + 1) * chunk).min(rows) {
                fill_row(r, &mut part);
                ends.push(part.len() as u32);
            }
            (ends, part)
        })
        .collect();
    offsets.clear();
    entries.clear();
    offsets.push(0);
    for (ends, part) in parts {
        let base = entries.len() as u32;
        offsets.extend(ends.iter().map(|e| base + e));
        entries.extend_from_slice(&part);
    }
}

/// A slice that the threads of a parallel pass write to concurrently. Sound because in
/// `par_shares` each thread writes only its own share, and in `par_blocks` a block writes only
/// to its own particles and their listed neighbours, and no two blocks that run at once share
/// any of those.
pub struct Scatter<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: PhantomData<&'a mut [T]>,
}

// SAFETY: see the type's doc: concurrent shares and blocks touch disjoint elements.
unsafe impl<T: Send> Sync for Scatter<'_, T> {}
unsafe impl<T: Send> Send for Scatter<'_, T> {}

impl<'a, T> Scatter<'a, T> {
    pub fn new(slice: &'a mut [T]) -> Self {
        Self { ptr: slice.as_mut_ptr(), len: slice.len(), _slice: PhantomData }
    }

    /// The elements in `range`.
    ///
    /// # Safety
    /// No other reference to any of them may be alive while the slice is.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn slice(&self, range: Range<usize>) -> &mut [T] {
        assert!(range.start <= range.end && range.end <= self.len);
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.len()) }
    }

    /// The element `i`.
    ///
    /// # Safety
    /// Only for an element of the calling thread's `par_shares` share, or from inside a
    /// `par_blocks` body for a particle of the block or one of its listed neighbours; and with
    /// no other reference to that element alive.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn at(&self, i: usize) -> &mut T {
        debug_assert!(i < self.len);
        unsafe { &mut *self.ptr.add(i) }
    }
}
