//! The `trackdyn` command line: parses arguments and calls the library.
//! Exit codes: 0 success, 1 the simulation failed, 2 bad input or usage.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            // Unreadable files, bad fields and logs that lack what was asked for are input errors.
            let bad_input = e.downcast_ref::<trackdyn::input::InputError>().is_some()
                || e.downcast_ref::<trackdyn::output::log_read::LogReadError>()
                    .is_some()
                || e.downcast_ref::<trackdyn::output::ride_report::RideReportError>()
                    .is_some();
            ExitCode::from(if bad_input { 2 } else { 1 })
        }
    }
}
