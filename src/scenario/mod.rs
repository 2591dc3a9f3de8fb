//! Scenario files: what to build (a rig or a vehicle), the physics switches, the step,
//! and the analyses to run; and the studies over them (settle, run, modal, sweeps), each
//! a sequence of phases on the one time loop (`crate::sim`).

pub mod bench;
pub mod checkpoint;
pub mod drive;
pub mod logger;
pub mod overrides;
pub mod ride;
pub mod run_log;
pub mod runner;
pub mod settle;
pub mod step_rule;
pub mod study;
pub mod summary;
pub mod sweep;
pub mod target;

/// Progress reports now live with the time loop; this path stays for the CLI.
pub use crate::sim::progress;

use crate::engine::Vec3;
use crate::input::{Checker, InputError, parse_ron};
use crate::modal::{ClassifyOptions, DifferenceSteps, ModalOptions};
use crate::model::chain::StraightChainSpec;
use crate::model::vehicle::{TensionerKind, VehicleSpec};
use overrides::Override;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Standard gravity [m/s²] (ISO 80000-3).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

fn standard_gravity() -> f64 {
    STANDARD_GRAVITY_MPS2
}

/// What a scenario simulates.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum Rig {
    /// A straight chain held at its end shoes (`model::chain`).
    StraightChain(StraightChainSpec),
    /// A tracked vehicle from a model file.
    Vehicle(Box<VehicleRig>),
}

/// What the drive does with the sprocket while the vehicle settles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
pub enum SprocketHold {
    /// Held at zero speed, as by the drive of a parked vehicle: the upper and lower runs
    /// may carry different tensions (docs/src/reference/study.md).
    #[default]
    Held,
    /// Free to turn: one tension all round the loop.
    Free,
}

/// The tensioner during a ride.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
pub enum TensionerOnRide {
    /// Held at its settled stroke by the model's joint-lock stiffness, carrying the
    /// settled force: a grease-cylinder tensioner, set at rest, then rigid.
    #[default]
    Locked,
    /// The tensioner of the settle, as it was (a constant force, a spring, a design
    /// length). A constant force yields to the drive's pull on the upper run (measured: at
    /// 3.7 kN·m of drive torque the hull lagged its chain by 0.46 m/s, then surged ahead to
    /// 1.83 m/s at 1.48 m/s commanded).
    #[serde(alias = "Constant")]
    AsSettled,
}

/// A vehicle scenario's choices about its model.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleRig {
    /// Model file, relative to the scenario file.
    pub model: PathBuf,
    /// One side, the hull (of half mass) held to the symmetry plane; else both sides.
    #[serde(default = "yes")]
    pub half_vehicle: bool,
    /// How the tensioner holds the idler while settling; default: the model's kind.
    #[serde(default)]
    pub tensioner: Option<TensionerKind>,
    /// Tensioner force (constant, or the spring's preload) per side [N]; default: the
    /// model's.
    #[serde(default)]
    pub tensioner_force_n: Option<f64>,
    /// Span 1's tension to settle at [N]: the tensioner's force (or preload) is solved for
    /// it, replacing `tensioner_force_n`, so that modes compare with another tool's at the
    /// same span tension.
    #[serde(default)]
    pub target_tension_n: Option<f64>,
    #[serde(default)]
    pub sprocket: SprocketHold,
    /// Ground level, model z [m]: the flat ground, or the datum of `road`.
    pub ground_z_m: f64,
    /// Road file (relative to the scenario file) laid at `ground_z_m`, world x along it
    /// (the vehicle starts with its sprocket axle at x = 0, facing +x); default: flat.
    #[serde(default)]
    pub road: Option<PathBuf>,
    /// What the tensioner does once a ride starts (after the settle).
    #[serde(default)]
    pub tensioner_on_ride: TensionerOnRide,
    /// The model and its path, read by [`Scenario::load`].
    #[serde(skip)]
    pub spec: Option<(PathBuf, VehicleSpec)>,
    /// How [`target::resolve`] met `target_tension_n` (for the settle report).
    #[serde(skip)]
    pub tension_match: Option<target::TensionMatch>,
    /// The road built from `road`, by [`Scenario::load`].
    #[serde(skip)]
    pub road_built: Option<std::sync::Arc<crate::road::Road>>,
}

