//! Logs cut short or damaged ("Nothing lost, nothing hung"): every complete message before
//! the damage is read, `inspect`, `psd` and `ride-report` print their partial result with a
//! warning naming the file and the offset and exit 1, `--strict` refuses (exit 2); corrupt
//! lengths and two logs interleaved never panic; a missing log is exit 2 everywhere.
//! The random damage of a small log, in-process, is `tests/log_fuzz.rs`.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use trackdyn::output::log_stream::{self, Item};

fn trackdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("log_damage");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// `smoke_short` riding `ride_s` after its settle, without modal analyses, logged by the
/// binary into `dir`.
fn ride_log(dir: &str, ride_s: &str) -> PathBuf {
    let dir = tmp(dir);
    let out = trackdyn(&[
        "run",
        "scenarios/smoke_short.ron",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        &format!("duration_s={ride_s}"),
        "--set",
        "modal.instants_s=[]",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir.join("smoke_short.mcap")
}

/// The log the tests of this file damage: 3 s of ride (2 s of it after the speed ramp,
/// enough for a ride report of a log cut short), written once.
fn log() -> &'static Path {
    static LOG: OnceLock<PathBuf> = OnceLock::new();
    LOG.get_or_init(|| ride_log("full", "3"))
}

/// A chunk of the intact log: where it ends and how many messages it holds.
struct Chunk {
    end: u64,
    messages: usize,
}

/// The messages of an intact log (topic, log time), in file order, and its chunks, read by
/// the mcap crate's own readers from memory (the reference the streaming reader is checked
/// against).
fn reference(bytes: &[u8]) -> (Vec<(String, u64)>, Vec<Chunk>) {
    let messages = mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time)
        })
        .collect();
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut chunks: Vec<Chunk> = summary
        .chunk_indexes
        .iter()
        .map(|c| Chunk {
            end: c.chunk_start_offset + c.chunk_length,
            messages: summary.stream_chunk(bytes, c).unwrap().count(),
        })
        .collect();
    chunks.sort_by_key(|c| c.end);
    (messages, chunks)
}

