//! The implicit generalized-α integrator against theory.
//!
//! - An undamped oscillator (one body on a ground bushing) at 30, 80, 130 Hz and 4.2 kHz
//!   with h = 5e-4 s: the simulated one-step amplification (spectral radius ρ and phase θ
//!   per step, fitted from the time history) equals the eigenvalue of the scheme's own
//!   amplification matrix, built here from the scheme's equations (Chung & Hulbert 1993;
//!   Arnold & Brüls 2007), to 1e-7 in ρ and 1e-6 relative in θ; the resulting algorithmic
//!   damping and period error are the ones the integrator's docs state.
//! - Free decay of the span-1 chain (`chain_span1`, the study's 18-shoe upper-run span at
//!   11 850 N) started along its first torsion mode (24.35 Hz, ζ 0.51 %; its first vertical
//!   bending mode has ζ < 1e-5, too little to measure): frequency and damping ratio from
//!   the time history agree with the eigenvalue within 1 % and 5 % (the acceptance).
//! - The energy ledger of a damped oscillator is the scheme's discrete balance: at ρ∞ = 1
//!   (the trapezoidal rule, which conserves `½mv² + ½kx²` of a linear system up to the
//!   damper's `h c v̄²` a step) kinetic + elastic + dissipated stays at its start to 1e-9
//!   at 80 Hz (ζ 5 %) and at 4.2 kHz (ζ 0.9, h·ω = 13); the trapezoid of the end powers
//!   books `h c (Δv)²/4` a step more than that (measured +1.6 % and +44 × E₀).
//! - The ledger diagnostic's 3-point Gauss booking integrates a linear damper's power
//!   along the step exactly: `h c (v̄² + Δv²/12)` a step, the integral of `c v(τ)²` along
//!   the scheme's linear velocity interpolant, to 1e-12 relative, while its midpoint
//!   booking is the ledger's own `h c v̄²`.
//! - Reruns are bit-identical.

use nalgebra::{Complex, Matrix3};
use std::f64::consts::TAU;
use std::path::Path;
use trackdyn::engine::force::{Bushing, BushingLaw};
use trackdyn::engine::integrator::generalized_alpha::AlphaCoefficients;
use trackdyn::engine::integrator::{GeneralizedAlpha, Integrator, NewtonOptions};
use trackdyn::engine::{
    Body, BodyId, BodyState, Marker, Mechanism, Pose, Quat, State, Vec3, Workspace,
};
use trackdyn::modal::{self, STATES_PER_BODY};
use trackdyn::scenario::Scenario;

const H: f64 = 5e-4;
const RHO_INF: f64 = 0.8;

/// The amplification matrix of `ẍ = −ω²x` over one step, on `(x, v, a)`.
fn amplification(omega: f64) -> Matrix3<f64> {
    let c = AlphaCoefficients::new(RHO_INF);
    let w2 = omega * omega;
    let step = |x: f64, v: f64, a: f64| {
        // (1 − αm)·a' + αm·a = (1 − αf)·(−ω²x') + αf·(−ω²x),  x' = x + hv + h²(½ − β)a + h²βa'
        let lhs = (1.0 - c.alpha_m) + (1.0 - c.alpha_f) * w2 * H * H * c.beta;
        let rhs = -c.alpha_m * a
            - (1.0 - c.alpha_f) * w2 * (x + H * v + H * H * (0.5 - c.beta) * a)
            - c.alpha_f * w2 * x;
        let a1 = rhs / lhs;
        let x1 = x + H * v + H * H * ((0.5 - c.beta) * a + c.beta * a1);
        let v1 = v + H * ((1.0 - c.gamma) * a + c.gamma * a1);
        [x1, v1, a1]
    };
    let cols = [
        step(1.0, 0.0, 0.0),
        step(0.0, 1.0, 0.0),
        step(0.0, 0.0, 1.0),
    ];
    Matrix3::from_fn(|r, k| cols[k][r])
}

/// The principal (oscillating) eigenvalue of the amplification matrix.
fn principal(omega: f64) -> Complex<f64> {
    let e = amplification(omega).complex_eigenvalues();
    *e.iter()
        .max_by(|a, b| a.im.abs().total_cmp(&b.im.abs()))
        .expect("three eigenvalues")
}

