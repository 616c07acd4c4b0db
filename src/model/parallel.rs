//! Parallel helpers with a fixed assignment of work to threads: each thread of the rayon pool
//! owns the same contiguous share of the particles in every pass ([`par_shares`], and the
//! blocks of [`NeighbourList::par_blocks`](super::NeighbourList::par_blocks)), so per-particle
//! arrays stay in one core's cache; [`Scatter`] gives the passes their disjoint writes.

use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs `body` on thread t's share [t·n/T, (t+1)·n/T) of 0..n, for every thread t of the
/// current rayon pool (T threads).
pub fn par_shares(n: usize, body: impl Fn(Range<usize>) + Sync) {
    let threads = rayon::current_num_threads();
    if threads == 1 {
        body(0..n);
        return;
    }
    rayon::broadcast(|ctx| {
        let t = ctx.index();
        body(n * t / threads..n * (t + 1) / threads);
    });
}

/// A slice that the blocks of one colour write to concurrently. Sound because a block writes
/// only to its own particles and their listed neighbours, and no two blocks of one colour
/// share any of those.
pub struct Scatter<'a, T> {
    ptr: *mut T,
    len: usize,
    _slice: PhantomData<&'a mut [T]>,
}

// SAFETY: see the type's doc: concurrent blocks touch disjoint elements.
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
    /// Only from inside a `par_blocks` body, for a particle of the block or one of its listed
    /// neighbours, and with no other reference to that element alive.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn at(&self, i: usize) -> &mut T {
        debug_assert!(i < self.len);
        unsafe { &mut *self.ptr.add(i) }
    }
}

/// A barrier for the threads of one `par_blocks` call: they spin briefly (colour passes are
/// short and there is one thread per core), then yield.
pub struct SpinBarrier {
    threads: usize,
    arrived: AtomicUsize,
    generation: AtomicUsize,
}

impl SpinBarrier {
    pub fn new(threads: usize) -> Self {
        Self { threads, arrived: AtomicUsize::new(0), generation: AtomicUsize::new(0) }
    }

    pub fn wait(&self) {
        let generation = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.threads {
            self.arrived.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
            return;
        }
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == generation {
            if spins < 10_000 {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
    }
}
