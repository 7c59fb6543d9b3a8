//! The two-thread machinery: a spinning barrier and a raw shared slice.
//!
//! The stepping loop keeps its worker threads alive for a whole segment of
//! steps (between two neighbour-list rebuilds) inside one
//! `std::thread::scope`, and separates its passes with [`SpinBarrier`]. Within
//! a pass each thread writes only its own chunk of an array and reads others
//! only in a later pass; [`Shared`] is the raw view that lets the passes do so.
//! Results never depend on the number of threads, because every quantity is
//! computed by one thread in a fixed order (see `sim/step.rs`).

use std::sync::atomic::{AtomicUsize, Ordering};

/// A sense-counting barrier that spins briefly, then yields.
pub(crate) struct SpinBarrier {
    n: usize,
    count: AtomicUsize,
    generation: AtomicUsize,
}

impl SpinBarrier {
    pub(crate) fn new(n: usize) -> Self {
        SpinBarrier { n, count: AtomicUsize::new(0), generation: AtomicUsize::new(0) }
    }

    /// Blocks until all `n` threads have called `wait` for this generation.
    pub(crate) fn wait(&self) {
        if self.n == 1 {
            return;
        }
        let gen = self.generation.load(Ordering::Acquire);
        if self.count.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.count.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
        } else {
            let mut spins = 0u32;
            while self.generation.load(Ordering::Acquire) == gen {
                if spins < 4_000 {
                    std::hint::spin_loop();
                    spins += 1;
                } else {
                    std::thread::yield_now();
                }
            }
        }
    }
}

/// A raw view of a slice shared by the threads of one segment.
///
/// Safety contract: the backing storage is not reallocated while a `Shared`
/// exists, and no element is written by one thread while another reads or
/// writes it within the same pass (passes are separated by barriers).
pub(crate) struct Shared<T> {
    ptr: *mut T,
    len: usize,
}

unsafe impl<T: Send> Send for Shared<T> {}
unsafe impl<T: Send> Sync for Shared<T> {}

impl<T> Shared<T> {
    pub(crate) fn new(v: &mut [T]) -> Self {
        Shared { ptr: v.as_mut_ptr(), len: v.len() }
    }

    /// The whole slice, read-only.
    ///
    /// # Safety
    /// No thread may write any element during the pass that reads it.
    #[inline]
    pub(crate) unsafe fn all(&self) -> &[T] {
        unsafe { std::slice::from_raw_parts(self.ptr, self.len) }
    }

    /// A mutable chunk.
    ///
    /// # Safety
    /// Chunks handed to different threads in one pass must not overlap, and no
    /// thread may read the chunk during that pass.
    #[inline]
    #[allow(clippy::mut_from_ref)]
    pub(crate) unsafe fn chunk_mut(&self, r: std::ops::Range<usize>) -> &mut [T] {
        assert!(r.start <= r.end && r.end <= self.len);
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.end - r.start) }
    }
}

/// Splits `0..n` into `parts` nearly equal contiguous ranges; range `k` of them.
pub(crate) fn chunk(n: usize, parts: usize, k: usize) -> std::ops::Range<usize> {
    let base = n / parts;
    let rem = n % parts;
    let start = k * base + k.min(rem);
    let len = base + usize::from(k < rem);
    start..start + len
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_cover_range() {
        for n in [0, 1, 7, 100] {
            for parts in 1..4 {
                let mut next = 0;
                for k in 0..parts {
                    let r = chunk(n, parts, k);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, n);
            }
        }
    }

    #[test]
    fn barrier_synchronises() {
        let b = SpinBarrier::new(2);
        let c = AtomicUsize::new(0);
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| {
                    for round in 0..1000 {
                        c.fetch_add(1, Ordering::SeqCst);
                        b.wait();
                        assert_eq!(c.load(Ordering::SeqCst), 2 * (round + 1));
                        b.wait();
                    }
                });
            }
        });
    }
}
