//! Shared write access to per-particle arrays from the blocks of
//! [`NeighbourList::par_blocks`](super::NeighbourList::par_blocks).

use std::marker::PhantomData;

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
        Self {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            _slice: PhantomData,
        }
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
