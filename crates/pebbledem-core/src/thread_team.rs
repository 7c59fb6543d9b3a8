//! The thread team: the worker threads of a segment of steps, the work
//! tickets they claim and the raw shared slice they write through.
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

/// Work claimed ticket by ticket, phase after phase: the stepping loop's
/// replacement for a barrier between passes.
///
/// A step is two phases (the pair pass, then the motion pass), each a fixed
/// list of tickets (chunks of pairs or particles, plus one serial ticket).
/// Each thread has a lane, a contiguous share of the phase's tickets (as a
/// static split would give it, so it works through neighbouring memory), and
/// claims them one by one; a thread whose lane is empty takes tickets from
/// the others' lanes. A lane is one word, `phase << 32 | next ticket`,
/// claimed by compare-and-swap, so a ticket always comes with the phase it
/// belongs to. A thread adds the count of tickets it completed to the
/// phase's total once, when it finds nothing left to claim; the thread whose
/// count completes the total opens the next phase. Nothing waits for a
/// thread to arrive: if the scheduler takes one away (another process on its
/// core), the others take its lane, and only a ticket already in hand is
/// waited for. A thread with nothing to claim spins briefly, yields, then
/// parks until the next phase opens. Which thread computes a ticket never
/// changes what it computes: results do not depend on the thread count or
/// the timing.
pub(crate) struct Tickets {
    phase: AtomicU64,
    lanes: Vec<Lane>,
    done: AtomicUsize,
    parked: AtomicUsize,
    threads: OnceLock<Vec<Thread>>,
}

/// One thread's share of a phase, alone on its cache line.
#[repr(align(128))]
struct Lane(AtomicU64);

impl Tickets {
    /// `lanes` threads; phase 0 open with `size` tickets.
    pub(crate) fn new(lanes: usize, size: usize) -> Self {
        let t = Tickets {
            phase: AtomicU64::new(0),
            lanes: (0..lanes.max(1)).map(|_| Lane(AtomicU64::new(0))).collect(),
            done: AtomicUsize::new(0),
            parked: AtomicUsize::new(0),
            threads: OnceLock::new(),
        };
        t.reset_lanes(0, size);
        t
    }

    /// The threads to wake when a phase opens (set once they exist).
    fn register(&self, threads: Vec<Thread>) {
        let _ = self.threads.set(threads);
    }

    /// Runs `work(lane)` on one thread per lane inside one scope (lane 0 on
    /// the calling thread), every thread registered to be woken by
    /// [`Tickets::open`].
    pub(crate) fn run_lanes(&self, work: impl Fn(usize) + Sync + Send + Copy) {
        std::thread::scope(|s| {
            let hs: Vec<_> = (1..self.lanes.len()).map(|k| s.spawn(move || work(k))).collect();
            let mut ts: Vec<Thread> = hs.iter().map(|h| h.thread().clone()).collect();
            ts.push(std::thread::current());
            self.register(ts);
            work(0);
        });
    }

    /// The open phase.
    #[inline]
    pub(crate) fn phase(&self) -> u32 {
        self.phase.load(Ordering::Acquire) as u32
    }

    fn reset_lanes(&self, phase: u32, size: usize) {
        for (u, l) in self.lanes.iter().enumerate() {
            let start = chunk(size, self.lanes.len(), u).start as u64;
            l.0.store((u64::from(phase) << 32) | start, Ordering::Relaxed);
        }
    }

    /// The next ticket of `phase` (`size` tickets) for the thread of `lane`:
    /// from its own lane, else from another's; None when every ticket of the
    /// phase is taken (or the phase is over).
    #[inline]
    pub(crate) fn next(&self, lane: usize, phase: u32, size: usize) -> Option<usize> {
        let n = self.lanes.len();
        (0..n).find_map(|k| self.take((lane + k) % n, phase, size))
    }

    #[inline]
    fn take(&self, u: usize, phase: u32, size: usize) -> Option<usize> {
        let end = chunk(size, self.lanes.len(), u).end;
        let l = &self.lanes[u].0;
        let mut w = l.load(Ordering::Acquire);
        loop {
            let i = w as u32 as usize;
            if (w >> 32) as u32 != phase || i >= end {
                return None;
            }
            match l.compare_exchange_weak(w, w + 1, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => return Some(i),
                Err(x) => w = x,
            }
        }
    }

    /// Adds the `count` tickets a thread completed to the phase's total
    /// (`size`, at least 1); true for the thread that completes it, which must
    /// then [`Tickets::open`] the next phase.
    ///
    /// Only a thread that completed tickets can complete the phase: one with
    /// none to add could otherwise read the finished total in the moment
    /// between the completing thread's add and its reset of the total, and
    /// open the next phase a second time (the phase's tickets then ran twice,
    /// the total overshot and every thread waited for good).
    #[inline]
    pub(crate) fn complete(&self, count: usize, size: usize) -> bool {
        if count == 0 {
            return false;
        }
        if self.done.fetch_add(count, Ordering::AcqRel) + count == size {
            self.done.store(0, Ordering::Relaxed);
            true
        } else {
            false
        }
    }

    /// Opens `phase` with `size` tickets (or [`STOP`]) and wakes parked threads.
    pub(crate) fn open(&self, phase: u32, size: usize) {
        self.reset_lanes(phase, size);
        // SeqCst store and load, as the waiter's count and check (Dekker):
        // one of the two sees the other.
        self.phase.store(u64::from(phase), Ordering::SeqCst);
        if self.parked.load(Ordering::SeqCst) > 0 {
            if let Some(ts) = self.threads.get() {
                for t in ts {
                    t.unpark();
                }
            }
        }
    }

