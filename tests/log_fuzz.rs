//! Random damage to a small real log never panics the log readers and never makes them
//! allocate beyond the per-record cap: bytes flipped, lengths overwritten with huge
//! values (2^60 must not allocate), the file truncated, blocks spliced over other places.
//! The readers run in-process (`log_stream::scan`, `inspect::read`, `Log`'s series,
//! attachment and metadata, the ride report). Its own binary: a global allocator tracks
//! the peak of live heap bytes, which no other test may disturb.
//!
//! `LOG_FUZZ_CASES`, `LOG_FUZZ_SEED`: more cases or other mutations by hand
//! (`LOG_FUZZ_CASES=5000 cargo test --release --test log_fuzz`).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use std::alloc::{GlobalAlloc, Layout, System};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use trackdyn::output::log_read::Log;
use trackdyn::output::log_stream::{self, Item, MAX_RECORD_BYTES};

struct Peak;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let live = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

// SAFETY: forwards to the system allocator; only counts the bytes live.
unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grew(layout.size());
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        grew(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            grew(new_size - layout.size());
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static PEAK_ALLOCATOR: Peak = Peak;

/// The heap's peak during `f`, above what was live before it [bytes].
fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let out = f();
    (out, PEAK.load(Ordering::Relaxed).saturating_sub(before))
}

fn tmp() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("log_fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A short ride of `smoke_short` (0.2 s of settle, 0.3 s of ride, no modal analysis): a real
/// log with schemas, channels, chunks, metadata, an attachment, a summary and a footer.
fn small_log() -> Vec<u8> {
    let dir = tmp();
    let out = Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(["run", "scenarios/smoke_short.ron", "--quiet", "--out"])
        .arg(&dir)
        .args(["--set", "duration_s=0.3", "--set", "modal.instants_s=[]"])
        .args(["--set", "settle.duration_s=0.2"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(dir.join("smoke_short.mcap")).unwrap()
}

/// Where the length fields of `log` are (offset, width): each file-level record's length,
/// and in each chunk its uncompressed size, its compression string's length (a u32) and
/// its compressed size.
fn length_fields(log: &[u8]) -> Vec<(usize, usize)> {
    let mut fields = Vec::new();
    let mut at = 8;
    while at + 9 <= log.len() {
        fields.push((at + 1, 8));
        let len = u64::from_le_bytes(log[at + 1..at + 9].try_into().unwrap()) as usize;
        if log[at] == mcap::records::op::CHUNK {
            let body = at + 9;
            let compression = u32::from_le_bytes(log[body + 28..body + 32].try_into().unwrap());
            fields.extend([
                (body + 16, 8),
                (body + 28, 4),
                (body + 32 + compression as usize, 8),
            ]);
        }
        if log[at] == mcap::records::op::FOOTER {
            break;
        }
        at += 9 + len;
    }
    fields
}

#[derive(Debug, Clone)]
enum Mutation {
    Flip {
        at: usize,
        xor: u8,
    },
    /// A length field (by index into `length_fields`) set to `value`.
    Length {
        which: usize,
        value: u64,
    },
    Truncate {
        at: usize,
    },
    /// `len` bytes from `from` copied over the bytes at `to`.
    Splice {
        from: usize,
        to: usize,
        len: usize,
    },
    Insert {
        at: usize,
        bytes: Vec<u8>,
    },
}

fn huge() -> impl Strategy<Value = u64> {
    prop_oneof![
        Just(1u64 << 60),
        Just(u64::MAX),
        Just(u64::MAX - 8),
        Just(1 << 32),
        Just(u32::MAX as u64),
        Just(MAX_RECORD_BYTES + 1),
        // Within the cap: allowed to be tried, and then found wrong.
        Just(MAX_RECORD_BYTES),
        0u64..1 << 20,
        any::<u64>(),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1u8..).prop_map(|(at, xor)| Mutation::Flip { at, xor }),
        (any::<usize>(), huge()).prop_map(|(which, value)| Mutation::Length { which, value }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        (any::<usize>(), any::<usize>(), 1usize..8192)
            .prop_map(|(from, to, len)| Mutation::Splice { from, to, len }),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..64))
            .prop_map(|(at, bytes)| Mutation::Insert { at, bytes }),
    ]
}

fn apply(log: &mut Vec<u8>, fields: &[(usize, usize)], m: &Mutation) {
    let n = log.len().max(1);
    match m {
        Mutation::Flip { at, xor } => {
            if let Some(b) = log.get_mut(at % n) {
                *b ^= xor;
            }
        }
        Mutation::Length { which, value } => {
            // A u32 field takes the value's low half.
            let (at, width) = fields[which % fields.len()];
            for (k, b) in value.to_le_bytes().iter().take(width).enumerate() {
                if let Some(slot) = log.get_mut(at + k) {
                    *slot = *b;
                }
            }
        }
        Mutation::Truncate { at } => log.truncate(at % n),
        Mutation::Splice { from, to, len } => {
            let (from, to) = (from % n, to % n);
            let len = (*len).min(log.len() - from).min(log.len() - to);
            log.copy_within(from..from + len, to);
        }
        Mutation::Insert { at, bytes } => {
            let at = at % n;
            log.splice(at..at, bytes.iter().copied());
        }
    }
}

/// Every reader over the log at `path`; `Err` names the one that panicked.
fn read_all(path: &Path) -> Result<(), String> {
    let guard = |what: &str, f: &mut dyn FnMut()| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
            .map_err(|_| format!("{what} panicked"))
    };
    guard("log_stream::scan", &mut || {
        let _ = log_stream::scan(path, |item| {
            if let Item::Message { data, .. } = item {
                std::hint::black_box(data);
            }
            ControlFlow::Continue(())
        });
    })?;
    guard("inspect::read", &mut || {
        let _ = trackdyn::output::inspect::read(path);
    })?;
    guard("Log", &mut || {
        if let Ok(log) = Log::open(path) {
            let _ = log.series("/vehicle/hull", "acceleration.z");
            let _ = log.attachment("road_profile.csv");
            let _ = log.metadata("trackdyn.ride");
            let _ = trackdyn::output::ride_report::ride_report(&log, 0.1, 0.5);
        }
    })
}

