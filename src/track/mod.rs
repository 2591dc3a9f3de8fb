//! The track: wrapping the chain around the wheels (initial shoe placement).

pub mod path;
pub mod wrap;
