//! `trackdyn run`: a scenario's settle and manoeuvre, logged; the run statistics on stderr.

use super::*;

pub(super) fn run_scenario(
    path: &Path,
    out: &Path,
    args: &ScenarioArgs,
    resumable: &trackdyn::scenario::runner::Resumable,
) -> Result<()> {
    let quiet = args.quiet;
    let _lock = lock_output(out)?;
    let scenario = load_scenario(path, args)?;
    if !quiet {
        let verb = match &resumable.resume {
            Some(c) => format!("resuming from {}", c.display()),
            None => "running".into(),
        };
        eprintln!(
            "{verb} `{}` → {}",
            scenario.name,
            out.join(format!("{}.mcap", scenario.name)).display()
        );
    }
    let (summary, _) = super::progress::with_bar(quiet, &scenario.name, || {
        trackdyn::scenario::runner::run_resumable(&scenario, out, &STOP, resumable)
    })?;
    if !quiet {
        // The message names the outcome itself ("completed 2.500 s ...", "interrupted at
        // ..."); a failure's does not always.
        let status = serde_json::to_value(summary.status)?;
        let status = status.as_str().unwrap_or_default();
        let outcome = if summary.message.starts_with(status) {
            summary.message.clone()
        } else {
            format!("{status}: {}", summary.message)
        };
        eprintln!(
            "{outcome} — {} steps of {:.3e} s in {:.2} s wall (real-time factor {:.3}, {:.0} steps/s); log {:.1} kB, {:.0} B per simulated s, writer {:.1} % of the wall time",
            summary.steps,
            summary.dt,
            summary.wall_s,
            summary.real_time_factor,
            summary.steps as f64 / summary.wall_s.max(1e-9),
            summary.log.file_bytes as f64 / 1e3,
            summary.log.bytes_per_simulated_s,
            100.0 * summary.log.writer_wall_s / summary.wall_s.max(1e-9)
        );
        for (phase, s) in [
            ("settle", &summary.settle_integrator),
            ("run", &summary.integrator),
        ] {
            if let Some(s) = s
                .as_ref()
                .filter(|s| s.kind == trackdyn::engine::integrator::Scheme::GeneralizedAlpha)
            {
                eprintln!(
                    "{phase}: {} steps, {:.2} Newton iterations per step, {} Jacobian refreshes, {} steps retaken in halves, {} symbolic analyses",
                    s.steps,
                    s.newton_iterations_mean,
                    s.jacobian_refreshes,
                    s.rejected_steps,
                    s.symbolic_analyses
                );
            }
        }
    }
    match summary.status {
        trackdyn::scenario::runner::Status::Completed => Ok(()),
        _ => Err(anyhow::anyhow!("{}", summary.message)),
    }
}
