//! Serde types of a vehicle model file (`models/*.ron`) and their validation.
//!
//! Positions are in the vehicle model frame of the reference study (its Adams/ATV frame):
//! origin on the mid-plane at the sprocket axis, x rearward (sprocket → idler), y to the
//! right, z up; the left track's mid-plane at `track_y_m`. Points in the track plane are
//! given as `(x, z)`. One side is described; the other is its mirror image in y.

use super::track::{LinkSpec, ShoeSpec};
use crate::engine::contact::friction::FrictionLaw;
use crate::engine::contact::guide::GuideLaw;
use crate::engine::contact::law::NormalLaw;
use crate::input::{Checker, InputError, parse_ron};
use serde::{Deserialize, Serialize};

/// A point in the track plane (model x, z) [m].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PointXz {
    pub x: f64,
    pub z: f64,
}

/// Principal inertia of a body about its centre of mass, model axes [kg·m²].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// How a wheel's width meets the shoes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Rims {
    /// One rim of the wheel's width.
    #[default]
    Single,
    /// Two rims of `(width − gap)/2` each, straddling the shoes' guide horns in the gap.
    Dual { gap_m: f64 },
}

/// A wheel (sprocket, idler, road wheel, support roll): spins about the lateral axis.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSpec {
    /// Radius of the surface the shoes' wheel faces roll on [m].
    pub radius_m: f64,
    /// Overall width across the rims [m].
    pub width_m: f64,
    #[serde(default)]
    pub rims: Rims,
    pub mass_kg: f64,
    /// About the axle and about a diameter [kg·m²].
    pub spin_inertia_kg_m2: f64,
    pub tilt_inertia_kg_m2: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HullSpec {
    /// Mass of the whole hull (both sides' share; a half vehicle takes half) [kg].
    pub mass_kg: f64,
    pub inertia_kg_m2: Inertia,
    /// Centre of mass, model frame (y = 0 on the mid-plane) [m].
    pub cg_m: PointXz,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SprocketSpec {
    pub centre_m: PointXz,
    /// Hub: the wheel the shoes' inner faces can touch between the teeth.
    pub hub: WheelSpec,
    pub teeth: usize,
    /// Radius of the pin seats [m]; `pitch / (2 sin(π/teeth))` for a chain that fits.
    pub pitch_radius_m: f64,
    /// Teeth are circles centred between the seats at the pitch radius [m].
    pub tooth_radius_m: f64,
}

/// How the tensioner holds the idler on its slide while the vehicle settles (ATV's
/// "tensioner setup").
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum TensionerKind {
    /// A constant force along the slide, the idler free: the study's force balance
    /// `T = F/(1 + cos α)`.
    #[default]
    ConstantForce,
    /// ATV's "Tensioner Force": a spring-damper of rate `stiffness_n_per_m` carrying the
    /// force as its preload with the idler at `preload_stroke_m` from its nominal centre
    /// (default: where the wrap put it); the idler then moves as the track settles, and
    /// the force with it.
    Spring {
        #[serde(default)]
        preload_stroke_m: Option<f64>,
    },
    /// ATV's "Tensioner Design Length": the idler held on its slide by the joint-lock
    /// stiffness at `stroke_m` from its nominal centre (default: where the wrap put it);
    /// the force is whatever the track pulls.
    DesignLength {
        #[serde(default)]
        stroke_m: Option<f64>,
    },
}

impl TensionerKind {
    /// The name the settle report uses (`constant_force`, `spring`, `design_length`).
    pub fn label(&self) -> &'static str {
        match self {
            Self::ConstantForce => "constant_force",
            Self::Spring { .. } => "spring",
            Self::DesignLength { .. } => "design_length",
        }
    }
}

/// The idler's tensioner: a force along the slide, a spring rate for the `Spring` kind, a
/// damper.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TensionerSpec {
    #[serde(default)]
    pub kind: TensionerKind,
    /// The constant force, or the spring's preload [N].
    pub force_n: f64,
    /// Rate of the `Spring` kind [N/m] (the others ignore it).
    pub stiffness_n_per_m: f64,
    pub damping_ns_per_m: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct IdlerSpec {
    /// Nominal centre (the slide's zero) [m].
    pub centre_m: PointXz,
    pub wheel: WheelSpec,
    /// Direction the tensioner pushes the idler, from +x (rearward) towards +z [°].
    pub slide_angle_deg: f64,
    /// Allowed travel along the slide from the nominal centre [m].
    pub travel_min_m: f64,
    pub travel_max_m: f64,
    pub tensioner: TensionerSpec,
}