fn yes() -> bool {
    true
}

/// What `trackdyn run` logs.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSection {
    /// Samples per simulated second of the poses (`/tf`) [Hz].
    pub rate_hz: f64,
    /// Samples per simulated second of the JSON signals (hull, drive, spans, wheels,
    /// run) [Hz]; default: `rate_hz`. Ride analysis wants more than the viewer: the
    /// ISO 2631 weighting reaches 100 Hz.
    pub signal_rate_hz: Option<f64>,
}

impl Default for OutputSection {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            signal_rate_hz: None,
        }
    }
}

/// Static equilibrium: damped dynamic relaxation for `duration_s`, then Newton's
/// iteration on the forces at rest.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SettleSection {
    /// Relaxation time [s].
    pub duration_s: f64,
    /// Mass-proportional damping rate of the relaxation [1/s]: about twice the lowest
    /// suspension frequency in rad/s damps it critically.
    pub damping_per_s: f64,
    /// The settle has converged when the largest net force on a body, at rest, is below
    /// this fraction of the total weight (`trackdyn settle` exits 1 otherwise; `run` and
    /// `modal` go on and log a warning).
    pub residual_tolerance: f64,
    /// Newton corrections after the relaxation, at most (0: the relaxation alone).
    pub newton_iterations: u32,
    /// Newton stops when the largest net force on a body is below this fraction of the
    /// total weight.
    pub newton_tolerance: f64,
    /// Then this much free dynamics (no relaxation damping, the ground's stiction on), as
    /// ATV settles (`simulate/dynamics, end=20.0` after its static solve, docs/src/reference/study.md):
    /// the studies start from the state at its end, which is not quite at rest [s]. With
    /// it, the static solution before holds the sprockets (`sprocket` then applies to the
    /// dynamics and what follows).
    pub dynamics_s: f64,
    /// The relaxation's own integrator (default: the scenario's `step`). An implicit
    /// relaxation before an explicit ride settles in a fraction of the time to the same
    /// equilibrium after Newton (`smoke_short`: 1.1 s against 4.7 s). The dynamics after
    /// it keep the scenario's step.
    pub step: Option<crate::engine::integrator::StepSection>,
}

impl Default for SettleSection {
    fn default() -> Self {
        Self {
            duration_s: 3.0,
            damping_per_s: 20.0,
            residual_tolerance: 1e-3,
            newton_iterations: 40,
            newton_tolerance: 1e-6,
            dynamics_s: 0.0,
            step: None,
        }
    }
}

/// Modal-analysis settings of a scenario.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModalSection {
    /// Instants to linearize at [s]; empty: the initial (equilibrium) state.
    pub instants_s: Vec<f64>,
    /// Modes above this natural frequency are left out of reports [Hz].
    pub max_freq_hz: Option<f64>,
    pub classify: ClassifyOptions,
    pub difference_steps: DifferenceSteps,
}

impl ModalSection {
    pub fn options(&self) -> ModalOptions {
        ModalOptions {
            steps: self.difference_steps,
            classify: self.classify,
            max_freq_hz: self.max_freq_hz,
        }
    }
}

