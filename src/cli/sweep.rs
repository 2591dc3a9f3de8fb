//! `trackdyn sweep` and `sweep-merge`: a scenario's cases in parallel, and their comparison.

use super::*;
use trackdyn::scenario::overrides::SetValue;

pub(super) fn sweep(
    path: &Path,
    jobs: Option<usize>,
    shard: Option<Shard>,
    out: Option<PathBuf>,
    args: &ScenarioArgs,
    format: Format,
    wide: bool,
) -> Result<()> {
    let mut sets = args.set.clone();
    if let Some(t) = args.target_tension_n {
        sets.push(Override {
            path: "rig.Vehicle.target_tension_n".into(),
            value: SetValue::Float(t),
            origin: "--target-tension-n".into(),
        });
    }
    let base = Scenario::load_with(path, &sets)?;
    // Refused before anything is printed or locked.
    trackdyn::scenario::sweep::section(&base, path)?;
    let name = base.name;
    let out = out.unwrap_or_else(|| Path::new("out").join(&name));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // More cases at a time than cores only share them (and a million threads is a crash).
    let jobs = match jobs {
        Some(0) => return Err(usage("--jobs", "must be at least 1, got 0".into()).into()),
        Some(j) if j > cores => {
            eprintln!("warning: --jobs {j} capped at the {cores} cores available");
            cores
        }
        j => j.unwrap_or(cores),
    };
    let shard = shard.unwrap_or(Shard::ALL);
    let quiet = args.quiet;
    let _lock = lock_output(&out)?;
    if !quiet {
        eprintln!("sweep of `{name}` → {}, {jobs} at a time", out.display());
    }
    let bars = super::progress::SweepBars::new(quiet);
    let (_, outcomes) =
        trackdyn::scenario::sweep::run(path, &sets, jobs, shard, &out, &STOP, &bars)?;
    if shard.n == 1 {
        // An interrupted sweep still tabulates the cases that ended.
        let complete = !STOP.load(std::sync::atomic::Ordering::Relaxed);
        sweep_table(std::slice::from_ref(&out), &out, format, complete, wide)?;
    } else if !quiet {
        eprintln!(
            "shard {}/{}: {} cases in {}; join the shards with `trackdyn sweep-merge DIR...`",
            shard.k,
            shard.n,
            outcomes.len(),
            out.display()
        );
    }
    let failed: Vec<String> = outcomes
        .iter()
        .filter(|c| c.status != trackdyn::scenario::runner::Status::Completed)
        .map(|c| format!("{} ({})", c.case.name, c.message))
        .collect();
    if STOP.load(std::sync::atomic::Ordering::Relaxed) {
        anyhow::bail!("interrupted: {} cases finished", outcomes.len());
    }
    if !failed.is_empty() {
        anyhow::bail!(
            "{} cases did not complete: {}",
            failed.len(),
            failed.join("; ")
        );
    }
    Ok(())
}

/// Columns of the table printed on a terminal (`--wide`: the whole of sweep.md).
const TERMINAL_COLUMNS: usize = 150;

/// Builds a sweep's table and plots from the case files in `dirs`, writes them to `out`
/// and prints the table.
pub(super) fn sweep_table(
    dirs: &[PathBuf],
    out: &Path,
    format: Format,
    complete: bool,
    wide: bool,
) -> Result<()> {
    let report = trackdyn::output::sweep_report::build(dirs, complete)?;
    let written = report.write(out, dirs)?;
    eprintln!(
        "wrote {}",
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    match format {
        Format::Json => print_json(&report),
        Format::Table if wide => {
            out!("{}", report.markdown());
            Ok(())
        }
        Format::Table => {
            out!("{}", report.terminal_table(TERMINAL_COLUMNS));
            Ok(())
        }
    }
}