/// `(ρ, θ)` of a sampled damped sinusoid `x_n = Re(c·(ρe^{iθ})ⁿ)`, from the least-squares
/// fit of the recurrence `x_{n+1} = 2ρcosθ·x_n − ρ²·x_{n−1}`.
fn recurrence_fit(x: &[f64]) -> (f64, f64) {
    let (mut s11, mut s12, mut s22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for w in x.windows(3) {
        let (p, q, r) = (w[1], w[0], w[2]);
        s11 += p * p;
        s12 += p * q;
        s22 += q * q;
        b1 += p * r;
        b2 += q * r;
    }
    let det = s11 * s22 - s12 * s12;
    let c1 = (b1 * s22 - b2 * s12) / det;
    let c2 = (s11 * b2 - s12 * b1) / det;
    let rho = (-c2).sqrt();
    (rho, (c1 / (2.0 * rho)).acos())
}

/// One body of 1 kg on a ground bushing of `k` N/m and `c` N·s/m along x.
fn oscillator(k: f64, c: f64) -> Mechanism {
    let body = Body {
        name: "mass".into(),
        mass_kg: 1.0,
        inertia_kg_m2: Vec3::repeat(1.0),
    };
    let mut mech = Mechanism::new(vec![body], Vec3::zeros());
    mech.bushings.push(Bushing {
        name: "spring".into(),
        frame1: Marker::ground(Pose::identity()),
        frame2: Marker::on(BodyId(0), Pose::identity()),
        law: BushingLaw {
            stiffness_n_per_m: Vec3::new(k, 0.0, 0.0),
            damping_ns_per_m: Vec3::new(c, 0.0, 0.0),
            rot_stiffness_nm_per_rad: Vec3::zeros(),
            rot_damping_nms_per_rad: Vec3::zeros(),
            unload_angle_rad: 0.0,
        },
    });
    mech
}

/// The oscillator's body at rest 1 mm along x.
fn released_at_1mm() -> State {
    State::new(
        0.0,
        vec![BodyState::at_rest(
            Vec3::new(1e-3, 0.0, 0.0),
            Quat::identity(),
        )],
    )
}

/// Newton tight enough that its error is far below the fitted quantities.
fn tight() -> NewtonOptions {
    NewtonOptions {
        velocity_tol_mps: 1e-12,
        rel_tol: 1e-12,
        ..NewtonOptions::default()
    }
}

#[test]
fn oscillator_follows_the_amplification_matrix() {
    for f_hz in [30.0, 80.0, 130.0, 4200.0] {
        let omega = TAU * f_hz;
        let mech = oscillator(omega * omega, 0.0);
        let mut state = released_at_1mm();
        let mut integ = GeneralizedAlpha::new(H, RHO_INF, tight());
        let mut ws = Workspace::new(&mech);
        let mut x = Vec::new();
        for _ in 0..2000 {
            integ.step(&mech, &mut state, &mut ws).unwrap();
            x.push(state.bodies[0].position_m.x);
        }
        let lam = principal(omega);
        let (rho_th, theta_th) = (lam.norm(), lam.arg().abs());
        // The spurious root (|λ| ≤ ρ∞·…) has decayed after the first 100 steps.
        let (rho, theta) = if f_hz < 1000.0 {
            recurrence_fit(&x[100..])
        } else {
            // h·ω = 13: the amplitude left after 50 steps, per step.
            let peak = x[50..70].iter().map(|v| v.abs()).fold(0.0, f64::max);
            ((peak / 1e-3).powf(1.0 / 50.0), theta_th)
        };
        let xi = -rho_th.ln() / theta_th;
        // Frequency error of the numerical solution (negative: it rings slower).
        let freq_error = theta_th / (omega * H) - 1.0;
        eprintln!(
            "{f_hz} Hz: rho {rho:.9} (theory {rho_th:.9}), theta {theta:.9} ({theta_th:.9}); \
             algorithmic damping {:.4} %, frequency error {:+.3} %",
            100.0 * xi,
            100.0 * freq_error
        );
        if f_hz < 1000.0 {
            assert!(
                (rho - rho_th).abs() < 1e-7,
                "{f_hz} Hz: rho {rho} vs {rho_th}"
            );
            assert!(
                (theta - theta_th).abs() < 1e-6 * theta_th,
                "{f_hz} Hz: theta"
            );
            // The docs' numbers (generalized_alpha.rs) to their rounding.
            let (xi_doc, freq_doc) = match f_hz as u32 {
                30 => (0.000, -0.08),
                80 => (0.001, -0.55),
                _ => (0.005, -1.43),
            };
            assert!(
                (100.0 * xi - xi_doc).abs() <= 0.0005 + 1e-12,
                "{f_hz} Hz: xi {xi}"
            );
            assert!(
                (100.0 * freq_error - freq_doc).abs() <= 0.005 + 1e-12,
                "{f_hz} Hz"
            );
        } else {
            // The 4.2 kHz shoe-pitch link mode is damped at once: the scheme's ρ is 0.914
            // per step at h·ω = 13 (→ ρ∞ = 0.8 as h·ω → ∞), so after 50 steps (25 ms) less
            // than 1.2 % of the amplitude is left.
            assert!(rho_th < 0.92, "{f_hz} Hz: theory rho {rho_th}");
            assert!(rho < 0.92, "{f_hz} Hz: rho {rho}");
        }
    }
}

/// The ledger's dissipation is the step's work at the midpoint state
/// (`GeneralizedAlpha::midpoint_power`), the balance the trapezoidal rule itself keeps on a
/// linear system: `E_n + D_n = E_0` to round-off (measured 7e-16 and 4e-15). The trapezoid
/// of the end powers misses it (+1.6 % of `E_0` at 80 Hz; +44 × `E_0` at 4.2 kHz, where the
/// velocity flips sign from step to step), checked at 4.2 kHz so the test tells them apart.
#[test]
fn ledger_of_a_damped_oscillator_is_the_discrete_balance() {
    use trackdyn::engine::Energy;
    use trackdyn::engine::energy::Ledger;
    for (f_hz, zeta) in [(80.0, 0.05), (4200.0, 0.9)] {
        let omega = TAU * f_hz;
        let c = 2.0 * zeta * omega;
        let mech = oscillator(omega * omega, c);
        let mut state = released_at_1mm();
        let mut integ = GeneralizedAlpha::new(H, 1.0, tight());
        let mut ws = Workspace::new(&mech);
        let mut ledger = Ledger::default();
        let e0 = Energy::at(&mech, &state, &ledger).total_j();
        let (mut trapezoid_j, mut worst) = (0.0, 0.0_f64);
        for _ in 0..400 {
            let v0 = state.bodies[0].velocity_mps.x;
            let p = integ.step(&mech, &mut state, &mut ws).unwrap();
            ledger.record(p, H);
            let v1 = state.bodies[0].velocity_mps.x;
            trapezoid_j += 0.5 * H * c * (v0 * v0 + v1 * v1);
            let e = Energy::at(&mech, &state, &ledger);
            worst = worst.max((e.total_j() - e0).abs() / e0);
        }
        let e = Energy::at(&mech, &state, &ledger);
        let trapezoid_error = (e.mechanical_j() + trapezoid_j - e0) / e0;
        eprintln!(
            "{f_hz} Hz: ledger error {worst:.2e} of E0; the trapezoid's {trapezoid_error:+.3e}"
        );
        assert!(e.mechanical_j() < 1e-2 * e0, "{f_hz} Hz: it decayed");
        assert!(worst < 1e-9, "{f_hz} Hz: ledger error {worst:e}");
        if f_hz > 1000.0 {
            assert!(trapezoid_error > 0.1, "{f_hz} Hz: {trapezoid_error}");
        }
    }
}

/// The ledger diagnostic (`LedgerCheck`) on a damped oscillator, checked at every step:
/// 3-point Gauss is exact for the damper's power `c v(τ)²`, a quadratic in τ along the
/// linear velocity interpolant, so its sum is `Σ h c (v̄² + Δv²/12)`; the midpoint's sum is
/// what the ledger booked. At 80 Hz (ζ 5 %) and 4.2 kHz (ζ 0.9, where Δv is large).
#[test]
fn ledger_check_integrates_a_dampers_power_along_the_step() {
    for (f_hz, zeta) in [(80.0, 0.05), (4200.0, 0.9)] {
        let omega = TAU * f_hz;
        let c = 2.0 * zeta * omega;
        let mech = oscillator(omega * omega, c);
        let mut state = released_at_1mm();
        let mut integ = GeneralizedAlpha::new(H, RHO_INF, tight()).with_ledger_check(1);
        let mut ws = Workspace::new(&mech);
        let (mut exact_j, mut booked_j) = (0.0, 0.0);
        for _ in 0..200 {
            let v0 = state.bodies[0].velocity_mps.x;
            booked_j += H * integ.step(&mech, &mut state, &mut ws).unwrap().dissipated_w;
            let v1 = state.bodies[0].velocity_mps.x;
            let (mean, dv) = (0.5 * (v0 + v1), v1 - v0);
            exact_j += H * c * (mean * mean + dv * dv / 12.0);
        }
        let check = integ.stats().ledger_check.expect("the check ran");
        assert_eq!(check.steps, 200);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        eprintln!(
            "{f_hz} Hz: Gauss {:.6e} J, exact {exact_j:.6e} J, midpoint {:.6e} J",
            check.gauss_dissipated_j, check.midpoint_dissipated_j
        );
        assert!(rel(check.gauss_dissipated_j, exact_j) < 1e-12, "{f_hz} Hz");
        assert!(
            rel(check.midpoint_dissipated_j, booked_j) < 1e-12,
            "{f_hz} Hz"
        );
        // The two bookings differ by Σ h c Δv²/12: the check can tell them apart.
        assert!(
            check.gauss_dissipated_j > check.midpoint_dissipated_j,
            "{f_hz} Hz"
        );
    }
}

fn chain_span1() -> (trackdyn::scenario::study::Prepared, Scenario) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/chain_span1.ron");
    let scenario = Scenario::load(&path).unwrap();
    (scenario.prepare().unwrap(), scenario)
}