fn config() -> Config {
    fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
        std::env::var(name).ok().and_then(|s| s.parse().ok())
    }
    Config {
        // 96 cases: about two seconds (10 ms a case); `LOG_FUZZ_CASES` for a longer hunt.
        cases: env("LOG_FUZZ_CASES").unwrap_or(96),
        rng_seed: RngSeed::Fixed(env("LOG_FUZZ_SEED").unwrap_or(2631)),
        failure_persistence: None,
        ..Config::default()
    }
}

#[test]
fn damaged_logs_never_panic_or_overallocate() {
    let log = small_log();
    let fields = length_fields(&log);
    let path = tmp().join("mutated.mcap");

    // The intact log: what reading it takes, the yardstick of the bounds below.
    std::fs::write(&path, &log).unwrap();
    let (read, intact) = peak_of(|| read_all(&path));
    read.unwrap();
    eprintln!(
        "log of {} bytes, {} length fields; reading it peaks at {intact} bytes",
        log.len(),
        fields.len()
    );

    // Each length field at 2^60: refused before anything of that size is allocated, so
    // the readers stay within what the intact log takes.
    for (k, _) in fields.iter().enumerate() {
        let mut bad = log.clone();
        apply(
            &mut bad,
            &fields,
            &Mutation::Length {
                which: k,
                value: 1 << 60,
            },
        );
        std::fs::write(&path, &bad).unwrap();
        let (read, peak) = peak_of(|| read_all(&path));
        read.unwrap();
        assert!(
            peak <= 2 * intact,
            "length field {k} at 2^60: peak {peak} bytes (intact log: {intact})"
        );
    }

    // Random damage: no panic, and no more than a record's cap on top of the intact read.
    let strategy = prop::collection::vec(mutation(), 1..4);
    let mut runner = TestRunner::new(config());
    let result = runner.run(&strategy, |mutations| {
        let mut bad = log.clone();
        for m in &mutations {
            apply(&mut bad, &fields, m);
        }
        std::fs::write(&path, &bad).unwrap();
        let (read, peak) = peak_of(|| read_all(&path));
        read.map_err(|e| TestCaseError::fail(format!("{mutations:?}: {e}")))?;
        let bound = MAX_RECORD_BYTES as usize + 2 * intact;
        if peak > bound {
            return Err(TestCaseError::fail(format!(
                "{mutations:?}: peak {peak} bytes, more than {bound}"
            )));
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
