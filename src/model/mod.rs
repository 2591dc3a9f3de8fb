//! Serde types of model files, their validation, and builders into a [`Mechanism`]
//! (converting to SI once, here; the engine never sees degrees or millimetres).
//!
//! [`Mechanism`]: crate::engine::Mechanism

pub mod build;
pub mod chain;
pub mod chain_models;
pub mod joints;
pub mod track;
pub mod vehicle;
