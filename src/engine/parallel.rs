//! Two halves of one evaluation side by side: on two threads when the caller runs inside a
//! rayon pool of more than one (`--threads 2`), one after the other otherwise (a library
//! caller outside any pool never waits on rayon's global pool).
//!
//! The halves are fixed by the model, not by the thread count: each writes its own
//! buffers and the caller combines them in a fixed order, so a run gives the same bits on
//! one thread as on two.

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
pub fn with_threads<R: Send>(
    threads: usize,
    f: impl FnOnce() -> R + Send,
) -> Result<R, rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("trackdyn-{i}"))
        .build()?;
    Ok(pool.install(f))
}
