//! Subcommands and their output (tables for people, JSON for scripts; CLI.md).

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use trackdyn::input::InputError;
use trackdyn::modal::ModeClass;
use trackdyn::output::{AnalyticReport, ModalReport, Table};
use trackdyn::scenario::study::modal_study;
use trackdyn::scenario::{Rig, Scenario};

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
    },
    /// The analytic chain models for a scenario's spans.
    Analytic {
        file: PathBuf,
        /// Chain tension [N] (default: the scenario's).
        #[arg(long = "tension-n")]
        tension_n: Option<f64>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Validate a scenario file.
    Check { file: PathBuf },
}

pub fn run() -> Result<()> {
    match Cli::parse().command {
        Command::Modal {
            scenario,
            at,
            format,
        } => modal(&scenario, &at, format),
        Command::Analytic {
            file,
            tension_n,
            format,
        } => analytic(&file, tension_n, format),
        Command::Check { file } => {
            let s = Scenario::load(&file)?;
            eprintln!("{}: ok (scenario `{}`)", file.display(), s.name);
            Ok(())
        }
    }
}

fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

fn modal(path: &Path, at: &[f64], format: Format) -> Result<()> {
    let scenario = Scenario::load(path)?;
    if let Some(t) = at.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
        return Err(InputError::Invalid {
            path: path.to_owned(),
            violations: vec![trackdyn::input::Violation {
                field: "--at".into(),
                rule: format!("instants must be ≥ 0 s, got {t}"),
            }],
        }
        .into());
    }
    let (report, timings) = modal_study(&scenario, at)?;
    for t in &timings {
        eprintln!(
            "t = {:.3} s: linearization {:.1} ms, eigen-solution {:.1} ms",
            t.t_s,
            t.linearize.as_secs_f64() * 1e3,
            t.eigen.as_secs_f64() * 1e3
        );
    }
    match format {
        Format::Json => print_json(&report),
        Format::Table => {
            print!("{}", modal_table(&scenario, &report));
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

fn modal_table(scenario: &Scenario, report: &ModalReport) -> String {
    let mut out = String::new();
    for inst in &report.instants {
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
        let tension = inst.spans.first().map(|s| s.tension_n);
        let analytic = scenario.analytic(tension);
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
        ]);
        for m in &inst.modes {
            let opt = |v: Option<usize>| v.map_or("-".to_string(), |v| v.to_string());
            let (model, model_hz, diff) = match reference_hz(&analytic, m.class, m.span, m.harmonic)
            {
                Some((name, f)) => (
                    name.to_string(),
                    format!("{f:.3}"),
                    format!("{:+.3}", 100.0 * (m.freq_hz / f - 1.0)),
                ),
                None => ("-".into(), "-".into(), "-".into()),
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
            ]);
        }
        out += &format!("{t}\n");
    }
    out
}

fn analytic(path: &Path, tension_n: Option<f64>, format: Format) -> Result<()> {
    let scenario = Scenario::load(path)?;
    let report = scenario.analytic(tension_n);
    if format == Format::Json {
        return print_json(&report);
    }
    let Rig::StraightChain(spec) = &scenario.rig;
    println!(
        "{}: analytic chain models ({} shoes, pitch {} m)\n",
        scenario.name, spec.shoes, spec.shoe.pitch_m
    );
    for s in &report.spans {
        println!(
            "span {}: {} shoes, held length {:.4} m, tension {:.1} N; string L = {:.4} m, mu = {:.3} kg/m\n",
            s.index, s.shoes, s.length_m, s.tension_n, s.string_length_m, s.string_density_kg_per_m
        );
    }
    let cols: Vec<(&str, &[f64])> = vec![
        ("string [Hz]", &report.spans[0].string_hz),
        (
            "discrete vertical [Hz]",
            &report.spans[0].discrete_vertical_hz,
        ),
        ("discrete lateral [Hz]", &report.discrete_lateral_hz),
        ("beam [Hz]", &report.beam_hz),
        ("torsion chain [Hz]", &report.torsion_chain_hz),
        ("torsion shaft (study) [Hz]", &report.torsion_shaft_hz),
    ];
    let rows = cols.iter().map(|c| c.1.len()).max().unwrap_or(0);
    let mut t = Table::new(std::iter::once("harmonic").chain(cols.iter().map(|c| c.0)));
    for i in 0..rows {
        t.row(
            std::iter::once((i + 1).to_string()).chain(
                cols.iter()
                    .map(|c| c.1.get(i).map_or("-".into(), |f| format!("{f:.3}"))),
            ),
        );
    }
    print!("{t}");
    println!(
        "\nbeam: pinned-pinned under tension, EJ = k_t*l = {:.1} N*m^2 (continuum limit of the hinged chain)",
        report.beam_ej_n_m2
    );
    Ok(())
}
