//! Analytic chain models of the reference study, computed from parameters, in SI units.
//!
//! The study (docs/src/reference/study.md): *A master's thesis, Politecnico di Torino
//! 2025: Multibody study of tracked vehicle's dynamics and track chain modeling*. Each model
//! lives in its own file and states its math there:
//!
//! * [`string`]: a taut string per free span, `f_i = i/(2L)·sqrt(T/μ)` (Tables 2.7, 2.8).
//! * [`discrete`]: the MDOF chain of rigid shoes with translation and rotation DOFs, joint
//!   springs, tension geometric stiffness and lumped supports; vertical bending (Tables 2.9,
//!   2.10) and lateral bending (Table 2.15).
//! * [`torsion`]: the study's continuous shaft, `f_i = (i/2)·sqrt(k_t/(n²·I))`
//!   (Table 2.11), the exact discrete fixed–fixed torsion chain, and the chain (or loop)
//!   on roll springs.
//! * [`irvine`]: the sagging span whose ends hold its length (a spring tensioner): the
//!   first symmetric mode of Irvine's cable theory.
//! * [`beam`]: a pinned–pinned Euler–Bernoulli beam under tension (Tables 2.13, 2.15) and
//!   the continuum rigidity `EJ = k_t·l` of a hinged chain.
//!
//! All functions are pure and deterministic, and return frequencies in Hz, ascending.

pub mod beam;
pub mod discrete;
pub mod irvine;
pub mod string;
pub mod torsion;

pub use beam::{beam_hz, chain_bending_stiffness_n_m2};
pub use discrete::{DiscreteChain, LumpedSupport};
pub use string::string_hz;
pub use torsion::{
    torsion_chain_end_springs_hz, torsion_chain_hz, torsion_chain_on_springs, torsion_shaft_hz,
};
