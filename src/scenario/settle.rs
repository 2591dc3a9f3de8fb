//! Static equilibrium of a vehicle: damped dynamic relaxation from the wrapped design
//! position under gravity and the tensioner force, to get close, then Newton's iteration
//! on the forces at rest (`engine::statics`); optionally `settle.dynamics_s` of free
//! dynamics after it, as ATV settles before its eigen-solution; and the settled state's
//! report (docs/src/reference/outputs.md `settle`).
//!
//! Relaxation: the integrator runs with every body's velocity scaled by `1 − c·dt` after
//! each step — mass-proportional damping at rate `c`, which damps the slow modes (hull
//! bounce and pitch, the sagging spans) near critically without touching the statics.
//! The residual is the largest net force on any body at the settled state with its
//! velocities zeroed, relative to the total weight.

use super::SettleSection;
use super::study::{Prepared, link_tensions, span_report};
use crate::engine::contact::geometry::circle_segment;
use crate::engine::contact::stick::Anchoring;
use crate::engine::integrator::IntegratorStats;
use crate::engine::statics::{self, StaticSolve};
use crate::engine::{BodyId, Mechanism, State, Vec3, Workspace, evaluate};
use crate::model::build::TrackSide;
use crate::model::vehicle::TensionerKind;
use crate::output::{SpanReport, WheelReport};
use crate::sim::{Free, Observe, Phase, SimError, Stepper, unobserved};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HullReport {
    pub z_m: f64,
    /// Right-handed about world y, nose down positive, as `/vehicle/hull`
    /// ([`crate::output::signals::attitude_rad`]).
    pub pitch_rad: f64,
}

/// A span's tension statistics over its links.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SettledSpan {
    #[serde(flatten)]
    pub span: SpanReport,
    pub tension_min_n: f64,
    pub tension_max_n: f64,
}

/// Tension statistics of a stretch of links.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunTension {
    pub links: usize,
    pub tension_mean_n: f64,
    pub tension_min_n: f64,
    pub tension_max_n: f64,
}

/// One link's place on the loop (its shoes' midpoint, model x and z) and tension.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LinkTension {
    pub link: usize,
    pub x_m: f64,
    pub z_m: f64,
    pub tension_n: f64,
}

/// The tensioner against the track on one idler.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IdlerBalance {
    pub side: String,
    /// How the tensioner held the idler (`constant_force`, `spring`, `design_length`).
    pub tensioner_kind: String,
    pub tensioner_force_n: f64,
    /// The idler's position along its slide from the nominal centre [m].
    pub travel_m: f64,
    /// Where the wrap put it [m].
    pub wrap_travel_m: f64,
    /// The two runs' link forces leaving the idler, projected on the slide [N].
    pub track_pull_n: f64,
    pub upper_run_tension_n: f64,
    pub lower_run_tension_n: f64,
    /// |tensioner − track pull| / tensioner.
    pub relative_error: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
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
    /// The first side's lower run: its links below the sprocket–idler centre line.
    pub lower_run: RunTension,
    /// Every link of the first side's loop, from where the track leaves the sprocket
    /// along the upper run to the idler, then back along the lower run.
    pub loop_tensions: Vec<LinkTension>,
    /// Relaxation steps taken: the first at `dt`, growing to `dt_max` once the iteration
    /// is quiet (implicit schemes).
    pub steps: u64,
    pub dt: f64,
    pub dt_max: f64,
    /// The residual is within the scenario's `settle.residual_tolerance`.
    pub converged: bool,
    pub residual_tolerance: f64,
    /// The static Newton iteration after the relaxation (`None`: not asked for).
    pub newton: Option<StaticSolve>,
    pub integrator: crate::engine::integrator::IntegratorStats,
    /// The free dynamics after the static solution (`None`: not asked for).
    pub dynamics: Option<SettleDynamics>,
    /// The tensioner force solved for the scenario's target tension (`None`: none asked).
    pub target_tension: Option<super::target::TensionMatch>,
}

/// What the free dynamics at the end of an ATV-like settle did.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SettleDynamics {
    pub duration_s: f64,
    pub steps: u64,
    /// The fastest body at the end: how far from rest the studies start [m/s].
    pub max_speed_mps: f64,
    pub max_speed_body: String,
    pub integrator: IntegratorStats,
}

