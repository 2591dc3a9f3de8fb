//! Subcommands and their output (tables for people, JSON for scripts; CLI.md).

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use trackdyn::input::{InputError, Violation};
use trackdyn::modal::ModeClass;
use trackdyn::model::vehicle::VehicleSpec;
use trackdyn::output::{AnalyticReport, Table};
use trackdyn::road::Road;
use trackdyn::road::spectrum::RoadSummary;
use trackdyn::scenario::Scenario;
use trackdyn::scenario::overrides::{Override, SetValue};
use trackdyn::scenario::settle::SettleReport;
use trackdyn::scenario::study::{ModalStudy, analytic_study, modal_study, starting_state};
use trackdyn::scenario::sweep::{CaseOutcome, Shard};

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
}

#[derive(Subcommand)]
enum Command {
    /// Linearize at the scenario's instants and print the modes.
    Modal {
        scenario: PathBuf,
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
    },
    /// The analytic chain models for a scenario's or a model file's spans.
    Analytic {
        file: PathBuf,
        /// Chain tension [N] (default: the scenario's, or the settled span tensions; required for a model file).
        #[arg(long = "tension-n")]
        tension_n: Option<f64>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Run a scenario: settle, then simulate; writes DIR/<name>.mcap and DIR/<name>.summary.json.
    Run {
        scenario: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// No progress on stderr.
        #[arg(long)]
        quiet: bool,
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
        /// No progress on stderr.
        #[arg(long)]
        quiet: bool,
        #[command(flatten)]
        target: ScenarioArgs,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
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
    },
    /// List an MCAP log's channels, schemas, message counts and time range.
    Inspect { log: PathBuf },
    /// Wrap the track and settle the vehicle to static equilibrium.
    Settle {
        scenario: PathBuf,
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
    },
    /// Time the standard work (settle, modal, a short ride; half and full tank) and print
    /// wall times, steps/s and real-time factors. Run from the project folder.
    Bench {
        /// One run each, the half tank only.
        #[arg(long)]
        quick: bool,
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
    },
}

pub fn run() -> Result<()> {
    match Cli::parse().command {
        Command::Bench { quick, format } => bench(quick, format),
        Command::Modal {
            scenario,
            at,
            target,
            format,
            animate,
            out,
        } => modal(&scenario, &at, &target, format, &animate, out.as_deref()),
        Command::Analytic {
            file,
            tension_n,
            format,
        } => analytic(&file, tension_n, format),
        Command::Settle {
            scenario,
            target,
            format,
        } => settle(&scenario, &target, format),
        Command::Run {
            scenario,
            out,
            quiet,
            target,
        } => run_scenario(&scenario, &out, quiet, &target),
        Command::Sweep {
            scenario,
            jobs,
            shard,
            out,
            quiet,
            target,
            format,
        } => sweep(&scenario, jobs, shard, out, quiet, &target, format),
        Command::SweepMerge { dirs, out, format } => {
            let out = out.unwrap_or_else(|| dirs[0].clone());
            sweep_table(&dirs, &out, format)
        }
        Command::Inspect { log } => inspect(&log),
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
        } => psd(&log, &topic, &field, window, overlap, from, format),
        Command::RideReport {
            log,
            plot,
            window,
            overlap,
            format,
        } => ride_report(&log, plot.as_deref(), window, overlap, format),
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

/// Validates a scenario, vehicle model or road file, told apart by their top-level name.
fn check(path: &Path) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|source| InputError::Io {
        path: path.to_owned(),
        source,
    })?;
    let top = trackdyn::input::top_level_name(&text);
    if top == Some("Vehicle") {
        let v = VehicleSpec::load(path)?;
        eprintln!("{}: ok (vehicle model `{}`)", path.display(), v.name);
    } else if top == Some("Road") {
        let road = Road::load(path)?;
        eprintln!(
            "{}: ok (road `{}`, {})",
            path.display(),
            road.name(),
            road.kind()
        );
    } else {
        let s = Scenario::load(path)?;
        let cases = s.sweep.as_ref().map_or(Vec::new(), |w| w.cases());
        for case in &cases {
            trackdyn::scenario::sweep::case_scenario(path, &[], case)?;
        }
        let sweep = if cases.is_empty() {
            String::new()
        } else {
            format!(", its {} sweep cases too", cases.len())
        };
        eprintln!("{}: ok (scenario `{}`{sweep})", path.display(), s.name);
    }
    Ok(())
}

