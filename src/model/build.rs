//! The builder: a vehicle model file into a [`Mechanism`] — bodies, compliant joints,
//! torsion bars, the tensioner, the wrapped track and the contact model — placed in the
//! world frame at its design position.
//!
//! World frame (ROS REP-103): x forward, y left, z up. The vehicle drives towards world +x,
//! i.e. model −x, so a model point `(x, y, z)` sits at world `(−x, −y, z)`; the left track
//! (model y = −1.27 m) is at world y = +1.27 m. Joint frames have z along world +y.

use super::vehicle::{
    JointLockSpec, PointXz, ShoeCount, TensionerKind, TensionerSpec, VehicleSpec, WheelSpec,
};
use crate::engine::contact::dispatch::{
    ContactModel, Ground, Owner, PairLaw, ShoeContact, Teeth, WheelContact, WheelKind,
};
use crate::engine::contact::ground::Level;
use crate::engine::contact::pairs::{Collider, Shape, Side as ColliderSide};
use crate::engine::force::{Bushing, Tensioner};
use crate::engine::partition::Part;
use crate::engine::{Body, BodyId, BodyState, Marker, Mat3, Mechanism, Pose, Quat, State, Vec3};
use crate::modal::{ChainLayout, Span};
use crate::track::wrap::{PinCircle, Wrap, WrapError, WrapInput, wrap};
use nalgebra::{Rotation3, Vector2};

/// Choices a scenario makes about a model.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildOptions {
    /// One side with the hull (of half mass) held to the symmetry plane, or both sides.
    pub half: bool,
    /// How the tensioner holds the idler.
    pub tensioner: TensionerKind,
    /// Tensioner force (constant, or the spring's preload) per side [N].
    pub tensioner_force_n: f64,
    /// The drive holds the sprocket still (a parked vehicle), else it turns freely.
    pub sprocket_held: bool,
    /// Flat ground height, model (= world) z [m]; `None`: no ground.
    pub ground_z_m: Option<f64>,
    /// Gravity [m/s²] along world −z.
    pub gravity_mps2: f64,
    /// The fastest a shoe moves [m/s], for the pair finding's period
    /// ([`ContactSpec::pair_period_for`](crate::model::vehicle::ContactSpec::pair_period_for)).
    pub shoe_speed_mps: f64,
}

impl BuildOptions {
    /// The model at its design position and nothing else: half vehicle, its own tensioner
    /// force, sprocket held, no ground, no gravity (for checks and analytic spans).
    pub fn design(spec: &VehicleSpec) -> Self {
        Self {
            half: true,
            tensioner: spec.idler.tensioner.kind,
            tensioner_force_n: spec.idler.tensioner.force_n,
            sprocket_held: true,
            ground_z_m: None,
            gravity_mps2: 0.0,
            // Parked.
            shoe_speed_mps: crate::scenario::step_rule::shoe_speed_bound_mps(None),
        }
    }
}

/// The bodies and elements of one side.
#[derive(Debug, Clone)]
pub struct TrackSide {
    pub name: &'static str,
    pub sprocket: BodyId,
    /// Bushing index of the sprocket's revolute (its pin torque is the drive's).
    pub sprocket_joint: usize,
    pub idler: BodyId,
    pub arms: Vec<BodyId>,
    pub road_wheels: Vec<BodyId>,
    pub support_rolls: Vec<BodyId>,
    pub shoes: Vec<BodyId>,
    /// Index of the tensioner in `Mechanism::tensioners`.
    pub tensioner: usize,
    /// Bushing indices of the arm pivots (their pin angle is the arm angle).
    pub arm_joints: Vec<usize>,
    /// Bushing index of the link behind shoe k (shoe k → k+1).
    pub links: Vec<usize>,
    pub wrap: Wrap,
    /// The upper run's spans, sprocket → support rolls → idler.
    pub layout: ChainLayout,
}

