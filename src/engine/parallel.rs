//! Two halves of one evaluation side by side: on two threads when the caller runs inside a
//! rayon pool of more than one (`--threads 2`), one after the other otherwise (a library
//! caller outside any pool never waits on rayon's global pool).
//!
//! The halves are fixed by the model, not by the thread count: each writes its own
//! buffers and the caller combines them in a fixed order, so a run gives the same bits on
//! one thread as on two.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// `(a(), b())`, possibly at the same time.
pub fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA + Send,
    B: FnOnce() -> RB + Send,
    RA: Send,
    RB: Send,
{
    if rayon::current_thread_index().is_some() && rayon::current_num_threads() > 1 {
        rayon::join(a, b)
    } else {
        (a(), b())
    }
}

/// Runs `f` inside a rayon pool of `threads` threads (at least 1): [`join`]'s halves run
/// side by side from 2 on, and rayon's other work inside `f` (a modal analysis's inverse
/// iterations) uses the same threads.
///
/// The pool's other threads wait actively while `f` runs: a rayon worker left idle goes
/// to sleep within tens of microseconds, about the time between two evaluations, and was
/// then woken too late to take its half, which the first thread ran itself. The waits
/// start from `f`'s thread, on every thread but that one: started before `install`, a
/// waiting thread could take `f` itself (it runs the pool's jobs as they come) and leave
/// the other to sleep: of the 181 000 halves of the full tank's 5 s ride the first thread
/// then ran 15 400 and 17 600 itself (2 runs of 4), against 440–4 900 in the others and
/// with the waits started here.
pub fn with_threads<R: Send>(
    threads: usize,
    f: impl FnOnce() -> R + Send,
) -> Result<R, rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("trackdyn-{i}"))
        .build()?;
    Ok(pool.install(|| {
        let runner = rayon::current_thread_index();
        let done = Arc::new(AtomicBool::new(false));
        let waiting = Arc::clone(&done);
        rayon::spawn_broadcast(move |ctx| {
            if Some(ctx.index()) != runner {
                wait_actively(&waiting);
            }
        });
        // Ends the waits however `f` ends (a panic included).
        struct Done(Arc<AtomicBool>);
        impl Drop for Done {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Release);
            }
        }
        let _done = Done(done);
        f()
    }))
}

/// Runs the pool's jobs as they come until `done`; yields the core now and then to
/// threads outside the pool (the log's writer).
fn wait_actively(done: &AtomicBool) {
    let mut idle = 0u32;
    while !done.load(Ordering::Acquire) {
        if rayon::yield_now() == Some(rayon::Yield::Executed) {
            idle = 0;
        } else {
            idle += 1;
            if idle.is_multiple_of(64) {
                std::thread::yield_now();
            } else {
                std::hint::spin_loop();
            }
        }
    }
}
