//! Torsion of the track chain about its longitudinal axis (section 2.4 of the study).
//!
//! Two models of the same chain of `n` shoes, each of roll inertia `I`, joined by torsion
//! springs `k_t`, with the roll of both ends held:
//!
//! * [`torsion_shaft_hz`]: the study's continuous shaft. Smearing the chain into a uniform
//!   fixed–fixed shaft of length `L = n·l` with torsional rigidity `GJ = k_t·l` and polar
//!   inertia per length `I/l` gives the wave speed `c = sqrt(GJ/(I/l)) = l·sqrt(k_t/I)` and
//!   `f_i = i·c/(2L) = (i/2)·sqrt(k_t/(n²·I))`. The study prints `sqrt(k_t/(n·I))`, but its
//!   numbers (Table 2.11: 13.37·i Hz) need `n²`.
//! * [`torsion_chain_hz`]: the exact discrete chain. Shoes `1` and `n` are held, shoes
//!   `2..n−1` are free (`N = n−2` DOFs) and `n−1` springs join neighbours. Shoe `j` obeys
//!   `I·θ̈_j = k_t·(θ_{j−1} − 2θ_j + θ_{j+1})` with `θ_1 = θ_n = 0`, the fixed–fixed
//!   spring–mass chain. The trial `θ_j = sin(r·π·(j−1)/(n−1))` meets both end conditions
//!   and gives `ω² = (2k_t/I)·(1 − cos(rπ/(n−1))) = (4k_t/I)·sin²(rπ/(2(n−1)))`, so
//!
//!   ```text
//!   ω_r = 2·sqrt(k_t/I)·sin(rπ/(2(n−1))),   r = 1..n−2.
//!   ```
//!
//!   For `r ≪ n` this is `(r/2)·sqrt(k_t/((n−1)²·I))` in Hz: the shaft formula with the
//!   elastic span `(n−1)·l` (between the held shoes) in place of `n·l`.
//! * [`torsion_chain_end_springs_hz`]: the same chain with its end shoes free on roll
//!   springs `k_e` to the ground (what a wheel's contact stations or a rig's anchors
//!   give): all `n` shoes move, `I·θ̈ = −K·θ` with `K` tridiagonal, `−k_t` off the
//!   diagonal and `2k_t` on it but `k_t + k_e` at both ends; its eigenvalues `ω²·I`. As
//!   `k_e → ∞` the end shoes stand still and the fixed–fixed chain remains; at `k_e = 0`
//!   the free–free chain, `ω_r = 2·sqrt(k_t/I)·sin(rπ/(2n))`, `r = 0..n−1`.
//! * [`torsion_chain_on_springs`]: the general case both of those are: every shoe `j` on
//!   its own roll spring `k_j` (zero where nothing holds it), the chain open or closed
//!   into a loop (a vehicle's track, the last shoe joined to the first), with the mode
//!   shapes. A vehicle's loop, each shoe on what its wheel and ground contacts give it,
//!   is the reference for its upper run's torsion modes.

use nalgebra::{DMatrix, SymmetricEigen};
use std::f64::consts::PI;

/// The study's continuous-shaft torsion frequencies (Hz):
/// `f_i = (i/2)·sqrt(k_t/(n²·I))`, `i = 1..=harmonics`, ascending.
///
/// `k_rot_nm_per_rad` is the torsion spring between neighbouring shoes, `inertia_kg_m2`
/// the roll inertia of one shoe and `shoes` the number `n` of shoes in the shaft.
pub fn torsion_shaft_hz(
    k_rot_nm_per_rad: f64,
    inertia_kg_m2: f64,
    shoes: usize,
    harmonics: usize,
) -> Vec<f64> {
    let n = shoes as f64;
    let fundamental_hz = 0.5 * (k_rot_nm_per_rad / (n * n * inertia_kg_m2)).sqrt();
    (1..=harmonics).map(|i| i as f64 * fundamental_hz).collect()
}

