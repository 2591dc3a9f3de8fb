//! A run's MCAP log: its head (the run's metadata, the scene, the road), the ride's
//! metadata, the modal attachments, and the log of a resumed run, which starts as a copy
//! of what the interrupted run had written before its checkpoint.

use super::ride::Ride;
use super::study::Prepared;
use super::summary::RUN_METADATA;
use super::{Rig, Scenario};
use crate::engine::Vec3;
use crate::output::InstantReport;
use crate::output::mcap_log::{Level, LogError, McapLog};
use crate::output::ride_report::{
    MODAL_ATTACHMENT, MODAL_TRACKS_ATTACHMENT, RIDE_METADATA, ROAD_ATTACHMENT,
};
use crate::output::scene;
use std::path::Path;

/// Creates the log at `path` with its head: the run's metadata, the scene, the road (as
/// drawn and as a profile attachment) and the first `/log` line.
pub fn create(
    scenario: &Scenario,
    p: &Prepared,
    path: &Path,
    run_id: &str,
    rate_hz: f64,
) -> Result<McapLog, LogError> {
    let mut log = McapLog::create(path)?;
    log.metadata(
        RUN_METADATA,
        [
            ("run_id", run_id.to_string()),
            ("scenario", scenario.name.clone()),
            ("version", env!("CARGO_PKG_VERSION").to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
    )?;
    log.write_typed("/scene", 0.0, scene::scene(&p.mechanism, 0.0))?;
    if let Rig::Vehicle(rig) = &scenario.rig {
        let hull = p
            .vehicle
            .as_ref()
            .map_or(Vec3::zeros(), |v| p.initial.bodies[v.hull.0].position_m);
        match &rig.road_built {
            None => log.write_typed("/road", 0.0, scene::flat_road(rig.ground_z_m, &hull, 0.0))?,
            Some(road) => {
                // The road the vehicle can reach, as the contacts see it: a 400 km road
                // drawn whole took 5 GB and wrote 1.7 GB for a 2.5 s run.
                let (x0, x1) = reach_m(scenario, road.extent_m(), hull.x);
                let height = |x: f64, y: f64| rig.ground_z_m + road.height(x, y);
                let xs: Vec<f64> = (0..=((x1 - x0) / 0.1).ceil() as usize)
                    .map(|i| x0 + 0.1 * i as f64)
                    .collect();
                let half = road.half_track_width_m() + 1.0;
                log.write_typed("/road", 0.0, scene::road_mesh(&xs, half, 9, &height, 0.0))?;
                let dx = road.spacing_m().clamp(0.005, 0.05);
                let profile = road.profile(x0, x1, dx);
                let mut csv = String::from("x_m,z_left_m,z_right_m\n");
                for ((x, l), r) in profile
                    .x_m
                    .iter()
                    .zip(&profile.z_left_m)
                    .zip(&profile.z_right_m)
                {
                    csv.push_str(&format!("{x},{l},{r}\n"));
                }
                log.attach(0.0, ROAD_ATTACHMENT, "text/csv", csv.into_bytes())?;
            }
        }
    }
    log.log(
        0.0,
        Level::Info,
        &format!(
            "run of `{}` started: step {:.3e} s, output {} Hz",
            scenario.name, p.dt_s, rate_hz
        ),
    )?;
    Ok(log)
}

/// The log of a resumed run at `partial`: the first `records` records of the
/// interrupted run's log — its partial file if the run was killed, else the finished
/// `mcap` — copied, the rest of the run to follow. The error says why it cannot.
pub fn resume(mcap: &Path, partial: &Path, records: u64) -> Result<McapLog, String> {
    let source = if partial.exists() { partial } else { mcap };
    if !source.exists() {
        return Err(format!(
            "the log it continues is gone (neither {} nor {} exists)",
            mcap.display(),
            partial.display()
        ));
    }
    // The copy is written where the source may be: move the source aside first.
    let aside = source.with_file_name(format!(
        ".{}.resumed-from",
        mcap.file_name().unwrap_or_default().to_string_lossy()
    ));
    std::fs::rename(source, &aside)
        .map_err(|e| format!("cannot move {} aside: {e}", source.display()))?;
    let copied = (|| {
        let mut log = McapLog::create(partial).map_err(|e| e.to_string())?;
        log.copy_prefix(&aside, records)
            .map_err(|e| format!("the log {}: {e}", source.display()))?;
        Ok(log)
    })();
    match copied {
        Ok(log) => {
            let _ = std::fs::remove_file(&aside);
            Ok(log)
        }
        Err(e) => {
            // Leave the interrupted run's log as it was.
            let _ = std::fs::remove_file(partial);
            let _ = std::fs::rename(&aside, source);
            Err(e)
        }
    }
}

/// The ride's metadata record: where it starts, where its steady part begins, the
/// sprocket's teeth (for the meshing frequency).
pub fn ride_metadata(
    log: &mut McapLog,
    scenario: &Scenario,
    p: &Prepared,
    r: &Ride,
) -> Result<(), LogError> {
    let teeth = p
        .mechanism
        .contact
        .as_ref()
        .and_then(|c| c.wheels.iter().find_map(|w| w.teeth.map(|t| t.count)));
    let pairs = [
        ("scenario", scenario.name.clone()),
        ("ride_start_s", r.t0_s.to_string()),
        ("steady_from_s", r.steady_from_s().to_string()),
        ("teeth", teeth.map_or(String::new(), |n| n.to_string())),
    ];
    log.metadata(
        RIDE_METADATA,
        pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
    )
}

/// The modal reports and the modes tracked through them, as attachments at `t_s`.
pub fn modal_attachments(
    log: &mut McapLog,
    t_s: f64,
    modal: &[InstantReport],
) -> Result<(), LogError> {
    let json = serde_json::to_vec(modal).expect("modal reports serialize");
    log.attach(t_s, MODAL_ATTACHMENT, "application/json", json)?;
    // The tracking `modal` prints, for `ride-report` (the log carries no signatures).
    let tracks = crate::output::report::tracks_through(modal);
    let attachment = crate::output::report::TracksAttachment {
        gaps: crate::output::report::track_gaps(modal, &tracks),
        tracks,
    };
    let json = serde_json::to_vec(&attachment).expect("tracks serialize");
    log.attach(t_s, MODAL_TRACKS_ATTACHMENT, "application/json", json)
}

/// The stretch of road `[x0, x1]` (within the road's `extent`) a vehicle starting at
/// `hull_x` can reach in the run: 10 m behind it to 10 m past the farthest it can go at
/// twice the drive's top target speed (the drive overshoots a step in its target by
/// much less), the whole road's extent clipped to that.
fn reach_m(scenario: &Scenario, extent: (f64, f64), hull_x: f64) -> (f64, f64) {
    let top_mps = scenario.drive.as_ref().map_or(0.0, |d| {
        d.target_mps
            .iter()
            .map(|&(_, v)| v.abs())
            .fold(0.0, f64::max)
    });
    let ahead = 2.0 * top_mps * (scenario.duration_s + scenario.settle.dynamics_s);
    let (lo, hi) = (hull_x - ahead - 10.0, hull_x + ahead + 10.0);
    (
        extent.0.max(lo).min(hull_x - 10.0),
        extent.1.min(hi).max(hull_x + 10.0),
    )
}
