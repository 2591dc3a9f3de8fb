//! Subcommands and their output (tables for people, JSON for scripts; docs/src/reference/outputs.md), one module
//! per subcommand.

/// `println!` that hands a failed write back (`?`) instead of panicking: stdout closed by
/// the reader (`trackdyn modal … | head`) ends the command quietly (see `main`).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)?;
    }};
}

/// `print!` of the same kind as [`outln`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout(), $($arg)*)?;
    }};
}

mod analytic;
mod bench;
mod check;
mod inspect;
mod modal;
mod progress;
mod psd;
mod ride_report;
mod road;
mod run;
mod settle;
mod sweep;

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use trackdyn::input::InputError;
use trackdyn::output::log_stream::{Damage, Damaged};
use trackdyn::scenario::Scenario;
use trackdyn::scenario::overrides::Override;
use trackdyn::scenario::sweep::Shard;

use analytic::analytic;
use bench::bench;
use check::check;
use inspect::inspect;
use modal::modal;
use psd::psd;
use ride_report::ride_report;
use road::road_summary;
use run::run_scenario;
use settle::{settle, settle_summary};
use sweep::{sweep, sweep_table};

#[derive(Parser)]
#[command(
    name = "trackdyn",
    version,
    about = "Multibody simulator for tracked vehicles: track-chain statics, modes and rides"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    Table,
    Json,
}

/// What every simulation command takes beside its scenario file.
#[derive(clap::Args)]
struct ScenarioArgs {
    /// Solve the tensioner force (or preload) so that span 1 carries this tension at the end of the settle [N].
    #[arg(long = "target-tension-n")]
    target_tension_n: Option<f64>,
    /// Override a value: PATH=VALUE, a dotted path into the scenario or (`model.`...) its
    /// model, e.g. `--set model.track.link.unload_angle_deg=24` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = Override::parse)]
    set: Vec<Override>,
    /// No progress on stderr.
    #[arg(long)]
    quiet: bool,
}

/// The threads of one simulation.
#[derive(clap::Args, Clone, Copy)]
struct Threads {
    /// Threads of the simulation: from 2 on, a step's force evaluation and Jacobian blocks
    /// run in two fixed halves side by side, and a modal analysis's inverse iterations
    /// use all N; the output is the same bits on any count [default: the step on one
    /// thread, the inverse iterations on all cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
}

