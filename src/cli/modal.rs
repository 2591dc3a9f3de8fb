//! `trackdyn modal`: modes at the scenario's instants, beside the analytic models.

use super::*;
use trackdyn::input::InputError;
use trackdyn::modal::{Mode, ModeClass};
use trackdyn::output::AnalyticReport;
use trackdyn::output::Table;
use trackdyn::scenario::study::ModalStudy;
use trackdyn::scenario::study::modal_study;

pub(super) fn modal(
    path: &Path,
    at: &[f64],
    args: &ScenarioArgs,
    format: Format,
    animate: &[usize],
    out: Option<&Path>,
    all: bool,
) -> Result<()> {
    let scenario = load_scenario(path, args)?;
    if let Some(t) = at.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
        return Err(
            InputError::invalid(path, "--at", format!("instants must be ≥ 0 s, got {t}")).into(),
        );
    }
    let study =
        super::progress::with_bar(args.quiet, &scenario.name, || modal_study(&scenario, at))?;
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
                modes.iter().find(|m| m.index == i).ok_or_else(|| {
                    InputError::invalid(
                        path,
                        "--animate",
                        format!("no mode {i} (the listing has 0..{})", modes.len()),
                    )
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
            out!("{}", modal_table(&study, all));
            Ok(())
        }
    }
}

/// The analytic model frequency that belongs beside a classified mode.
pub(super) fn reference_hz(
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
        ModeClass::Torsion if !analytic.torsion_on_wheels_hz.is_empty() => analytic
            .torsion_on_wheels_hz
            .get(h)
            .copied()
            .flatten()
            .map(|f| ("torsion on wheels", f)),
        ModeClass::Torsion => analytic
            .torsion_chain_hz
            .get(h)
            .map(|f| ("torsion chain", *f)),
        _ => None,
    }
}

/// Whether the table lists `m` by default: the chain families and the hull's modes; the
/// rigid-body and unclassified ones are counted under it (`--all` lists them).
fn listed_by_default(m: &Mode) -> bool {
    !matches!(m.class, ModeClass::RigidBody | ModeClass::Other)
}

/// The modes the table leaves out, counted by kind.
fn not_listed(modes: &[&Mode]) -> String {
    let rigid = modes
        .iter()
        .filter(|m| m.class == ModeClass::RigidBody)
        .count();
    let other: Vec<_> = modes
        .iter()
        .filter(|m| m.class == ModeClass::Other)
        .collect();
    let overdamped = other.iter().filter(|m| m.damping_ratio >= 1.0).count();
    format!(
        "not listed: {rigid} rigid-body modes (zero frequency) and {} other modes ({overdamped} of them \
         overdamped), motions no chain or hull family describes; `--all` lists every mode\n\n",
        other.len()
    )
}

