//! What trackdyn writes: the JSON shapes of docs/src/reference/outputs.md and their tables for people.

pub mod animate;
pub mod atomic;
pub mod inspect;
pub mod lock;
pub mod log_read;
pub mod log_stream;
pub mod mcap_log;
pub mod plot;
pub mod report;
pub mod ride_report;
pub mod scene;
pub mod signals;
pub mod sweep_report;
pub mod table;

pub use report::{
    AnalyticReport, AnalyticSpan, GroundLinearization, InstantReport, ModalReport, SpanReport,
    WheelReport,
};
pub use table::Table;
