//! `trackdyn inspect`: an MCAP log's channels, schemas, counts and time range.

use super::*;

pub(super) fn inspect(path: &Path, format: Format, strict: bool) -> Result<()> {
    let report = trackdyn::output::inspect::read(path)?;
    let damage = report.damaged.as_ref();
    check_damage(path, damage, strict, Ok::<_, anyhow::Error>(()))?;
    match format {
        Format::Json => print_json(&report)?,
        Format::Table => out!("{report}"),
    }
    partial(path, damage)
}