/// Torsion bar of a road-wheel arm: torque `preload + k·(angle − design angle)` holding the
/// wheel down.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionSpringSpec {
    pub stiffness_nm_per_rad: f64,
    /// Torque at the design arm angle [N·m].
    pub preload_nm: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Pivot to wheel centre [m].
    pub length_m: f64,
    pub mass_kg: f64,
    /// About the pivot axis (lateral) and the two others, at its centre of mass [kg·m²].
    pub spin_inertia_kg_m2: f64,
    pub tilt_inertia_kg_m2: f64,
}

/// A road-wheel station template: wheel on a trailing arm with torsion bar and damper.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoadWheelSpec {
    pub wheel: WheelSpec,
    pub arm: ArmSpec,
    pub spring: TorsionSpringSpec,
    /// Rotational damper of the arm [N·m·s/rad].
    pub damper_nms_per_rad: f64,
}

/// Where a station sits: the wheel centre at the design position and the arm's angle.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    pub wheel_m: PointXz,
    /// Angle of the arm below the horizontal, pivot → wheel pointing rearward [°].
    pub arm_angle_deg: f64,
}

/// Shoe geometry for contacts and wrapping, relative to the pin line.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PadSpec {
    pub width_m: f64,
    /// From the pin line to the face the wheels roll on (inside the loop) [m].
    pub wheel_face_offset_m: f64,
    /// From the pin line to the ground face (outside the loop) [m].
    pub ground_face_offset_m: f64,
    pub pin_radius_m: f64,
    /// Sample points on the ground face: along the shoe × across it.
    pub ground_samples_along: usize,
    pub ground_samples_across: usize,
    /// The guide horn on the shoe's centre line, standing on the wheel face; in a dual-rim
    /// wheel's gap it meets the rims' inner faces (`contact.guide`'s law, the clearance
    /// from the gap). Without it, or on a single-rim wheel, the guide is the lumped spring
    /// at the shoe's centre.
    #[serde(default)]
    pub guide_horn: Option<GuideHornSpec>,
}

/// A shoe's guide horn.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GuideHornSpec {
    /// Across the track [m].
    pub width_m: f64,
    /// Above the wheel face [m].
    pub height_m: f64,
}

/// How many shoes: a count, or the count that closes the loop nearest the nominal idler.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
pub enum ShoeCount {
    Auto,
    Count(usize),
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    pub shoes: ShoeCount,
    pub shoe: ShoeSpec,
    pub link: LinkSpec,
    pub pad: PadSpec,
}

/// Stiffness of the locked axes of the compliant joints.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct JointLockSpec {
    pub stiffness_n_per_m: f64,
    pub damping_ns_per_m: f64,
    pub rot_stiffness_nm_per_rad: f64,
    pub rot_damping_nms_per_rad: f64,
}

/// Normal law and friction of one pair kind.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    pub normal: NormalLaw,
    pub friction: FrictionLaw,
    /// Elastic–plastic stiction (shoe–ground only): the sample points stick to where they
    /// touched down, so the lower run does not creep under traction.
    #[serde(default)]
    pub stick: Option<crate::engine::contact::stick::StickLaw>,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    pub shoe_road_wheel: PairSpec,
    pub shoe_sprocket: PairSpec,
    pub shoe_idler: PairSpec,
    pub shoe_support_roll: PairSpec,
    pub shoe_ground: PairSpec,
    /// Lateral guidance of the shoes by every wheel that presses on them.
    pub guide: GuideLaw,
    /// Contact stations across each rim (Gauss–Legendre points, 1 to 4): 1 is the rim's
    /// mid-plane; 2 or more carry the roll moment of a face pressed unevenly, the roll
    /// stiffness of an even elastic line load exactly.
    #[serde(default = "one_station")]
    pub stations_per_rim: usize,
    /// Pair finding: shoe–wheel gaps up to this distance count as pairs [m]. It must cover
    /// what a shoe travels between two findings (the scenario's step is checked for it).
    #[serde(default = "default_prediction_m")]
    pub prediction_m: f64,
    /// Pairs are found again at the first step boundary this long after the last finding
    /// [s]. Default: half the time the fastest shoe takes to cross `prediction_m`
    /// ([`ContactSpec::pair_period_for`]; 0.53 ms on a 2.5 m/s ride, 2.5 ms parked).
    #[serde(default)]
    pub pair_period_s: Option<f64>,
}