/// A scenario file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    pub rig: Rig,
    /// Gravity acts along world −z with this magnitude; 0 switches it off [m/s²].
    #[serde(default = "standard_gravity")]
    pub gravity_mps2: f64,
    /// The integrator and its step: `Implicit(dt_s: 5e-4)` (generalized-α, the default,
    /// at its default step) or `Explicit(dt_s: ..)` (semi-implicit Euler, the reference;
    /// its step defaults to the stability estimate from the model's stiffness-to-mass
    /// ratios).
    #[serde(default)]
    pub step: crate::engine::integrator::StepSection,
    #[serde(default)]
    pub settle: SettleSection,
    /// Simulated time after the settle (a vehicle) or from the start (a rig) [s].
    #[serde(default)]
    pub duration_s: f64,
    /// Logging of `trackdyn run`; a scenario without it cannot be run.
    #[serde(default)]
    pub output: Option<OutputSection>,
    #[serde(default)]
    pub modal: ModalSection,
    /// The drive of a ride after the settle; without it a vehicle stands parked.
    #[serde(default)]
    pub drive: Option<drive::DriveSection>,
    /// Values that replace the scenario's or its model's (paths as in
    /// [`overrides`]: `{"model.track.link.unload_angle_deg": 24.0}`), applied in the
    /// order of their paths, before `--set` on the command line.
    #[serde(default)]
    pub overrides: std::collections::BTreeMap<String, overrides::SetValue>,
    /// The cases of `trackdyn sweep`.
    #[serde(default)]
    pub sweep: Option<sweep::SweepSection>,
    /// The file it was read from (for errors found after loading).
    #[serde(skip)]
    pub file: PathBuf,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, InputError> {
        Self::load_with(path, &[])
    }

    /// Reads a scenario file, applies its `overrides` and then `extra` (`--set`, a sweep
    /// case) to it and its model, and validates the result.
    pub fn load_with(path: &Path, extra: &[Override]) -> Result<Self, InputError> {
        let parsed: Scenario = parse_ron(path)?;
        let all: Vec<Override> = parsed
            .overrides
            .iter()
            .map(|(p, v)| Override {
                path: p.clone(),
                value: v.clone(),
                origin: "overrides".into(),
            })
            .chain(extra.iter().cloned())
            .collect();
        let own: Vec<(&str, &Override)> = all
            .iter()
            .filter(|o| o.model_path().is_none())
            .map(|o| (o.path.as_str(), o))
            .collect();
        let model: Vec<(&str, &Override)> = all
            .iter()
            .filter_map(|o| o.model_path().map(|p| (p, o)))
            .collect();
        let mut s = overrides::apply(&parsed, &own, path)?;
        s.file = path.to_owned();
        s.check(path).map_err(|e| blame_overrides(e, &own))?;
        match &mut s.rig {
            Rig::StraightChain(_) if !model.is_empty() => {
                let mut c = Checker::default();
                for (_, o) in &model {
                    c.fail(
                        format!("{} {}", o.origin, o.path),
                        "a straight-chain scenario has no model file; set its rig.StraightChain fields",
                    );
                }
                c.finish(path)?;
            }
            Rig::StraightChain(_) => {}
            Rig::Vehicle(rig) => {
                let dir = path.parent().unwrap_or(Path::new("."));
                let model_path = dir.join(&rig.model);
                let spec = (|| {
                    let spec: VehicleSpec = parse_ron(&model_path)?;
                    let spec = overrides::apply(&spec, &model, &model_path)?;
                    spec.validate(&model_path)?;
                    Ok(spec)
                })()
                .map_err(|e| referred(path, "rig.Vehicle.model", e))?;
                let mut c = Checker::default();
                rig.check_against(&spec, &mut c);
                let (step_field, dt_s) = step_field_and_dt(&s.step);
                step_rule::check(&mut c, step_field, dt_s, &spec.contact, s.drive.as_ref());
                c.finish(path)?;
                if let Some(road) = &rig.road {
                    let road_path = dir.join(road);
                    let built = crate::road::Road::load(&road_path)
                        .map_err(|e| referred(path, "rig.Vehicle.road", e))?;
                    let mut c = Checker::default();
                    check_track_width(&mut c, &built, &road_path, &spec, &model_path);
                    c.finish(path)?;
                    rig.road_built = Some(std::sync::Arc::new(built));
                }
                rig.spec = Some((model_path, spec));
            }
        }
        Ok(s)
    }

    pub fn check(&self, path: &Path) -> Result<(), InputError> {
        let mut c = Checker::default();
        if self.name.trim().is_empty() {
            c.fail("name", "must not be empty");
        }
        match &self.rig {
            Rig::StraightChain(chain) => chain.check(&mut c, "rig.StraightChain"),
            Rig::Vehicle(v) => {
                if let Some(f) = v.tensioner_force_n {
                    c.non_negative("rig.Vehicle.tensioner_force_n", f);
                }
                if let Some(t) = v.target_tension_n {
                    c.positive("rig.Vehicle.target_tension_n", t);
                }
                c.finite("rig.Vehicle.ground_z_m", v.ground_z_m);
            }
        }
        c.positive("settle.duration_s", self.settle.duration_s);
        c.non_negative("duration_s", self.duration_s);
        if let Some(o) = &self.output {
            c.positive("output.rate_hz", o.rate_hz);
            if let Some(r) = o.signal_rate_hz {
                c.positive("output.signal_rate_hz", r);
            }
        }
        c.non_negative("settle.damping_per_s", self.settle.damping_per_s);
        c.positive("settle.residual_tolerance", self.settle.residual_tolerance);
        c.positive("settle.newton_tolerance", self.settle.newton_tolerance);
        c.non_negative("settle.dynamics_s", self.settle.dynamics_s);
        c.non_negative("gravity_mps2", self.gravity_mps2);
        // The run's clock ends at the settle's relaxation and dynamics plus the ride.
        let end_s = self.settle.duration_s + self.settle.dynamics_s + self.duration_s;
        check_step(&mut c, "step", &self.step, end_s);
        if let Some(step) = &self.settle.step {
            check_step(&mut c, "settle.step", step, end_s);
        }
        for (i, t) in self.modal.instants_s.iter().enumerate() {
            c.non_negative(&format!("modal.instants_s[{i}]"), *t);
        }
        if let Some(d) = &self.drive {
            d.check(&mut c, "drive");
        }
        if let Some(f) = self.modal.max_freq_hz {
            c.positive("modal.max_freq_hz", f);
        }
        if let Some(s) = &self.sweep {
            s.check(&mut c);
        }
        c.finish(path)
    }

    pub fn gravity_vector(&self) -> Vec3 {
        Vec3::new(0.0, 0.0, -self.gravity_mps2)
    }
}

