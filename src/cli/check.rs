//! `trackdyn check`: validates a model, road or scenario file (and every case of its sweep).

use super::*;
use trackdyn::input::InputError;
use trackdyn::model::vehicle::VehicleSpec;
use trackdyn::road::Road;

/// Validates a scenario, vehicle model or road file, told apart by their top-level name.
pub(super) fn check(path: &Path) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|error| InputError::Io {
        path: path.to_owned(),
        error,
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