/// A built vehicle at its design position, at rest.
#[derive(Debug, Clone)]
pub struct Vehicle {
    pub mechanism: Mechanism,
    pub initial: State,
    pub parts: VehicleParts,
}

/// Where the vehicle's parts are in the mechanism.
#[derive(Debug, Clone)]
pub struct VehicleParts {
    pub hull: BodyId,
    pub sides: Vec<TrackSide>,
    pub half: bool,
    /// How the tensioners were built.
    pub tensioner: TensionerKind,
}

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("the {side} track cannot be wrapped: {source}")]
    Wrap {
        side: &'static str,
        source: WrapError,
    },
}

/// The tensioner element of `kind`, the wrap having put the idler at `wrap_stroke_m`.
fn tensioner(
    name: String,
    slide: Marker,
    idler: Marker,
    opts: &BuildOptions,
    spec: &TensionerSpec,
    lock: &JointLockSpec,
    wrap_stroke_m: f64,
) -> Tensioner {
    let (force_n, stiffness_n_per_m, free_stroke_m, damping_ns_per_m) = match opts.tensioner {
        TensionerKind::ConstantForce => (
            opts.tensioner_force_n,
            0.0,
            wrap_stroke_m,
            spec.damping_ns_per_m,
        ),
        TensionerKind::Spring { preload_stroke_m } => (
            opts.tensioner_force_n,
            spec.stiffness_n_per_m,
            preload_stroke_m.unwrap_or(wrap_stroke_m),
            spec.damping_ns_per_m,
        ),
        TensionerKind::DesignLength { stroke_m } => (
            0.0,
            lock.stiffness_n_per_m,
            stroke_m.unwrap_or(wrap_stroke_m),
            lock.damping_ns_per_m,
        ),
    };
    Tensioner {
        name,
        frame1: slide,
        frame2: idler,
        force_n,
        stiffness_n_per_m,
        free_stroke_m,
        damping_ns_per_m,
    }
}

fn to_world(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(-x, -y, z)
}

/// Joint frame rotation: z along world +y.
fn lateral_z() -> Quat {
    Quat::from_axis_angle(&Vec3::x_axis(), -std::f64::consts::FRAC_PI_2)
}

struct Builder<'a> {
    spec: &'a VehicleSpec,
    opts: &'a BuildOptions,
    mech: Mechanism,
    bodies: Vec<BodyState>,
    colliders: Vec<Collider>,
    owners: Vec<Owner>,
    shoes: Vec<ShoeContact>,
    wheels: Vec<WheelContact>,
}

