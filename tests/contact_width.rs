//! Contact across the wheel width (`contact::pair_blocks::pair_points`): a shoe pressed by
//! a dual-rim road wheel at its stations has their roll stiffness,
//!
//! ```text
//! K = Σ_j k'_j · (y_j − u)²,    k'_j = w_j · ∂N/∂δ (δ_j),
//! ```
//!
//! `y_j` the stations' offsets along the wheel axis, `w_j` their weights, `u` the shoe
//! centre's offset, `N(δ)` the pair's normal law: a roll `φ` about the shoe's along-track
//! axis deepens the face by `(y_j − u)·φ` at station j, and the stations' normal forces
//! turn that into the moment `−K·φ` (first order in φ; the point stays in its station's
//! plane, so the arms do not change). Checked against a central difference of the pair's
//! own torque at the settled 15 kN tank, to 1e-4 (the difference's own error is ~1e-8),
//! with the guide horn's `k_guide·h²` added (the guide acts at the horn, `h` from the
//! shoe's centre, which the roll moves laterally by `h·φ`).
//! Stations at the Gauss points of each rim give an even elastic line load's roll
//! stiffness `k'·Σ_rims (w_r³/12 + w_r·c_r²)/W` exactly.

use std::path::Path;
use trackdyn::engine::contact::dispatch::{ContactElement, Owner, WheelKind};
use trackdyn::engine::contact::pair_blocks::pair_points;
use trackdyn::engine::force::Wrenches;
use trackdyn::engine::{Quat, Vec3};
use trackdyn::model::vehicle::{Rims, WheelSpec};
use trackdyn::scenario::Scenario;
use trackdyn::scenario::settle::settle;

#[test]
fn gauss_stations_integrate_an_even_line_load() {
    let wheel = WheelSpec {
        radius_m: 0.32,
        width_m: 0.355,
        rims: Rims::Dual { gap_m: 0.09 },
        mass_kg: 35.0,
        spin_inertia_kg_m2: 1.0,
        tilt_inertia_kg_m2: 1.0,
    };
    let (w, c): (f64, f64) = (0.5 * (0.355 - 0.09), 0.5 * (0.09 + 0.5 * (0.355 - 0.09)));
    let exact = 2.0 * (w.powi(3) / 12.0 + w * c * c) / (2.0 * w);
    for n in 2..=4 {
        let st = wheel.stations(n);
        let sum: f64 = st.iter().map(|s| s.weight).sum();
        let second: f64 = st.iter().map(|s| s.weight * s.offset_m * s.offset_m).sum();
        assert!((sum - 1.0).abs() < 1e-14, "{n}: weights sum to {sum}");
        assert!(
            (second / exact - 1.0).abs() < 1e-12,
            "{n}: {second} against {exact}"
        );
    }
}

#[test]
fn a_shoe_under_a_dual_road_wheel_has_the_roll_stiffness_of_its_stations() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/atv_default_constant_15kN.ron");
    let scenario = Scenario::load(&path).unwrap();
    let p = scenario.prepare().unwrap();
    let (state, _) = settle(&scenario.name, &p, &scenario.settle).unwrap();
    let model = p.mechanism.contact.as_ref().unwrap();
    // The road-wheel pair whose deepest station is deepest, every station in touch.
    let (pair, rim) = state
        .contact
        .pairs
        .iter()
        .filter(|&&(_, cj)| {
            matches!(model.owners[cj], Owner::Wheel(w) if model.wheels[w].kind == WheelKind::RoadWheel)
        })
        .filter_map(|&pair| Some((pair, pair_points(model, &state, pair)?.0)))
        .filter(|(_, rim)| rim.iter().flatten().all(|(cp, _)| cp.depth_m > 0.0))
        .max_by(|a, b| {
            let d = |r: &trackdyn::engine::contact::pair_blocks::RimPoints| {
                r.iter().flatten().map(|(cp, _)| cp.depth_m).fold(0.0, f64::max)
            };
            d(&a.1).total_cmp(&d(&b.1))
        })
        .expect("a road wheel presses a shoe");
    let (Owner::Shoe(s), Owner::Wheel(w)) = (model.owners[pair.0], model.owners[pair.1]) else {
        panic!("a shoe–wheel pair")
    };
    let (shoe, wheel) = (&model.shoes[s], &model.wheels[w]);
    assert_eq!(wheel.stations.len(), 4, "two rims of two stations");
    let (wb, sb) = (&state.bodies[wheel.body.0], &state.bodies[shoe.body.0]);
    let axis = wb.orientation * Vec3::y();
    let u = (sb.position_m - wb.position_m).dot(&axis);
    let closed: f64 = rim
        .iter()
        .flatten()
        .zip(&wheel.stations)
        .map(|((cp, weight), st)| {
            let k = weight * model.road_wheel.normal.force_derivatives(cp.depth_m, 0.0).0;
            k * (st.offset_m - u).powi(2)
        })
        .sum();

    // The guide at the horn, h below the shoe's centre, follows the roll laterally by h·φ:
    // k_guide·h² more (the wheel presses past the engagement ramp, so fully engaged).
    let (horn, _) = shoe.horn.expect("the default tank's shoes have horns");
    let deepest = rim
        .iter()
        .flatten()
        .map(|(cp, _)| cp.depth_m)
        .fold(0.0, f64::max);
    assert!(deepest > model.road_wheel.normal.damping_ramp_m);
    let closed = closed + model.guide.stiffness_n_per_m * horn.z * horn.z;
    let roll_axis = sb.orientation * Vec3::x();
    let moment = |phi: f64| {
        let mut st = state.clone();
        let b = &mut st.bodies[shoe.body.0];
        b.orientation *= Quat::from_axis_angle(&Vec3::x_axis(), phi);
        let mut out = Wrenches::zeros(p.mechanism.n_bodies());
        model.apply_element(&st, ContactElement::Pair(pair.0, pair.1), &mut out);
        out.torque_nm[shoe.body.0].dot(&roll_axis)
    };
    let h = 1e-6;
    let measured = -(moment(h) - moment(-h)) / (2.0 * h);
    eprintln!(
        "shoe {} under {}: roll stiffness {measured:.1} N·m/rad, closed form {closed:.1} (u = {:.2e} m, depths {:?})",
        p.mechanism.bodies[shoe.body.0].name,
        p.mechanism.bodies[wheel.body.0].name,
        u,
        rim.iter()
            .flatten()
            .map(|(cp, _)| cp.depth_m)
            .collect::<Vec<_>>()
    );
    assert!(
        (measured / closed - 1.0).abs() < 1e-4,
        "measured {measured} against {closed}"
    );
}
