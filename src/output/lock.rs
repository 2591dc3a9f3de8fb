//! One writer per output folder: a run holds `<folder>/.trackdyn.lock` (its pid and the
//! process's start time) while it writes there, so a second run into the same folder is
//! refused instead of interleaving its log with the first one's. A lock left by a process
//! that is gone (killed, crashed) is taken over with a warning.
//!
//! "Gone" is read from `/proc/<pid>/stat`: the pid missing, or alive with another start
//! time (the pid reused). Where there is no `/proc`, a lock counts as held; the error says
//! which file to remove.

use std::io::Write;
use std::path::{Path, PathBuf};

const LOCK_NAME: &str = ".trackdyn.lock";

#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error(
        "{} is in use by another trackdyn run (pid {pid}, lock {}); wait for it, choose another \
         --out, or remove the lock file if no run is writing there",
        dir.display(), lock.display()
    )]
    Held {
        dir: PathBuf,
        lock: PathBuf,
        pid: u32,
    },
    #[error("cannot lock {}: {source}", lock.display())]
    Io {
        lock: PathBuf,
        source: std::io::Error,
    },
}

/// The owner a lock file names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Owner {
    pid: u32,
    /// The process's start time [clock ticks after boot]; `None` where unknown.
    started: Option<u64>,
}

impl Owner {
    fn me() -> Self {
        let pid = std::process::id();
        Self {
            pid,
            started: start_time(pid),
        }
    }

    fn parse(text: &str) -> Option<Self> {
        let mut pid = None;
        let mut started = None;
        for line in text.lines() {
            match line.split_once(' ') {
                Some(("pid", v)) => pid = v.trim().parse().ok(),
                Some(("started", v)) => started = v.trim().parse().ok(),
                _ => {}
            }
        }
        Some(Self { pid: pid?, started })
    }

    fn text(&self) -> String {
        match self.started {
            Some(s) => format!("pid {}\nstarted {s}\n", self.pid),
            None => format!("pid {}\n", self.pid),
        }
    }

    /// Whether the process is still the one that wrote the lock.
    fn alive(&self) -> bool {
        if !Path::new("/proc/self/stat").exists() {
            return true;
        }
        match (start_time(self.pid), self.started) {
            (None, _) => false,
            (Some(now), Some(then)) => now == then,
            (Some(_), None) => true,
        }
    }
}

/// Field 22 of `/proc/<pid>/stat` (after the command name, which may hold spaces);
/// `None` for a process that is gone, a zombie (state `Z`, killed and not yet reaped)
/// included.
fn start_time(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let mut fields = stat[stat.rfind(')')? + 1..].split_whitespace();
    if matches!(fields.next(), Some("Z" | "X")) {
        return None;
    }
    fields.nth(18)?.parse().ok()
}

/// The held lock; released (the file removed) when dropped.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
}

impl OutputLock {
    /// Locks `dir` (created if missing). Returns the lock and, when a dead run's lock was
    /// taken over, a warning to print.
    pub fn acquire(dir: &Path) -> Result<(Self, Option<String>), LockError> {
        let lock = dir.join(LOCK_NAME);
        let io = |source| LockError::Io {
            lock: lock.clone(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(io)?;
        let me = Owner::me();
        let mut warning = None;
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&lock)
            {
                Ok(mut f) => {
                    f.write_all(me.text().as_bytes()).map_err(io)?;
                    return Ok((Self { path: lock }, warning));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&lock).unwrap_or_default();
                    match Owner::parse(&text) {
                        Some(owner) if owner.alive() => {
                            return Err(LockError::Held {
                                dir: dir.to_owned(),
                                lock,
                                pid: owner.pid,
                            });
                        }
                        owner => {
                            warning = Some(format!(
                                "took over {}: {} is gone",
                                lock.display(),
                                owner.map_or("the run that left it".into(), |o| format!(
                                    "the run that held it (pid {})",
                                    o.pid
                                ))
                            ));
                            let _ = std::fs::remove_file(&lock);
                        }
                    }
                }
                Err(e) => return Err(io(e)),
            }
        }
        // Another run took it between the removal and the creation.
        Err(LockError::Held {
            dir: dir.to_owned(),
            pid: std::fs::read_to_string(&lock)
                .ok()
                .and_then(|t| Owner::parse(&t))
                .map_or(0, |o| o.pid),
            lock,
        })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Only a lock that is still this process's own is removed.
        let ours = std::fs::read_to_string(&self.path)
            .ok()
            .and_then(|t| Owner::parse(&t))
            .is_some_and(|o| o.pid == std::process::id());
        if ours {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("trackdyn-lock-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_held_folder_is_refused_and_released_on_drop() {
        let d = dir("held");
        let (lock, warning) = OutputLock::acquire(&d).unwrap();
        assert!(warning.is_none());
        let err = OutputLock::acquire(&d).unwrap_err();
        assert!(matches!(err, LockError::Held { pid, .. } if pid == std::process::id()));
        drop(lock);
        assert!(!d.join(LOCK_NAME).exists());
        OutputLock::acquire(&d).unwrap();
    }

    #[test]
    fn a_dead_runs_lock_is_taken_over_with_a_warning() {
        let d = dir("stale");
        std::fs::create_dir_all(&d).unwrap();
        // pid_max on Linux is at most 2^22: this pid cannot be running.
        std::fs::write(d.join(LOCK_NAME), "pid 4294967000\nstarted 1\n").unwrap();
        let (_lock, warning) = OutputLock::acquire(&d).unwrap();
        assert!(warning.unwrap().contains("pid 4294967000"));
    }
}
