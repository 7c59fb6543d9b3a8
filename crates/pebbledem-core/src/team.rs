//! The two-thread machinery: work tickets and a raw shared slice.
//!
//! The stepping loop keeps its worker threads alive for a whole segment of
//! steps (between two neighbour-list rebuilds) inside one
//! `std::thread::scope`; its passes are phases of [`Tickets`], chunks that
//! whichever thread is free claims. Within a phase each ticket writes only
//! its own chunk of an array and reads others only in a later phase;
//! [`Shared`] is the raw view that lets the tickets do so. Results never
//! depend on the number of threads, because every quantity is computed by
//! one ticket in a fixed order (see `sim/step.rs`).

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::thread::Thread;

/// The phase that ends a segment ([`Tickets::publish`] it to stop every thread).
pub(crate) const STOP: u32 = u32::MAX;

/// Work claimed ticket by ticket, phase after phase, by whichever thread is
/// running: the stepping loop's replacement for a barrier between passes.
///
/// A step is two phases (the pair pass, then the motion pass), each a fixed
/// list of tickets (chunks of pairs or particles, plus one serial ticket).
/// A thread claims the next ticket of the current phase with one atomic
/// add on a word holding `phase << 32 | next ticket`, so a ticket always
/// comes with the phase it belongs to. The thread that completes a phase's
/// last ticket opens the next phase. Nothing waits for a thread: if the
/// scheduler takes one away (another process on its core), the other claims
/// its share, and only a ticket already in hand is waited for. A thread
/// with nothing to claim spins briefly, yields, then parks until the next
/// phase opens. Which thread computes a ticket never changes what it
/// computes: results do not depend on the thread count or the timing.
pub(crate) struct Tickets {
    word: AtomicU64,
    done: AtomicUsize,
    parked: AtomicUsize,
    threads: OnceLock<Vec<Thread>>,
}

impl Tickets {
    /// Opens phase 0.
    pub(crate) fn new() -> Self {
        Tickets {
            word: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            parked: AtomicUsize::new(0),
            threads: OnceLock::new(),
        }
    }

    /// The threads to wake when a phase opens (set once they exist).
    pub(crate) fn register(&self, threads: Vec<Thread>) {
        let _ = self.threads.set(threads);
    }

    /// Claims a ticket: `(phase, ticket)`; the ticket may lie past the
    /// phase's last one (then wait for the next phase).
    #[inline]
    pub(crate) fn claim(&self) -> (u32, u32) {
        let w = self.word.fetch_add(1, Ordering::AcqRel);
        ((w >> 32) as u32, w as u32)
    }

    /// Marks one ticket of the current phase (`size` tickets) done; true for
    /// the thread that completed the last one, which must then
    /// [`Tickets::publish`] the next phase.
    #[inline]
    pub(crate) fn complete(&self, size: usize) -> bool {
        if self.done.fetch_add(1, Ordering::AcqRel) + 1 == size {
            self.done.store(0, Ordering::Relaxed);
            true
        } else {
            false
        }
    }

    /// Opens `phase` (or [`STOP`]) and wakes parked threads.
    pub(crate) fn publish(&self, phase: u32) {
        // SeqCst store and load, as the waiter's count and check (Dekker):
        // one of the two sees the other.
        self.word.store(u64::from(phase) << 32, Ordering::SeqCst);
        if self.parked.load(Ordering::SeqCst) > 0 {
            if let Some(ts) = self.threads.get() {
                for t in ts {
                    t.unpark();
                }
            }
        }
    }

    /// Waits until a phase other than `phase` is open.
    pub(crate) fn wait_past(&self, phase: u32) {
        let open = || (self.word.load(Ordering::Acquire) >> 32) as u32 != phase;
        for _ in 0..4_000 {
            if open() {
                return;
            }
            std::hint::spin_loop();
        }
        for _ in 0..16 {
            if open() {
                return;
            }
            std::thread::yield_now();
        }
        while !open() {
            // Registered before the last check: a publish after it sees the
            // count and unparks (park's token keeps an early unpark).
            self.parked.fetch_add(1, Ordering::SeqCst);
            if (self.word.load(Ordering::SeqCst) >> 32) as u32 == phase {
                std::thread::park_timeout(std::time::Duration::from_millis(1));
            }
            self.parked.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

/// A raw view of a slice shared by the threads of one segment.
///
/// Safety contract: the backing storage is not reallocated while a `Shared`
/// exists, and no element is written by one thread while another reads or
/// writes it within the same pass (passes are separate phases of tickets).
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
    fn tickets_run_every_ticket_of_a_phase_once_before_the_next_opens() {
        // Three threads, 200 phases of 7 tickets: every ticket is done exactly
        // once, and no ticket of phase p + 1 starts before all of phase p are done.
        let t = Tickets::new();
        let hits: Vec<AtomicUsize> = (0..200 * 7).map(|_| AtomicUsize::new(0)).collect();
        let finished = AtomicUsize::new(0);
        let work = || loop {
            let (phase, k) = t.claim();
            if phase == STOP {
                return;
            }
            if k >= 7 {
                t.wait_past(phase);
                continue;
            }
            let f = finished.load(Ordering::SeqCst);
            assert!(
                f >= phase as usize * 7 && f < (phase as usize + 1) * 7,
                "phase {phase} opened with {f} tickets done"
            );
            hits[phase as usize * 7 + k as usize].fetch_add(1, Ordering::SeqCst);
            finished.fetch_add(1, Ordering::SeqCst);
            if t.complete(7) {
                t.publish(if phase + 1 == 200 { STOP } else { phase + 1 });
            }
        };
        std::thread::scope(|s| {
            let hs: Vec<_> = (0..2).map(|_| s.spawn(work)).collect();
            let mut ts: Vec<_> = hs.iter().map(|h| h.thread().clone()).collect();
            ts.push(std::thread::current());
            t.register(ts);
            work();
        });
        assert!(hits.iter().all(|h| h.load(Ordering::SeqCst) == 1));
    }
}