impl ContactSpec {
    /// The pair finding's period for shoes that move at most `shoe_speed_mps`: the model's,
    /// or half the time such a shoe takes to cross the prediction distance. Rounded to
    /// whole steps (`contact::history::pair_interval_s`, at most half a step more) the
    /// interval then stays below that time at any step shorter than it, so no gap closes
    /// unseen (`scenario::step_rule`). Found every 2e-4 s before, the pairs took 5–7 % of
    /// `smoke_short`'s ride in rapier's narrow phase.
    pub fn pair_period_for(&self, shoe_speed_mps: f64) -> f64 {
        self.pair_period_s
            .unwrap_or(0.5 * self.prediction_m / shoe_speed_mps)
    }
}

fn one_station() -> usize {
    1
}

fn default_prediction_m() -> f64 {
    0.01
}

/// Ground sample points along or across a shoe, at most (each is a contact element on
/// every shoe: more is a typing slip, not resolution).
pub const MAX_GROUND_SAMPLES: usize = 16;

/// Shoes on one side, at most (a tank has 70–110).
pub const MAX_SHOES: usize = 1000;

/// A vehicle model file (`Vehicle(..)` in RON).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename = "Vehicle")]
pub struct VehicleSpec {
    pub name: String,
    pub hull: HullSpec,
    /// Lateral position of the left track's mid-plane, model y [m].
    pub track_y_m: f64,
    pub sprocket: SprocketSpec,
    pub idler: IdlerSpec,
    pub road_wheel: RoadWheelSpec,
    /// Stations from the idler side (road wheel 1) to the sprocket side.
    pub stations: Vec<StationSpec>,
    pub support_roll: WheelSpec,
    /// Support roll centres from the sprocket towards the idler.
    pub support_rolls: Vec<PointXz>,
    pub track: TrackSpec,
    pub joints: JointLockSpec,
    pub contact: ContactSpec,
}

