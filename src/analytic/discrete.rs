//! Discrete MDOF bending chain (section 2.3.3 of the study; lateral variant in 2.5.2).
//!
//! `n` rigid shoes of pitch `l`, mass `m` and inertia `I` about the bending axis, each with
//! two DOFs: the transverse translation `z_i` of its centre and its rotation `φ_i`. The DOF
//! vector is `q = (z_1, φ_1, z_2, φ_2, …, z_n, φ_n)` and `M = diag(m, I, m, I, …)`.
//!
//! The stiffness matrix `K` is assembled from the potential energy:
//!
//! * **Joint translation spring.** Shoe `i` meets shoe `i+1` at `+l/2` of `i` and `−l/2` of
//!   `i+1`; the pin points separate by `δ_i = z_{i+1} − z_i − (l/2)(φ_i + φ_{i+1})`, and the
//!   spring `k` stores `k·δ_i²/2`, i.e. `K += k·b·bᵀ` with `b = ∂δ_i/∂q` (`+1` at `z_{i+1}`,
//!   `−1` at `z_i`, `−l/2` at `φ_i` and `φ_{i+1}`).
//! * **Joint rotation spring.** `k_t·(φ_{i+1} − φ_i)²/2`. Together with the translation
//!   spring this gives the `φ_i–φ_{i+1}` block `−k_t + k·l²/4`. (The study's printed
//!   equations of motion write `−(k_t + k·l²/4)`, a sign typo; only the assembled form is
//!   symmetric positive definite and reproduces its tables.)
//! * **Geometric stiffness of the tension.** A shoe rotated by `φ_i` shortens its
//!   projection on the chain axis by `l·(1 − cos φ_i) ≈ l·φ_i²/2`, against which the tension
//!   `T` does work: `T·l·φ_i²/2`, so `T·l` on the diagonal of every rotation DOF.
//! * **Lumped supports.** A spring `k_s` to ground on shoe `j` adds `k_s` to `K[z_j, z_j]`
//!   (the study models the support-roller contact of the lateral run this way).
//!
//! Boundary conditions: the ends are pinned, so `z_1` and `z_n` are removed, leaving
//! `2n − 2` DOFs (the end rotations stay free). The frequencies solve `K·v = ω²·M·v`; since
//! `M` is diagonal and positive, this is the standard symmetric problem
//! `(M^{-1/2}·K·M^{-1/2})·u = ω²·u`, solved with nalgebra's symmetric eigen-decomposition.
//!
//! Vertical bending uses the soft pin hinge (`k_t` = 30 N·mm/deg); lateral bending uses the
//! stiff lateral hinge (`k_t` = 3e6 N·mm/deg) and a support spring (docs/src/physics/formulation.md).

use std::f64::consts::PI;

use nalgebra::DMatrix;
use serde::Serialize;

/// A translational spring from one shoe's transverse DOF to ground.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LumpedSupport {
    /// Shoe number, 1-based (`1..=shoes`). Supports on the pinned end shoes have no effect.
    pub shoe: usize,
    /// Spring rate (N/m).
    pub stiffness_n_per_m: f64,
}

/// The discrete bending chain: `shoes` rigid shoes with pinned ends (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiscreteChain {
    /// Number of shoes `n` in the span, end shoes included.
    pub shoes: usize,
    /// Shoe pitch `l` (m): distance between the two joints of one shoe.
    pub pitch_m: f64,
    /// Shoe mass `m` (kg).
    pub mass_kg: f64,
    /// Shoe inertia `I` about the bending axis through its centre (kg·m²).
    pub inertia_kg_m2: f64,
    /// Joint translational spring `k` along the bending direction (N/m).
    pub k_trans_n_per_m: f64,
    /// Joint rotational spring `k_t` about the bending axis (N·m/rad).
    pub k_rot_nm_per_rad: f64,
    /// Chain tension `T` (N).
    pub tension_n: f64,
    /// Springs to ground on individual shoes.
    pub supports: Vec<LumpedSupport>,
}

