//! Progress bars on stderr (indicatif) for settles, runs and sweeps: simulated time of the
//! phase, real-time factor, elapsed time and ETA. Hidden with `--quiet` and when stderr is
//! not a terminal (indicatif draws only to an attended terminal).

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;
use trackdyn::scenario::progress::Progress;
use trackdyn::scenario::sweep::{Case, CaseOutcome, Observer};

fn target(quiet: bool) -> ProgressDrawTarget {
    if quiet {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    }
}

/// A bar named `prefix`.
pub(super) fn bar(quiet: bool, prefix: &str) -> ProgressBar {
    let style = ProgressStyle::with_template(
        "{prefix:>14} [{elapsed_precise}] {wide_bar} {msg} (ETA {eta})",
    )
    .expect("a valid template");
    ProgressBar::with_draw_target(Some(1), target(quiet))
        .with_style(style)
        .with_prefix(prefix.to_string())
}

/// The sink that moves `bar`: per phase, its simulated seconds and real-time factor.
pub(super) fn sink(bar: ProgressBar) -> impl Fn(Progress) + 'static {
    let phase = RefCell::new((String::new(), Instant::now()));
    move |p: Progress| {
        let mut current = phase.borrow_mut();
        if current.0 != p.phase {
            *current = (p.phase.to_string(), Instant::now());
            bar.reset_eta();
        }
        let wall = current.1.elapsed().as_secs_f64();
        bar.set_length((p.end_s * 1e3).max(1.0) as u64);
        bar.set_position((p.t_s * 1e3) as u64);
        bar.set_message(format!(
            "{} {:.2}/{:.2} s, real-time factor {:.2}",
            p.phase,
            p.t_s,
            p.end_s,
            if wall > 0.0 { p.t_s / wall } else { 0.0 }
        ));
    }
}

/// Runs `body` with a bar for its time loops, cleared at the end.
pub(super) fn with_bar<R>(quiet: bool, prefix: &str, body: impl FnOnce() -> R) -> R {
    let bar = bar(quiet, prefix);
    let result = trackdyn::scenario::progress::with_sink(sink(bar.clone()), body);
    bar.finish_and_clear();
    result
}

/// A sweep's bars: one per running case, and a line per case as it ends.
pub(super) struct SweepBars {
    multi: MultiProgress,
    quiet: bool,
    running: Mutex<BTreeMap<usize, ProgressBar>>,
    done: Mutex<usize>,
}

impl SweepBars {
    pub(super) fn new(quiet: bool) -> Self {
        Self {
            multi: MultiProgress::with_draw_target(target(quiet)),
            quiet,
            running: Mutex::new(BTreeMap::new()),
            done: Mutex::new(0),
        }
    }
}

impl Observer for SweepBars {
    fn started(&self, case: &Case) -> Box<dyn Fn(Progress)> {
        let bar = self.multi.add(bar(self.quiet, &case.name));
        self.running
            .lock()
            .expect("not poisoned")
            .insert(case.index, bar.clone());
        Box::new(sink(bar))
    }

    fn finished(&self, c: &CaseOutcome, total: usize) {
        if let Some(bar) = self
            .running
            .lock()
            .expect("not poisoned")
            .remove(&c.case.index)
        {
            bar.finish_and_clear();
            self.multi.remove(&bar);
        }
        let k = {
            let mut done = self.done.lock().expect("not poisoned");
            *done += 1;
            *done
        };
        let line = format!(
            "[{k}/{total}] {}: {:?} in {:.1} s wall (real-time factor {:.3})",
            c.case.name, c.status, c.wall_s, c.real_time_factor
        );
        if self.quiet {
        } else if self.multi.is_hidden() {
            eprintln!("{line}");
        } else {
            let _ = self.multi.println(line);
        }
    }
}
