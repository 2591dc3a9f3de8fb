//! Reading an MCAP log record by record from its file, whatever state the file is in.
//!
//! Memory is bounded by the largest record and decompressed chunk, not by the file, and
//! no byte sequence makes the reader panic or allocate on a length it has not checked:
//! a record's length against the bytes left in the file and [`MAX_RECORD_BYTES`], a
//! chunk's decompressed size against the cap, its records' lengths against the chunk,
//! the strings and maps of a record against its body, all before anything is allocated
//! or sliced.
//!
//! A log cut short (a killed run: no summary, no footer) or damaged (corrupt bytes, two
//! writers on one file) is read up to its first damage: every complete record before it
//! is visited, and the scan ends with [`End::Damaged`], the byte offset of the record that
//! could not be read and why. It does not resynchronise after the damage: what follows is
//! not trusted.
//!
//! The file's records are framed here; a chunk is opened by `mcap::sans_io::LinearReader`,
//! which decompresses it and checks its CRC before any of its records is visited. So the
//! messages read are those of complete chunks: a chunk cut short (the writer killed while
//! writing it) cannot be checked, and its messages are not read.

use mcap::records::{Record, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufReader, Read};
use std::ops::ControlFlow;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// The largest record, and the largest decompressed chunk, a log may have (the writer's
/// chunks hold 1 MiB, its attachments a few MiB): a length beyond it is damage.
pub const MAX_RECORD_BYTES: u64 = 256 << 20;

/// A record's opcode (1 byte) and length (u64) in front of its body.
const HEAD: usize = 9;

#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    // The cause is in the message, not chained: `error: {e:#}` would print it twice.
    #[error("{}: cannot read: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{}: not an MCAP log (it does not start with the MCAP magic bytes)", path.display())]
    NotMcap { path: PathBuf },
}

/// Where a scan stopped before the log's end, and why.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Damage {
    /// Byte offset in the file of the first record that could not be read.
    pub offset: u64,
    pub reason: String,
}

impl std::fmt::Display for Damage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "damaged at byte {}: {}", self.offset, self.reason)
    }
}

/// A damaged log, as an error: refused (`--strict`, exit 2), or read up to its damage and
/// reported after the output (exit 1, printed as a warning).
#[derive(Debug, thiserror::Error)]
#[error(
    "{}: {damage}{}",
    path.display(),
    if *strict { " (--strict: refused)" } else { "; the output covers the log up to there" }
)]
pub struct Damaged {
    pub path: PathBuf,
    pub damage: Damage,
    pub strict: bool,
}

/// How a scan ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum End {
    /// At the footer and the closing magic, the file's last bytes. `summary`: the footer
    /// points at a summary section (the writer finished the file).
    Complete { summary: bool },
    /// At the first damage: every complete record before it was visited.
    Damaged(Damage),
    /// The visitor asked to stop.
    Stopped,
}

/// A scanned file: its length and how the scan ended.
#[derive(Debug)]
pub struct Scan {
    pub bytes: u64,
    pub end: End,
}

impl Scan {
    pub fn damage(&self) -> Option<&Damage> {
        match &self.end {
            End::Damaged(d) => Some(d),
            _ => None,
        }
    }
}

/// A channel as its record defines it.
#[derive(Debug, Clone)]
pub struct Channel {
    pub topic: String,
    pub message_encoding: String,
    /// The schema's name; `None` for a channel without a schema.
    pub schema: Option<String>,
    /// The schema record itself (for a copy of the log).
    pub schema_record: Option<std::sync::Arc<SchemaRecord>>,
}

/// A schema as its record defines it.
#[derive(Debug, Clone)]
pub struct SchemaRecord {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// What a scan hands its visitor, in file order.
pub enum Item<'a> {
    Message {
        channel: &'a Channel,
        log_time: u64,
        data: &'a [u8],
    },
    Attachment {
        name: &'a str,
        media_type: &'a str,
        log_time: u64,
        data: &'a [u8],
    },
    Metadata {
        name: &'a str,
        metadata: &'a BTreeMap<String, String>,
    },
}