impl DiscreteChain {
    /// All `2n − 2` natural frequencies (Hz), ascending.
    ///
    /// Eigenvalues that round-off leaves slightly negative are clamped to zero. Fewer than
    /// two shoes give an empty vector.
    ///
    /// # Panics
    ///
    /// If a support names a shoe outside `1..=shoes`.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        let n = self.shoes;
        if n < 2 {
            return Vec::new();
        }
        for support in &self.supports {
            assert!(
                (1..=n).contains(&support.shoe),
                "lumped support on shoe {} of a {n}-shoe chain (shoes are numbered 1..={n})",
                support.shoe
            );
        }
        let k = self.stiffness_full();
        // Keep every DOF but z_1 (index 0) and z_n (index 2n − 2).
        let kept: Vec<usize> = (0..2 * n).filter(|&d| d != 0 && d != 2 * n - 2).collect();
        let mass = |dof: usize| {
            if dof.is_multiple_of(2) {
                self.mass_kg
            } else {
                self.inertia_kg_m2
            }
        };
        let a = DMatrix::from_fn(kept.len(), kept.len(), |r, c| {
            let (dr, dc) = (kept[r], kept[c]);
            k[(dr, dc)] / (mass(dr) * mass(dc)).sqrt()
        });
        let mut f: Vec<f64> = a
            .symmetric_eigenvalues()
            .iter()
            .map(|&omega2| omega2.max(0.0).sqrt() / (2.0 * PI))
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }

    /// The unconstrained `2n × 2n` stiffness matrix, DOFs ordered `(z_1, φ_1, …, z_n, φ_n)`.
    fn stiffness_full(&self) -> DMatrix<f64> {
        let n = self.shoes;
        let z = |i: usize| 2 * i;
        let phi = |i: usize| 2 * i + 1;
        let half_pitch = 0.5 * self.pitch_m;
        let mut k = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n - 1 {
            let b = [
                (z(i + 1), 1.0),
                (z(i), -1.0),
                (phi(i), -half_pitch),
                (phi(i + 1), -half_pitch),
            ];
            for &(r, br) in &b {
                for &(c, bc) in &b {
                    k[(r, c)] += self.k_trans_n_per_m * br * bc;
                }
            }
            k[(phi(i), phi(i))] += self.k_rot_nm_per_rad;
            k[(phi(i + 1), phi(i + 1))] += self.k_rot_nm_per_rad;
            k[(phi(i), phi(i + 1))] -= self.k_rot_nm_per_rad;
            k[(phi(i + 1), phi(i))] -= self.k_rot_nm_per_rad;
        }
        for i in 0..n {
            k[(phi(i), phi(i))] += self.tension_n * self.pitch_m;
        }
        for support in &self.supports {
            k[(z(support.shoe - 1), z(support.shoe - 1))] += support.stiffness_n_per_m;
        }
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::{beam_hz, chain_bending_stiffness_n_m2, string_hz};

    /// The study's segment-1 vertical chain (Table 2.9 parameters).
    fn vertical_segment_1() -> DiscreteChain {
        DiscreteChain {
            shoes: 18,
            pitch_m: 0.1524,
            mass_kg: 15.0,
            inertia_kg_m2: 0.025,
            k_trans_n_per_m: 5.2e8,
            k_rot_nm_per_rad: 30e-3 * 180.0 / PI,
            tension_n: 11_850.0,
            supports: Vec::new(),
        }
    }

    #[test]
    fn counts_two_n_minus_two_ascending_positive_frequencies() {
        let f = vertical_segment_1().frequencies_hz();
        assert_eq!(f.len(), 2 * 18 - 2);
        assert!(f[0] > 0.0, "lowest frequency {} should be positive", f[0]);
        assert!(f.windows(2).all(|w| w[0] <= w[1]), "not ascending: {f:?}");
    }

    /// With k_t = T = 0 the chain is n pinned links between two pins: n − 1 mechanism
    /// modes (frequency below 1e-3 Hz) and n − 1 joint-spring modes (above 100 Hz).
    #[test]
    fn hinged_chain_without_stiffening_has_n_minus_one_mechanisms() {
        let chain = DiscreteChain {
            k_rot_nm_per_rad: 0.0,
            tension_n: 0.0,
            ..vertical_segment_1()
        };
        let f = chain.frequencies_hz();
        let mechanisms = f.iter().filter(|&&f_hz| f_hz < 1e-3).count();
        let elastic = f.iter().filter(|&&f_hz| f_hz > 100.0).count();
        assert_eq!((mechanisms, elastic), (17, 17), "frequencies: {f:?}");
    }

    /// The segment-1 shoes with k_t = 0 and n = 200: the lowest five modes are those of a
    /// beaded string of span (n−1)·l and μ = m/l within 0.5 %. The chain sits about
    /// 1/(2n) = 0.25 % high: its n shoes carry geometric stiffness T·l over n·l, the string
    /// T over (n−1)·l. Rotary inertia, (I/m)·(iπ/L)² ≤ 5e-4 for i ≤ 5, pulls the other way.
    #[test]
    fn tension_only_chain_approaches_the_string() {
        let shoes = 200;
        let chain = DiscreteChain {
            shoes,
            k_rot_nm_per_rad: 0.0,
            ..vertical_segment_1()
        };
        let span_m = (shoes - 1) as f64 * chain.pitch_m;
        let string = string_hz(span_m, chain.tension_n, chain.mass_kg / chain.pitch_m, 5);
        let f = chain.frequencies_hz();
        for (i, (d, s)) in f.iter().zip(&string).enumerate() {
            assert!(
                (d / s - 1.0).abs() < 5e-3,
                "harmonic {}: chain {d}, string {s}",
                i + 1
            );
        }
    }

    /// The segment-1 shoes with the lateral hinge k_t, T = 0 and n = 200: the lowest five
    /// modes are those of a pinned–pinned beam with EJ = k_t·l, span (n−1)·l, μ = m/l
    /// within 1e-4 relative (measured: 1e-5 at the fifth harmonic).
    #[test]
    fn bending_only_chain_approaches_the_beam() {
        let shoes = 200;
        let chain = DiscreteChain {
            shoes,
            k_rot_nm_per_rad: 171_887.338_539_246_96,
            tension_n: 0.0,
            ..vertical_segment_1()
        };
        let span_m = (shoes - 1) as f64 * chain.pitch_m;
        let ej = chain_bending_stiffness_n_m2(chain.k_rot_nm_per_rad, chain.pitch_m);
        let beam = beam_hz(span_m, ej, chain.mass_kg / chain.pitch_m, 0.0, 5);
        let f = chain.frequencies_hz();
        for (i, (d, b)) in f.iter().zip(&beam).enumerate() {
            assert!(
                (d / b - 1.0).abs() < 1e-4,
                "harmonic {}: chain {d}, beam {b}",
                i + 1
            );
        }
    }

    /// A support adds a positive semi-definite term to K, so no frequency may drop, and
    /// the lowest must rise (by more than 1e-6 relative).
    #[test]
    fn a_support_spring_never_lowers_a_frequency() {
        let free = vertical_segment_1();
        let supported = DiscreteChain {
            supports: vec![LumpedSupport {
                shoe: 9,
                stiffness_n_per_m: 2.0e5,
            }],
            ..free.clone()
        };
        let (f0, f1) = (free.frequencies_hz(), supported.frequencies_hz());
        for (i, (a, b)) in f0.iter().zip(&f1).enumerate() {
            assert!(
                *b >= a * (1.0 - 1e-12),
                "mode {} dropped: {a} -> {b}",
                i + 1
            );
        }
        assert!(
            f1[0] > f0[0] * (1.0 + 1e-6),
            "fundamental did not rise: {} -> {}",
            f0[0],
            f1[0]
        );
    }

    /// A support on a pinned end shoe acts on a removed DOF: identical frequencies.
    #[test]
    fn a_support_on_a_pinned_end_does_nothing() {
        let free = vertical_segment_1();
        let on_end = DiscreteChain {
            supports: vec![LumpedSupport {
                shoe: 18,
                stiffness_n_per_m: 2.0e5,
            }],
            ..free.clone()
        };
        assert_eq!(free.frequencies_hz(), on_end.frequencies_hz());
    }

    #[test]
    fn fewer_than_two_shoes_is_empty() {
        let chain = DiscreteChain {
            shoes: 1,
            ..vertical_segment_1()
        };
        assert!(chain.frequencies_hz().is_empty());
    }

    #[test]
    #[should_panic(expected = "lumped support on shoe 19")]
    fn a_support_beyond_the_chain_is_rejected() {
        let chain = DiscreteChain {
            supports: vec![LumpedSupport {
                shoe: 19,
                stiffness_n_per_m: 1.0,
            }],
            ..vertical_segment_1()
        };
        chain.frequencies_hz();
    }
}