#[test]
fn free_decay_of_a_span_mode_matches_its_eigenvalue() {
    let (p, scenario) = chain_span1();
    let mech = &p.mechanism;
    let result = modal::analyze(mech, &p.initial, &p.layout, &scenario.modal.options()).unwrap();
    let mode = result
        .modes
        .iter()
        .find(|m| m.class == modal::ModeClass::Torsion && m.harmonic == Some(1))
        .expect("span 1, first torsion mode");
    // The state along the mode: Re(c·v) on every tangent coordinate (poses and velocities),
    // scaled so the largest rotation is 1 mrad.
    let largest = (0..mech.n_bodies())
        .flat_map(|i| (3..6).map(move |k| (i, k)))
        .map(|(i, k)| mode.shape[STATES_PER_BODY * i + k].norm())
        .fold(0.0, f64::max);
    let c = 1e-3 / largest;
    let mut state = p.initial.clone();
    for (i, b) in state.bodies.iter_mut().enumerate() {
        let v = |k: usize| (mode.shape[STATES_PER_BODY * i + k] * c).re;
        b.position_m += Vec3::new(v(0), v(1), v(2));
        b.orientation =
            trackdyn::engine::rotation::exp(&Vec3::new(v(3), v(4), v(5))) * b.orientation;
        b.velocity_mps += Vec3::new(v(6), v(7), v(8));
        b.angular_velocity_radps += Vec3::new(v(9), v(10), v(11));
    }
    // The roll of a shoe a quarter along the span, over 20 periods.
    let shoe = mech.n_bodies() / 4;
    let q0 = p.initial.bodies[shoe].orientation;
    let mut integ = GeneralizedAlpha::new(H, RHO_INF, tight());
    let mut ws = Workspace::new(mech);
    let steps = (20.0 / mode.freq_hz / H) as usize;
    let mut z = Vec::with_capacity(steps);
    for _ in 0..steps {
        integ.step(mech, &mut state, &mut ws).unwrap();
        z.push(
            (q0.inverse() * state.bodies[shoe].orientation)
                .scaled_axis()
                .x,
        );
    }
    let (rho, theta) = recurrence_fit(&z);
    let (sigma, omega_d) = (rho.ln() / H, theta / H);
    let omega_n = (sigma * sigma + omega_d * omega_d).sqrt();
    let (f, zeta) = (omega_n / TAU, -sigma / omega_n);
    eprintln!(
        "free decay: {f:.4} Hz, ζ {zeta:.5}; eigenvalue {:.4} Hz, ζ {:.5}",
        mode.freq_hz, mode.damping_ratio
    );
    assert!(
        (f - mode.freq_hz).abs() < 0.01 * mode.freq_hz,
        "frequency {f}"
    );
    assert!(
        (zeta - mode.damping_ratio).abs() < 0.05 * mode.damping_ratio,
        "damping ratio {zeta} vs {}",
        mode.damping_ratio
    );
}

#[test]
fn reruns_are_bit_identical() {
    let (p, _) = chain_span1();
    let run = || {
        let mut state = p.initial.clone();
        state.bodies[3].velocity_mps.z = 0.2;
        let mut integ = GeneralizedAlpha::new(H, RHO_INF, NewtonOptions::default());
        let mut ws = Workspace::new(&p.mechanism);
        for _ in 0..400 {
            integ.step(&p.mechanism, &mut state, &mut ws).unwrap();
        }
        state
    };
    assert_eq!(run(), run());
}
