//! Progress of long work (settles, runs, the cases of a sweep), for whoever shows it.
//!
//! The time loops call [`report`] at every step; it costs a thread-local read unless a
//! sink is installed on this thread ([`with_sink`]), and then reaches the sink at most
//! ten times per wall second. A sink per thread lets a sweep's cases, one per rayon
//! thread, each drive their own progress line. Nothing computed depends on it.

use std::cell::RefCell;
use std::time::{Duration, Instant};

/// Where a time loop is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress<'a> {
    /// `settle`, `settle dynamics`, `run`, `ride`, ...
    pub phase: &'a str,
    /// Simulated time reached within the phase, and where the phase ends [s].
    pub t_s: f64,
    pub end_s: f64,
}

struct Sink {
    show: Box<dyn Fn(Progress)>,
    next: Instant,
}

const PERIOD: Duration = Duration::from_millis(100);

thread_local! {
    static SINK: RefCell<Option<Sink>> = const { RefCell::new(None) };
}

/// Runs `body` with `show` hearing this thread's progress reports.
pub fn with_sink<R>(show: impl Fn(Progress) + 'static, body: impl FnOnce() -> R) -> R {
    let previous = SINK.with(|s| {
        s.borrow_mut().replace(Sink {
            show: Box::new(show),
            next: Instant::now(),
        })
    });
    let result = body();
    SINK.with(|s| *s.borrow_mut() = previous);
    result
}

/// A time loop's position: `t_s` of `end_s` simulated seconds into `phase`.
pub fn report(phase: &str, t_s: f64, end_s: f64) {
    SINK.with(|s| {
        if let Some(sink) = s.borrow_mut().as_mut() {
            let now = Instant::now();
            if now >= sink.next {
                sink.next = now + PERIOD;
                (sink.show)(Progress { phase, t_s, end_s });
            }
        }
    });
}