impl Builder<'_> {
    fn body(
        &mut self,
        name: String,
        mass_kg: f64,
        inertia: Vec3,
        position: Vec3,
        orientation: Quat,
    ) -> BodyId {
        self.mech.bodies.push(Body {
            name,
            mass_kg,
            inertia_kg_m2: inertia,
        });
        self.bodies.push(BodyState::at_rest(position, orientation));
        BodyId(self.mech.bodies.len() - 1)
    }

    fn wheel_body(&mut self, name: String, w: &WheelSpec, centre: Vec3) -> BodyId {
        self.body(
            name,
            w.mass_kg,
            Vec3::new(
                w.tilt_inertia_kg_m2,
                w.spin_inertia_kg_m2,
                w.tilt_inertia_kg_m2,
            ),
            centre,
            Quat::identity(),
        )
    }

    /// A marker on `body` at the world point `at` with the world rotation `rot`.
    fn marker(&self, body: BodyId, at: Vec3, rot: Quat) -> Marker {
        let b = &self.bodies[body.0];
        let q_inv = b.orientation.inverse();
        Marker::on(
            body,
            Pose::from_parts((q_inv * (at - b.position_m)).into(), q_inv * rot),
        )
    }

    /// A bushing joint between two bodies at the world point `at`, frame rotation `rot`.
    fn joint(
        &mut self,
        name: String,
        a: BodyId,
        b: BodyId,
        at: Vec3,
        rot: Quat,
        law: crate::engine::force::BushingLaw,
    ) -> usize {
        let (frame1, frame2) = (self.marker(a, at, rot), self.marker(b, at, rot));
        self.mech.bushings.push(Bushing {
            name,
            frame1,
            frame2,
            law,
        });
        self.mech.bushings.len() - 1
    }

    /// A wheel collider and its contact entry.
    fn wheel_contact(
        &mut self,
        body: BodyId,
        kind: WheelKind,
        radius_m: f64,
        collider_radius_m: f64,
        wheel: &WheelSpec,
        teeth: Option<Teeth>,
    ) {
        let width_m = wheel.width_m;
        self.owners.push(Owner::Wheel(self.wheels.len()));
        self.colliders.push(Collider {
            body,
            offset: Pose::identity(),
            shape: Shape::Cylinder {
                radius_m: collider_radius_m,
                half_width_m: 0.5 * width_m,
            },
            side: ColliderSide::Wheel,
        });
        self.wheels.push(WheelContact {
            body,
            kind,
            radius_m,
            width_m,
            stations: wheel.stations(self.spec.contact.stations_per_rim),
            gap_m: match wheel.rims {
                super::vehicle::Rims::Single => None,
                super::vehicle::Rims::Dual { gap_m } => Some(gap_m),
            },
            teeth,
        });
    }

    /// The bodies and elements of one side, its bodies marked as `part`'s.
    fn side(
        &mut self,
        hull: BodyId,
        name: &'static str,
        part: Part,
        track_y: f64,
    ) -> Result<TrackSide, BuildError> {
        let first_body = self.mech.bodies.len();
        let side = self.side_bodies(hull, name, track_y)?;
        for b in first_body..self.mech.bodies.len() {
            self.mech.partition.mark(BodyId(b), part);
        }
        Ok(side)
    }

    fn side_bodies(
        &mut self,
        hull: BodyId,
        name: &'static str,
        track_y: f64,
    ) -> Result<TrackSide, BuildError> {
        let s = self.spec;
        let lock = &s.joints;
        let at = |p: &PointXz| to_world(p.x, track_y, p.z);
        let joint_rot = lateral_z();

        let sprocket = self.wheel_body(
            format!("{name}_sprocket"),
            &s.sprocket.hub,
            at(&s.sprocket.centre_m),
        );
        let hold = if self.opts.sprocket_held {
            (lock.rot_stiffness_nm_per_rad, lock.rot_damping_nms_per_rad)
        } else {
            (0.0, 0.0)
        };
        let sprocket_joint = self.joint(
            format!("{name}_sprocket_revolute"),
            hull,
            sprocket,
            at(&s.sprocket.centre_m),
            joint_rot,
            lock.revolute(hold.0, hold.1, 0.0),
        );

        let mut rolls = Vec::new();
        for (k, p) in s.support_rolls.iter().enumerate() {
            let r = self.wheel_body(
                format!("{name}_support_roll_{}", k + 1),
                &s.support_roll,
                at(p),
            );
            self.joint(
                format!("{name}_support_roll_{}_revolute", k + 1),
                hull,
                r,
                at(p),
                joint_rot,
                lock.revolute(0.0, 0.0, 0.0),
            );
            rolls.push(r);
        }

        // Road wheels on trailing arms: the pivot ahead of and above the wheel.
        let rw = &s.road_wheel;
        let (mut arms, mut wheels, mut arm_joints) = (Vec::new(), Vec::new(), Vec::new());
        // Wheel up is a positive pin rotation about world +y; the preload holds it down.
        let unload = -rw.spring.preload_nm / rw.spring.stiffness_nm_per_rad.max(f64::MIN_POSITIVE);
        for (k, st) in s.stations.iter().enumerate() {
            let a = st.arm_angle_deg.to_radians();
            let w = st.wheel_m;
            let pivot = PointXz {
                x: w.x - rw.arm.length_m * a.cos(),
                z: w.z + rw.arm.length_m * a.sin(),
            };
            let mid = PointXz {
                x: 0.5 * (w.x + pivot.x),
                z: 0.5 * (w.z + pivot.z),
            };
            let arm = self.body(
                format!("{name}_arm_{}", k + 1),
                rw.arm.mass_kg,
                Vec3::new(
                    rw.arm.tilt_inertia_kg_m2,
                    rw.arm.spin_inertia_kg_m2,
                    rw.arm.tilt_inertia_kg_m2,
                ),
                at(&mid),
                Quat::identity(),
            );
            let j = self.joint(
                format!("{name}_arm_{}_pivot", k + 1),
                hull,
                arm,
                at(&pivot),
                joint_rot,
                lock.revolute(
                    rw.spring.stiffness_nm_per_rad,
                    rw.damper_nms_per_rad,
                    unload,
                ),
            );
            let wheel = self.wheel_body(format!("{name}_road_wheel_{}", k + 1), &rw.wheel, at(&w));
            self.joint(
                format!("{name}_road_wheel_{}_revolute", k + 1),
                arm,
                wheel,
                at(&w),
                joint_rot,
                lock.revolute(0.0, 0.0, 0.0),
            );
            arms.push(arm);
            wheels.push(wheel);
            arm_joints.push(j);
        }

        // The track wrap (model x–z plane) decides the idler's place on its slide.
        let id = &s.idler;
        let slide = id.slide_angle_deg.to_radians();
        let face = s.track.pad.wheel_face_offset_m;
        // Shoes lie on a wheel as chords: with the pins on a circle of radius
        // sqrt((r + face)² + (l/2)²) the middle of each shoe's wheel face just touches it.
        let half_pitch = 0.5 * s.track.shoe.pitch_m;
        let pin_circle = |r: f64| (r + face).hypot(half_pitch);
        let circle = |name: &str, c: &PointXz, r: f64| PinCircle {
            name: name.into(),
            centre_m: Vector2::new(c.x, c.z),
            radius_m: r,
        };
        let mut circles = vec![circle(
            "sprocket",
            &s.sprocket.centre_m,
            s.sprocket.pitch_radius_m,
        )];
        for (k, p) in s.support_rolls.iter().enumerate() {
            circles.push(circle(
                &format!("support_roll_{}", k + 1),
                p,
                pin_circle(s.support_roll.radius_m),
            ));
        }
        let idler_index = circles.len();
        circles.push(circle("idler", &id.centre_m, pin_circle(id.wheel.radius_m)));
        for (k, st) in s.stations.iter().enumerate() {
            circles.push(circle(
                &format!("road_wheel_{}", k + 1),
                &st.wheel_m,
                pin_circle(rw.wheel.radius_m),
            ));
        }
        let input = WrapInput {
            circles,
            idler: idler_index,
            idler_slide_dir: Vector2::new(slide.cos(), slide.sin()),
            idler_travel_m: (id.travel_min_m, id.travel_max_m),
            pitch_m: s.track.shoe.pitch_m,
            shoes: match s.track.shoes {
                ShoeCount::Auto => None,
                ShoeCount::Count(n) => Some(n),
            },
        };
        let wrapped = wrap(&input).map_err(|source| BuildError::Wrap { side: name, source })?;

        let idler_centre = PointXz {
            x: wrapped.idler_centre_m.x,
            z: wrapped.idler_centre_m.y,
        };
        let idler = self.wheel_body(format!("{name}_idler"), &id.wheel, at(&idler_centre));
        // Slide frame on the hull at the nominal centre: x along the push, z lateral.
        let push = to_world(slide.cos(), 0.0, slide.sin());
        let slide_rot =
            Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Mat3::from_columns(&[
                push,
                Vec3::y().cross(&push),
                Vec3::y(),
            ])));
        let nominal = at(&id.centre_m);
        let slide_frame = self.marker(hull, nominal, slide_rot);
        let idler_frame = self.marker(idler, at(&idler_centre), slide_rot);
        self.mech.bushings.push(Bushing {
            name: format!("{name}_idler_slide"),
            frame1: slide_frame.clone(),
            frame2: idler_frame.clone(),
            law: lock.slide_pin(),
        });
        self.mech.tensioners.push(tensioner(
            format!("{name}_tensioner"),
            slide_frame,
            idler_frame,
            self.opts,
            &id.tensioner,
            lock,
            wrapped.idler_offset_m,
        ));
        let tensioner = self.mech.tensioners.len() - 1;

        // Shoes: x along the loop, y = −world y (the pin), z outward.
        let shoe = &s.track.shoe;
        let mut shoes = Vec::with_capacity(wrapped.shoes.len());
        for (k, p) in wrapped.shoes.iter().enumerate() {
            let (sa, ca) = p.angle_rad.sin_cos();
            let axes = Mat3::from_columns(&[
                Vec3::new(-ca, 0.0, sa),
                Vec3::new(0.0, -1.0, 0.0),
                Vec3::new(sa, 0.0, ca),
            ]);
            let q = Quat::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
            let id = self.body(
                format!("{name}_shoe_{}", k + 1),
                shoe.mass_kg,
                shoe.inertia_body(),
                to_world(p.centre_m.x, track_y, p.centre_m.y),
                q,
            );
            shoes.push(id);
            self.shoe_contact(id);
        }
        let n = shoes.len();
        let link = s.track.link.law();
        let mut links = Vec::with_capacity(n);
        for k in 0..n {
            self.mech.bushings.push(Bushing {
                name: format!("{name}_link_{}", k + 1),
                frame1: Marker::on(shoes[k], shoe.pin_frame(1.0)),
                frame2: Marker::on(shoes[(k + 1) % n], shoe.pin_frame(-1.0)),
                law: link.clone(),
            });
            links.push(self.mech.bushings.len() - 1);
        }

        // Wheels the shoes meet.
        let teeth = Teeth {
            count: s.sprocket.teeth,
            pitch_radius_m: s.sprocket.pitch_radius_m,
            tooth_radius_m: s.sprocket.tooth_radius_m,
            seat_phase_rad: seat_phase(&wrapped, &s.sprocket.centre_m),
        };
        let sp = &s.sprocket;
        self.wheel_contact(
            sprocket,
            WheelKind::Sprocket,
            sp.hub.radius_m,
            sp.pitch_radius_m + sp.tooth_radius_m,
            &sp.hub,
            Some(teeth),
        );
        self.wheel_contact(
            idler,
            WheelKind::Idler,
            id.wheel.radius_m,
            id.wheel.radius_m,
            &id.wheel,
            None,
        );
        for &w in &wheels {
            self.wheel_contact(
                w,
                WheelKind::RoadWheel,
                rw.wheel.radius_m,
                rw.wheel.radius_m,
                &rw.wheel,
                None,
            );
        }
        for &r in &rolls {
            let roll = &s.support_roll;
            self.wheel_contact(
                r,
                WheelKind::SupportRoll,
                roll.radius_m,
                roll.radius_m,
                roll,
                None,
            );
        }

        let mut ends = vec![(s.sprocket.centre_m.x, "sprocket".to_string(), sprocket)];
        for (k, (p, &r)) in s.support_rolls.iter().zip(&rolls).enumerate() {
            ends.push((p.x, format!("support_roll_{}", k + 1), r));
        }
        ends.push((wrapped.idler_centre_m.x, "idler".into(), idler));
        let layout = upper_run_layout(&s.sprocket.centre_m, &wrapped, &shoes, &links, &ends);
        Ok(TrackSide {
            name,
            sprocket,
            sprocket_joint,
            idler,
            arms,
            road_wheels: wheels,
            support_rolls: rolls,
            shoes,
            tensioner,
            arm_joints,
            links,
            wrap: wrapped,
            layout,
        })
    }

    /// Contact data and pair-finding collider of a shoe.
    fn shoe_contact(&mut self, body: BodyId) {
        let l = self.spec.track.shoe.pitch_m;
        let pad = &self.spec.track.pad;
        let (face, ground) = (pad.wheel_face_offset_m, pad.ground_face_offset_m);
        let (na, nc) = (pad.ground_samples_along, pad.ground_samples_across);
        let ground_points_m: Vec<Vec3> = (0..na)
            .flat_map(|i| {
                (0..nc).map(move |j| {
                    Vec3::new(
                        l * ((i as f64 + 0.5) / na as f64 - 0.5),
                        pad.width_m * ((j as f64 + 0.5) / nc as f64 - 0.5),
                        ground,
                    )
                })
            })
            .collect();
        self.owners.push(Owner::Shoe(self.shoes.len()));
        self.colliders.push(Collider {
            body,
            offset: Pose::translation(0.0, 0.0, 0.5 * (ground - face)),
            shape: Shape::Cuboid {
                half_extents_m: [0.5 * l, 0.5 * pad.width_m, 0.5 * (ground + face)],
            },
            side: ColliderSide::Shoe,
        });
        self.shoes.push(ShoeContact {
            body,
            wheel_face_m: [
                Vec3::new(-0.5 * l, 0.0, -face),
                Vec3::new(0.5 * l, 0.0, -face),
            ],
            pin_m: Vec3::new(0.5 * l, 0.0, 0.0),
            pin_radius_m: pad.pin_radius_m,
            width_m: pad.width_m,
            // The horn stands on the wheel face (inside the loop, −z): it meets a rim's
            // inner face along its height, so at half of it.
            horn: pad
                .guide_horn
                .map(|h| (Vec3::new(0.0, 0.0, -face - 0.5 * h.height_m), h.width_m)),
            ground_reach_m: ground_points_m.iter().map(|p| p.norm()).fold(0.0, f64::max),
            ground_points_m,
        });
    }
}