pub(super) fn modal_table(study: &ModalStudy, all: bool) -> String {
    let report = &study.report;
    let mut out = String::new();
    for (inst, analytic) in report.instants.iter().zip(&study.analytic) {
        out += &format!(
            "{}: modes at t = {:.3} s ({} states, {} modes{})\n\n",
            report.scenario,
            inst.t,
            inst.n_states,
            inst.modes.len(),
            if inst.dense_eigenvectors {
                "; vectors from the dense eigen-solution"
            } else {
                ""
            }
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
        let (listed, hidden): (Vec<_>, Vec<_>) =
            inst.modes.iter().partition(|m| all || listed_by_default(m));
        for m in listed {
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
                // A rigid-body eigenvalue is numerically zero: its ratio is noise.
                if m.class == ModeClass::RigidBody {
                    "-".to_string()
                } else {
                    format!("{:.3}", 100.0 * m.damping_ratio)
                },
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
        if !hidden.is_empty() {
            out += &not_listed(&hidden);
        }
        out += &unstable_lines(&inst.modes);
    }
    out += &tracks_table(report);
    out
}

/// The eigenvalues with a positive real part beyond the linearization's noise, one line
/// each under the table (frequency, real part, class), or one line saying there are none.
fn unstable_lines(modes: &[Mode]) -> String {
    let unstable: Vec<&Mode> = modes.iter().filter(|m| m.unstable).collect();
    if unstable.is_empty() {
        return "no eigenvalue with a positive real part (nothing grows from this state)\n\n"
            .into();
    }
    let mut out = format!(
        "{} eigenvalues with a positive real part (motions that grow from this state):\n",
        unstable.len()
    );
    for m in unstable {
        let place = match (m.span, m.harmonic) {
            (Some(s), Some(h)) => format!(", span {s} harmonic {h}"),
            (None, Some(h)) => format!(", harmonic {h}"),
            _ => String::new(),
        };
        out += &format!(
            "  #{}: {:.3} Hz, Re λ = {:+.3e} 1/s (doubling in {:.3} s), {}{place}\n",
            m.index,
            m.freq_hz,
            m.eig_re,
            std::f64::consts::LN_2 / m.eig_re,
            m.class.label()
        );
    }
    out + "\n"
}

/// The chain modes followed through the instants: frequency and MAC to the previous
/// instant (empty with one instant).
fn tracks_table(report: &trackdyn::output::ModalReport) -> String {
    if report.tracks.is_empty() {
        return String::new();
    }
    let mut head = vec!["mode".to_string()];
    head.extend(
        report
            .instants
            .iter()
            .map(|i| format!("t = {} s [Hz] (MAC)", i.t)),
    );
    let mut t = Table::new(head);
    for track in &report.tracks {
        let mut row = vec![track.track_id.clone()];
        row.extend(track.points.iter().map(|p| {
            p.as_ref().map_or("-".into(), |p| {
                let mac = p
                    .mac_to_previous
                    .map_or(String::new(), |m| format!(" ({m:.3})"));
                let flag = if p.broken { " broken" } else { "" };
                format!("{:.3}{mac}{flag}", p.freq_hz)
            })
        }));
        t.row(row);
    }
    format!(
        "chain modes followed through the instants by MAC (upper run's motion; broken: MAC < {})\n\n{t}\n",
        trackdyn::modal::track::BREAK_MAC
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(index: usize, eig_re: f64, eig_im: f64, unstable: bool) -> Mode {
        let norm = eig_re.hypot(eig_im);
        Mode {
            index,
            freq_hz: norm / std::f64::consts::TAU,
            damped_freq_hz: eig_im / std::f64::consts::TAU,
            damping_ratio: -eig_re / norm,
            eig_re,
            eig_im,
            class: ModeClass::VerticalBending,
            span: Some(2),
            harmonic: Some(1),
            unstable,
            string_ratio: None,
            hull_motion: None,
            shape: Vec::new(),
            signature: Vec::new(),
        }
    }

    /// A growing mode is listed with its frequency, real part, the time its amplitude
    /// takes to double (ln 2 / Re λ) and its class; a stable set says so in one line.
    #[test]
    fn unstable_eigenvalues_are_listed_under_the_table() {
        let text = unstable_lines(&[mode(0, -0.5, 60.0, false), mode(1, 0.25, 62.8, true)]);
        assert!(
            text.starts_with("1 eigenvalues with a positive real part"),
            "{text}"
        );
        let f = 0.25f64.hypot(62.8) / std::f64::consts::TAU;
        let row = format!(
            "#1: {f:.3} Hz, Re λ = +2.500e-1 1/s (doubling in {:.3} s), vertical bending, span 2 harmonic 1",
            std::f64::consts::LN_2 / 0.25
        );
        assert!(text.contains(&row), "{text}");
        assert!(!text.contains("#0"));
        let none = unstable_lines(&[mode(0, -0.5, 60.0, false)]);
        assert_eq!(none.trim_end().lines().count(), 1, "{none}");
    }
}
