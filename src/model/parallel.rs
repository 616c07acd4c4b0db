//! Parallel helpers. [`par_shares`] gives each thread of the rayon pool the same contiguous
//! share of the particles in every pass, so per-particle arrays stay in one core's cache;
//! [`Scatter`] gives the passes their disjoint writes; [`Rows`] are compressed-row lists
//! filled in parallel.

use std::marker::PhantomData;
use std::ops::Range;

use super::particles::heap_bytes;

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

/// Rows a task of [`Rows::fill`] fills, and a chunk holds.
const ROWS_PER_CHUNK: usize = 256;

/// The rows of chunk `c` of `rows` rows.
fn chunk_rows(c: usize, rows: usize) -> Range<usize> {
    c * ROWS_PER_CHUNK..((c + 1) * ROWS_PER_CHUNK).min(rows)
}

/// Where row `r` of rows starting at `starts` ends in its chunk's buffer of `len` entries:
/// where the next row starts, or the buffer's end for the chunk's last row.
#[inline(always)]
fn row_end(starts: &[u32], r: usize, len: usize) -> usize {
    if r + 1 == chunk_rows(r / ROWS_PER_CHUNK, starts.len()).end {
        len
    } else {
        starts[r + 1] as usize
    }
}

/// Lists in rows (compressed-row form), filled in parallel: each chunk of [`ROWS_PER_CHUNK`]
/// rows in its own buffer, which the next fill reuses. So a rebuild neither joins the chunks
/// into one array (a serial copy of every entry) nor pages in new memory.
#[derive(Clone, Debug, Default)]
pub struct Rows<T> {
    /// Where each row starts in its chunk's buffer.
    starts: Vec<u32>,
    chunks: Vec<Vec<T>>,
}

impl<T: Copy + Send + Sync> Rows<T> {
    /// Refills the lists with `rows` rows, `fill_row(r, entries)` pushing row r's entries.
    /// Rows are filled in parallel, a chunk to a task.
    pub fn fill(&mut self, rows: usize, fill_row: impl Fn(usize, &mut Vec<T>) + Sync) {
        use rayon::prelude::*;
        self.chunks.resize_with(rows.div_ceil(ROWS_PER_CHUNK), Vec::new);
        self.starts.resize(rows, 0);
        let starts = Scatter::new(&mut self.starts);
        self.chunks.par_iter_mut().enumerate().for_each(|(c, entries)| {
            entries.clear();
            let range = chunk_rows(c, rows);
            // SAFETY: the chunks' rows are disjoint.
            for (r, start) in range.clone().zip(unsafe { starts.slice(range) }) {
                *start = entries.len() as u32;
                fill_row(r, entries);
            }
        });
    }

    /// Row `r`'s entries.
    #[inline(always)]
    pub fn row(&self, r: usize) -> &[T] {
        let entries = &self.chunks[r / ROWS_PER_CHUNK];
        &entries[self.starts[r] as usize..row_end(&self.starts, r, entries.len())]
    }

    /// Runs `body(r, entries)` on every row r and its entries, in parallel, a chunk to a task.
    pub fn par_rows_mut(&mut self, body: impl Fn(usize, &mut [T]) + Sync) {
        use rayon::prelude::*;
        let starts = &self.starts;
        self.chunks.par_iter_mut().enumerate().for_each(|(c, entries)| {
            let len = entries.len();
            let mut rest = entries.as_mut_slice();
            for r in chunk_rows(c, starts.len()) {
                let (row, tail) = rest.split_at_mut(row_end(starts, r, len) - starts[r] as usize);
                body(r, row);
                rest = tail;
            }
        });
    }

    /// Heap bytes of the lists and their buffers.
    pub fn heap_bytes(&self) -> usize {
        heap_bytes(&self.starts) + heap_bytes(&self.chunks) + self.chunks.iter().map(heap_bytes).sum::<usize>()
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
