//! The step's second thread: one helper kept warm between the two-part phases of a step (the
//! flesh narrow phase and its pushes), so that handing it a part costs an atomic store, not a
//! wake-up. Through rayon's pool each hand-over woke a sleeping worker: on this 2-core VM the
//! ten-brick pile ran slower on two threads than on one (2.7 against 3.3 times real time,
//! 485 µs of CPU a step against 360: the caller waited for the worker to wake).
//!
//! The helper spins while work is likely to come (`SPIN`), then parks until the next part; it
//! runs each part to the end, and the caller waits for it before it returns, so the part may
//! borrow from the caller's stack. What runs where is fixed (part 1 on the helper), so the
//! bits do not depend on it.

use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long the helper spins for the next part before it parks: longer than a step's serial
/// work between two parts (about 0.1–0.3 ms in a contact-rich scene), so that within a run it
/// stays awake, and short enough that an idle node does not keep a core busy.
const SPIN: Duration = Duration::from_micros(500);

/// A part handed over: a pointer to the caller's `&mut dyn FnMut()`, valid until `done`
/// reaches the part's number.
type Part<'a> = &'a mut (dyn FnMut() + Send + 'a);

struct Shared {
    /// Parts handed over, and parts finished (the helper sets it to `posted` when done).
    posted: AtomicU64,
    done: AtomicU64,
    part: AtomicPtr<Part<'static>>,
    /// The helper is parked (or about to be): the caller unparks it.
    parked: AtomicBool,
    /// The part panicked (the caller panics in turn, not waits forever).
    panicked: AtomicBool,
    quit: AtomicBool,
}

/// The helper thread (started on first use, stopped with its owner).
pub(super) struct Helper {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Helper {
    pub fn new() -> std::io::Result<Helper> {
        let shared = Arc::new(Shared {
            posted: AtomicU64::new(0),
            done: AtomicU64::new(0),
            part: AtomicPtr::new(std::ptr::null_mut()),
            parked: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
            quit: AtomicBool::new(false),
        });
        let s = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("soft_skin-step".into())
            .spawn(move || serve(&s))?;
        Ok(Helper {
            shared,
            thread: Some(thread),
        })
    }

    /// `second` on the helper while the calling thread runs `first`; returns when both are
    /// done. A panic in `second` is raised here.
    pub fn both(&self, first: impl FnOnce(), mut second: impl FnMut() + Send) {
        let s = &self.shared;
        let mut part: Part = &mut second;
        // SAFETY: the helper only calls the part before it stores `done` = this number, and
        // this function does not return (nor unwind: `first` runs inside catch_unwind) before
        // it has seen that store, so the part and what it borrows outlive every use.
        let ptr = &mut part as *mut Part as *mut Part<'static>;
        s.part.store(ptr, Ordering::Release);
        let n = s.posted.fetch_add(1, Ordering::SeqCst) + 1;
        if s.parked.load(Ordering::SeqCst) {
            if let Some(t) = &self.thread {
                t.thread().unpark();
            }
        }
        let first = std::panic::catch_unwind(std::panic::AssertUnwindSafe(first));
        while s.done.load(Ordering::Acquire) < n {
            std::hint::spin_loop();
        }
        s.part.store(std::ptr::null_mut(), Ordering::Relaxed);
        if let Err(e) = first {
            std::panic::resume_unwind(e);
        }
        if s.panicked.swap(false, Ordering::SeqCst) {
            panic!("the step's helper thread panicked in its part");
        }
    }
}

impl Drop for Helper {
    fn drop(&mut self) {
        self.shared.quit.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

/// The helper's loop: run each part handed over, spin `SPIN` for the next, then park.
fn serve(s: &Shared) {
    let mut seen = 0u64;
    let mut idle_since = Instant::now();
    loop {
        let n = s.posted.load(Ordering::Acquire);
        if n != seen {
            let ptr = s.part.load(Ordering::Acquire);
            // SAFETY: see `Helper::both`: the pointer is valid until `done` reaches `n`.
            let part = unsafe { &mut *ptr };
            if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (*part)())).is_err() {
                s.panicked.store(true, Ordering::SeqCst);
            }
            seen = n;
            s.done.store(n, Ordering::Release);
            idle_since = Instant::now();
            continue;
        }
        if s.quit.load(Ordering::SeqCst) {
            return;
        }
        if idle_since.elapsed() < SPIN {
            std::hint::spin_loop();
            continue;
        }
        // Parked only if nothing was posted after `parked` was set (the caller checks
        // `parked` after posting: one of the two sees the other).
        s.parked.store(true, Ordering::SeqCst);
        if s.posted.load(Ordering::SeqCst) == seen && !s.quit.load(Ordering::SeqCst) {
            std::thread::park();
        }
        s.parked.store(false, Ordering::SeqCst);
        idle_since = Instant::now();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_parts_run_once_each_and_borrow_from_the_caller() {
        let h = Helper::new().unwrap();
        let mut a = vec![0u64; 4];
        let mut b = vec![0u64; 4];
        for round in 1..=1000u64 {
            h.both(|| a[0] += round, || b[0] += 2 * round);
            if round % 100 == 0 {
                // Idle long enough for the helper to park, then wake it again.
                std::thread::sleep(SPIN * 3);
            }
        }
        assert_eq!(a[0], 500_500);
        assert_eq!(b[0], 1_001_000);
    }

    #[test]
    fn a_panic_in_the_helpers_part_reaches_the_caller() {
        let h = Helper::new().unwrap();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            h.both(|| {}, || panic!("part"));
        }));
        assert!(r.is_err());
        // And the helper still serves.
        let mut x = 0;
        h.both(|| {}, || x += 1);
        assert_eq!(x, 1);
    }
}
