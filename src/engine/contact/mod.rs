//! Contacts, in two stages (docs/src/physics/contacts.md): pair finding with rapier's collision pipeline
//! ([`pairs`], the only file that touches rapier), and per-step evaluation of each pair on
//! its exact geometry ([`dispatch`] by pair kind, [`geometry`]) with the compliant normal
//! law ([`law`]), regularized Coulomb friction ([`friction`]) and the guide horns' lateral
//! hold ([`guide`]). Shoes meet the ground ([`ground`]) at sample points of their faces, which stick
//! to it elastically ([`stick`]). Newton's corrections are shortened where the
//! wheels' friction is not convex ([`slip_limit`]).

pub mod dispatch;
pub mod friction;
pub mod geometry;
pub mod ground;
pub mod ground_blocks;
pub mod guide;
pub mod history;
pub mod law;
pub mod pair_blocks;
pub mod pairs;
pub mod slip_limit;
pub mod stick;
