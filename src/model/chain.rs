//! The straight-chain rig: a row of shoes along world x, held so that the analytic chain
//! models apply exactly (docs/src/physics/formulation.md). It is trackdyn's counterpart of a track test
//! rig — one span of track, no vehicle.
//!
//! Boundary conditions: the centres of the first and last shoe are held in the two
//! transverse directions (world y lateral, z normal) and are free along the chain; a dead
//! load equal to the tension pulls the outer pin of each end shoe outward along x; the
//! roll of the end shoes is held; all other rotations are free. The holds are stiff
//! bushings to the ground.

use super::chain_models::{ChainModels, ChainSpan};
use super::track::{LinkSpec, ShoeSpec};
use crate::engine::force::{Bushing, BushingLaw, ConstantLoad, Tensioner};
use crate::engine::{Body, BodyId, BodyState, Marker, Mat3, Mechanism, Pose, State, Vec3};
use crate::input::Checker;
use crate::modal::{ChainLayout, Span};
use crate::output::AnalyticReport;
use serde::{Deserialize, Serialize};

/// The stiff holds of the end shoes.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AnchorSpec {
    /// Lateral and normal stiffness of the centre hold [N/m].
    pub stiffness_n_per_m: f64,
    /// Roll stiffness of the hold [N·m/rad].
    pub rot_stiffness_nm_per_rad: f64,
}

/// A straight chain of identical shoes under tension.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StraightChainSpec {
    pub shoes: usize,
    pub shoe: ShoeSpec,
    pub link: LinkSpec,
    /// Chain tension, applied as the end dead loads [N].
    pub tension_n: f64,
    pub anchor: AnchorSpec,
    /// A spring tensioner at the last shoe instead of its dead load: rate [N/m], carrying
    /// the tension at the built state; the first shoe's centre is then held along the chain
    /// too, so the span's length is held by the spring and the links in series (Irvine's
    /// cable, `analytic::irvine`). Default: dead loads at both ends.
    #[serde(default)]
    pub end_spring_n_per_m: Option<f64>,
}

/// The built rig: mechanism, its static equilibrium and the chain layout for modes.
#[derive(Debug, Clone)]
pub struct StraightChain {
    pub mechanism: Mechanism,
    pub equilibrium: State,
    pub layout: ChainLayout,
}

impl StraightChainSpec {
    pub fn check(&self, c: &mut Checker, field: &str) {
        if self.shoes < 3 {
            c.fail(
                format!("{field}.shoes"),
                format!(
                    "must be at least 3 (two held ends and a free shoe), got {}",
                    self.shoes
                ),
            );
        }
        self.shoe.check(c, &format!("{field}.shoe"));
        self.link.check(c, &format!("{field}.link"));
        c.non_negative(&format!("{field}.tension_n"), self.tension_n);
        c.positive(
            &format!("{field}.anchor.stiffness_n_per_m"),
            self.anchor.stiffness_n_per_m,
        );
        c.positive(
            &format!("{field}.anchor.rot_stiffness_nm_per_rad"),
            self.anchor.rot_stiffness_nm_per_rad,
        );
        if let Some(k) = self.end_spring_n_per_m {
            c.positive(&format!("{field}.end_spring_n_per_m"), k);
        }
    }

    /// Pin-to-pin distance at equilibrium: the pitch plus the axial link stretch `T/k_x` [m].
    pub fn loaded_pitch_m(&self) -> f64 {
        self.shoe.pitch_m + self.tension_n / self.link.stiffness_n_per_m.x
    }

    /// Distance between the held centres of the end shoes [m].
    pub fn held_length_m(&self) -> f64 {
        (self.shoes - 1) as f64 * self.loaded_pitch_m()
    }