#[derive(Subcommand)]
enum Command {
    /// Linearize at the scenario's instants and print the modes.
    Modal {
        scenario: PathBuf,
        #[command(flatten)]
        threads: Threads,
        /// Instants to linearize at [s] (default: the scenario's modal instants, else t = 0).
        #[arg(long = "at", num_args = 1..)]
        at: Vec<f64>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        #[command(flatten)]
        target: ScenarioArgs,
        /// Mode indices (of the first instant) to animate into `--out`.
        #[arg(long, value_delimiter = ',', requires = "out")]
        animate: Vec<usize>,
        /// MCAP file for the mode animations.
        #[arg(long)]
        out: Option<PathBuf>,
        /// List every mode in the table, rigid-body and unclassified ones too (JSON always
        /// has them all).
        #[arg(long)]
        all: bool,
    },
    /// The analytic chain models for a scenario's or a model file's spans.
    Analytic {
        file: PathBuf,
        #[command(flatten)]
        threads: Threads,
        /// Chain tension [N] (default: the scenario's, or the settled span tensions; required for a model file).
        #[arg(long = "tension-n")]
        tension_n: Option<f64>,
        #[command(flatten)]
        target: ScenarioArgs,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Run a scenario: settle, then simulate; writes DIR/<name>.mcap and DIR/<name>.summary.json.
    Run {
        scenario: PathBuf,
        #[command(flatten)]
        threads: Threads,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Write DIR/<name>.checkpoint when the run's main phase starts (after the settle),
        /// every this many seconds of simulated time, and at an interrupt [s].
        #[arg(long, value_name = "SECONDS")]
        checkpoint_every: Option<f64>,
        /// Go on from a checkpoint of this scenario (the same inputs, given again) and
        /// finish its log and summary as the uninterrupted run would have.
        #[arg(long, value_name = "CHECKPOINT")]
        resume: Option<PathBuf>,
        #[command(flatten)]
        target: ScenarioArgs,
    },
    /// Run a scenario's sweep cases, in parallel, and compare them: DIR/<case>.mcap and
    /// .summary.json per case, DIR/sweep.json, sweep.csv, sweep.md and SVG plots.
    Sweep {
        scenario: PathBuf,
        /// Cases run at once (one thread each) [default: the machine's cores].
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only the cases K, K+N, K+2N, ... (K from 0, e.g. a job array's index); join
        /// the shards' folders with `sweep-merge`.
        #[arg(long, value_name = "K/N")]
        shard: Option<Shard>,
        /// Output folder [default: out/<scenario name>].
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        target: ScenarioArgs,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Print the whole table (sweep.md, every mode and MAC) instead of the one that
        /// fits a terminal.
        #[arg(long)]
        wide: bool,
    },
    /// Join the folders of `sweep --shard K/N` runs into the table and plots of one sweep.
    SweepMerge {
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where the table and plots go [default: the first folder].
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Print the whole table (sweep.md) instead of the one that fits a terminal.
        #[arg(long)]
        wide: bool,
    },
    /// List an MCAP log's channels, schemas, message counts and time range.
    Inspect {
        log: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Refuse a damaged log (cut short, corrupt) with exit 2 instead of reading it up
        /// to the damage (a warning, exit 1).
        #[arg(long)]
        strict: bool,
    },
    /// Wrap the track and settle the vehicle to static equilibrium.
    Settle {
        scenario: PathBuf,
        #[command(flatten)]
        threads: Threads,
        #[command(flatten)]
        target: ScenarioArgs,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Synthesize or load a road; print its spatial PSD summary and ISO 8608 class.
    Road {
        road: PathBuf,
        /// Write both track profiles as CSV (`x_m,z_left_m,z_right_m`) at the road's spacing.
        #[arg(long)]
        export: Option<PathBuf>,
        /// Write the log-log PSD of both tracks with the ISO 8608 class boundaries as SVG.
        #[arg(long)]
        plot: Option<PathBuf>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Validate a scenario, vehicle model or road file.
    Check { file: PathBuf },
    /// Welch PSD of a logged JSON signal (a dotted field path, e.g. acceleration.z).
    Psd {
        log: PathBuf,
        #[arg(long)]
        topic: String,
        #[arg(long)]
        field: String,
        /// Segment length [s].
        #[arg(long, default_value_t = 10.0)]
        window: f64,
        /// Overlap of consecutive segments, a fraction of a segment.
        #[arg(long, default_value_t = 0.9)]
        overlap: f64,
        /// Analyse from this log time on [s] (default: the whole record).
        #[arg(long)]
        from: Option<f64>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Refuse a damaged log (cut short, corrupt) with exit 2 instead of reading it up
        /// to the damage (a warning, exit 1).
        #[arg(long)]
        strict: bool,
    },
    /// Time the standard work (settle, modal, a short ride; half and full tank) and print
    /// wall times, steps/s and real-time factors. Run from the project folder.
    Bench {
        /// One run each, the half tank only.
        #[arg(long)]
        quick: bool,
        /// Simulated seconds of the two rides (default: `smoke_short`'s 4 s).
        #[arg(long, value_name = "S")]
        ride_s: Option<f64>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Ride analysis of a run's log: RMS, ISO 2631 Wk-weighted RMS, PSD, road PSD, FRF, modal lines.
    RideReport {
        log: PathBuf,
        /// Folder for the SVG plots (PSD, FRF with the modal lines, road PSD).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// PSD segment length [s] (the study: 10 s).
        #[arg(long, default_value_t = 10.0)]
        window: f64,
        /// PSD segment overlap (the study: 0.9).
        #[arg(long, default_value_t = 0.9)]
        overlap: f64,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Refuse a damaged log (cut short, corrupt) with exit 2 instead of reading it up
        /// to the damage (a warning, exit 1).
        #[arg(long)]
        strict: bool,
    },
}

pub fn run() -> Result<()> {
    let command = Cli::parse().command;
    if matches!(command, Command::Run { .. } | Command::Sweep { .. }) {
        // Before any work, so a signal during the loading still ends in a summary that
        // says `interrupted`.
        ctrlc::set_handler(|| STOP.store(true, std::sync::atomic::Ordering::Relaxed))?;
    }
    let threads = match &command {
        Command::Modal { threads, .. }
        | Command::Analytic { threads, .. }
        | Command::Run { threads, .. }
        | Command::Settle { threads, .. } => threads.threads,
        _ => None,
    };
    match threads {
        Some(n) => trackdyn::engine::parallel::with_threads(n.into(), || dispatch(command))?,
        None => dispatch(command),
    }
}

fn dispatch(command: Command) -> Result<()> {
    match command {
        Command::Bench {
            quick,
            ride_s,
            format,
        } => bench(quick, ride_s, format),
        Command::Modal {
            scenario,
            at,
            target,
            format,
            animate,
            out,
            all,
            ..
        } => modal(
            &scenario,
            &at,
            &target,
            format,
            &animate,
            out.as_deref(),
            all,
        ),
        Command::Analytic {
            file,
            tension_n,
            target,
            format,
            ..
        } => analytic(&file, tension_n, &target, format),
        Command::Settle {
            scenario,
            target,
            format,
            ..
        } => settle(&scenario, &target, format),
        Command::Run {
            scenario,
            out,
            checkpoint_every,
            resume,
            target,
            ..
        } => {
            if let Some(every) = checkpoint_every.filter(|s| !(s.is_finite() && *s > 0.0)) {
                return Err(usage(
                    "--checkpoint-every",
                    format!("a positive number of seconds, not {every}"),
                )
                .into());
            }
            let resumable = trackdyn::scenario::runner::Resumable {
                checkpoint_every_s: checkpoint_every,
                resume,
            };
            run_scenario(&scenario, &out, &target, &resumable)
        }
        Command::Sweep {
            scenario,
            jobs,
            shard,
            out,
            target,
            format,
            wide,
        } => sweep(&scenario, jobs, shard, out, &target, format, wide),
        Command::SweepMerge {
            dirs,
            out,
            format,
            wide,
        } => {
            let out = out.unwrap_or_else(|| dirs[0].clone());
            let _lock = lock_output(&out)?;
            sweep_table(&dirs, &out, format, true, wide)
        }
        Command::Inspect {
            log,
            format,
            strict,
        } => inspect(&log, format, strict),
        Command::Road {
            road,
            export,
            plot,
            format,
        } => road_summary(&road, export.as_deref(), plot.as_deref(), format),
        Command::Check { file } => check(&file),
        Command::Psd {
            log,
            topic,
            field,
            window,
            overlap,
            from,
            format,
            strict,
        } => psd(&log, &topic, &field, window, overlap, from, format, strict),
        Command::RideReport {
            log,
            plot,
            window,
            overlap,
            format,
            strict,
        } => ride_report(&log, plot.as_deref(), window, overlap, format, strict),
    }
}

/// Loads a scenario with the `--set` overrides, and `--target-tension-n` in place of its
/// `rig.Vehicle.target_tension_n`.
fn load_scenario(path: &Path, args: &ScenarioArgs) -> Result<Scenario> {
    let mut scenario = Scenario::load_with(path, &args.set)?;
    if let Some(t) = args.target_tension_n {
        scenario.set_target_tension(t, "--target-tension-n")?;
    }
    Ok(scenario)
}

/// Locks the output folder `dir` for this command (a second writer is refused, exit 2),
/// once its path is known to fit the summaries (UTF-8) — before any work.
fn lock_output(dir: &Path) -> Result<trackdyn::output::lock::OutputLock> {
    if dir.to_str().is_none() {
        return Err(usage(
            "--out",
            format!(
                "`{}` is not valid UTF-8: the summaries record the output paths as text",
                dir.display()
            ),
        )
        .into());
    }
    let (lock, warning) = trackdyn::output::lock::OutputLock::acquire(dir)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    Ok(lock)
}

/// Set by SIGINT/SIGTERM; the run loop stops at the next step and finishes its log.
static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    outln!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// Bad analysis input (a window longer than the record, a negative overlap): exit 2.
fn usage(field: &str, rule: String) -> InputError {
    InputError::invalid("command line", field, rule)
}

/// How a command that read a log goes on if the log is damaged (cut short, corrupt):
/// `--strict` refuses it (exit 2) before any output; otherwise the command's `result` is
/// what it made of the part before the damage, and an error it met says where the log
/// stopped (what it looked for may have been in the part lost).
fn check_damage<T, E: Into<anyhow::Error>>(
    path: &Path,
    damage: Option<&Damage>,
    strict: bool,
    result: Result<T, E>,
) -> Result<T> {
    match damage {
        Some(d) if strict => Err(damaged(path, d, true).into()),
        Some(d) => result.map_err(|e| e.into().context(format!("{}: {d}", path.display()))),
        None => result.map_err(Into::into),
    }
}

/// The end of a command that printed what it read of a damaged log: a warning naming the
/// file and the offset, exit 1 (`main`).
fn partial(path: &Path, damage: Option<&Damage>) -> Result<()> {
    match damage {
        Some(d) => Err(damaged(path, d, false).into()),
        None => Ok(()),
    }
}

fn damaged(path: &Path, damage: &Damage, strict: bool) -> Damaged {
    Damaged {
        path: path.to_owned(),
        damage: damage.clone(),
        strict,
    }
}