/// Opens the log at `path`: the file, read past its first bytes, and its length. The first
/// bytes must be the MCAP magic (a file shorter than the magic passes if it is a prefix of
/// it: a log cut right after it was created).
fn open(path: &Path) -> Result<(BufReader<File>, u64), StreamError> {
    let io = |error| StreamError::Io {
        path: path.to_owned(),
        error,
    };
    let file = File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    let mut file = BufReader::with_capacity(1 << 16, file);
    let mut magic = [0u8; 8];
    let n = len.min(magic.len() as u64) as usize;
    file.read_exact(&mut magic[..n]).map_err(io)?;
    if magic[..n] != mcap::MAGIC[..n] {
        return Err(StreamError::NotMcap {
            path: path.to_owned(),
        });
    }
    Ok((file, len))
}

/// Checks that `path` opens and starts as an MCAP log.
pub fn check(path: &Path) -> Result<(), StreamError> {
    open(path).map(|_| ())
}

/// Visits every message, attachment and metadata record of the log at `path` in file
/// order, up to its end, its first damage, or until `visit` breaks.
pub fn scan(
    path: &Path,
    mut visit: impl FnMut(Item<'_>) -> ControlFlow<()>,
) -> Result<Scan, StreamError> {
    let (file, bytes) = open(path)?;
    let mut scanner = Scanner {
        file,
        len: bytes,
        // `open` has read the magic.
        pos: bytes.min(mcap::MAGIC.len() as u64),
        record: Vec::new(),
        links: Links::default(),
    };
    let end = match scanner.run(&mut visit) {
        Ok(end) => end,
        Err(Halt::Damage(d)) => End::Damaged(d),
        Err(Halt::Stopped) => End::Stopped,
        Err(Halt::Io(error)) => {
            return Err(StreamError::Io {
                path: path.to_owned(),
                error,
            });
        }
    };
    Ok(Scan { bytes, end })
}

/// Why the scan stops before the footer.
enum Halt {
    Damage(Damage),
    Stopped,
    Io(std::io::Error),
}

fn damage(offset: u64, reason: impl Into<String>) -> Halt {
    Halt::Damage(Damage {
        offset,
        reason: reason.into(),
    })
}

struct Scanner {
    file: BufReader<File>,
    /// The file's length when it was opened: what the lengths are checked against.
    len: u64,
    /// Offset of the next byte to read.
    pos: u64,
    /// The current record, opcode and length included; reused, so it holds the largest so far.
    record: Vec<u8>,
    links: Links,
}

impl Scanner {
    fn run(&mut self, visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>) -> Result<End, Halt> {
        if self.len < mcap::MAGIC.len() as u64 {
            return Err(damage(
                0,
                format!(
                    "the file ends after {} bytes, inside the MCAP magic",
                    self.len
                ),
            ));
        }
        loop {
            let offset = self.pos;
            let left = self.len - offset;
            if left == 0 {
                return Err(damage(
                    offset,
                    "the file ends here, without a footer: the writer did not finish it \
                     (killed, or still writing)",
                ));
            }
            if left < HEAD as u64 {
                return Err(damage(
                    offset,
                    format!("the file ends {left} bytes into a record's opcode and length"),
                ));
            }
            self.record.resize(HEAD, 0);
            self.read(0)?;
            let opcode = self.record[0];
            let mut len = [0u8; 8];
            len.copy_from_slice(&self.record[1..HEAD]);
            let len = u64::from_le_bytes(len);
            let after = left - HEAD as u64;
            if len > after {
                return Err(damage(
                    offset,
                    format!(
                        "{} record of {len} bytes, but only {after} bytes follow its header \
                         (the file is cut short, or the length is corrupt)",
                        name(opcode)
                    ),
                ));
            }
            if len > MAX_RECORD_BYTES {
                return Err(damage(
                    offset,
                    format!(
                        "{} record of {len} bytes, more than the {} MiB a record may have",
                        name(opcode),
                        MAX_RECORD_BYTES >> 20
                    ),
                ));
            }
            // `len` fits in the file and the cap: now it may be allocated.
            self.record.resize(HEAD + len as usize, 0);
            self.read(HEAD)?;
            let flow = match opcode {
                op::FOOTER => return self.footer(offset),
                op::CHUNK => chunk(&self.record, &mut self.links, visit),
                _ => self.links.handle(opcode, &self.record[HEAD..], visit),
            };
            match flow {
                Ok(ControlFlow::Continue(())) => {}
                Ok(ControlFlow::Break(())) => return Err(Halt::Stopped),
                Err(reason) => return Err(damage(offset, reason)),
            }
        }
    }

    /// Reads the file into `record[from..]`, which the caller has checked the file holds.
    fn read(&mut self, from: usize) -> Result<(), Halt> {
        match self.file.read_exact(&mut self.record[from..]) {
            Ok(()) => {
                self.pos += (self.record.len() - from) as u64;
                Ok(())
            }
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                Err(damage(self.pos, "the file got shorter while it was read"))
            }
            Err(e) => Err(Halt::Io(e)),
        }
    }

    /// The footer, then the closing magic and nothing after it.
    fn footer(&mut self, offset: u64) -> Result<End, Halt> {
        let summary = match parse(op::FOOTER, &self.record[HEAD..]) {
            Ok(Record::Footer(f)) => f.summary_start != 0,
            Ok(_) => false,
            Err(reason) => return Err(damage(offset, reason)),
        };
        let at = self.pos;
        let magic = mcap::MAGIC.len();
        if self.len - at < magic as u64 {
            return Err(damage(at, "the file ends inside the closing MCAP magic"));
        }
        self.record.resize(magic, 0);
        self.read(0)?;
        if self.record != mcap::MAGIC {
            return Err(damage(at, "no MCAP magic after the footer"));
        }
        if self.pos < self.len {
            return Err(damage(
                self.pos,
                format!(
                    "{} bytes after the end of the log (a second writer on the file?)",
                    self.len - self.pos
                ),
            ));
        }
        Ok(End::Complete { summary })
    }
}

