//! Outputs that are either the old ones or the new ones, never half of either: every file
//! is written under a partial name beside its final one (`.<name>.partial`) and renamed
//! over it once complete, so a run killed on the way leaves the previous good outputs in
//! place (and a partial file the next run overwrites).
//!
//! A set of files that belong together (a log and its summary; a sweep case's files) is
//! committed as one ([`Pending::commit`]): its last file, the seal (the summary), is
//! removed first and renamed last, so a seal on disk always describes the files beside it.
//! Between those two renames (microseconds) a kill leaves the new files without a seal.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The name `dest` is written under until it is complete: `.<name>.partial` beside it.
pub fn partial_path(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dest.with_file_name(format!(".{name}.partial"))
}

/// An I/O error that names its file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct WriteError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

fn named(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    move |source| WriteError {
        path: path.to_owned(),
        source,
    }
}

/// Writes `bytes` to `path` and flushes them to the disk.
fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let mut f = File::create(path).map_err(named(path))?;
    f.write_all(bytes).map_err(named(path))?;
    f.sync_all().map_err(named(path))
}

/// Writes one file atomically: complete at `dest`, or the old one left there.
pub fn write_file(dest: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let mut p = Pending::default();
    p.write(dest, bytes)?;
    p.commit()
}

/// Files written under their partial names, to be renamed together; dropped without
/// [`Pending::commit`], the partial files are removed.
#[derive(Debug, Default)]
pub struct Pending {
    /// (partial, final) names, in the order they are renamed; the last is the seal.
    files: Vec<(PathBuf, PathBuf)>,
}

impl Pending {
    /// Adds `dest`, already written and flushed at [`partial_path`]`(dest)`.
    pub fn add_written(&mut self, dest: &Path) {
        self.files.push((partial_path(dest), dest.to_owned()));
    }

    /// Writes `bytes` for `dest` under its partial name and adds it.
    pub fn write(&mut self, dest: &Path, bytes: &[u8]) -> Result<(), WriteError> {
        let partial = partial_path(dest);
        write_synced(&partial, bytes)?;
        self.files.push((partial, dest.to_owned()));
        Ok(())
    }

    /// Renames every file over its final name: the seal (the last file added) off first
    /// and on last.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let files = std::mem::take(&mut self.files);
        if let Some((_, seal)) = files.last() {
            match std::fs::remove_file(seal) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(named(seal)(e)),
                _ => {}
            }
        }
        for (i, (partial, dest)) in files.iter().enumerate() {
            if let Err(e) = std::fs::rename(partial, dest) {
                // What was not renamed is not left behind half-named.
                for (p, _) in &files[i..] {
                    let _ = std::fs::remove_file(p);
                }
                return Err(named(dest)(e));
            }
        }
        // The renames themselves reach the disk with the folder's entry.
        if let Some(dir) = files.last().and_then(|(_, d)| d.parent()) {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            if let Ok(d) = File::open(dir) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        for (partial, _) in &self.files {
            let _ = std::fs::remove_file(partial);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("trackdyn-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_set_replaces_the_old_one_whole_and_leaves_no_partial_file() {
        let d = dir("set");
        let (log, summary) = (d.join("a.mcap"), d.join("a.summary.json"));
        std::fs::write(&log, "old log").unwrap();
        std::fs::write(&summary, "old summary").unwrap();
        let mut p = Pending::default();
        p.write(&log, b"new log").unwrap();
        p.write(&summary, b"new summary").unwrap();
        // Before the commit the old set is what is there.
        assert_eq!(std::fs::read_to_string(&summary).unwrap(), "old summary");
        p.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&log).unwrap(), "new log");
        assert_eq!(std::fs::read_to_string(&summary).unwrap(), "new summary");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn a_set_dropped_before_its_commit_leaves_the_old_files() {
        let d = dir("dropped");
        let log = d.join("a.mcap");
        std::fs::write(&log, "old log").unwrap();
        let mut p = Pending::default();
        p.write(&log, b"new log").unwrap();
        assert!(partial_path(&log).exists());
        drop(p);
        assert!(!partial_path(&log).exists());
        assert_eq!(std::fs::read_to_string(&log).unwrap(), "old log");
    }
}
