//! `trackdyn analytic`: the analytic chain models of a scenario's or a model's spans.

use super::*;
use trackdyn::input::InputError;
use trackdyn::model::vehicle::VehicleSpec;
use trackdyn::output::Table;
use trackdyn::scenario::study::analytic_study;

pub(super) fn analytic(
    path: &Path,
    tension_n: Option<f64>,
    args: &ScenarioArgs,
    format: Format,
) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|error| InputError::Io {
        path: path.to_owned(),
        error,
    })?;
    let (name, report) = if trackdyn::input::top_level_name(&text) == Some("Vehicle") {
        // A model file's own fields, as `model.` paths (the same as from a scenario).
        let sets: Vec<(&str, &Override)> = args
            .set
            .iter()
            .map(|o| (o.model_path().unwrap_or(&o.path), o))
            .collect();
        let spec = trackdyn::scenario::overrides::apply(&VehicleSpec::load(path)?, &sets, path)?;
        spec.validate(path)?;
        let tension = tension_n.ok_or_else(|| InputError::invalid(path, "--tension-n", "a model file has no settled tension: give --tension-n, or run analytic on a scenario"))?;
        (
            spec.name.clone(),
            trackdyn::scenario::study::model_analytic(&spec, tension),
        )
    } else {
        let scenario = load_scenario(path, args)?;
        (scenario.name.clone(), analytic_study(&scenario, tension_n)?)
    };
    if format == Format::Json {
        return print_json(&report);
    }
    outln!("{name}: analytic chain models\n");
    for s in &report.spans {
        outln!(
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
    out!("\n{t}");
    outln!(
        "\nbeam: pinned-pinned under tension, EJ = k_t*l = {:.1} N*m^2 (continuum limit of the hinged chain)",
        report.beam_ej_n_m2
    );
    Ok(())
}