impl WheelSpec {
    /// The contact stations across the rims with `per_rim` Gauss–Legendre points each:
    /// offsets from the mid-plane along the axis and weights (summing to 1, each rim's share
    /// its width's).
    pub fn stations(&self, per_rim: usize) -> Vec<crate::engine::contact::dispatch::Station> {
        // Nodes on [−1, 1] and weights (summing to 2).
        let (nodes, weights): (&[f64], &[f64]) = match per_rim {
            1 => (&[0.0], &[2.0]),
            2 => (
                &[-0.577_350_269_189_625_8, 0.577_350_269_189_625_8],
                &[1.0, 1.0],
            ),
            3 => (
                &[-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
                &[5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0],
            ),
            _ => (
                &[
                    -0.861_136_311_594_052_6,
                    -0.339_981_043_584_856_3,
                    0.339_981_043_584_856_3,
                    0.861_136_311_594_052_6,
                ],
                &[
                    0.347_854_845_137_453_9,
                    0.652_145_154_862_546_1,
                    0.652_145_154_862_546_1,
                    0.347_854_845_137_453_9,
                ],
            ),
        };
        let rims: Vec<(f64, f64)> = match self.rims {
            Rims::Single => vec![(0.0, self.width_m)],
            Rims::Dual { gap_m } => {
                let w = 0.5 * (self.width_m - gap_m);
                let c = 0.5 * (gap_m + w);
                vec![(-c, w), (c, w)]
            }
        };
        let total: f64 = rims.iter().map(|r| r.1).sum();
        rims.iter()
            .flat_map(|&(centre, width)| {
                nodes.iter().zip(weights).map(move |(x, w)| {
                    crate::engine::contact::dispatch::Station {
                        offset_m: centre + 0.5 * width * x,
                        weight: 0.5 * w * width / total,
                    }
                })
            })
            .collect()
    }

    fn check(&self, c: &mut Checker, f: &str) {
        c.positive(&format!("{f}.radius_m"), self.radius_m);
        c.positive(&format!("{f}.width_m"), self.width_m);
        if let Rims::Dual { gap_m } = self.rims
            && !(gap_m > 0.0 && gap_m < self.width_m)
        {
            c.fail(
                format!("{f}.rims.Dual.gap_m"),
                format!(
                    "must lie between 0 and the width {} m, got {gap_m}",
                    self.width_m
                ),
            );
        }
        c.positive(&format!("{f}.mass_kg"), self.mass_kg);
        c.positive(&format!("{f}.spin_inertia_kg_m2"), self.spin_inertia_kg_m2);
        c.positive(&format!("{f}.tilt_inertia_kg_m2"), self.tilt_inertia_kg_m2);
        check_density(
            c,
            &format!("{f}.mass_kg"),
            self.mass_kg,
            std::f64::consts::PI * self.radius_m.powi(2) * self.width_m,
            "a cylinder of its radius and width",
        );
        // Spin about the axle, the same tilt about both diameters.
        if self.spin_inertia_kg_m2 > 2.0 * self.tilt_inertia_kg_m2 * (1.0 + 1e-9) {
            c.fail(
                format!("{f}.spin_inertia_kg_m2"),
                format!(
                    "{} kg·m² exceeds twice the tilt inertia ({} kg·m², the sum of the two \
                     diameters'): no wheel has such inertia",
                    self.spin_inertia_kg_m2,
                    2.0 * self.tilt_inertia_kg_m2
                ),
            );
        }
    }
}

impl IdlerSpec {
    /// A slide position must lie within the idler's travel.
    pub fn check_stroke(&self, c: &mut Checker, f: &str, stroke_m: f64) {
        if !(self.travel_min_m..=self.travel_max_m).contains(&stroke_m) {
            c.fail(
                f,
                format!(
                    "must lie within the idler's travel [{}, {}] m (idler.travel_min_m, travel_max_m), got {stroke_m}",
                    self.travel_min_m, self.travel_max_m
                ),
            );
        }
    }
}

/// The densest material (osmium) [kg/m³]: no part is denser than its envelope filled
/// with it, so a mass above that is a unit slip (grams for kilograms).
pub const MAX_DENSITY_KG_M3: f64 = 22_600.0;

/// `mass_kg` must fit in `volume_m3` (the part's envelope, `envelope` saying what it is).
fn check_density(c: &mut Checker, f: &str, mass_kg: f64, volume_m3: f64, envelope: &str) {
    if mass_kg > 0.0 && volume_m3 > 0.0 && mass_kg / volume_m3 > MAX_DENSITY_KG_M3 {
        c.fail(
            f,
            format!(
                "{mass_kg} kg in {envelope} of {volume_m3:.4} m³ is {:.0} kg/m³, denser than any \
                 material ({MAX_DENSITY_KG_M3} kg/m³): a mass in grams?",
                mass_kg / volume_m3
            ),
        );
    }
}

/// Principal moments of inertia of a real body satisfy the triangle inequality (each at
/// most the sum of the other two); `moments` are (axis name, value).
fn check_triangle(c: &mut Checker, f: &str, moments: [(&str, f64); 3]) {
    let sum: f64 = moments.iter().map(|m| m.1).sum();
    for (axis, v) in moments {
        // 1e-9: rounding of moments that sit on the bound (a flat plate).
        if v > 0.0 && sum.is_finite() && v > (sum - v) * (1.0 + 1e-9) {
            c.fail(
                format!("{f}.{axis}"),
                format!(
                    "{v} kg·m² exceeds the sum of the other two principal moments, {}: no body has such inertia",
                    sum - v
                ),
            );
        }
    }
}

fn check_point(c: &mut Checker, f: &str, p: &PointXz) {
    c.finite(&format!("{f}.x"), p.x);
    c.finite(&format!("{f}.z"), p.z);
}

/// Checks one pair kind's laws; `grounded`: the shoe–ground pair, the only one whose
/// sample points can stick (the others have no anchors and would drop `stick` silently).
fn check_pair(c: &mut Checker, f: &str, p: &PairSpec, grounded: bool) {
    match (&p.stick, grounded) {
        (Some(_), false) => c.fail(
            format!("{f}.stick"),
            "only contact.shoe_ground uses stick (ground sample points anchored where they \
             touch down); the wheel pairs have no anchors: remove it",
        ),
        (Some(s), true) => {
            c.positive(&format!("{f}.stick.stiffness_n_per_m"), s.stiffness_n_per_m);
            c.non_negative(&format!("{f}.stick.damping_ns_per_m"), s.damping_ns_per_m);
        }
        (None, _) => {}
    }
    c.positive(&format!("{f}.normal.stiffness"), p.normal.stiffness);
    if !(p.normal.exponent.is_finite() && p.normal.exponent >= 1.0) {
        c.fail(
            format!("{f}.normal.exponent"),
            format!("must be ≥ 1, got {}", p.normal.exponent),
        );
    }
    c.non_negative(
        &format!("{f}.normal.damping_ns_per_m"),
        p.normal.damping_ns_per_m,
    );
    c.positive(
        &format!("{f}.normal.damping_ramp_m"),
        p.normal.damping_ramp_m,
    );
    c.non_negative(
        &format!("{f}.friction.static_coefficient"),
        p.friction.static_coefficient,
    );
    c.non_negative(
        &format!("{f}.friction.dynamic_coefficient"),
        p.friction.dynamic_coefficient,
    );
    c.positive(
        &format!("{f}.friction.stiction_velocity_mps"),
        p.friction.stiction_velocity_mps,
    );
    if p.friction.transition_velocity_mps <= p.friction.stiction_velocity_mps
        || p.friction.transition_velocity_mps.is_nan()
    {
        c.fail(
            format!("{f}.friction.transition_velocity_mps"),
            format!(
                "must exceed the stiction velocity {} m/s, got {}",
                p.friction.stiction_velocity_mps, p.friction.transition_velocity_mps
            ),
        );
    }
}

/// Distance between two points of the track plane [m].
fn distance(a: &PointXz, b: &PointXz) -> f64 {
    (a.x - b.x).hypot(a.z - b.z)
}

impl VehicleSpec {
    /// Reads a model file and refuses physical nonsense, including a track that cannot be
    /// wrapped (checked by building the vehicle once).
    pub fn load(path: &std::path::Path) -> Result<Self, InputError> {
        let spec: VehicleSpec = parse_ron(path)?;
        spec.validate(path)?;
        Ok(spec)
    }