impl Scenario {
    /// The ride from `state` (the settled vehicle; its control set for the ride), if the
    /// scenario drives.
    pub fn ride(
        &self,
        p: &study::Prepared,
        state: &mut crate::engine::State,
    ) -> Option<ride::Ride> {
        let (Rig::Vehicle(rig), Some(drive)) = (&self.rig, &self.drive) else {
            return None;
        };
        Some(ride::Ride::new(p, drive, state, rig.tensioner_lock()))
    }

    /// The ride that started at `start` (a checkpoint's); `None` without a drive.
    pub fn ride_from(&self, p: &study::Prepared, start: ride::RideStart) -> Option<ride::Ride> {
        let (Rig::Vehicle(rig), Some(drive)) = (&self.rig, &self.drive) else {
            return None;
        };
        Some(ride::Ride::resumed(p, drive, start, rig.tensioner_lock()))
    }
}

impl Scenario {
    /// Sets span 1's target tension (`--target-tension-n`), checked as the file's field
    /// would be; errors name `field`.
    pub fn set_target_tension(&mut self, tension_n: f64, field: &str) -> Result<(), InputError> {
        let mut c = Checker::default();
        match &mut self.rig {
            Rig::Vehicle(rig) => {
                c.positive(field, tension_n);
                rig.target_tension_n = Some(tension_n);
                let spec = &rig.model().1;
                rig.check_against(spec, &mut c);
            }
            Rig::StraightChain(_) => c.fail(field, "a straight chain carries its own tension_n"),
        }
        c.finish(Path::new("command line"))
    }
}

/// Names the override a refused value came from: `step.Implicit.dt_s (set by --set
/// step)`, so the file is not blamed for a value the command line gave.
fn blame_overrides(e: InputError, own: &[(&str, &Override)]) -> InputError {
    let InputError::Invalid {
        path,
        mut violations,
    } = e
    else {
        return e;
    };
    for v in &mut violations {
        if let Some(o) = overrides::set_by(&v.field, own) {
            v.field = format!("{} (set by {})", v.field, o.label());
        }
    }
    InputError::Invalid { path, violations }
}

