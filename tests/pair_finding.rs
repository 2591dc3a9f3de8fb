//! Pair finding (rapier's broad phase and a separating-axis test, `contact::pairs`) checked over a ride
//! against what it stands in for, on 1.5 s of the implicit smoke ride (the settled tank
//! driven from rest towards 2 m/s on the class-D road) with the pairs found every third
//! step (1.5 ms, where the ride's own period rounds to every step), so that the steps in
//! between lean on the prediction distance (10 mm), at every step:
//! - no contact is missed: every shoe–wheel combination whose exact geometry is in touch
//!   (`pair_points`: a station of the shoe's face on a rim, or its pin on a tooth) is
//!   among the pairs of the last finding;
//! - no pair is bogus: right after a finding, each pair found is within the prediction
//!   distance by an analytic bound that cannot exceed the true gap — the distance from the
//!   shoe collider's bounding sphere (it holds the cuboid) to the wheel collider's
//!   cylinder;
//! - the pairs are a function of the poses alone: a fresh finder finds the very list the
//!   ride's finder, whose broad phase carries candidates from earlier findings, found
//!   (every tenth finding).
//!
//! With a prediction distance of 0.1 mm instead the first check fails (a shoe touches a
//! wheel unseen 0.74 s into the ride); at 1 mm it holds.

use crate::common;

use trackdyn::engine::contact::dispatch::ContactModel;
use trackdyn::engine::contact::pair_blocks::pair_points;
use trackdyn::engine::contact::pairs::{PairFinder, Shape, Side};
use trackdyn::engine::{Pose, State, Vec3};
use trackdyn::scenario::study::starting_state;
use trackdyn::sim::Stepper;

/// The collider `i`'s pose in the world at `state`.
fn collider_pose(model: &ContactModel, state: &State, i: usize) -> Pose {
    let c = &model.colliders[i];
    let b = &state.bodies[c.body.0];
    Pose::from_parts(b.position_m.into(), b.orientation) * c.offset
}

/// Distance from the world point `p` to the cylinder collider `j` (axis its y), 0 inside.
fn to_cylinder(model: &ContactModel, state: &State, j: usize, p: &Vec3) -> f64 {
    let Shape::Cylinder {
        radius_m,
        half_width_m,
    } = model.colliders[j].shape
    else {
        panic!("collider {j} is not a wheel's cylinder");
    };
    let local = collider_pose(model, state, j).inverse_transform_point(&(*p).into());
    let radial = (local.x.hypot(local.z) - radius_m).max(0.0);
    let axial = (local.y.abs() - half_width_m).max(0.0);
    radial.hypot(axial)
}

/// A lower bound of the gap between shoe collider `i` and wheel collider `j` [m].
fn gap_bound(model: &ContactModel, state: &State, i: usize, j: usize) -> f64 {
    let Shape::Cuboid { half_extents_m } = model.colliders[i].shape else {
        panic!("collider {i} is not a shoe's cuboid");
    };
    let centre = collider_pose(model, state, i).translation.vector;
    let radius = Vec3::from(half_extents_m).norm();
    to_cylinder(model, state, j, &centre) - radius
}

fn touching(model: &ContactModel, state: &State, pair: (usize, usize)) -> bool {
    pair_points(model, state, pair).is_some_and(|(rim, teeth)| {
        rim.iter().flatten().any(|(cp, _)| cp.depth_m > 0.0)
            || teeth.iter().flatten().any(|cp| cp.depth_m > 0.0)
    })
}

#[test]
fn rapier_pairs_hold_every_contact_of_a_ride() {
    let scenario = common::implicit_smoke(1.5, Vec::new());
    let mut p = scenario.prepare().unwrap();
    p.mechanism.contact.as_mut().unwrap().pair_period_s = 1.5e-3;
    let (mut state, _) = starting_state(&scenario, &p).unwrap();
    let ride = scenario.ride(&p, &mut state).expect("smoke_short drives");
    let mech = &p.mechanism;
    let model = mech.contact.as_ref().expect("the tank has contacts");
    let side = |s: Side| {
        (0..model.colliders.len())
            .filter(|&i| model.colliders[i].side == s)
            .collect::<Vec<_>>()
    };
    let (shoes, wheels) = (side(Side::Shoe), side(Side::Wheel));
    let mut stepper = Stepper::new(p.integrator(), &ride.mechanism, state.t_s, 1.5);
    let (mut steps, mut contacts, mut findings, mut found) = (0usize, 0usize, 0usize, 0usize);
    while !stepper.at_end() {
        stepper.step(&ride, &mut state).unwrap();
        steps += 1;
        let pairs = &state.contact.pairs;
        for &i in &shoes {
            for &j in &wheels {
                if touching(model, &state, (i, j)) {
                    contacts += 1;
                    assert!(
                        pairs.binary_search(&(i, j)).is_ok(),
                        "t = {:.4} s: shoe collider {i} touches wheel collider {j}, not among the pairs",
                        state.t_s
                    );
                }
            }
        }
        if state.contact.since_pairs_s == Some(0.0) {
            findings += 1;
            // Every tenth finding (a fresh finder builds its tree: 20 ms).
            if findings % 10 == 0 {
                let mut fresh = Vec::new();
                PairFinder::new(&model.colliders, model.prediction_m).find(
                    &model.colliders,
                    &state,
                    &mut fresh,
                );
                assert_eq!(
                    &fresh, pairs,
                    "t = {:.4} s: a fresh finder's pairs",
                    state.t_s
                );
            }
            for &(i, j) in pairs {
                found += 1;
                let bound = gap_bound(model, &state, i, j);
                assert!(
                    bound <= model.prediction_m,
                    "t = {:.4} s: pair ({i}, {j}) found with a gap of at least {bound} m",
                    state.t_s
                );
            }
        }
    }
    eprintln!("{steps} steps: {contacts} contacts, {findings} findings of {found} pairs");
    // The check saw the ride: each step has at least the five road wheels on a shoe each,
    // and the sprocket and the idler on their wraps (measured 16.8 contacts a step); the
    // pairs are found every third step (measured 27 a finding).
    assert!(
        contacts > 10 * steps,
        "{contacts} contacts in {steps} steps"
    );
    assert!(
        findings * 4 > steps && found > 10 * findings,
        "{findings} findings, {found} pairs"
    );
}