/// The messages `log_stream` reads from `path`, and where it says the log is damaged.
fn streamed(path: &Path) -> (Vec<(String, u64)>, Option<u64>) {
    let mut messages = Vec::new();
    let scan = log_stream::scan(path, |item| {
        if let Item::Message {
            channel, log_time, ..
        } = item
        {
            messages.push((channel.topic.clone(), log_time));
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    (messages, scan.damage().map(|d| d.offset))
}

/// The command exited `code` with an error or warning on stderr that names `path`, and
/// did not panic.
fn assert_exit(out: &Output, code: i32, path: &Path) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{path:?}: {err}");
    assert!(err.contains(path.to_str().unwrap()), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn psd_args(path: &Path) -> Vec<&str> {
    vec![
        "psd",
        path.to_str().unwrap(),
        "--topic",
        "/vehicle/hull",
        "--field",
        "acceleration.z",
        "--window",
        "0.2",
        "--format",
        "json",
    ]
}

#[test]
fn a_log_cut_short_reads_every_message_before_the_cut() {
    let bytes = std::fs::read(log()).unwrap();
    let (all, chunks) = reference(&bytes);
    assert!(chunks.len() >= 3, "{} chunks", chunks.len());
    let len = bytes.len() as u64;
    let cuts = [
        // In the header record, in the first chunk, right at the end of one (in the
        // message index after it), through the file, in the summary, in the closing magic.
        20,
        chunks[0].end - 100,
        chunks[1].end,
        len / 3,
        len / 2,
        4 * len / 5,
        len - 100,
        len - 3,
    ];
    for cut in cuts {
        let path = tmp(&format!("cut_{cut}.mcap"));
        std::fs::write(&path, &bytes[..cut as usize]).unwrap();
        let (got, offset) = streamed(&path);
        let complete: Vec<&Chunk> = chunks.iter().filter(|c| c.end <= cut).collect();
        let expected: usize = complete.iter().map(|c| c.messages).sum();
        assert_eq!(got, all[..expected], "cut at {cut}");
        let offset = offset.expect("a log cut short is damaged");
        let last_end = complete.last().map_or(8, |c| c.end);
        assert!(
            (last_end..=cut).contains(&offset),
            "cut at {cut}: damage at {offset}, the last complete chunk ends at {last_end}"
        );

        // `inspect`: the messages before the cut, the warning, exit 1; `--strict`: exit 2.
        let out = trackdyn(&["inspect", path.to_str().unwrap(), "--format", "json"]);
        let err = assert_exit(&out, 1, &path);
        assert!(err.contains(&format!("damaged at byte {offset}")), "{err}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let counted: u64 = v["topics"]
            .as_object()
            .unwrap()
            .values()
            .map(|t| t["count"].as_u64().unwrap())
            .sum();
        assert_eq!(counted, expected as u64, "cut at {cut}");
        assert_eq!(v["finished"], false);
        assert_eq!(v["damaged"]["offset"], offset);
        let strict = trackdyn(&["inspect", path.to_str().unwrap(), "--strict"]);
        assert_exit(&strict, 2, &path);
        assert!(strict.stdout.is_empty());
    }

    // `psd` and `ride-report` of a log cut at 4/5: their result from what is left, exit 1;
    // `--strict`: refused, nothing on stdout.
    let path = tmp(&format!("cut_{}.mcap", 4 * len / 5));
    let mut ride = vec!["ride-report", path.to_str().unwrap(), "--format", "json"];
    let mut psd = psd_args(&path);
    for args in [&mut psd, &mut ride] {
        let out = trackdyn(args);
        let err = assert_exit(&out, 1, &path);
        assert!(
            err.contains("warning:") && err.contains("damaged at byte"),
            "{err}"
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(v["damaged"]["offset"].as_u64().is_some(), "{args:?}");
        args.push("--strict");
        let out = trackdyn(args);
        assert_exit(&out, 2, &path);
        assert!(out.stdout.is_empty());
    }
}

/// The intact log's outputs have no `damaged` field and exit 0.
#[test]
fn an_intact_log_reads_whole() {
    let (got, damage) = streamed(log());
    assert_eq!(damage, None);
    assert_eq!(got, reference(&std::fs::read(log()).unwrap()).0);
    let path = log();
    for args in [
        vec![
            "inspect",
            path.to_str().unwrap(),
            "--format",
            "json",
            "--strict",
        ],
        psd_args(path),
        vec!["ride-report", path.to_str().unwrap(), "--format", "json"],
    ] {
        let out = trackdyn(&args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(v.get("damaged").is_none(), "{args:?}");
    }
}

/// Reads `path` with the three commands: none panics, each exits 1 or 2 naming the file.
fn never_panics(path: &Path) {
    for args in [
        vec!["inspect", path.to_str().unwrap()],
        psd_args(path),
        vec!["ride-report", path.to_str().unwrap()],
    ] {
        let out = trackdyn(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            matches!(out.status.code(), Some(1 | 2)),
            "{args:?}: exit {:?}: {err}",
            out.status.code()
        );
        assert!(err.contains(path.to_str().unwrap()), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// The u64 at `at` of `bytes` set to `value`.
fn set_u64(bytes: &mut [u8], at: usize, value: u64) {
    bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
}

#[test]
fn corrupt_lengths_never_panic() {
    let bytes = std::fs::read(log()).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chunk = summary.chunk_indexes[0].chunk_start_offset as usize;
    let huge = [u64::MAX, u64::MAX - 8, 1 << 60, 1 << 40, bytes.len() as u64];
    // The header record's length (the panic of the mcap crate's reader), the first chunk's
    // record length, its uncompressed size and its compressed size.
    let fields = [9, chunk + 1, chunk + 9 + 16, chunk + 9 + 32 + "zstd".len()];
    for (k, at) in fields.into_iter().enumerate() {
        for value in huge {
            let mut bad = bytes.clone();
            set_u64(&mut bad, at, value);
            let path = tmp(&format!("length_{k}_{value}.mcap"));
            std::fs::write(&path, &bad).unwrap();
            let (got, damage) = streamed(&path);
            let offset = damage.expect("a corrupt length is damage");
            assert!(offset as usize <= at, "field at {at}: damage at {offset}");
            if k > 0 {
                // Everything before the first chunk is there; no message is read from it.
                assert!(got.is_empty(), "{} messages", got.len());
            }
        }
    }
    // The commands, on one value of each field.
    for k in 0..fields.len() {
        never_panics(&tmp(&format!("length_{k}_{}.mcap", 1u64 << 60)));
    }
}

/// Two runs writing one file at once: each overwrites the other's blocks at the same
/// offsets, so the file alternates between the two logs.
#[test]
fn two_logs_interleaved_never_panic() {
    let a = std::fs::read(log()).unwrap();
    let b = std::fs::read(ride_log("other", "1.5")).unwrap();
    for block in [4096, 65536] {
        let n = a.len().max(b.len());
        let mixed: Vec<u8> = (0..n)
            .filter_map(|i| {
                let (mine, other) = if (i / block) % 2 == 0 {
                    (&a, &b)
                } else {
                    (&b, &a)
                };
                mine.get(i).or(other.get(i)).copied()
            })
            .collect();
        let path = tmp(&format!("interleaved_{block}.mcap"));
        std::fs::write(&path, &mixed).unwrap();
        let (_, damage) = streamed(&path);
        assert!(damage.is_some(), "block {block}: the mix reads as intact");
        never_panics(&path);
    }
}

#[test]
fn a_missing_log_is_bad_input() {
    let path = Path::new("no_such_log.mcap");
    for args in [
        vec!["inspect", "no_such_log.mcap"],
        psd_args(path),
        vec!["ride-report", "no_such_log.mcap"],
    ] {
        let out = trackdyn(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("no_such_log.mcap: cannot read"), "{err}");
        // The cause once (it used to be printed twice by `inspect`).
        assert_eq!(err.matches("No such file").count(), 1, "{err}");
    }
    let out = trackdyn(&["inspect", "Cargo.toml"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("Cargo.toml: not an MCAP log"), "{err}");
}

/// A log of `messages` on the JSON channel `/vehicle/hull`, written by the mcap crate.
fn json_log(name: &str, messages: &[&str]) -> PathBuf {
    let path = tmp(name);
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let channel = w
        .add_channel(0, "/vehicle/hull", "json", &Default::default())
        .unwrap();
    for (k, data) in messages.iter().enumerate() {
        let t = 2_000_000 * (k as u64 + 1);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: k as u32,
            log_time: t,
            publish_time: t,
        };
        w.write_to_known_channel(&header, data.as_bytes()).unwrap();
    }
    w.finish().unwrap();
    path
}

/// `psd` of a message that is not JSON says so, with its topic and log time (it said "no
/// numeric field … (first message: null)"); of a log with too few samples, that the log has
/// too few (it blamed `--from`, not given).
#[test]
fn psd_names_bad_json_and_short_logs() {
    let z = r#"{"acceleration": {"z": 1.5}}"#;
    let bad = json_log("not_json.mcap", &[z, z, "{\"acceleration\": {", z, z]);
    let out = trackdyn(&psd_args(&bad));
    let err = assert_exit(&out, 2, &bad);
    assert!(
        err.contains("the message on `/vehicle/hull` at log time 0.006 s is not valid JSON"),
        "{err}"
    );
    let short = json_log("two_samples.mcap", &[z, z]);
    let out = trackdyn(&psd_args(&short));
    let err = assert_exit(&out, 2, &short);
    assert!(err.contains("the log has only 2 samples"), "{err}");
    assert!(!err.contains("--from"), "{err}");
}