/// The least step the clock can take at the run's end `end_s`: `t + h` must keep six
/// digits of `h` (a step below `t·ε` would not move the clock, and the run would hang).
fn least_step_s(end_s: f64) -> f64 {
    1e6 * f64::EPSILON * end_s.max(1.0)
}

/// More steps than this in one run are refused: 10⁹ implicit steps of the half tank take
/// weeks on this kind of machine, so such a step is a typo, not a study.
const MAX_STEPS: f64 = 1e9;

/// The integrator section `step` at `prefix` (`step` or `settle.step`) of a run whose
/// clock ends at `end_s`: a finite, positive step the clock advances by, at most
/// [`MAX_STEPS`] of them, and sane Newton settings.
fn check_step(
    c: &mut Checker,
    prefix: &str,
    step: &crate::engine::integrator::StepSection,
    end_s: f64,
) {
    use crate::engine::integrator::StepSection;
    let dt = match *step {
        StepSection::Explicit { dt_s: Some(dt) } => Some((format!("{prefix}.Explicit.dt_s"), dt)),
        StepSection::Explicit { dt_s: None } => None,
        StepSection::Implicit {
            dt_s,
            rho_inf,
            newton,
            ledger_check_every: _,
        } => {
            let field = |f: &str| format!("{prefix}.Implicit.{f}");
            if !(0.0..=1.0).contains(&rho_inf) {
                c.fail(field("rho_inf"), "must be within [0, 1]");
            }
            c.positive(&field("newton.velocity_tol_mps"), newton.velocity_tol_mps);
            c.positive(
                &field("newton.angular_velocity_tol_radps"),
                newton.angular_velocity_tol_radps,
            );
            c.non_negative(&field("newton.rel_tol"), newton.rel_tol);
            if newton.max_iterations == 0 {
                c.fail(field("newton.max_iterations"), "must be at least 1");
            }
            c.finite(&field("newton.refresh_rate"), newton.refresh_rate);
            Some((field("dt_s"), dt_s))
        }
    };
    let Some((field, dt)) = dt else {
        return;
    };
    if !(dt.is_finite() && dt > 0.0) {
        c.positive(&field, dt);
    } else if end_s.is_finite() && dt < least_step_s(end_s) {
        c.fail(
            field,
            format!(
                "{dt:e} s is too small for the clock to advance: the run ends at {end_s} s, \
                 where a step must be at least {:.1e} s",
                least_step_s(end_s)
            ),
        );
    } else if end_s / dt > MAX_STEPS {
        c.fail(
            field,
            format!(
                "{dt:e} s would take {:.1e} steps to the run's end at {end_s} s (at most {MAX_STEPS:.0e})",
                end_s / dt
            ),
        );
    }
}

/// The step's field path and its value (`None`: the default explicit step).
fn step_field_and_dt(step: &crate::engine::integrator::StepSection) -> (&'static str, Option<f64>) {
    use crate::engine::integrator::StepSection;
    match *step {
        StepSection::Explicit { dt_s } => ("step.Explicit.dt_s", dt_s),
        StepSection::Implicit { dt_s, .. } => ("step.Implicit.dt_s", Some(dt_s)),
    }
}

/// An error in a file the scenario at `path` refers to by `field`, named with both.
fn referred(path: &Path, field: &str, e: InputError) -> InputError {
    InputError::invalid(path, field, e.to_string())
}

/// How far the road's track width may be from the vehicle's [m]: a width given to the
/// millimetre. The road's profiles are what its track centre lines carry; a vehicle whose
/// tracks run elsewhere rides a blend of the two (at 0.3 m off a centre line of a 2.54 m
/// road, 4 % of the other track's profile), not the road it was given.
pub const TRACK_WIDTH_TOLERANCE_M: f64 = 1e-3;