/// The records of a chunk (`record`: opcode, length and body, checked to fit the file and
/// the cap), decompressed and their CRC checked by the mcap crate before the first is
/// visited.
fn chunk(
    record: &[u8],
    links: &mut Links,
    visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>,
) -> Result<ControlFlow<()>, String> {
    let Record::Chunk { header, .. } = parse(op::CHUNK, &record[HEAD..])? else {
        return Err("a chunk record that is not one".into());
    };
    // The crate would reserve the stated size before decompressing into it.
    if header.uncompressed_size > MAX_RECORD_BYTES {
        return Err(format!(
            "a chunk of {} bytes decompressed, more than the {} MiB a chunk may have",
            header.uncompressed_size,
            MAX_RECORD_BYTES >> 20
        ));
    }
    // No record in the chunk is longer than the chunk, compressed or not (both within the
    // cap, checked above).
    let limit = header.uncompressed_size.max(record.len() as u64) as usize;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(limit),
    );
    let mut rest = record;
    loop {
        // The lengths that could make the crate panic or over-allocate are checked above and
        // by its record length limit; a panic on a case not foreseen is reported as damage,
        // not the end of the program (the reader is dropped after it: its state is moot).
        let r = &mut reader;
        let event = catch_unwind(AssertUnwindSafe(move || {
            let r = r;
            r.next_event()
        }))
        .map_err(|_| "the mcap crate panicked reading this chunk".to_string())?;
        match event {
            None => return Ok(ControlFlow::Continue(())),
            Some(Err(e)) => return Err(format!("chunk: {e}")),
            Some(Ok(LinearReadEvent::ReadRequest(n))) => {
                // Never more than the chunk: the reader sees the chunk's end as the file's.
                let n = n.min(rest.len());
                reader.insert(n)[..n].copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            Some(Ok(LinearReadEvent::Record { opcode, data })) => {
                if let ControlFlow::Break(()) = links.handle(opcode, data, visit)? {
                    return Ok(ControlFlow::Break(()));
                }
            }
        }
    }
}