    /// Waits until a phase other than `phase` is open; true when it had to
    /// park (the wait outlasted the spinning: a sign that the thread holding
    /// the last ticket was taken off its core).
    pub(crate) fn wait_past(&self, phase: u32) -> bool {
        let open = || self.phase() != phase;
        for _ in 0..4_000 {
            if open() {
                return false;
            }
            std::hint::spin_loop();
        }
        for _ in 0..16 {
            if open() {
                return false;
            }
            std::thread::yield_now();
        }
        self.park_until(|ph| ph != phase);
        true
    }

    /// Parks until `done(open phase)` (woken by [`Tickets::open`]).
    fn park_until(&self, done: impl Fn(u32) -> bool) {
        let open = |order| done(self.phase.load(order) as u32);
        while !open(Ordering::Acquire) {
            // Registered before the last check: an open after it sees the
            // count and unparks (park's token keeps an early unpark).
            self.parked.fetch_add(1, Ordering::SeqCst);
            if !open(Ordering::SeqCst) {
                std::thread::park_timeout(std::time::Duration::from_millis(1));
            }
            self.parked.fetch_sub(1, Ordering::SeqCst);
        }
    }

    /// Leaves the segment's work to the other threads while more than one
    /// of `active` is working: returns false (keep working) for the last
    /// active thread. A thread that has left waits for [`STOP`]; its lane
    /// goes to the others.
    pub(crate) fn retire(&self, active: &AtomicUsize) -> bool {
        let mut n = active.load(Ordering::Acquire);
        while n > 1 {
            match active.compare_exchange(n, n - 1, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => {
                    self.park_until(|ph| ph == STOP);
                    return true;
                }
                Err(m) => n = m,
            }
        }
        false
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

/// `s[k]` without a bounds check, for the hot loops that test their
/// indices once per group or per segment instead of at every read.
///
/// # Safety
/// `k < s.len()`.
#[inline(always)]
pub(crate) unsafe fn at<T>(s: &[T], k: usize) -> &T {
    debug_assert!(k < s.len());
    // SAFETY: the caller's promise.
    unsafe { s.get_unchecked(k) }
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
        let t = Tickets::new(3, 7);
        let hits: Vec<AtomicUsize> = (0..200 * 7).map(|_| AtomicUsize::new(0)).collect();
        let finished = AtomicUsize::new(0);
        let work = |lane: usize| loop {
            let phase = t.phase();
            if phase == STOP {
                return;
            }
            let mut count = 0;
            while let Some(k) = t.next(lane, phase, 7) {
                let f = finished.load(Ordering::SeqCst);
                assert!(
                    f >= phase as usize * 7 && f < (phase as usize + 1) * 7,
                    "phase {phase} opened with {f} tickets done"
                );
                hits[phase as usize * 7 + k].fetch_add(1, Ordering::SeqCst);
                finished.fetch_add(1, Ordering::SeqCst);
                count += 1;
            }
            if t.complete(count, 7) {
                t.open(if phase + 1 == 200 { STOP } else { phase + 1 }, 7);
            } else {
                t.wait_past(phase);
            }
        };
        t.run_lanes(work);
        assert!(hits.iter().all(|h| h.load(Ordering::SeqCst) == 1));
    }

    #[test]
    fn a_thread_with_no_tickets_done_never_completes_a_phase() {
        // The window of the race below, set up by hand: the completing
        // thread has added its count (the total is the phase's size) and not
        // yet reset it; a thread that completed nothing must not see its add
        // as the completing one.
        let t = Tickets::new(2, 3);
        t.done.store(3, Ordering::SeqCst);
        assert!(!t.complete(0, 3));
        t.done.store(0, Ordering::SeqCst);
        assert!(!t.complete(2, 3));
        assert!(t.complete(1, 3), "the add that makes the total completes the phase");
        assert_eq!(t.done.load(Ordering::SeqCst), 0, "and resets the total");
    }

    #[test]
    fn a_phase_is_completed_by_one_thread_only() {
        // Four threads on (at most) two cores, phases of one ticket: most
        // threads complete zero tickets, and one preempted between its
        // completing add and the reset of the total must not let a thread
        // with nothing done complete the phase a second time (which opened
        // the next phase twice and hung a two-thread run in CI). Timing-
        // dependent (on an idle machine the old rule failed it in 0.07 s);
        // the test above is the deterministic one.
        const PHASES: u32 = 100_000;
        let t = Tickets::new(4, 1);
        let opened = AtomicUsize::new(0);
        let twice = AtomicUsize::new(0);
        let work = |lane: usize| loop {
            let phase = t.phase();
            if phase == STOP {
                return;
            }
            let count = usize::from(t.next(lane, phase, 1).is_some());
            if t.complete(count, 1) {
                if opened.fetch_add(1, Ordering::SeqCst) != phase as usize {
                    twice.fetch_add(1, Ordering::SeqCst);
                    t.open(STOP, 0);
                    return;
                }
                t.open(if phase + 1 == PHASES { STOP } else { phase + 1 }, 1);
            } else {
                t.wait_past(phase);
            }
        };
        t.run_lanes(work);
        assert_eq!(twice.load(Ordering::SeqCst), 0, "a phase was completed twice");
        assert_eq!(opened.load(Ordering::SeqCst), PHASES as usize);
    }
}
