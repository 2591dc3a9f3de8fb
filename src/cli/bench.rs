//! `trackdyn bench`: times the standard work.

use super::*;
use trackdyn::output::Table;

pub(super) fn bench(quick: bool, ride_s: Option<f64>, format: Format) -> Result<()> {
    eprintln!(
        "timing the standard work{} …",
        if quick { " (quick)" } else { "" }
    );
    let rows = trackdyn::scenario::bench::bench(Path::new("."), quick, ride_s)?;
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
        "a step: iterations / f / line searches / slip limits / refreshes / halvings",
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
            r.newton.map_or_else(
                || "-".into(),
                |n| {
                    format!(
                        "{:.2} / {:.2} / {:.2} / {:.3} / {:.3} / {:.4}",
                        n.iterations,
                        n.evaluations,
                        n.line_searches,
                        n.slip_limited,
                        n.refreshes,
                        n.halvings
                    )
                },
            ),
        ]);
    }
    outln!("{t}");
    Ok(())
}
