//! trackdyn: a multibody time-domain simulator for tracked vehicles.
//!
//! The crate reads as the physics: [`engine`] integrates free rigid bodies joined by
//! force elements, [`modal`] linearizes and solves for modes, [`analytic`] holds the
//! closed-form and discrete chain models of the reference study.

pub mod analytic;
pub mod engine;
pub mod input;
pub mod modal;
pub mod model;
pub mod output;
pub mod road;
pub mod scenario;
pub mod signal;
pub mod sim;
pub mod track;