/// The road's track centre lines (±track_width_m/2) must be the vehicle's (±|track_y_m|).
fn check_track_width(
    c: &mut Checker,
    road: &crate::road::Road,
    road_path: &Path,
    spec: &VehicleSpec,
    model_path: &Path,
) {
    let (road_w, vehicle_w) = (2.0 * road.half_track_width_m(), 2.0 * spec.track_y_m.abs());
    if (road_w - vehicle_w).abs() > TRACK_WIDTH_TOLERANCE_M {
        c.fail(
            "rig.Vehicle.road",
            format!(
                "the road's track_width_m {road_w} m ({}) must equal the vehicle's track spacing \
                 2·|track_y_m| = {vehicle_w} m ({}) within {} mm",
                road_path.display(),
                model_path.display(),
                1e3 * TRACK_WIDTH_TOLERANCE_M
            ),
        );
    }
}

/// How far the ground may lie from the shoes' ground face at the design position, where
/// the settle starts [m]: farther below, the vehicle falls (0.25 m take 0.23 s); above, the
/// track starts buried. Beyond it a length in millimetres, or the wrong sign.
pub const GROUND_GAP_LIMIT_M: f64 = 0.25;

impl VehicleRig {
    /// The rig's choices that depend on its model.
    fn check_against(&self, spec: &VehicleSpec, c: &mut Checker) {
        let design = spec.design_ground_z_m();
        if (self.ground_z_m - design).abs() > GROUND_GAP_LIMIT_M {
            c.fail(
                "rig.Vehicle.ground_z_m",
                format!(
                    "must lie within {GROUND_GAP_LIMIT_M} m of the shoes' ground face at the design \
                     position, z = {design:.4} m (the settle starts there), got {}",
                    self.ground_z_m
                ),
            );
        }
        let kind = self.tensioner.unwrap_or(spec.idler.tensioner.kind);
        match self.tensioner {
            Some(TensionerKind::DesignLength { stroke_m: Some(s) }) => {
                spec.idler
                    .check_stroke(c, "rig.Vehicle.tensioner.DesignLength.stroke_m", s)
            }
            Some(TensionerKind::Spring {
                preload_stroke_m: Some(s),
            }) => spec
                .idler
                .check_stroke(c, "rig.Vehicle.tensioner.Spring.preload_stroke_m", s),
            _ => {}
        }
        if self.target_tension_n.is_some() && matches!(kind, TensionerKind::DesignLength { .. }) {
            c.fail(
                "rig.Vehicle.target_tension_n",
                "needs a tensioner set by its force (ConstantForce or Spring), not DesignLength",
            );
        }
        if matches!(kind, TensionerKind::Spring { .. })
            && spec.idler.tensioner.stiffness_n_per_m <= 0.0
        {
            c.fail(
                "rig.Vehicle.tensioner",
                "Spring needs the model's idler.tensioner.stiffness_n_per_m > 0",
            );
        }
    }

    /// The model file's path and content (present once loaded).
    /// The locked tensioner's stiffness [N/m] and damping [N·s/m] on a ride, if it locks.
    pub fn tensioner_lock(&self) -> Option<(f64, f64)> {
        let lock = &self.model().1.joints;
        (self.tensioner_on_ride == TensionerOnRide::Locked)
            .then_some((lock.stiffness_n_per_m, lock.damping_ns_per_m))
    }

    pub fn model(&self) -> &(PathBuf, VehicleSpec) {
        self.spec.as_ref().expect("Scenario::load reads the model")
    }

    /// The build of this rig's model, for shoes that move at most `shoe_speed_mps`.
    pub fn build_options(
        &self,
        gravity_mps2: f64,
        shoe_speed_mps: f64,
    ) -> crate::model::build::BuildOptions {
        let (_, spec) = self.model();
        crate::model::build::BuildOptions {
            half: self.half_vehicle,
            tensioner: self.tensioner.unwrap_or(spec.idler.tensioner.kind),
            tensioner_force_n: self
                .tensioner_force_n
                .unwrap_or(spec.idler.tensioner.force_n),
            sprocket_held: self.sprocket == SprocketHold::Held,
            ground_z_m: Some(self.ground_z_m),
            gravity_mps2,
            shoe_speed_mps,
        }
    }
}
