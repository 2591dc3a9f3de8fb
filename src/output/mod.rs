//! What trackdyn writes: the JSON shapes of CLI.md and their tables for people.

pub mod report;
pub mod table;

pub use report::{AnalyticReport, AnalyticSpan, InstantReport, ModalReport, SpanReport};
pub use table::Table;