/// First and last shoe (loop order) lying on the idler at `state`: the contiguous block of
/// shoes whose wheel face is within 1 mm of its rim, around the shoes the wrap put there.
fn idler_wrap(mech: &Mechanism, state: &State, side: &TrackSide) -> (usize, usize) {
    let n = side.shoes.len();
    let contact = mech.contact.as_ref().expect("a vehicle has contacts");
    let idler = contact
        .wheels
        .iter()
        .find(|w| w.body == side.idler)
        .expect("the idler is a contact wheel");
    let ib = &state.bodies[side.idler.0];
    let on_idler = |k: usize| {
        let shoe = &contact
            .shoes
            .iter()
            .find(|s| s.body == side.shoes[k])
            .expect("every shoe has contact data");
        let b = &state.bodies[shoe.body.0];
        let [a, c] = shoe.wheel_face_m.map(|p| b.position_m + b.orientation * p);
        circle_segment(
            &ib.position_m,
            idler.radius_m,
            &(ib.orientation * Vec3::y()),
            &a,
            &c,
        )
        .depth_m
            > -1e-3
    };
    let circle = Some(1 + side.support_rolls.len()); // the wrap's circles: sprocket, rolls, idler, ...
    let wrapped: Vec<usize> = (0..n)
        .filter(|&k| side.wrap.shoes[k].on == circle)
        .collect();
    // An idler wrapped by less than a pitch may carry no shoe centre: start from the shoe
    // nearest it then.
    let seed = match wrapped.get(wrapped.len() / 2) {
        Some(&k) => k,
        None => (0..n)
            .min_by(|&a, &b| {
                let d =
                    |k: usize| (state.bodies[side.shoes[k].0].position_m - ib.position_m).norm();
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0),
    };
    let (mut first, mut last) = (seed, seed);
    while on_idler((first + n - 1) % n) && (first + n - 1) % n != last {
        first = (first + n - 1) % n;
    }
    while on_idler((last + 1) % n) && (last + 1) % n != first {
        last = (last + 1) % n;
    }
    (first, last)
}

/// The relaxation: every body's velocity scaled by `1 − c·h` after each step of `h`.
struct Relax<'a> {
    mechanism: &'a Mechanism,
    damping_per_s: f64,
}

impl Phase for Relax<'_> {
    fn name(&self) -> &str {
        "settle"
    }

    fn mechanism(&self) -> &Mechanism {
        self.mechanism
    }

    fn after_step(&self, state: &mut State, h_s: f64) {
        let keep = 1.0 - self.damping_per_s * h_s;
        for b in state.bodies.iter_mut() {
            b.velocity_mps *= keep;
            b.angular_velocity_radps *= keep;
        }
    }
}

/// Relaxes `p` to static equilibrium; returns the settled state (at rest) and its report.
pub fn settle(
    name: &str,
    p: &Prepared,
    section: &SettleSection,
) -> Result<(State, SettleReport), SimError> {
    settle_observed(name, p, section, &mut unobserved)
}