/// All `n−2` natural frequencies (Hz, ascending) of the discrete fixed–fixed torsion
/// chain: `ω_r = 2·sqrt(k_t/I)·sin(rπ/(2(n−1)))`, `r = 1..=n−2`.
///
/// `shoes` counts the held end shoes too; fewer than 3 shoes leave no free DOF and give an
/// empty vector.
pub fn torsion_chain_hz(k_rot_nm_per_rad: f64, inertia_kg_m2: f64, shoes: usize) -> Vec<f64> {
    let omega_max_rad_s = 2.0 * (k_rot_nm_per_rad / inertia_kg_m2).sqrt();
    let springs = shoes.saturating_sub(1) as f64;
    (1..=shoes.saturating_sub(2))
        .map(|r| omega_max_rad_s * (r as f64 * PI / (2.0 * springs)).sin() / (2.0 * PI))
        .collect()
}

/// All `n` natural frequencies (Hz, ascending) of the discrete torsion chain whose end
/// shoes sit on roll springs `k_end_nm_per_rad` to the ground (see the module doc).
pub fn torsion_chain_end_springs_hz(
    k_rot_nm_per_rad: f64,
    inertia_kg_m2: f64,
    shoes: usize,
    k_end_nm_per_rad: f64,
) -> Vec<f64> {
    let springs: Vec<f64> = (0..shoes)
        .map(|j| {
            if j == 0 || j + 1 == shoes {
                k_end_nm_per_rad
            } else {
                0.0
            }
        })
        .collect();
    torsion_chain_on_springs(k_rot_nm_per_rad, inertia_kg_m2, &springs, false)
        .into_iter()
        .map(|m| m.0)
        .collect()
}