    /// Refuses physical nonsense and a track that cannot be wrapped; errors name `path`.
    pub fn validate(&self, path: &std::path::Path) -> Result<(), InputError> {
        let mut c = Checker::default();
        self.check(&mut c);
        c.finish(path)?;
        let opts = super::build::BuildOptions::design(self);
        self.build(&opts)
            .map_err(|e| InputError::invalid(path, "track.shoes", e.to_string()))?;
        Ok(())
    }

    /// Model z of the lowest shoes' ground face at the design position: under the lowest
    /// road wheel, its radius, the pad's wheel face and ground face below its centre [m].
    pub fn design_ground_z_m(&self) -> f64 {
        let pad = &self.track.pad;
        self.stations
            .iter()
            .map(|s| s.wheel_m.z)
            .fold(f64::INFINITY, f64::min)
            - self.road_wheel.wheel.radius_m
            - pad.wheel_face_offset_m
            - pad.ground_face_offset_m
    }

    /// Physical sense of the whole model; field paths as in the file.
    pub fn check(&self, c: &mut Checker) {
        if self.name.trim().is_empty() {
            c.fail("name", "must not be empty");
        }
        c.positive("hull.mass_kg", self.hull.mass_kg);
        let i = &self.hull.inertia_kg_m2;
        for (axis, v) in [("x", i.x), ("y", i.y), ("z", i.z)] {
            c.positive(&format!("hull.inertia_kg_m2.{axis}"), v);
        }
        check_triangle(
            c,
            "hull.inertia_kg_m2",
            [("x", i.x), ("y", i.y), ("z", i.z)],
        );
        check_point(c, "hull.cg_m", &self.hull.cg_m);
        c.finite("track_y_m", self.track_y_m);

        let s = &self.sprocket;
        check_point(c, "sprocket.centre_m", &s.centre_m);
        s.hub.check(c, "sprocket.hub");
        if s.teeth < 3 {
            c.fail(
                "sprocket.teeth",
                format!("must be at least 3, got {}", s.teeth),
            );
        }
        c.positive("sprocket.pitch_radius_m", s.pitch_radius_m);
        c.positive("sprocket.tooth_radius_m", s.tooth_radius_m);
        let fit =
            self.track.shoe.pitch_m / (2.0 * (std::f64::consts::PI / s.teeth.max(3) as f64).sin());
        if (s.pitch_radius_m - fit).abs() > 0.01 * fit {
            c.fail(
                "sprocket.pitch_radius_m",
                format!(
                    "must fit the chain: pitch/(2 sin(π/teeth)) = {fit:.5} m for {} teeth and pitch {} m, got {}",
                    s.teeth, self.track.shoe.pitch_m, s.pitch_radius_m
                ),
            );
        }

        let id = &self.idler;
        check_point(c, "idler.centre_m", &id.centre_m);
        id.wheel.check(c, "idler.wheel");
        c.finite("idler.slide_angle_deg", id.slide_angle_deg);
        if !(id.travel_min_m <= 0.0 && id.travel_max_m >= 0.0) {
            c.fail("idler.travel_min_m", format!(
                "the travel must contain the nominal centre: need travel_min_m ≤ 0 ≤ travel_max_m, got [{}, {}]",
                id.travel_min_m, id.travel_max_m
            ));
        }
        // A stroke longer than the wheelbase is a unit slip (mm for m); the wrap tries
        // every shoe count that closes within the travel, so it also bounds that work.
        let reach = distance(&self.sprocket.centre_m, &id.centre_m);
        if id.travel_max_m - id.travel_min_m >= reach {
            c.fail(
                "idler.travel_max_m",
                format!(
                    "the travel [{}, {}] m must be shorter than the idler's distance to the sprocket, {reach:.3} m",
                    id.travel_min_m, id.travel_max_m
                ),
            );
        }
        c.non_negative("idler.tensioner.force_n", id.tensioner.force_n);
        if let TensionerKind::Spring {
            preload_stroke_m: Some(s),
        } = id.tensioner.kind
        {
            id.check_stroke(c, "idler.tensioner.kind.Spring.preload_stroke_m", s);
        }
        if matches!(id.tensioner.kind, TensionerKind::Spring { .. }) {
            c.positive(
                "idler.tensioner.stiffness_n_per_m",
                id.tensioner.stiffness_n_per_m,
            );
        } else {
            c.non_negative(
                "idler.tensioner.stiffness_n_per_m",
                id.tensioner.stiffness_n_per_m,
            );
        }
        if let TensionerKind::DesignLength { stroke_m: Some(s) } = id.tensioner.kind {
            id.check_stroke(c, "idler.tensioner.kind.DesignLength.stroke_m", s);
        }
        c.non_negative(
            "idler.tensioner.damping_ns_per_m",
            id.tensioner.damping_ns_per_m,
        );

        let rw = &self.road_wheel;
        rw.wheel.check(c, "road_wheel.wheel");
        c.positive("road_wheel.arm.length_m", rw.arm.length_m);
        c.positive("road_wheel.arm.mass_kg", rw.arm.mass_kg);
        c.positive(
            "road_wheel.arm.spin_inertia_kg_m2",
            rw.arm.spin_inertia_kg_m2,
        );
        c.positive(
            "road_wheel.arm.tilt_inertia_kg_m2",
            rw.arm.tilt_inertia_kg_m2,
        );
        // The builder sets the bar's unloaded angle at −preload/k below the design angle:
        // at k = 0 that is infinitely far (a NaN torque at the first step), and without
        // preload a free arm holds nothing up.
        if !(rw.spring.stiffness_nm_per_rad.is_finite() && rw.spring.stiffness_nm_per_rad > 0.0) {
            c.fail(
                "road_wheel.spring.stiffness_nm_per_rad",
                format!(
                    "must be a positive number: a torsion bar of zero rate cannot hold the wheel down \
                     (its unloaded angle is −preload/k), got {}",
                    rw.spring.stiffness_nm_per_rad
                ),
            );
        }
        c.finite("road_wheel.spring.preload_nm", rw.spring.preload_nm);
        c.non_negative("road_wheel.damper_nms_per_rad", rw.damper_nms_per_rad);
        if self.stations.is_empty() {
            c.fail("stations", "must list at least one road-wheel station");
        }
        for (k, st) in self.stations.iter().enumerate() {
            check_point(c, &format!("stations[{k}].wheel_m"), &st.wheel_m);
            c.finite(&format!("stations[{k}].arm_angle_deg"), st.arm_angle_deg);
        }
        self.support_roll.check(c, "support_roll");
        for (k, p) in self.support_rolls.iter().enumerate() {
            check_point(c, &format!("support_rolls[{k}]"), p);
        }

        self.track.shoe.check(c, "track.shoe");
        let si = &self.track.shoe.inertia_kg_m2;
        check_triangle(
            c,
            "track.shoe.inertia_kg_m2",
            [
                ("pin", si.pin),
                ("along_track", si.along_track),
                ("normal", si.normal),
            ],
        );
        let pad = &self.track.pad;
        let horn = pad.guide_horn.map_or(0.0, |h| h.width_m * h.height_m);
        check_density(
            c,
            "track.shoe.mass_kg",
            self.track.shoe.mass_kg,
            self.track.shoe.pitch_m
                * (pad.width_m * (pad.wheel_face_offset_m + pad.ground_face_offset_m) + horn),
            "its pitch × pad width × the pad's faces (guide horn included)",
        );
        self.track.link.check(c, "track.link");
        c.positive("track.pad.width_m", pad.width_m);
        c.non_negative("track.pad.wheel_face_offset_m", pad.wheel_face_offset_m);
        c.non_negative("track.pad.ground_face_offset_m", pad.ground_face_offset_m);
        c.positive("track.pad.pin_radius_m", pad.pin_radius_m);
        if let Some(h) = pad.guide_horn {
            c.positive("track.pad.guide_horn.width_m", h.width_m);
            c.positive("track.pad.guide_horn.height_m", h.height_m);
            for (name, w) in [
                ("sprocket.hub", &self.sprocket.hub),
                ("idler.wheel", &self.idler.wheel),
                ("road_wheel.wheel", &self.road_wheel.wheel),
                ("support_roll", &self.support_roll),
            ] {
                if let Rims::Dual { gap_m } = w.rims
                    && h.width_m > gap_m
                {
                    c.fail(
                        "track.pad.guide_horn.width_m",
                        format!(
                            "must fit the gap of {name}.rims ({gap_m} m), got {}",
                            h.width_m
                        ),
                    );
                }
            }
        }
        for (name, n) in [
            ("ground_samples_along", pad.ground_samples_along),
            ("ground_samples_across", pad.ground_samples_across),
        ] {
            if !(1..=MAX_GROUND_SAMPLES).contains(&n) {
                c.fail(
                    format!("track.pad.{name}"),
                    format!("must be 1 to {MAX_GROUND_SAMPLES}, got {n}"),
                );
            }
        }
        if let ShoeCount::Count(n) = self.track.shoes {
            if n < 8 {
                c.fail(
                    "track.shoes",
                    format!("a closed track needs more than a handful of shoes, got Count({n})"),
                );
            } else if n > MAX_SHOES {
                c.fail(
                    "track.shoes",
                    format!("at most {MAX_SHOES} shoes a side, got Count({n})"),
                );
            }
        }
        self.check_extent(c);

        let j = &self.joints;
        c.positive("joints.stiffness_n_per_m", j.stiffness_n_per_m);
        c.non_negative("joints.damping_ns_per_m", j.damping_ns_per_m);
        c.positive(
            "joints.rot_stiffness_nm_per_rad",
            j.rot_stiffness_nm_per_rad,
        );
        c.non_negative("joints.rot_damping_nms_per_rad", j.rot_damping_nms_per_rad);

        let k = &self.contact;
        for (name, p) in [
            ("shoe_road_wheel", &k.shoe_road_wheel),
            ("shoe_sprocket", &k.shoe_sprocket),
            ("shoe_idler", &k.shoe_idler),
            ("shoe_support_roll", &k.shoe_support_roll),
            ("shoe_ground", &k.shoe_ground),
        ] {
            check_pair(c, &format!("contact.{name}"), p, name == "shoe_ground");
        }
        c.positive("contact.prediction_m", k.prediction_m);
        if let Some(period) = k.pair_period_s {
            c.positive("contact.pair_period_s", period);
        }
        c.non_negative("contact.guide.clearance_m", k.guide.clearance_m);
        c.non_negative("contact.guide.stiffness_n_per_m", k.guide.stiffness_n_per_m);
        c.non_negative("contact.guide.damping_ns_per_m", k.guide.damping_ns_per_m);
        if !(1..=4).contains(&k.stations_per_rim) {
            c.fail(
                "contact.stations_per_rim",
                format!("must be 1 to 4, got {}", k.stations_per_rim),
            );
        }
        self.check_clearances(c);
    }