/// Angle of a pin seat of the sprocket (body x towards body z, i.e. world −x towards +z)
/// that matches the wrap: the first pin, which sits on the sprocket where the upper run
/// leaves it.
fn seat_phase(w: &Wrap, centre: &PointXz) -> f64 {
    let p = w.pins_m[0];
    // Model (x, z) → world (−x, z): body x is world x, so the angle is atan2(z, −x).
    (p.y - centre.z).atan2(-(p.x - centre.x))
}

/// The upper run (shoes above the sprocket–idler centre line, between their centres) and
/// its spans between consecutive `ends` (wheels at model x, sprocket first, idler last):
/// spans are counted between wheel centres, as the study does (18 + 13 shoes on the
/// default tank).
fn upper_run_layout(
    sprocket: &PointXz,
    w: &Wrap,
    shoes: &[BodyId],
    links: &[usize],
    ends: &[(f64, String, BodyId)],
) -> ChainLayout {
    let (x0, x1) = (sprocket.x, w.idler_centre_m.x);
    let above = |c: &Vector2<f64>| {
        c.y > sprocket.z + (w.idler_centre_m.y - sprocket.z) * (c.x - x0) / (x1 - x0)
    };
    let upper: Vec<usize> = (0..shoes.len())
        .filter(|&k| above(&w.shoes[k].centre_m) && (x0..x1).contains(&w.shoes[k].centre_m.x))
        .collect();
    // Along the run (world −x, towards the idler), lateral = the shoes' y, normal up.
    let axes = Mat3::from_columns(&[-Vec3::x(), -Vec3::y(), Vec3::z()]);
    let span_of = |index: usize,
                   ks: &[usize],
                   from: &(f64, String, BodyId),
                   to: &(f64, String, BodyId)| Span {
        index,
        from: from.1.clone(),
        to: to.1.clone(),
        shoes: ks.iter().map(|&k| shoes[k]).collect(),
        links: ks.windows(2).map(|p| links[p[0]]).collect(),
        axes,
        ends: Some([from.2, to.2]),
    };
    let spans = ends
        .windows(2)
        .enumerate()
        .map(|(i, pair)| {
            let ks: Vec<usize> = upper
                .iter()
                .copied()
                .filter(|&k| (pair[0].0..pair[1].0).contains(&w.shoes[k].centre_m.x))
                .collect();
            span_of(i + 1, &ks, &pair[0], &pair[1])
        })
        .collect();
    let run = span_of(0, &upper, &ends[0], &ends[ends.len() - 1]);
    ChainLayout {
        vertical_spans: spans,
        run,
        run_span: None,
        hull: None,
        mirror_run: Vec::new(),
    }
}