/// Set by SIGINT/SIGTERM; the run loop stops at the next step and finishes its log.
static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn run_scenario(path: &Path, out: &Path, quiet: bool, args: &ScenarioArgs) -> Result<()> {
    let scenario = load_scenario(path, args)?;
    ctrlc::set_handler(|| STOP.store(true, std::sync::atomic::Ordering::Relaxed))?;
    if !quiet {
        eprintln!(
            "running `{}` → {}",
            scenario.name,
            out.join(format!("{}.mcap", scenario.name)).display()
        );
    }
    let (summary, _) = trackdyn::scenario::runner::run(&scenario, out, &STOP)?;
    if !quiet {
        eprintln!(
            "{:?}: {} — {} steps of {:.3e} s in {:.2} s wall (real-time factor {:.3}, {:.0} steps/s); log {:.1} kB, {:.0} B per simulated s, writer {:.1} % of the wall time",
            summary.status,
            summary.message,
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
            if let Some(s) = s.as_ref().filter(|s| s.kind == "generalized_alpha") {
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

fn sweep(
    path: &Path,
    jobs: Option<usize>,
    shard: Option<Shard>,
    out: Option<PathBuf>,
    quiet: bool,
    args: &ScenarioArgs,
    format: Format,
) -> Result<()> {
    let mut sets = args.set.clone();
    if let Some(t) = args.target_tension_n {
        sets.push(Override {
            path: "rig.Vehicle.target_tension_n".into(),
            value: SetValue::Float(t),
            origin: "--target-tension-n".into(),
        });
    }
    let name = Scenario::load_with(path, &sets)?.name;
    let out = out.unwrap_or_else(|| Path::new("out").join(&name));
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let shard = shard.unwrap_or(Shard::ALL);
    ctrlc::set_handler(|| STOP.store(true, std::sync::atomic::Ordering::Relaxed))?;
    if !quiet {
        eprintln!("sweep of `{name}` → {}, {jobs} at a time", out.display());
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let progress = |c: &CaseOutcome, total: usize| {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if !quiet {
            eprintln!(
                "[{k}/{total}] {}: {:?} in {:.1} s wall (real-time factor {:.3})",
                c.case.name, c.status, c.wall_s, c.real_time_factor
            );
        }
    };
    let (_, outcomes) =
        trackdyn::scenario::sweep::run(path, &sets, jobs, shard, &out, &STOP, &progress)?;
    if shard.n == 1 {
        sweep_table(std::slice::from_ref(&out), &out, format)?;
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

/// Builds a sweep's table and plots from the case files in `dirs`, writes them to `out`
/// and prints the table.
fn sweep_table(dirs: &[PathBuf], out: &Path, format: Format) -> Result<()> {
    let report = trackdyn::output::sweep_report::build(dirs, true)?;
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
        Format::Table => {
            print!("{}", report.markdown());
            Ok(())
        }
    }
}

fn inspect(path: &Path) -> Result<()> {
    let report = trackdyn::output::inspect::inspect(path)?;
    print!("{report}");
    Ok(())
}

fn bench(quick: bool, format: Format) -> Result<()> {
    eprintln!(
        "timing the standard work{} …",
        if quick { " (quick)" } else { "" }
    );
    let rows = trackdyn::scenario::bench::bench(Path::new("."), quick)?;
    if format == Format::Json {
        return print_json(&rows);
    }
    let mut t = Table::new([
        "work",
        "scenario",
        "wall [s]",
        "steps",
        "steps/s",
        "real-time factor",
        "runs",
    ]);
    for r in &rows {
        t.row([
            r.work.clone(),
            r.scenario.clone(),
            format!("{:.3}", r.wall_s),
            r.steps.to_string(),
            if r.steps > 0 {
                format!("{:.0}", r.steps_per_s)
            } else {
                "-".into()
            },
            if r.real_time_factor > 0.0 {
                format!("{:.3}", r.real_time_factor)
            } else {
                "-".into()
            },
            r.repeats.to_string(),
        ]);
    }
    println!("{t}");
    Ok(())
}

fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

fn modal(
    path: &Path,
    at: &[f64],
    args: &ScenarioArgs,
    format: Format,
    animate: &[usize],
    out: Option<&Path>,
) -> Result<()> {
    let scenario = load_scenario(path, args)?;
    if let Some(t) = at.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
        return Err(InputError::Invalid {
            path: path.to_owned(),
            violations: vec![Violation {
                field: "--at".into(),
                rule: format!("instants must be ≥ 0 s, got {t}"),
            }],
        }
        .into());
    }
    let study = modal_study(&scenario, at)?;
    if let Some(settle) = &study.settle {
        eprintln!("{}", settle_summary(settle));
    }
    for t in &study.timings {
        eprintln!(
            "t = {:.3} s: linearization {:.1} ms, eigen-solution {:.1} ms",
            t.t_s,
            t.linearize.as_secs_f64() * 1e3,
            t.eigen.as_secs_f64() * 1e3
        );
    }
    if let Some(out) = out {
        let modes = &study.report.instants[0].modes;
        let chosen = animate
            .iter()
            .map(|&i| {
                modes
                    .iter()
                    .find(|m| m.index == i)
                    .ok_or_else(|| InputError::Invalid {
                        path: path.to_owned(),
                        violations: vec![Violation {
                            field: "--animate".into(),
                            rule: format!("no mode {i} (the listing has 0..{})", modes.len()),
                        }],
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        trackdyn::output::animate::write(
            out,
            &study.prepared.mechanism,
            &study.states[0],
            &chosen,
        )?;
        eprintln!(
            "animated {} modes into {} (largest translation {} m, one cycle per second)",
            chosen.len(),
            out.display(),
            trackdyn::output::animate::AMPLITUDE_M
        );
    }
    match format {
        Format::Json => print_json(&study.report),
        Format::Table => {
            print!("{}", modal_table(&study));
            Ok(())
        }
    }
}

/// The analytic model frequency that belongs beside a classified mode.
fn reference_hz(
    analytic: &AnalyticReport,
    class: ModeClass,
    span: Option<usize>,
    harmonic: Option<usize>,
) -> Option<(&'static str, f64)> {
    let h = harmonic?.checked_sub(1)?;
    match class {
        ModeClass::VerticalBending => {
            let s = analytic.spans.iter().find(|s| Some(s.index) == span)?;
            s.discrete_vertical_hz
                .get(h)
                .map(|f| ("discrete vertical", *f))
        }
        ModeClass::LateralBending => analytic
            .discrete_lateral_hz
            .get(h)
            .map(|f| ("discrete lateral", *f)),
        ModeClass::Torsion => analytic
            .torsion_chain_hz
            .get(h)
            .map(|f| ("torsion chain", *f)),
        _ => None,
    }
}

fn modal_table(study: &ModalStudy) -> String {
    let report = &study.report;
    let mut out = String::new();
    for (inst, analytic) in report.instants.iter().zip(&study.analytic) {
        out += &format!(
            "{}: modes at t = {:.3} s ({} states, {} modes listed)\n\n",
            report.scenario,
            inst.t,
            inst.n_states,
            inst.modes.len()
        );
        let mut spans = Table::new(["span", "from", "to", "shoes", "length [m]", "tension [N]"]);
        for s in &inst.spans {
            spans.row([
                s.index.to_string(),
                s.from.clone(),
                s.to.clone(),
                s.shoes.to_string(),
                format!("{:.4}", s.length_m),
                format!("{:.1}", s.tension_n),
            ]);
        }
        out += &format!("{spans}\n");
        let mut t = Table::new([
            "#",
            "f_n [Hz]",
            "f_d [Hz]",
            "zeta [%]",
            "class",
            "span",
            "harmonic",
            "model",
            "model [Hz]",
            "diff [%]",
            "string [Hz]",
            "f/string",
        ]);
        for m in &inst.modes {
            let opt = |v: Option<usize>| v.map_or("-".to_string(), |v| v.to_string());
            let (model, model_hz, diff) = match reference_hz(analytic, m.class, m.span, m.harmonic)
            {
                Some((name, f)) => (
                    name.to_string(),
                    format!("{f:.3}"),
                    format!("{:+.3}", 100.0 * (m.freq_hz / f - 1.0)),
                ),
                None => ("-".into(), "-".into(), "-".into()),
            };
            let string_hz = match (m.class, m.harmonic) {
                (ModeClass::VerticalBending, Some(h)) => analytic
                    .spans
                    .iter()
                    .find(|s| Some(s.index) == m.span)
                    .and_then(|s| s.string_hz.get(h - 1))
                    .map_or("-".into(), |f| format!("{f:.3}")),
                _ => "-".into(),
            };
            t.row([
                m.index.to_string(),
                format!("{:.3}", m.freq_hz),
                format!("{:.3}", m.damped_freq_hz),
                format!("{:.3}", 100.0 * m.damping_ratio),
                m.class.label().to_string(),
                opt(m.span),
                opt(m.harmonic),
                model,
                model_hz,
                diff,
                string_hz,
                m.string_ratio.map_or("-".into(), |r| format!("{r:.4}")),
            ]);
        }
        out += &format!("{t}\n");
        let unstable: Vec<String> = inst
            .modes
            .iter()
            .filter(|m| m.unstable)
            .map(|m| {
                format!(
                    "#{} (Re λ = {:+.3e} 1/s, {:.3} Hz)",
                    m.index, m.eig_re, m.freq_hz
                )
            })
            .collect();
        if !unstable.is_empty() {
            out += &format!(
                "{} eigenvalues with a positive real part (growing from this state): {}\n\n",
                unstable.len(),
                unstable.join(", ")
            );
        }
    }
    out
}

fn analytic(path: &Path, tension_n: Option<f64>, format: Format) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|source| InputError::Io {
        path: path.to_owned(),
        source,
    })?;
    let (name, report) = if trackdyn::input::top_level_name(&text) == Some("Vehicle") {
        let spec = VehicleSpec::load(path)?;
        let tension = tension_n.ok_or_else(|| InputError::Invalid {
            path: path.to_owned(),
            violations: vec![Violation {
                field: "--tension-n".into(),
                rule: "a model file has no settled tension: give --tension-n, or run analytic on a scenario".into(),
            }],
        })?;
        (
            spec.name.clone(),
            trackdyn::scenario::study::model_analytic(&spec, tension),
        )
    } else {
        let scenario = Scenario::load(path)?;
        (scenario.name.clone(), analytic_study(&scenario, tension_n)?)
    };
    if format == Format::Json {
        return print_json(&report);
    }
    println!("{name}: analytic chain models\n");
    for s in &report.spans {
        println!(
            "span {}: {} shoes (discrete model: {}), length {:.4} m, tension {:.1} N; string L = {:.4} m, mu = {:.3} kg/m",
            s.index,
            s.shoes,
            s.model_shoes,
            s.length_m,
            s.tension_n,
            s.string_length_m,
            s.string_density_kg_per_m
        );
    }
    let mut cols: Vec<(String, &[f64])> = Vec::new();
    for s in &report.spans {
        cols.push((format!("span {} string [Hz]", s.index), &s.string_hz));
        cols.push((
            format!("span {} discrete vertical [Hz]", s.index),
            &s.discrete_vertical_hz,
        ));
    }
    cols.push(("discrete lateral [Hz]".into(), &report.discrete_lateral_hz));
    cols.push(("beam [Hz]".into(), &report.beam_hz));
    cols.push(("torsion chain [Hz]".into(), &report.torsion_chain_hz));
    cols.push((
        "torsion shaft (study) [Hz]".into(),
        &report.torsion_shaft_hz,
    ));
    let rows = cols.iter().map(|c| c.1.len()).max().unwrap_or(0);
    let mut t =
        Table::new(std::iter::once("harmonic".to_string()).chain(cols.iter().map(|c| c.0.clone())));
    for i in 0..rows {
        t.row(
            std::iter::once((i + 1).to_string()).chain(
                cols.iter()
                    .map(|c| c.1.get(i).map_or("-".into(), |f| format!("{f:.3}"))),
            ),
        );
    }
    print!("\n{t}");
    println!(
        "\nbeam: pinned-pinned under tension, EJ = k_t*l = {:.1} N*m^2 (continuum limit of the hinged chain)",
        report.beam_ej_n_m2
    );
    Ok(())
}

fn settle_summary(r: &SettleReport) -> String {
    let steps = if r.dt_max > r.dt {
        format!("{} steps of {:.3e} … {:.3e} s", r.steps, r.dt, r.dt_max)
    } else {
        format!("{} steps of {:.3e} s", r.steps, r.dt)
    };
    let newton = r.newton.map_or(String::new(), |n| {
        format!(
            ", then {} Newton corrections ({:.2e} → {:.2e} of the weight)",
            n.iterations,
            n.residual_start_n / r.total_weight_n,
            n.residual_end_n / r.total_weight_n
        )
    });
    let dynamics = r.dynamics.as_ref().map_or(String::new(), |d| {
        format!(
            ", then {:.2} s of free dynamics ({} steps; fastest at the end {} at {:.2e} m/s)",
            d.duration_s, d.steps, d.max_speed_body, d.max_speed_mps
        )
    });
    let target = r.target_tension.map_or(String::new(), |m| {
        format!(
            "; tensioner force {:.1} N for span 1 at {:.1} N (target {:.1} N, {} settles)",
            m.force_n, m.tension_n, m.target_n, m.settles
        )
    });
    format!(
        "settled in {:.2} s ({steps}{newton}{dynamics}{target}): residual {:.2e} of the weight (on {}), ground force {:.1} N of {:.1} N weight",
        r.t_settle, r.residual, r.residual_body, r.ground_force_n, r.total_weight_n
    )
}

fn settle(path: &Path, args: &ScenarioArgs, format: Format) -> Result<()> {
    let scenario = load_scenario(path, args)?;
    let started = std::time::Instant::now();
    let scenario = trackdyn::scenario::target::resolve(&scenario)?;
    let p = scenario.prepare()?;
    if p.vehicle.is_none() {
        return Err(InputError::Invalid {
            path: path.to_owned(),
            violations: vec![Violation {
                field: "rig".into(),
                rule:
                    "settle needs a Vehicle rig (a StraightChain starts at its exact equilibrium)"
                        .into(),
            }],
        }
        .into());
    }
    let (_, report) = starting_state(&scenario, &p)?;
    let report = report.expect("a vehicle settles");
    eprintln!(
        "{} in {:.2} s wall",
        settle_summary(&report),
        started.elapsed().as_secs_f64()
    );
    let converged = || {
        if report.converged {
            Ok(())
        } else {
            Err(anyhow::anyhow!(
                "the settle did not converge: residual {:.3e} of the weight (on {}) after {:.3} s, above the tolerance {:.1e} (settle.residual_tolerance); lengthen settle.duration_s",
                report.residual,
                report.residual_body,
                report.t_settle,
                report.residual_tolerance
            ))
        }
    };
    if format == Format::Json {
        print_json(&report)?;
        return converged();
    }
    println!("{}: static equilibrium\n", report.scenario);
    println!(
        "weight {:.1} N, ground force {:.1} N ({:+.3} %), residual {:.2e}",
        report.total_weight_n,
        report.ground_force_n,
        100.0 * (report.ground_force_n / report.total_weight_n - 1.0),
        report.residual
    );
    println!(
        "hull: z {:.4} m, pitch {:.5} rad; tensioner {:.1} N\n",
        report.hull.z_m, report.hull.pitch_rad, report.tensioner_force_n
    );
    let mut w = Table::new(["side", "wheel", "load [N]", "arm angle [deg]"]);
    for x in &report.wheels {
        w.row([
            x.side.clone(),
            x.name.clone(),
            format!("{:.1}", x.normal_force_n),
            format!("{:.3}", x.arm_angle_rad.to_degrees()),
        ]);
    }
    println!("{w}");
    let mut t = Table::new([
        "span",
        "from",
        "to",
        "shoes",
        "length [m]",
        "tension [N]",
        "min [N]",
        "max [N]",
    ]);
    for s in &report.spans {
        t.row([
            s.span.index.to_string(),
            s.span.from.clone(),
            s.span.to.clone(),
            s.span.shoes.to_string(),
            format!("{:.4}", s.span.length_m),
            format!("{:.1}", s.span.tension_n),
            format!("{:.1}", s.tension_min_n),
            format!("{:.1}", s.tension_max_n),
        ]);
    }
    println!("{t}");
    let l = &report.lower_run;
    println!(
        "lower run ({} links below the sprocket–idler line): tension {:.1} N mean, {:.1} … {:.1} N\n",
        l.links, l.tension_mean_n, l.tension_min_n, l.tension_max_n
    );
    let mut i = Table::new([
        "side",
        "tensioner",
        "travel [mm]",
        "from wrap [mm]",
        "tensioner [N]",
        "upper run [N]",
        "lower run [N]",
        "track pull [N]",
        "error [%]",
    ]);
    for b in &report.idlers {
        i.row([
            b.side.clone(),
            b.tensioner_kind.to_string(),
            format!("{:.2}", 1e3 * b.travel_m),
            format!("{:+.2}", 1e3 * (b.travel_m - b.wrap_travel_m)),
            format!("{:.1}", b.tensioner_force_n),
            format!("{:.1}", b.upper_run_tension_n),
            format!("{:.1}", b.lower_run_tension_n),
            format!("{:.1}", b.track_pull_n),
            format!("{:.3}", 100.0 * b.relative_error),
        ]);
    }
    print!("{i}");
    converged()
}

/// Bad analysis input (a window longer than the record, a negative overlap): exit 2.
fn usage(field: &str, rule: String) -> InputError {
    InputError::Invalid {
        path: PathBuf::from("command line"),
        violations: vec![Violation {
            field: field.into(),
            rule,
        }],
    }
}

/// `psd` in JSON.
#[derive(serde::Serialize)]
struct PsdReport {
    log: String,
    topic: String,
    field: String,
    from_s: f64,
    to_s: f64,
    sample_rate_hz: f64,
    segment_s: f64,
    overlap: f64,
    mean: f64,
    rms: f64,
    rms_psd: f64,
    peaks: Vec<trackdyn::signal::welch::Peak>,
    freq_hz: Vec<f64>,
    density: Vec<f64>,
}

fn psd(
    path: &Path,
    topic: &str,
    field: &str,
    window_s: f64,
    overlap: f64,
    from: Option<f64>,
    format: Format,
) -> Result<()> {
    use trackdyn::signal::{self, WelchOptions};
    let log = trackdyn::output::log_read::Log::open(path)?;
    let mut series = log.series(topic, field)?;
    if let Some(t) = from {
        series = series.from(t);
    }
    let n = series.values.len();
    if n < 4 {
        return Err(usage("--from", format!("only {n} samples to analyse")).into());
    }
    let fs = series.rate_hz();
    let opts = WelchOptions::from_seconds(window_s, overlap, fs)
        .map_err(|e| usage("--window/--overlap", e.to_string()))?;
    let mean = signal::mean(&series.values)?;
    let centred: Vec<f64> = series.values.iter().map(|v| v - mean).collect();
    let spectrum = signal::welch(&centred, fs, &opts)?;
    let report = PsdReport {
        log: path.display().to_string(),
        topic: topic.into(),
        field: field.into(),
        from_s: series.t_s[0],
        to_s: series.t_s[n - 1],
        sample_rate_hz: fs,
        segment_s: opts.segment_len.min(n) as f64 / fs,
        overlap,
        mean,
        rms: signal::rms(&centred)?,
        rms_psd: spectrum.rms(),
        peaks: spectrum.peaks(0.0, 8),
        freq_hz: spectrum.freq_hz,
        density: spectrum.density,
    };
    if format == Format::Json {
        return print_json(&report);
    }
    println!(
        "{} {} {}: {} samples at {:.1} Hz, t = {:.3} … {:.3} s; Welch {:.2} s segments, {:.0} % overlap (Hann, constant detrend)",
        report.log,
        topic,
        field,
        n,
        fs,
        report.from_s,
        report.to_s,
        report.segment_s,
        100.0 * overlap
    );
    println!(
        "mean {:.6e}, RMS {:.6e} (time) / {:.6e} (∫PSD)\n",
        report.mean, report.rms, report.rms_psd
    );
    let mut t = Table::new(["peak", "freq [Hz]", "PSD [unit²/Hz]"]);
    for (i, p) in report.peaks.iter().enumerate() {
        t.row([
            format!("{}", i + 1),
            format!("{:.4}", p.freq_hz),
            format!("{:.4e}", p.density),
        ]);
    }
    print!("{t}");
    Ok(())
}

fn ride_report(
    path: &Path,
    plot: Option<&Path>,
    window_s: f64,
    overlap: f64,
    format: Format,
) -> Result<()> {
    use trackdyn::output::ride_report;
    if !(window_s.is_finite() && window_s > 0.0 && (0.0..1.0).contains(&overlap)) {
        return Err(usage(
            "--window/--overlap",
            format!(
                "need a positive window and an overlap in [0, 1), got {window_s} s and {overlap}"
            ),
        )
        .into());
    }
    let log = trackdyn::output::log_read::Log::open(path)?;
    let r = ride_report::ride_report(&log, window_s, overlap)?;
    if let Some(dir) = plot {
        for file in ride_report::write_plots(&r, dir)? {
            eprintln!("wrote {}", file.display());
        }
    }
    if format == Format::Json {
        return print_json(&r);
    }
    println!(
        "{} (`{}`): ride analysed over t = {:.2} … {:.2} s at {:.3} m/s mean, {:.0} Hz samples",
        r.log, r.scenario, r.from_s, r.to_s, r.mean_speed_mps, r.sample_rate_hz
    );
    println!(
        "CG vertical acceleration: RMS {:.4} m/s² (time), {:.4} m/s² (∫PSD, {:.1} s segments)",
        r.accel_z_rms, r.accel_z_rms_psd, r.psd_segment_s
    );
    match &r.accel_z_weighted_wk {
        Some(w) => println!(
            "ISO 2631-1 Wk: a_w {:.4} m/s², crest factor {:.2}, MTVV {:.4} m/s², VDV {:.4} m/s^1.75",
            w.rms, w.crest_factor, w.mtvv, w.vdv
        ),
        None => println!("ISO 2631-1 Wk: not computed (the signal rate is below 250 Hz)"),
    }
    if let Some(f) = r.meshing_hz {
        println!("tooth meshing at the mean sprocket speed: {f:.3} Hz");
    }
    let mut t = Table::new(["PSD peak", "freq [Hz]", "PSD [(m/s²)²/Hz]"]);
    for (i, p) in r.psd_peaks.iter().enumerate() {
        t.row([
            format!("{}", i + 1),
            format!("{:.3}", p.freq_hz),
            format!("{:.4e}", p.density),
        ]);
    }
    print!("\n{t}");
    if !r.modal.is_empty() {
        let frf = r.frf.as_ref().map(|h| trackdyn::signal::Spectrum {
            freq_hz: h.freq_hz.clone(),
            density: h.value.clone(),
        });
        let mut t = Table::new(["t [s]", "mode", "freq [Hz]", "damping ratio", "FRF there"]);
        for m in &r.modal {
            let gain = frf
                .as_ref()
                .and_then(|h| h.interpolate_at(m.freq_hz))
                .map_or("-".into(), |g| format!("{g:.3}"));
            t.row([
                format!("{:.1}", m.t),
                m.label.clone(),
                format!("{:.3}", m.freq_hz),
                format!("{:.3}", m.damping_ratio),
                gain,
            ]);
        }
        print!("\n{t}");
    }
    if r.frf.is_none() {
        println!("\nno road profile in the log: no road PSD or FRF");
    }
    Ok(())
}

/// Writes both track profiles over the road's extent at its spacing as CSV.
fn export_profile(road: &Road, path: &Path) -> Result<()> {
    use std::io::Write;
    let (a, b) = road.extent_m();
    let p = road.profile(a, b, road.spacing_m());
    let mut out = std::io::BufWriter::new(
        std::fs::File::create(path)
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?,
    );
    writeln!(out, "x_m,z_left_m,z_right_m")?;
    for i in 0..p.x_m.len() {
        // Shortest round-trip formatting: read back, the numbers are the same bits.
        writeln!(out, "{},{},{}", p.x_m[i], p.z_left_m[i], p.z_right_m[i])?;
    }
    out.flush()?;
    eprintln!(
        "exported {} rows ({} to {} m every {} m) to {}",
        p.x_m.len(),
        a,
        b,
        road.spacing_m(),
        path.display()
    );
    Ok(())
}

fn road_summary(
    path: &Path,
    export: Option<&Path>,
    plot: Option<&Path>,
    format: Format,
) -> Result<()> {
    let started = std::time::Instant::now();
    let road = Road::load(path)?;
    eprintln!(
        "{}: built in {:.1} ms",
        road.name(),
        started.elapsed().as_secs_f64() * 1e3
    );
    if let Some(out) = export {
        export_profile(&road, out)?;
    }
    let s = trackdyn::road::spectrum::summarize(&road)?;
    if let Some(out) = plot {
        trackdyn::output::plot::write_svg(&trackdyn::road::spectrum::psd_figure(&s), out)?;
        eprintln!("wrote the PSD plot to {}", out.display());
    }
    match format {
        Format::Json => print_json(&s),
        Format::Table => {
            print!("{}", road_table(&s));
            Ok(())
        }
    }
}

fn opt_e(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.4e}"))
}

fn road_table(s: &RoadSummary) -> String {
    let mut out = format!(
        "{}: {} road, {:.2} m; analysed {:.2}–{:.2} m every {} m\n",
        s.name, s.kind, s.length_m, s.analysed_from_m, s.analysed_to_m, s.spacing_m
    );
    out += &format!(
        "Welch: {:.2} m segments ({} averages), {:.0} % overlap, {} window, {} detrend\n",
        s.welch.segment_m,
        s.welch.averages,
        100.0 * s.welch.overlap,
        s.welch.window,
        s.welch.detrend
    );
    out += &format!(
        "RMS height (about the least-squares line): left {:.4} m, right {:.4} m\n\n",
        s.rms_m.left, s.rms_m.right
    );
    let class = |c: Option<trackdyn::road::iso8608::Class>| c.map_or("-", |c| c.letter());
    out += &format!(
        "ISO 8608 class {} (fit over {:.3}–{:.3} cycles/m): Gd(n0) = {} m^3 with w = 2; free fit w = {}, Gd(n0) = {} m^3\n",
        class(s.class),
        s.fit_band_cpm.0,
        s.fit_band_cpm.1,
        opt_e(s.gd_n0_m3),
        s.waviness.map_or("-".into(), |w| format!("{w:.3}")),
        opt_e(s.gd_n0_free_w_m3)
    );
    if let Some(t) = &s.target {
        out += &format!(
            "target: class {}, Gd(n0) = {:.4e} m^3, w = {}, band {}–{} cycles/m\n",
            t.class.letter(),
            t.gd_n0_m3,
            t.waviness,
            t.band_cpm.0,
            t.band_cpm.1
        );
    }
    let mut t = Table::new([
        "octave [cycles/m]",
        "left [m^3]",
        "right [m^3]",
        "target [m^3]",
        "left - target [dB]",
        "right - target [dB]",
    ]);
    for o in &s.octaves {
        let db = |v: f64| {
            o.target_m3
                .map_or("-".into(), |g| format!("{:+.2}", 10.0 * (v / g).log10()))
        };
        t.row([
            format!("{}", o.centre_cpm),
            format!("{:.4e}", o.left_m3),
            format!("{:.4e}", o.right_m3),
            opt_e(o.target_m3),
            db(o.left_m3),
            db(o.right_m3),
        ]);
    }
    out += &format!("\n{t}");
    out
}