    /// The wheels' centres and radii (sprocket teeth included), named by their fields.
    fn wheels(&self) -> Vec<(String, PointXz, f64)> {
        let mut wheels: Vec<(String, PointXz, f64)> = vec![
            (
                "sprocket".into(),
                self.sprocket.centre_m,
                self.sprocket.pitch_radius_m + self.sprocket.tooth_radius_m,
            ),
            (
                "idler".into(),
                self.idler.centre_m,
                self.idler.wheel.radius_m,
            ),
        ];
        for (k, st) in self.stations.iter().enumerate() {
            wheels.push((
                format!("stations[{k}]"),
                st.wheel_m,
                self.road_wheel.wheel.radius_m,
            ));
        }
        for (k, p) in self.support_rolls.iter().enumerate() {
            wheels.push((
                format!("support_rolls[{k}]"),
                *p,
                self.support_roll.radius_m,
            ));
        }
        wheels
    }

    /// A track round the wheels is about as long as the box around them at most (a convex
    /// loop inside a rectangle is shorter than its perimeter; the pins run a few cm outside
    /// the wheels); more than [`MAX_SHOES`] pitches of it is a unit slip (mm for m), or a
    /// wrap that would not end.
    fn check_extent(&self, c: &mut Checker) {
        let (mut x0, mut x1, mut z0, mut z1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (_, p, r) in self.wheels() {
            (x0, x1) = (x0.min(p.x - r), x1.max(p.x + r));
            (z0, z1) = (z0.min(p.z - r), z1.max(p.z + r));
        }
        let perimeter = 2.0 * ((x1 - x0) + (z1 - z0));
        let pitch = self.track.shoe.pitch_m;
        if pitch > 0.0 && perimeter / pitch > MAX_SHOES as f64 {
            c.fail(
                "track.shoe.pitch_m",
                format!(
                    "the wheels span {:.3} × {:.3} m: a track round them could take up to {:.0} shoes of pitch {pitch} m, at most {MAX_SHOES}",
                    x1 - x0,
                    z1 - z0,
                    perimeter / pitch
                ),
            );
        }
    }

    /// Wheels that overlap each other cannot be assembled.
    fn check_clearances(&self, c: &mut Checker) {
        let wheels = self.wheels();
        for a in 0..wheels.len() {
            for b in a + 1..wheels.len() {
                let (na, pa, ra) = &wheels[a];
                let (nb, pb, rb) = &wheels[b];
                let d = distance(pa, pb);
                if d < ra + rb {
                    c.fail(
                        nb.clone(),
                        format!(
                            "overlaps {na}: centres {d:.4} m apart, radii add up to {:.4} m",
                            ra + rb
                        ),
                    );
                }
            }
        }
    }
}
