//! `trackdyn inspect`: an MCAP log's channels, schemas, counts and time range.

use super::*;

pub(super) fn inspect(path: &Path, format: Format) -> Result<()> {
    let report = trackdyn::output::inspect::read(path)?;
    match format {
        Format::Json => print_json(&report),
        Format::Table => {
            out!("{report}");
            Ok(())
        }
    }
}