    /// Builds the rig under gravity `gravity_mps2` (world) at its static equilibrium, which
    /// is exact when gravity is off: every link stretched by `T/k_x`, shoes aligned.
    pub fn build(&self, gravity_mps2: Vec3) -> StraightChain {
        let n = self.shoes;
        let pitch = self.loaded_pitch_m();
        let x_of = |i: usize| (i as f64 - 0.5 * (n - 1) as f64) * pitch;
        let bodies = (0..n)
            .map(|i| Body {
                name: format!("shoe_{}", i + 1),
                mass_kg: self.shoe.mass_kg,
                inertia_kg_m2: self.shoe.inertia_body(),
            })
            .collect();
        let mut mech = Mechanism::new(bodies, gravity_mps2);
        let law = self.link.law();
        for i in 0..n - 1 {
            mech.bushings.push(Bushing {
                name: format!("link_{}_{}", i + 1, i + 2),
                frame1: Marker::on(BodyId(i), self.shoe.pin_frame(1.0)),
                frame2: Marker::on(BodyId(i + 1), self.shoe.pin_frame(-1.0)),
                law: law.clone(),
            });
        }
        let (k, kr) = (
            self.anchor.stiffness_n_per_m,
            self.anchor.rot_stiffness_nm_per_rad,
        );
        let hold = |axial: f64| BushingLaw {
            stiffness_n_per_m: Vec3::new(axial, k, k),
            damping_ns_per_m: Vec3::zeros(),
            rot_stiffness_nm_per_rad: Vec3::new(kr, 0.0, 0.0),
            rot_damping_nms_per_rad: Vec3::zeros(),
            unload_angle_rad: 0.0,
        };
        for (i, end, name) in [(0, -1.0, "first"), (n - 1, 1.0, "last")] {
            let spring = self.end_spring_n_per_m;
            mech.bushings.push(Bushing {
                name: format!("hold_{name}"),
                frame1: Marker::ground(Pose::translation(x_of(i), 0.0, 0.0)),
                frame2: Marker::on(BodyId(i), Pose::identity()),
                law: hold(if spring.is_some() && i == 0 { k } else { 0.0 }),
            });
            if let (Some(rate), true) = (spring, i == n - 1) {
                let pin = Pose::translation(x_of(i) + 0.5 * self.shoe.pitch_m, 0.0, 0.0);
                mech.tensioners.push(Tensioner {
                    name: "tensioner".into(),
                    frame1: Marker::ground(pin),
                    frame2: Marker::on(BodyId(i), self.shoe.pin_frame(1.0)),
                    force_n: self.tension_n,
                    stiffness_n_per_m: rate,
                    free_stroke_m: 0.0,
                    damping_ns_per_m: 0.0,
                });
                continue;
            }
            mech.loads.push(ConstantLoad {
                name: format!("tension_{name}"),
                body: BodyId(i),
                point_body_m: Vec3::new(0.5 * end * self.shoe.pitch_m, 0.0, 0.0),
                force_world_n: Vec3::new(end * self.tension_n, 0.0, 0.0),
                torque_world_nm: Vec3::zeros(),
            });
        }
        let equilibrium = State::new(
            0.0,
            (0..n)
                .map(|i| BodyState::at_rest(Vec3::new(x_of(i), 0.0, 0.0), Default::default()))
                .collect(),
        );
        let span = Span {
            index: 1,
            from: "shoe_1".into(),
            to: format!("shoe_{n}"),
            shoes: (0..n).map(BodyId).collect(),
            links: (0..n - 1).collect(),
            axes: Mat3::identity(),
            ends: None,
        };
        let layout = ChainLayout {
            vertical_spans: vec![span.clone()],
            run: span,
            run_span: Some(1),
            hull: None,
            mirror_run: Vec::new(),
        };
        StraightChain {
            mechanism: mech,
            equilibrium,
            layout,
        }
    }

    /// Length of the string model of this rig [m]. The end shoes are levers pinned at
    /// their centres with the tension at both pins; balancing the end shoe's moments
    /// (`(l/2)·T·φ₁ = T·l·φ₀`) gives the string the end condition `w = (l/4)·w'` at the
    /// inner pin, i.e. a node l/4 inboard of each held centre: `L = (n − 1.5)·l`.
    pub fn string_length_m(&self) -> f64 {
        (self.shoes as f64 - 1.5) * self.loaded_pitch_m()
    }

    /// The analytic chain models for this rig's parameters and boundary conditions.
    pub fn analytic(&self, tension_n: f64) -> AnalyticReport {
        let span = ChainSpan {
            index: 1,
            shoes: self.shoes,
            model_shoes: self.shoes,
            length_m: self.held_length_m(),
            string_length_m: self.string_length_m(),
            tension_n,
        };
        let mut report = ChainModels {
            shoe: &self.shoe,
            link: &self.link,
        }
        .report(&[span], self.shoes, self.held_length_m(), tension_n);
        // The rig's end shoes roll on their anchors' springs, not held rigidly.
        report.torsion_chain_hz = crate::analytic::torsion_chain_end_springs_hz(
            self.link.rot_stiffness_nm_per_rad.x,
            self.shoe.inertia_kg_m2.along_track,
            self.shoes,
            self.anchor.rot_stiffness_nm_per_rad,
        );
        report
    }
}
