//! Contacts: compliant normal force law, regularized Coulomb friction and the pair
//! geometry they are evaluated on.

pub mod dispatch;
pub mod friction;
pub mod geometry;
pub mod guide;
pub mod law;
pub mod pairs;
