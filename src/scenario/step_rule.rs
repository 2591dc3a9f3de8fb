//! The step against the contact pair finding: shoe–wheel pairs are found every
//! [`pair_interval_s`] (the model's `contact.pair_period_s`, or by default half the time
//! the fastest shoe takes to cross the prediction distance, rounded to whole steps), and a
//! gap that closes faster than `contact.prediction_m` in that time is missed, so a shoe
//! passes into a wheel unseen. The rule: speed bound × interval < prediction distance.
//!
//! The speed bound is that of the fastest shoe. A driven vehicle at speed v moves its upper
//! run at 2v over the ground (the chain runs at v about the hull); relative to a wheel a
//! shoe moves at most that, so 2v bounds both. The target speed is the drive's largest
//! `target_mps`, times [`SPEED_OVERSHOOT`] for the controller's overshoot (measured 1.24
//! with the tensioner `AsSettled`: 1.83 m/s at 1.48 m/s commanded), plus
//! [`MOTION_MARGIN_MPS`] for the motion across the track that a parked vehicle has too:
//! the drop and bounce while it settles, a road wheel's travel over a bump (a 0.2 m free
//! fall ends at 2 m/s). Parked, the bound is that margin alone.

use super::drive::DriveSection;
use crate::engine::contact::history::pair_interval_s;
use crate::input::Checker;
use crate::model::vehicle::ContactSpec;

/// Over-ground speed of the upper run per vehicle speed.
pub const SHOE_SPEED_PER_VEHICLE_SPEED: f64 = 2.0;
/// The drive's speed over its largest target, at most.
pub const SPEED_OVERSHOOT: f64 = 1.5;
/// Shoe speed across the track, driven or parked [m/s].
pub const MOTION_MARGIN_MPS: f64 = 2.0;

/// The fastest a shoe moves with `drive` (`None`: parked) [m/s].
pub fn shoe_speed_bound_mps(drive: Option<&DriveSection>) -> f64 {
    let top = drive.map_or(0.0, |d| {
        d.target_mps.iter().map(|p| p.1.abs()).fold(0.0, f64::max)
    });
    SHOE_SPEED_PER_VEHICLE_SPEED * SPEED_OVERSHOOT * top + MOTION_MARGIN_MPS
}

/// Checks that the pair finding at the step `dt_s` (`None`: the default explicit step, the
/// links' stability limit, ~2e-5 s on the shipped models, far below any pair period, so
/// the period alone sets the interval) sees the fastest shoe coming; the step's field is
/// `step_field`. Nothing to check when the numbers are already refused elsewhere.
pub fn check(
    c: &mut Checker,
    step_field: &str,
    dt_s: Option<f64>,
    contact: &ContactSpec,
    drive: Option<&DriveSection>,
) {
    let speed = shoe_speed_bound_mps(drive);
    let (period, reach) = (contact.pair_period_for(speed), contact.prediction_m);
    let dt = dt_s.unwrap_or(period);
    if !(dt > 0.0 && period > 0.0 && reach > 0.0 && dt.is_finite() && period.is_finite()) {
        return;
    }
    let interval = pair_interval_s(period, dt);
    let travel = speed * interval;
    if travel < reach {
        return;
    }
    // One step per finding: the step sets the interval; else the period does.
    let by_step = dt_s.is_some() && interval <= dt * (1.0 + 1e-12);
    let field = if by_step {
        step_field.to_string()
    } else {
        "model.contact.pair_period_s".to_string()
    };
    let fix = if by_step {
        format!("take a step below {:.3e} s", reach / speed)
    } else {
        format!(
            "shorten the model's contact.pair_period_s (pairs at most every {:.3e} s, the \
             rounding to whole steps included) or raise contact.prediction_m",
            reach / speed
        )
    };
    let why = match drive {
        Some(_) => format!(
            "{SHOE_SPEED_PER_VEHICLE_SPEED} × {SPEED_OVERSHOOT} × the drive's top target speed \
             + {MOTION_MARGIN_MPS} m/s"
        ),
        None => format!("parked: {MOTION_MARGIN_MPS} m/s"),
    };
    c.fail(
        field,
        format!(
            "pairs are found every {interval:.3e} s, in which a shoe at up to {speed:.2} m/s \
             ({why}) travels {:.2} mm, not less than the contact prediction distance {:.2} mm \
             (model contact.prediction_m): {fix}",
            1e3 * travel,
            1e3 * reach
        ),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact() -> ContactSpec {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/atv_default_tank.ron");
        crate::input::parse_ron::<crate::model::vehicle::VehicleSpec>(&path)
            .unwrap()
            .contact
    }

    fn drive(top_mps: f64) -> DriveSection {
        DriveSection {
            target_mps: vec![(0.0, 0.0), (5.0, top_mps)],
            ..DriveSection::default()
        }
    }

    fn refused_with(
        contact: &ContactSpec,
        dt_s: Option<f64>,
        drive: Option<&DriveSection>,
    ) -> Vec<String> {
        let mut c = Checker::default();
        check(&mut c, "step.Implicit.dt_s", dt_s, contact, drive);
        c.violations.into_iter().map(|v| v.field).collect()
    }

    fn refused(dt_s: Option<f64>, drive: Option<&DriveSection>) -> Vec<String> {
        refused_with(&contact(), dt_s, drive)
    }

    /// 10 mm of prediction: parked (2 m/s) up to 5 ms; at 2.5 m/s (9.5 m/s) up to 1.05 ms.
    #[test]
    fn the_step_must_keep_the_fastest_shoe_within_the_prediction_distance() {
        assert!(refused(Some(4.9e-3), None).is_empty());
        assert_eq!(refused(Some(5.1e-3), None), ["step.Implicit.dt_s"]);
        let ride = drive(2.5);
        assert!(refused(Some(1.0e-3), Some(&ride)).is_empty());
        assert_eq!(refused(Some(1.1e-3), Some(&ride)), ["step.Implicit.dt_s"]);
        assert!(refused(None, Some(&ride)).is_empty());
        // 30 m/s: 92 m/s of shoe. The default period follows it (54 µs); a model's 2e-4 s
        // lets it travel 18.4 mm: the period is at fault.
        assert!(refused(None, Some(&drive(30.0))).is_empty());
        let fixed = ContactSpec {
            pair_period_s: Some(2e-4),
            ..contact()
        };
        assert_eq!(
            refused_with(&fixed, None, Some(&drive(30.0))),
            ["model.contact.pair_period_s"]
        );
    }

    /// The default period, rounded to whole steps, keeps the fastest shoe within the
    /// prediction distance at every step below the crossing time (10 mm at 9.5 m/s,
    /// 1.05 ms): steps from 1e-5 s to 1.04 ms pass, as the rounding's bound (half a period
    /// plus half a step) says; 1.06 ms is refused by the step.
    #[test]
    fn the_default_period_passes_at_every_step_below_the_crossing_time() {
        let ride = drive(2.5);
        let crossing = 0.01 / shoe_speed_bound_mps(Some(&ride));
        for i in 1..=104 {
            let dt = 1e-5 * f64::from(i);
            assert!(dt < crossing);
            assert!(refused(Some(dt), Some(&ride)).is_empty(), "dt {dt}");
        }
        assert_eq!(refused(Some(1.06e-3), Some(&ride)), ["step.Implicit.dt_s"]);
    }
}