/// The schemas and channels seen so far: messages name their channel by id.
#[derive(Default)]
struct Links {
    schemas: HashMap<u16, std::sync::Arc<SchemaRecord>>,
    channels: HashMap<u16, Channel>,
}

impl Links {
    /// One record (outside a chunk or in one); `Err` is the reason it is damage.
    fn handle(
        &mut self,
        opcode: u8,
        body: &[u8],
        visit: &mut impl FnMut(Item<'_>) -> ControlFlow<()>,
    ) -> Result<ControlFlow<()>, String> {
        // The header, indexes, statistics and data end hold nothing read here.
        if !matches!(
            opcode,
            op::SCHEMA | op::CHANNEL | op::MESSAGE | op::ATTACHMENT | op::METADATA
        ) {
            return Ok(ControlFlow::Continue(()));
        }
        Ok(match parse(opcode, body)? {
            Record::Schema { header, data } => {
                self.schemas.entry(header.id).or_insert_with(|| {
                    std::sync::Arc::new(SchemaRecord {
                        name: header.name,
                        encoding: header.encoding,
                        data: data.into_owned(),
                    })
                });
                ControlFlow::Continue(())
            }
            Record::Channel(c) => {
                let schema = match c.schema_id {
                    0 => None,
                    id => Some(self.schemas.get(&id).cloned().ok_or_else(|| {
                        format!(
                            "channel {} (`{}`) names schema {id}, which no schema record defined",
                            c.id, c.topic
                        )
                    })?),
                };
                self.channels.entry(c.id).or_insert(Channel {
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    schema: schema.as_ref().map(|s| s.name.clone()),
                    schema_record: schema,
                });
                ControlFlow::Continue(())
            }
            Record::Message { header, data } => {
                let channel = self.channels.get(&header.channel_id).ok_or_else(|| {
                    format!(
                        "a message on channel {}, which no channel record defined",
                        header.channel_id
                    )
                })?;
                visit(Item::Message {
                    channel,
                    log_time: header.log_time,
                    data: &data,
                })
            }
            Record::Attachment { header, data, .. } => visit(Item::Attachment {
                name: &header.name,
                media_type: &header.media_type,
                log_time: header.log_time,
                data: &data,
            }),
            Record::Metadata(m) => visit(Item::Metadata {
                name: &m.name,
                metadata: &m.metadata,
            }),
            _ => ControlFlow::Continue(()),
        })
    }
}

/// `mcap::parse_record`, once every string and map in the body is known to fit in it (the
/// parser reserves a string's stated length, up to 4 GiB, before reading it).
fn parse(opcode: u8, body: &[u8]) -> Result<Record<'_>, String> {
    if !lengths_fit(opcode, body) {
        return Err(format!(
            "{} record with a field longer than the record",
            name(opcode)
        ));
    }
    // The crate slices by lengths it has checked, or `lengths_fit` has; a panic on a case
    // not foreseen is reported as damage, not the end of the program.
    match catch_unwind(|| mcap::parse_record(opcode, body)) {
        Ok(Ok(record)) => Ok(record),
        Ok(Err(e)) => Err(format!("{} record does not parse: {e}", name(opcode))),
        Err(_) => Err(format!("{} record made the mcap crate panic", name(opcode))),
    }
}

/// A field of a record body, as far as its length goes.
#[derive(Clone, Copy)]
enum Field {
    Fixed(usize),
    /// A u32 length and that many bytes.
    Str,
    /// A u32 length in bytes, then string pairs.
    Map,
}