impl VehicleSpec {
    /// Builds the vehicle at its design position: the track wrapped with the idler where
    /// the loop closes, everything at rest.
    pub fn build(&self, opts: &BuildOptions) -> Result<Vehicle, BuildError> {
        let mut b = Builder {
            spec: self,
            opts,
            mech: Mechanism::new(Vec::new(), Vec3::new(0.0, 0.0, -opts.gravity_mps2)),
            bodies: Vec::new(),
            colliders: Vec::new(),
            owners: Vec::new(),
            shoes: Vec::new(),
            wheels: Vec::new(),
        };
        let share = if opts.half { 0.5 } else { 1.0 };
        let h = &self.hull;
        let hull_at = to_world(h.cg_m.x, 0.0, h.cg_m.z);
        let hull = b.body(
            "hull".into(),
            share * h.mass_kg,
            share * Vec3::new(h.inertia_kg_m2.x, h.inertia_kg_m2.y, h.inertia_kg_m2.z),
            hull_at,
            Quat::identity(),
        );
        if opts.half {
            // Held to the symmetry plane: free in x, z and pitch.
            let frame1 = Marker::ground(Pose::from_parts(hull_at.into(), lateral_z()));
            let frame2 = b.marker(hull, hull_at, lateral_z());
            b.mech.bushings.push(Bushing {
                name: "hull_symmetry_plane".into(),
                frame1,
                frame2,
                law: self.joints.planar(),
            });
        }
        let mut sides = vec![b.side(hull, "left", Part::LeftTrack, self.track_y_m)?];
        sides[0].layout.hull = Some(hull);
        if !opts.half {
            sides.push(b.side(hull, "right", Part::RightTrack, -self.track_y_m)?);
            sides[0].layout.mirror_run = sides[1].layout.run.shoes.clone();
        }
        let c = &self.contact;
        let pair = |p: &super::vehicle::PairSpec| PairLaw {
            normal: p.normal,
            friction: p.friction,
        };
        b.mech.contact = Some(ContactModel {
            shoes: b.shoes,
            wheels: b.wheels,
            colliders: b.colliders,
            owners: b.owners,
            road_wheel: pair(&c.shoe_road_wheel),
            sprocket: pair(&c.shoe_sprocket),
            idler: pair(&c.shoe_idler),
            support_roll: pair(&c.shoe_support_roll),
            ground: opts.ground_z_m.map(|z| Ground {
                surface: std::sync::Arc::new(Level { height_m: z }),
                law: pair(&c.shoe_ground),
                stick: c.shoe_ground.stick,
            }),
            guide: c.guide,
            prediction_m: c.prediction_m,
            pair_period_s: c.pair_period_for(opts.shoe_speed_mps),
        });
        // Rebuild gravity now that all bodies exist.
        b.mech.gravity = crate::engine::force::Gravity::new(
            Vec3::new(0.0, 0.0, -opts.gravity_mps2),
            &b.mech.bodies,
        );
        Ok(Vehicle {
            mechanism: b.mech,
            initial: State::new(0.0, b.bodies),
            parts: VehicleParts {
                hull,
                sides,
                half: opts.half,
                tensioner: opts.tensioner,
            },
        })
    }
}