/// The modes `(Hz, roll of each shoe)`, ascending, of the torsion chain whose shoe `j`
/// sits on the roll spring `springs_nm_per_rad[j]` to the ground: `I·θ̈ = −K·θ` with `k_t`
/// between neighbours, the last shoe joined to the first if `closed` (see the module doc).
pub fn torsion_chain_on_springs(
    k_rot_nm_per_rad: f64,
    inertia_kg_m2: f64,
    springs_nm_per_rad: &[f64],
    closed: bool,
) -> Vec<(f64, Vec<f64>)> {
    let n = springs_nm_per_rad.len();
    let mut k = DMatrix::zeros(n, n);
    let joints = if closed && n > 2 {
        n
    } else {
        n.saturating_sub(1)
    };
    for j in 0..joints {
        let (a, b) = (j, (j + 1) % n);
        k[(a, a)] += k_rot_nm_per_rad;
        k[(b, b)] += k_rot_nm_per_rad;
        k[(a, b)] -= k_rot_nm_per_rad;
        k[(b, a)] -= k_rot_nm_per_rad;
    }
    for (j, &kj) in springs_nm_per_rad.iter().enumerate() {
        k[(j, j)] += kj;
    }
    let eig = SymmetricEigen::new(k / inertia_kg_m2);
    let mut modes: Vec<(f64, Vec<f64>)> = eig
        .eigenvalues
        .iter()
        .zip(eig.eigenvectors.column_iter())
        .map(|(&w2, v)| (w2.max(0.0).sqrt() / (2.0 * PI), v.iter().copied().collect()))
        .collect();
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    modes
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stiff end springs give the held chain (1e9·k_t: to 1e-6), none the free–free chain
    /// `2·sqrt(k_t/I)·sin(rπ/(2n))` (to 1e-9).
    #[test]
    fn end_springs_span_the_held_and_the_free_chain() {
        let shoes = 18;
        let held = torsion_chain_hz(K_T, I, shoes);
        let stiff = torsion_chain_end_springs_hz(K_T, I, shoes, 1e9 * K_T);
        for (h, s) in held.iter().zip(&stiff) {
            assert!((s / h - 1.0).abs() < 1e-6, "{s} against {h}");
        }
        let free = torsion_chain_end_springs_hz(K_T, I, shoes, 0.0);
        for (r, f) in free.iter().enumerate().skip(1) {
            let closed =
                2.0 * (K_T / I).sqrt() * (r as f64 * PI / (2.0 * shoes as f64)).sin() / (2.0 * PI);
            assert!(
                (f / closed - 1.0).abs() < 1e-9,
                "mode {r}: {f} against {closed}"
            );
        }
        assert!(free[0].abs() < 1e-6);
    }

    /// A free ring of `n` shoes has `ω = 2·sqrt(k_t/I)·sin(rπ/n)`, `r = 0..n−1` (each
    /// `r ≠ 0, n/2` twice; to 1e-9), and the held shoes of a ring on one stiff spring
    /// leave the fixed–fixed chain of `n + 1` shoes (1e9·k_t: to 1e-6).
    #[test]
    fn closed_loop_is_the_ring() {
        let n = 20;
        let ring = torsion_chain_on_springs(K_T, I, &vec![0.0; n], true);
        let mut closed: Vec<f64> = (0..n)
            .map(|r| 2.0 * (K_T / I).sqrt() * (r as f64 * PI / n as f64).sin() / (2.0 * PI))
            .collect();
        closed.sort_by(f64::total_cmp);
        for ((f, _), c) in ring.iter().zip(&closed).skip(1) {
            assert!((f / c - 1.0).abs() < 1e-9, "{f} against {c}");
        }
        let mut springs = vec![0.0; n];
        springs[0] = 1e9 * K_T;
        let held = torsion_chain_hz(K_T, I, n + 1);
        let pinned = torsion_chain_on_springs(K_T, I, &springs, true);
        for (h, (p, shape)) in held.iter().zip(&pinned) {
            assert!((p / h - 1.0).abs() < 1e-6, "{p} against {h}");
            assert!(shape[0].abs() < 1e-6, "the held shoe rolls: {shape:?}");
        }
    }

    const K_T: f64 = 171_887.338_539_246_96;
    const I: f64 = 0.25;

    /// 31 shoes, k_t = 171 887 N·m/rad, I = 0.25 kg·m²: f_i = 13.374·i Hz (to 1e-3 Hz).
    #[test]
    fn shaft_fundamental_of_the_upper_run() {
        let f = torsion_shaft_hz(K_T, I, 31, 5);
        for (i, f_hz) in f.iter().enumerate() {
            let expected = 13.374 * (i + 1) as f64;
            assert!(
                (f_hz - expected).abs() < 1e-3 * (i + 1) as f64,
                "f_{} = {f_hz}",
                i + 1
            );
        }
    }

    /// The closed form equals the eigenvalues of the assembled tridiagonal chain
    /// (k_t/I)·tridiag(−1, 2, −1) to 1e-9 relative.
    #[test]
    fn chain_matches_the_assembled_eigenproblem() {
        let shoes = 12;
        let free = shoes - 2;
        let stiffness_per_inertia = K_T / I;
        let a = DMatrix::from_fn(free, free, |r, c| match r.abs_diff(c) {
            0 => 2.0 * stiffness_per_inertia,
            1 => -stiffness_per_inertia,
            _ => 0.0,
        });
        let mut assembled: Vec<f64> = SymmetricEigen::new(a)
            .eigenvalues
            .iter()
            .map(|&w2| w2.max(0.0).sqrt() / (2.0 * PI))
            .collect();
        assembled.sort_by(f64::total_cmp);
        let closed = torsion_chain_hz(K_T, I, shoes);
        assert_eq!(closed.len(), free);
        for (r, (c, a)) in closed.iter().zip(&assembled).enumerate() {
            assert!(
                (c / a - 1.0).abs() < 1e-9,
                "mode {}: closed {c}, assembled {a}",
                r + 1
            );
        }
    }

    /// For n = 2000 the low harmonics of the chain agree with the shaft within 0.1 %
    /// (the n/(n−1) span factor is 5e-4, the dispersion (rπ/2n)²/6 is below 1e-5).
    #[test]
    fn long_chain_approaches_the_shaft() {
        let shoes = 2000;
        let chain = torsion_chain_hz(K_T, I, shoes);
        let shaft = torsion_shaft_hz(K_T, I, shoes, 5);
        for (r, (c, s)) in chain.iter().zip(&shaft).enumerate() {
            assert!(
                (c / s - 1.0).abs() < 1e-3,
                "harmonic {}: chain {c}, shaft {s}",
                r + 1
            );
        }
    }

    #[test]
    fn chain_frequencies_are_ascending_and_counted() {
        let f = torsion_chain_hz(K_T, I, 31);
        assert_eq!(f.len(), 29);
        assert!(f.windows(2).all(|w| w[0] < w[1]), "not ascending: {f:?}");
        assert!(torsion_chain_hz(K_T, I, 2).is_empty());
        assert!(torsion_chain_hz(K_T, I, 0).is_empty());
    }
}
