//! The contact history a [`State`] carries: which shoe and wheel colliders are near (pair
//! finding) and where each ground sample point stuck (its anchor, `contact::stick`).
//!
//! `f` reads the history and never writes it, so Newton iterates and linearization
//! perturbations cannot move it; [`ContactHistory::sync`] advances it at accepted step
//! boundaries: pairs again when due, anchors set on touch-down, dragged while sliding,
//! cleared on lift-off.

use super::dispatch::{ContactModel, Ground, GroundSample, ground_samples};
use super::geometry::normal_and_slip;
use super::pairs::PairFinder;
use super::stick::{Anchor, Anchoring, StickLaw};
use crate::engine::State;

#[derive(Debug, Default, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct ContactHistory {
    /// Near (shoe collider, wheel collider) pairs of the last pair finding, sorted.
    pub pairs: Vec<(usize, usize)>,
    /// Where each ground sample point stuck (shoes in order); empty before the first sync.
    pub anchors: Vec<Option<Anchor>>,
    /// Whether the anchors follow the motion (a ride) or are released (the settle, the
    /// linearization: every point counts as anchored where it is).
    pub anchoring: Anchoring,
    /// Time since the pairs were last found [s]; `None`: never found for these poses.
    pub since_pairs_s: Option<f64>,
}

/// `clone_from` reuses the buffers (as `State`'s).
impl Clone for ContactHistory {
    fn clone(&self) -> Self {
        Self {
            pairs: self.pairs.clone(),
            anchors: self.anchors.clone(),
            anchoring: self.anchoring,
            since_pairs_s: self.since_pairs_s,
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.pairs.clone_from(&source.pairs);
        self.anchors.clone_from(&source.anchors);
        self.anchoring = source.anchoring;
        self.since_pairs_s = source.since_pairs_s;
    }
}

impl ContactHistory {
    /// True when the pairs have been found for this state's poses at least once.
    pub fn is_synced(&self) -> bool {
        self.since_pairs_s.is_some()
    }

    /// Brings the history up to `state` (whose history this is), `dt_s` after the last
    /// sync: pairs again when `model.pair_period_s` has passed (or never found), anchors
    /// evolved when they follow the motion. Returns the stick springs' energy at the
    /// synced state [J] (0 with released anchors).
    pub fn sync(
        state: &mut State,
        model: &ContactModel,
        finder: &mut PairFinder,
        dt_s: f64,
    ) -> f64 {
        let mut h = std::mem::take(&mut state.contact);
        let since = h.since_pairs_s.map(|s| s + dt_s);
        if since.is_none_or(|s| pairs_due(s, dt_s, model.pair_period_s)) {
            finder.find(&model.colliders, state, &mut h.pairs);
            h.since_pairs_s = Some(0.0);
        } else {
            h.since_pairs_s = since;
        }
        h.anchors.resize(model.ground_points(), None);
        let released = match h.anchoring {
            Anchoring::Evolve => evolve_anchors(model, state, &mut h.anchors),
            Anchoring::Released => 0.0,
        };
        state.contact = h;
        released
    }
}

/// Moves the `anchors` (one per ground point) to `state`: set where a point touched
/// down, dragged along a stretch past the static limit, cleared where it lifted off.
/// Returns the stick springs' energy at `state` with the moved anchors [J] (what an
/// evaluation there counts in [`ContactTotals::stick_energy_j`](super::dispatch::ContactTotals::stick_energy_j)).
fn evolve_anchors(model: &ContactModel, state: &State, anchors: &mut [Option<Anchor>]) -> f64 {
    let Some(ground) = &model.ground else {
        return 0.0;
    };
    let Some(stick) = &ground.stick else {
        return 0.0;
    };
    let mut stored = 0.0;
    let ceiling = ground.surface.ceiling_m();
    let mut anchors = anchors.iter_mut();
    for shoe in &model.shoes {
        let points = &shoe.ground_points_m;
        if shoe.clear_of(state, ceiling) {
            anchors.by_ref().take(points.len()).for_each(|a| *a = None);
            continue;
        }
        for (sample, anchor) in ground_samples(state, shoe.body, points).zip(anchors.by_ref()) {
            stored += evolve_anchor(ground, stick, &sample, anchor);
        }
    }
    stored
}

/// [`evolve_anchors`] for one ground point at `sample`; returns its spring's
/// energy [J].
fn evolve_anchor(
    ground: &Ground,
    stick: &StickLaw,
    sample: &GroundSample,
    anchor: &mut Option<Anchor>,
) -> f64 {
    let cp = ContactModel::ground_contact(ground, sample.point_m);
    if cp.depth_m <= 0.0 {
        *anchor = None;
        return 0.0;
    }
    let foot = cp.point_m + cp.normal * (0.5 * cp.depth_m);
    let (approach, slip) = normal_and_slip(&cp.normal, &sample.velocity_mps);
    let normal = ground.law.normal.force_n(cp.depth_m, approach);
    let fresh = Anchor {
        point_m: foot,
        sliding: false,
        normal_n: normal.max(0.0),
    };
    let moved = anchor.map_or(fresh, |a| {
        stick.drag(&ground.law.friction, normal, &a, &foot, &cp.normal, &slip)
    });
    *anchor = Some(moved);
    stick.energy_j(&moved.point_m, &foot, &cp.normal)
}

/// Pairs are found again at a step boundary `since_s` after the last finding once the
/// period is reached within half a step (so a period that is a whole number of steps is
/// met despite rounding).
fn pairs_due(since_s: f64, dt_s: f64, pair_period_s: f64) -> bool {
    since_s + 0.5 * dt_s >= pair_period_s
}

/// The time between two pair findings at the step `dt_s` [s]: the first whole number of
/// steps, at least one, at which [`pairs_due`] holds, `max(1, ⌈period/dt − ½⌉)·dt`.
pub fn pair_interval_s(pair_period_s: f64, dt_s: f64) -> f64 {
    (pair_period_s / dt_s - 0.5).ceil().max(1.0) * dt_s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form counts the steps `sync` takes between findings.
    #[test]
    fn pair_interval_counts_the_steps_between_findings() {
        for dt in [
            1e-5, 2e-5, 3e-5, 7e-5, 1e-4, 1.3e-4, 2e-4, 2.5e-4, 5e-4, 2e-3,
        ] {
            let (mut since, mut steps) = (0.0, 0);
            loop {
                since += dt;
                steps += 1;
                if pairs_due(since, dt, 2e-4) {
                    break;
                }
            }
            let interval = pair_interval_s(2e-4, dt);
            assert!(
                (interval - steps as f64 * dt).abs() < 1e-12 * dt,
                "dt {dt}: {steps} steps, closed form {interval}"
            );
        }
    }
}