/// Whether every string and map of the record body, in the MCAP layout of its opcode, fits
/// in the body (the record types this reader parses; the rest have none or are not parsed).
fn lengths_fit(opcode: u8, body: &[u8]) -> bool {
    use Field::{Fixed, Map, Str};
    let layout: &[Field] = match opcode {
        // id; name, encoding; the data's u32 length (checked by the parser).
        op::SCHEMA => &[Fixed(2), Str, Str, Fixed(4)],
        // id, schema id; topic, message encoding, metadata.
        op::CHANNEL => &[Fixed(4), Str, Str, Map],
        // times, sizes and CRC; compression; compressed size.
        op::CHUNK => &[Fixed(28), Str, Fixed(8)],
        // times; name, media type; data length, (data), CRC: the parser slices 4 bytes off
        // the end.
        op::ATTACHMENT => &[Fixed(16), Str, Str, Fixed(8 + 4)],
        op::METADATA => &[Str, Map],
        _ => &[],
    };
    let mut at = 0usize;
    for field in layout {
        let end = match *field {
            Fixed(n) => at.checked_add(n).filter(|&end| end <= body.len()),
            Str => string_end(body, at),
            Map => map_end(body, at),
        };
        match end {
            Some(end) => at = end,
            None => return false,
        }
    }
    true
}

/// The u32 at `at` of `body`, if it holds one.
fn u32_at(body: &[u8], at: usize) -> Option<usize> {
    let b = body.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
}

/// Where the length-prefixed string at `at` ends, if it fits in `body`.
fn string_end(body: &[u8], at: usize) -> Option<usize> {
    let end = at.checked_add(4)?.checked_add(u32_at(body, at)?)?;
    (end <= body.len()).then_some(end)
}

/// Where the string map at `at` (its length in bytes, then key and value strings) ends, if
/// it and every string it holds fit in `body`.
fn map_end(body: &[u8], at: usize) -> Option<usize> {
    let start = at.checked_add(4)?;
    let stop = start.checked_add(u32_at(body, at)?)?;
    let mut p = start;
    while p < stop {
        p = string_end(body, string_end(body, p)?)?;
    }
    Some(p)
}

/// A record type's name, for messages.
fn name(opcode: u8) -> String {
    match opcode {
        op::HEADER => "header",
        op::FOOTER => "footer",
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        op::CHUNK => "chunk",
        op::MESSAGE_INDEX => "message index",
        op::CHUNK_INDEX => "chunk index",
        op::ATTACHMENT => "attachment",
        op::ATTACHMENT_INDEX => "attachment index",
        op::STATISTICS => "statistics",
        op::METADATA => "metadata",
        op::METADATA_INDEX => "metadata index",
        op::SUMMARY_OFFSET => "summary offset",
        op::DATA_END => "data end",
        other => return format!("opcode {other:#04x}"),
    }
    .into()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A metadata body: its name, then a map of `pairs` whose byte length says `map_len`.
    fn metadata(map_len: u32, pairs: &[(&str, &str)]) -> Vec<u8> {
        let string = |s: &str| [&(s.len() as u32).to_le_bytes()[..], s.as_bytes()].concat();
        let mut body = string("trackdyn.ride");
        body.extend(map_len.to_le_bytes());
        for (k, v) in pairs {
            body.extend(string(k));
            body.extend(string(v));
        }
        body
    }

    #[test]
    fn strings_and_maps_must_fit_in_their_record() {
        let good = metadata(2 * 4 + 2 + 3, &[("ab", "cde")]);
        assert!(lengths_fit(op::METADATA, &good));
        assert!(parse(op::METADATA, &good).is_ok());
        // A map longer than the record, a string in it longer than the record.
        assert!(!lengths_fit(
            op::METADATA,
            &metadata(u32::MAX, &[("ab", "cde")])
        ));
        let mut long_value = good.clone();
        let at = good.len() - 3 - 4;
        long_value[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(!lengths_fit(op::METADATA, &long_value));
        assert!(parse(op::METADATA, &long_value).is_err());
        // An attachment too short for the CRC the parser slices off its end.
        assert!(!lengths_fit(op::ATTACHMENT, &[0; 16 + 8 + 8]));
        assert!(parse(op::ATTACHMENT, &[0; 16 + 8 + 8]).is_err());
    }
}
