//! Static equilibrium of a vehicle: damped dynamic relaxation from the wrapped design
//! position under gravity and the tensioner force, and the settled state's report
//! (CLI.md `settle`).
//!
//! Relaxation: the integrator runs with every body's velocity scaled by `1 − c·dt` after
//! each step — mass-proportional damping at rate `c`, which damps the slow modes (hull
//! bounce and pitch, the sagging spans) near critically without touching the statics.
//! The residual is the largest net force on any body at the settled state with its
//! velocities zeroed, relative to the total weight.

use super::SettleSection;
use super::run::SimError;
use super::study::{Prepared, span_report};
use crate::engine::{
    BodyId, Integrator, Mechanism, SemiImplicitEuler, State, Vec3, Workspace, evaluate,
};
use crate::model::build::TrackSide;
use crate::output::SpanReport;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct HullReport {
    pub z_m: f64,
    pub pitch_rad: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct WheelReport {
    pub name: String,
    pub side: String,
    /// Vertical force of the track on the wheel [N].
    pub normal_force_n: f64,
    /// Arm angle below the horizontal [rad].
    pub arm_angle_rad: f64,
}

/// A span's tension statistics over its links.
#[derive(Debug, Clone, Serialize)]
pub struct SettledSpan {
    #[serde(flatten)]
    pub span: SpanReport,
    pub tension_min_n: f64,
    pub tension_max_n: f64,
}

/// The tensioner against the track on one idler.
#[derive(Debug, Clone, Serialize)]
pub struct IdlerBalance {
    pub side: String,
    pub tensioner_force_n: f64,
    /// The two runs' link tensions leaving the idler, projected on the slide [N].
    pub track_pull_n: f64,
    pub upper_run_tension_n: f64,
    pub lower_run_tension_n: f64,
    /// |tensioner − track pull| / tensioner.
    pub relative_error: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct SettleReport {
    pub scenario: String,
    pub t_settle: f64,
    /// Largest net force on a body / total weight.
    pub residual: f64,
    pub residual_force_n: f64,
    pub residual_body: String,
    pub total_weight_n: f64,
    pub ground_force_n: f64,
    pub hull: HullReport,
    pub wheels: Vec<WheelReport>,
    pub spans: Vec<SettledSpan>,
    pub tensioner_force_n: f64,
    pub idlers: Vec<IdlerBalance>,
    pub steps: u64,
    pub dt: f64,
}

/// Link tensions (`k·d_x` of each link) [N].
fn tensions(mech: &Mechanism, state: &State, links: &[usize]) -> Vec<f64> {
    links
        .iter()
        .map(|&l| -mech.bushings[l].response(state).force_n.x)
        .collect()
}

/// Relaxes `p` to static equilibrium; returns the settled state (at rest) and its report.
pub fn settle(
    name: &str,
    p: &Prepared,
    section: &SettleSection,
) -> Result<(State, SettleReport), SimError> {
    let mech = &p.mechanism;
    let mut state = p.initial.clone();
    let mut ws = Workspace::new(mech);
    let mut integ = SemiImplicitEuler { dt_s: p.dt_s };
    let steps = (section.duration_s / p.dt_s).ceil() as u64;
    let keep = 1.0 - section.damping_per_s * p.dt_s;
    for _ in 0..steps {
        integ.step(mech, &mut state, &mut ws);
        for (i, b) in state.bodies.iter_mut().enumerate() {
            b.velocity_mps *= keep;
            b.angular_velocity_radps *= keep;
            if !b.is_finite() {
                return Err(SimError::Diverged {
                    t_s: state.t_s,
                    body: mech.bodies[i].name.clone(),
                });
            }
        }
    }
    for b in &mut state.bodies {
        b.velocity_mps = Vec3::zeros();
        b.angular_velocity_radps = Vec3::zeros();
    }
    evaluate(mech, &state, &mut ws);
    let total_weight_n: f64 = mech
        .bodies
        .iter()
        .map(|b| b.mass_kg * -mech.gravity.acceleration_mps2.z)
        .sum();
    let (residual_force_n, worst) = ws
        .total
        .force_n
        .iter()
        .enumerate()
        .map(|(i, f)| (f.norm(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    let parts = p.vehicle.as_ref().expect("settle needs a vehicle");
    let report = SettleReport {
        scenario: name.to_string(),
        t_settle: state.t_s,
        residual: residual_force_n / total_weight_n,
        residual_force_n,
        residual_body: mech.bodies[worst].name.clone(),
        total_weight_n,
        ground_force_n: ws.contact_totals.ground_force_n,
        hull: hull_report(&state, parts.hull),
        wheels: parts
            .sides
            .iter()
            .flat_map(|s| wheel_reports(mech, &state, &ws, s))
            .collect(),
        spans: parts.sides[0]
            .layout
            .vertical_spans
            .iter()
            .map(|s| settled_span(mech, &state, s))
            .collect(),
        tensioner_force_n: mech.tensioners[parts.sides[0].tensioner]
            .stroke_and_force(&state)
            .1,
        idlers: parts
            .sides
            .iter()
            .map(|s| idler_balance(mech, &state, s))
            .collect(),
        steps,
        dt: p.dt_s,
    };
    Ok((state, report))
}

fn hull_report(state: &State, hull: BodyId) -> HullReport {
    let b = &state.bodies[hull.0];
    // Pitch: the elevation of the hull's forward (world x) axis, nose up positive.
    let forward = b.orientation * Vec3::x();
    HullReport {
        z_m: b.position_m.z,
        pitch_rad: forward.z.atan2(forward.x),
    }
}

fn wheel_reports(
    mech: &Mechanism,
    state: &State,
    ws: &Workspace,
    side: &TrackSide,
) -> Vec<WheelReport> {
    side.road_wheels
        .iter()
        .zip(&side.arm_joints)
        .map(|(&w, &j)| {
            let joint = &mech.bushings[j];
            // Arm from pivot to wheel centre, in the track plane (world x is model −x).
            let pivot = {
                let m = &joint.frame1;
                let h = &state.bodies[m.body.expect("arm pivots are on the hull").0];
                h.position_m + h.orientation * m.offset_m()
            };
            let arm = state.bodies[w.0].position_m - pivot;
            WheelReport {
                name: mech.bodies[w.0]
                    .name
                    .trim_start_matches(&format!("{}_", side.name))
                    .to_string(),
                side: side.name.to_string(),
                normal_force_n: ws.contacts.force_n[w.0].z,
                arm_angle_rad: (-arm.z).atan2(arm.x.abs()),
            }
        })
        .collect()
}

fn settled_span(mech: &Mechanism, state: &State, span: &crate::modal::Span) -> SettledSpan {
    let t = tensions(mech, state, &span.links);
    SettledSpan {
        span: span_report(mech, state, span),
        tension_min_n: t.iter().copied().fold(f64::INFINITY, f64::min),
        tension_max_n: t.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// The tensioner force against the pull of the two runs leaving the idler: the link
/// that brings the upper run onto the idler and the one that takes the lower run off it,
/// each pulling along its off-idler shoe's axis.
fn idler_balance(mech: &Mechanism, state: &State, side: &TrackSide) -> IdlerBalance {
    let idler = Some(1 + side.support_rolls.len()); // circles: sprocket, rolls, idler, ...
    let on: Vec<usize> = (0..side.shoes.len())
        .filter(|&k| side.wrap.shoes[k].on == idler)
        .collect();
    let n = side.shoes.len();
    let (first, last) = (on[0], on[on.len() - 1]);
    let tensioner = &mech.tensioners[side.tensioner];
    let (_, force) = tensioner.stroke_and_force(state);
    let push = {
        let m = &tensioner.frame1;
        let h = &state.bodies[m.body.expect("the slide is on the hull").0];
        h.orientation * m.pose.rotation * Vec3::x()
    };
    // Link k joins shoe k to shoe k+1; shoes' x axes point along the loop (upper run
    // towards the idler, lower run away from it).
    let pull = |link: usize, shoe: usize, sense: f64| {
        let t = -mech.bushings[side.links[link]].response(state).force_n.x;
        let axis = state.bodies[side.shoes[shoe].0].orientation * Vec3::x();
        (t, t * (sense * axis).dot(&-push))
    };
    let before = (first + n - 1) % n;
    let (t_up, p_up) = pull(before, before, -1.0);
    let (t_low, p_low) = pull(last, (last + 1) % n, 1.0);
    let track_pull_n = p_up + p_low;
    IdlerBalance {
        side: side.name.to_string(),
        tensioner_force_n: force,
        track_pull_n,
        upper_run_tension_n: t_up,
        lower_run_tension_n: t_low,
        relative_error: (force - track_pull_n).abs() / force.abs().max(f64::MIN_POSITIVE),
    }
}