/// [`settle`], calling `observe` after every step (a logger, an interrupt check): it is
/// told the mechanism integrated, whose sprockets the relaxation holds; an error from
/// it stops the settle.
pub fn settle_observed(
    name: &str,
    p: &Prepared,
    section: &SettleSection,
    observe: &mut Observe<'_>,
) -> Result<(State, SettleReport), SimError> {
    // Before free dynamics the static solution holds the sprockets: a free sprocket leaves
    // the relaxing vehicle free to roll, and where it stops moves the shoes over the rolls,
    // whose polygon sets the span tensions (measured on the modified tank: 13 690 N after
    // 6 s of relaxation, 13 966 N after 10 s). The dynamics release them as the scenario
    // says.
    let held = (section.dynamics_s > 0.0).then(|| sprockets_held(p));
    let mech = held.as_ref().unwrap_or(&p.mechanism);
    let mut state = p.initial.clone();
    // The ground's friction without sticking state while relaxing (as the study's ATV
    // contact): the lower run settles where the chain puts it, not where it touched down.
    state.contact.anchoring = Anchoring::Released;
    let (step, dt0) = match section.step {
        Some(step) => super::study::resolved(step, mech, &state),
        None => (p.step, p.dt_s),
    };
    let integ = super::study::integrator_of(&step.for_relaxation(), dt0);
    let mut stepper = Stepper::new(integ, mech, state.t_s, 0.0).relaxing(section.duration_s);
    let relax = Relax {
        mechanism: mech,
        damping_per_s: section.damping_per_s,
    };
    stepper.finish(&relax, &mut state, observe)?;
    let (steps, dt) = (stepper.steps, stepper.step_s());
    let Stepper { mut ws, integ, .. } = stepper;
    for b in &mut state.bodies {
        b.velocity_mps = Vec3::zeros();
        b.angular_velocity_radps = Vec3::zeros();
    }
    let total_weight_n: f64 = mech
        .bodies
        .iter()
        .map(|b| b.mass_kg * -mech.gravity.acceleration_mps2.z)
        .sum();
    let newton = (section.newton_iterations > 0).then(|| {
        statics::solve(
            mech,
            &mut state,
            &mut ws,
            section.newton_tolerance * total_weight_n,
            section.newton_iterations,
        )
    });
    // What follows the settle (the dynamics, a ride, a parked run) has the ground points
    // stick where they stand from its first step on.
    state.contact.anchoring = Anchoring::Evolve;
    let mech = &p.mechanism;
    let dynamics = (section.dynamics_s > 0.0)
        .then(|| free_dynamics(mech, p, &mut state, &mut ws, section.dynamics_s, observe))
        .transpose()?;
    let mut at_rest = state.clone();
    for b in &mut at_rest.bodies {
        b.velocity_mps = Vec3::zeros();
        b.angular_velocity_radps = Vec3::zeros();
    }
    evaluate(mech, &at_rest, &mut ws);
    let (residual_force_n, worst) = ws
        .total
        .force_n
        .iter()
        .enumerate()
        .map(|(i, f)| (f.norm(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    let parts = p.vehicle.as_ref().expect("settle needs a vehicle");
    let loop_links = loop_tensions(mech, &at_rest, &parts.sides[0]);
    let report = SettleReport {
        scenario: name.to_string(),
        t_settle: state.t_s,
        residual: residual_force_n / total_weight_n,
        residual_force_n,
        residual_body: mech.bodies[worst].name.clone(),
        total_weight_n,
        ground_force_n: ws.contact_totals.ground_force_n,
        hull: hull_report(&at_rest, parts.hull),
        wheels: parts
            .sides
            .iter()
            .flat_map(|s| wheel_reports(mech, &at_rest, &ws, s))
            .collect(),
        spans: parts.sides[0]
            .layout
            .vertical_spans
            .iter()
            .map(|s| settled_span(mech, &at_rest, s))
            .collect(),
        tensioner_force_n: mech.tensioners[parts.sides[0].tensioner]
            .stroke_and_force(&at_rest)
            .1,
        idlers: parts
            .sides
            .iter()
            .map(|s| idler_balance(mech, &at_rest, s, parts.tensioner))
            .collect(),
        lower_run: lower_run(&at_rest, &parts.sides[0], &loop_links),
        loop_tensions: loop_links,
        steps,
        dt: dt0,
        dt_max: dt,
        converged: residual_force_n / total_weight_n <= section.residual_tolerance,
        residual_tolerance: section.residual_tolerance,
        newton,
        integrator: integ.stats(),
        dynamics,
        target_tension: p.tension_match,
    };
    Ok((state, report))
}

/// `p`'s mechanism with every sprocket's revolute locked about its axis too, as stiff as
/// about its other axes.
fn sprockets_held(p: &Prepared) -> Mechanism {
    let mut mech = p.mechanism.clone();
    for side in &p.vehicle.as_ref().expect("settle needs a vehicle").sides {
        let law = &mut mech.bushings[side.sprocket_joint].law;
        law.rot_stiffness_nm_per_rad.z = law.rot_stiffness_nm_per_rad.x;
        law.rot_damping_nms_per_rad.z = law.rot_damping_nms_per_rad.x;
    }
    mech
}

/// Free dynamics for `duration_s` from `state` at the scenario's step.
fn free_dynamics(
    mech: &Mechanism,
    p: &Prepared,
    state: &mut State,
    ws: &mut Workspace,
    duration_s: f64,
    observe: &mut Observe<'_>,
) -> Result<SettleDynamics, SimError> {
    let mut stepper = Stepper::new(p.integrator(), mech, state.t_s, duration_s);
    std::mem::swap(&mut stepper.ws, ws);
    let phase = Free {
        name: "settle dynamics",
        mechanism: mech,
    };
    let result = stepper.finish(&phase, state, observe);
    std::mem::swap(&mut stepper.ws, ws);
    result?;
    let (steps, integ) = (stepper.steps, stepper.integ);
    let (max_speed_mps, fastest) = state
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| (b.velocity_mps.norm(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    Ok(SettleDynamics {
        duration_s,
        steps,
        max_speed_mps,
        max_speed_body: mech.bodies[fastest].name.clone(),
        integrator: integ.stats(),
    })
}

fn hull_report(state: &State, hull: BodyId) -> HullReport {
    let b = &state.bodies[hull.0];
    HullReport {
        z_m: b.position_m.z,
        pitch_rad: crate::output::signals::attitude_rad(&b.orientation).1,
    }
}

pub fn wheel_reports(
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
    let t = link_tensions(mech, state, &span.links);
    SettledSpan {
        span: span_report(mech, state, span),
        tension_min_n: t.iter().copied().fold(f64::INFINITY, f64::min),
        tension_max_n: t.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// The loop's links in order (link k joins shoe k to shoe k + 1; shoe 0 leaves the
/// sprocket onto the upper run).
fn loop_tensions(mech: &Mechanism, state: &State, side: &TrackSide) -> Vec<LinkTension> {
    let n = side.shoes.len();
    let tensions = link_tensions(mech, state, &side.links);
    (0..n)
        .map(|k| {
            let mid = 0.5
                * (state.bodies[side.shoes[k].0].position_m
                    + state.bodies[side.shoes[(k + 1) % n].0].position_m);
            // World x is model −x.
            LinkTension {
                link: k,
                x_m: -mid.x,
                z_m: mid.z,
                tension_n: tensions[k],
            }
        })
        .collect()
}

/// Of the loop's `links`, those whose two shoes lie below the line through the sprocket
/// and idler centres, between them.
fn lower_run(state: &State, side: &TrackSide, links: &[LinkTension]) -> RunTension {
    let (a, b) = (
        state.bodies[side.sprocket.0].position_m,
        state.bodies[side.idler.0].position_m,
    );
    let below = |k: usize| {
        let c = state.bodies[side.shoes[k].0].position_m;
        let u = (c.x - a.x) / (b.x - a.x);
        (0.0..=1.0).contains(&u) && c.z < a.z + u * (b.z - a.z)
    };
    let n = side.shoes.len();
    let t: Vec<f64> = links
        .iter()
        .filter(|l| below(l.link) && below((l.link + 1) % n))
        .map(|l| l.tension_n)
        .collect();
    RunTension {
        links: t.len(),
        tension_mean_n: t.iter().sum::<f64>() / t.len().max(1) as f64,
        tension_min_n: t.iter().copied().fold(f64::INFINITY, f64::min),
        tension_max_n: t.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// The tensioner force against the pull of the two runs leaving the idler: the link
/// that brings the upper run onto the idler and the one that takes the lower run off it.
fn idler_balance(
    mech: &Mechanism,
    state: &State,
    side: &TrackSide,
    kind: TensionerKind,
) -> IdlerBalance {
    let n = side.shoes.len();
    let (first, last) = idler_wrap(mech, state, side);
    let tensioner = &mech.tensioners[side.tensioner];
    let (stroke, force) = tensioner.stroke_and_force(state);
    let push = {
        let m = &tensioner.frame1;
        let h = &state.bodies[m.body.expect("the slide is on the hull").0];
        h.orientation * m.pose.rotation * Vec3::x()
    };
    // The shoes on the idler and the idler are one free body along the slide: the
    // tensioner, the two cut links and gravity (normal to a level slide) act on it. Link
    // k joins shoe k (frame 1) to shoe k+1 (frame 2); its force on the wrapped shoe is
    // taken whole (tension and shear).
    let link_force_on = |link: usize, wrapped_is_frame2: bool| {
        let b = &mech.bushings[side.links[link]];
        let r = b.response(state);
        let frame1 = &state.bodies[b.frame1.body.expect("links join shoes").0];
        let f = frame1.orientation * b.frame1.pose.rotation * r.force_n;
        (-r.force_n.x, if wrapped_is_frame2 { f } else { -f })
    };
    let (t_up, f_up) = link_force_on((first + n - 1) % n, true);
    let (t_low, f_low) = link_force_on(last, false);
    let (p_up, p_low) = (-f_up.dot(&push), -f_low.dot(&push));
    let track_pull_n = p_up + p_low;
    IdlerBalance {
        side: side.name.to_string(),
        tensioner_kind: kind.label().to_string(),
        tensioner_force_n: force,
        travel_m: stroke,
        wrap_travel_m: side.wrap.idler_offset_m,
        track_pull_n,
        upper_run_tension_n: t_up,
        lower_run_tension_n: t_low,
        relative_error: (force - track_pull_n).abs() / force.abs().max(f64::MIN_POSITIVE),
    }
}
