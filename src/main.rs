//! The `trackdyn` command line: parses arguments and calls the library.
//! Exit codes: 0 success, 1 the simulation failed (or a damaged log was read only up to its
//! damage), 2 bad input or usage.

mod cli;

use std::process::ExitCode;
use trackdyn::output::log_stream::Damaged;

fn main() -> ExitCode {
    return_large_blocks_when_freed();
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        // The reader closed stdout (`| head`): it has what it wanted.
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            ExitCode::SUCCESS
        }
        // A damaged log read up to its damage: the output is there, but not all of it.
        Err(e) if e.downcast_ref::<Damaged>().is_some_and(|d| !d.strict) => {
            eprintln!("warning: {e:#}");
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::from(if bad_input(&e) { 2 } else { 1 })
        }
    }
}

/// The error and its causes, each cause once: most errors name their cause in their own
/// message already (`cannot read X: No such file`), and `{:#}` would repeat it.
fn message(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text = format!("{text}: {cause}");
        }
    }
    text
}

/// Unreadable files, bad fields, logs that lack what was asked for (or are damaged, with
/// `--strict`) and sweep folders that do not make one sweep are input errors (exit 2),
/// whatever error wraps them (the wrappers are transparent: their inner error is not a
/// `source` to walk to).
fn bad_input(e: &anyhow::Error) -> bool {
    use trackdyn::input::InputError;
    use trackdyn::output::lock::LockError;
    use trackdyn::output::log_read::LogReadError;
    use trackdyn::output::log_stream::StreamError;
    use trackdyn::output::ride_report::RideReportError;
    use trackdyn::output::sweep_report::SweepReportError;
    use trackdyn::scenario::bench::BenchError;
    use trackdyn::scenario::runner::RunError;
    use trackdyn::scenario::sweep::SweepError;
    let run = |r: &RunError| {
        matches!(
            r,
            RunError::Input(_) | RunError::Checkpoint(_) | RunError::Resume { .. }
        )
    };
    e.downcast_ref::<InputError>().is_some()
        || e.downcast_ref::<LockError>()
            .is_some_and(|l| matches!(l, LockError::Held { .. }))
        || e.downcast_ref::<LogReadError>().is_some()
        || e.downcast_ref::<StreamError>().is_some()
        || e.downcast_ref::<Damaged>().is_some_and(|d| d.strict)
        || e.downcast_ref::<RideReportError>().is_some()
        || e.downcast_ref::<SweepReportError>().is_some_and(|e| {
            matches!(
                e,
                SweepReportError::Read { .. } | SweepReportError::Mismatch(_)
            )
        })
        || e.downcast_ref::<RunError>().is_some_and(run)
        || e.downcast_ref::<BenchError>().is_some_and(|b| match b {
            BenchError::Input(_) | BenchError::RideDuration(_) => true,
            BenchError::Run(r) => run(r),
            _ => false,
        })
        || e.downcast_ref::<SweepError>().is_some_and(|s| match s {
            SweepError::Input(_) => true,
            SweepError::Run(r) => run(r),
            SweepError::Write { .. } => false,
        })
}

/// glibc raises its mmap threshold to the size of each large block freed (up to 32 MB)
/// and from then on serves blocks below it from its heaps, which keep what they free:
/// after the full tank's first modal analysis (its 8.6 MB halves and 17 MB workspaces)
/// the process held about 20 MB more for the rest of the ride, and `ride_iso_e_full`
/// peaked at 120 MB in its second analysis instead of 98 MB. A fixed threshold (glibc's
/// own starting value, 128 KiB) gives every large block back to the system when it is
/// freed. The step allocates nothing, so a ride's speed is unchanged; what it costs is
/// the page faults of fresh blocks: the full tank's eigen-solution 0.58 → 0.63 s
/// (`trackdyn bench`, medians).
fn return_large_blocks_when_freed() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        use std::ffi::c_int;
        const M_MMAP_THRESHOLD: c_int = -3;
        unsafe extern "C" {
            fn mallopt(param: c_int, value: c_int) -> c_int;
        }
        // SAFETY: mallopt only sets a parameter of glibc's allocator, before any thread starts.
        unsafe { mallopt(M_MMAP_THRESHOLD, 128 * 1024) };
    }
}
