//! The MCAP log of a run: chunked, zstd-compressed, with simulation time (nanoseconds
//! from the run's start) as log and publish time. Foxglove's typed protobuf messages for
//! the well-known channels (`/tf`, `/scene`, `/road`, `/log`), JSON with a JSON Schema for
//! the plot channels.
//!
//! Encoding, compression and writing run on a thread of their own ("mcap-writer"): the
//! simulation hands each message over as it is and goes on. The jobs run in the order
//! they were given, so the file's bytes are those of a writer in the simulation's thread.
//! [`McapLog::finish`] waits for them and writes the summary and footer; dropping the log
//! does the same, so every exit path (an error, a panic unwinding) leaves a complete,
//! readable file.

use foxglove::Encode;
use foxglove::messages::{Log, Timestamp};
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Log levels of `foxglove.Log`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info = 2,
    Warning = 3,
    Error = 4,
}

/// A channel and its next sequence number.
#[derive(Debug, Clone, Copy)]
struct Channel {
    id: u16,
    sequence: u32,
}

/// The writer's side: the file, its channels, and the payload written.
struct Sink {
    writer: mcap::Writer<BufWriter<File>>,
    channels: BTreeMap<String, Channel>,
    /// Message payload written [bytes], shared with the simulation's side.
    written: Arc<AtomicU64>,
}

/// Work for the writer thread.
type Job = Box<dyn FnOnce(&mut Sink) -> Result<(), LogError> + Send>;

/// Messages handed over and not yet written, at most: the simulation waits for the writer
/// beyond this (a 1 kHz ride's messages are a few kB, `/tf` of the full tank ≈ 60 kB).
const QUEUE: usize = 256;

/// Messages handed over together: one wake-up of the writer thread for each this many
/// (one a message, ≈ 5 000 a simulated second of a 1 kHz ride, took about 2 % of the
/// ride's samples in the kernel's wake-ups).
const BATCH: usize = 32;

/// The log, as the simulation sees it: a queue to the writer thread.
pub struct McapLog {
    queue: Option<SyncSender<Job>>,
    /// Messages not handed over yet (fewer than [`BATCH`]).
    pending: Vec<Job>,
    writer: Option<JoinHandle<Result<(), LogError>>>,
    /// The file, for the writer's errors.
    path: std::path::PathBuf,
    /// Message payload written so far [bytes], as the writer thread reports it.
    written: Arc<AtomicU64>,
    /// Records (messages, attachments, metadata) handed to the writer so far.
    records: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("cannot create {path}: {source}")]
    Create {
        path: String,
        source: std::io::Error,
    },
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("flushing the log to the disk: {0}")]
    Sync(std::io::Error),
    #[error(transparent)]
    Commit(super::atomic::WriteError),
    /// An error of the writer thread, with the file it was writing.
    #[error("{}: {error}", path.display())]
    At {
        path: std::path::PathBuf,
        error: Box<LogError>,
    },
    #[error("encoding a {0} message failed")]
    Encode(&'static str),
    #[error("the MCAP writer thread {0}")]
    Writer(&'static str),
}

/// Why the head of a log could not be copied ([`McapLog::copy_prefix`]).
#[derive(Debug, thiserror::Error)]
pub enum CopyError {
    #[error("{0}")]
    Read(String),
    #[error(transparent)]
    Write(#[from] LogError),
    #[error(
        "it holds {found} complete records where the checkpoint needs {needed}{}",
        damage.as_ref().map_or(String::new(), |d| format!(" ({d})"))
    )]
    Short {
        found: u64,
        needed: u64,
        damage: Option<String>,
    },
}

/// Simulation time [s] → log time [ns].
pub fn nanos(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

/// Simulation time as a Foxglove timestamp.
pub fn timestamp(t_s: f64) -> Timestamp {
    let ns = nanos(t_s);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

impl Sink {
    fn create(path: &Path) -> Result<Self, LogError> {
        let file = File::create(path).map_err(|source| LogError::Create {
            path: path.display().to_string(),
            source,
        })?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(1 << 20))
            // zstd in the writing thread: its multithreaded mode (mcap's default, a worker
            // per physical core) held a 42 MB context per log and spawned threads per
            // sweep case; a 1 MiB chunk compresses in a few ms.
            .compression_threads(0)
            .profile("")
            .create(BufWriter::new(file))?;
        Ok(Self {
            writer,
            channels: BTreeMap::new(),
            written: Arc::default(),
        })
    }

    /// The channel of `topic`, added with its schema on the topic's first message.
    fn channel(
        &mut self,
        topic: &str,
        schema: impl FnOnce() -> Result<(String, String, Vec<u8>, String), LogError>,
    ) -> Result<(), LogError> {
        if self.channels.contains_key(topic) {
            return Ok(());
        }
        let (name, encoding, data, message_encoding) = schema()?;
        let sid = self.writer.add_schema(&name, &encoding, &data)?;
        let id = self
            .writer
            .add_channel(sid, topic, &message_encoding, &BTreeMap::new())?;
        self.channels
            .insert(topic.to_string(), Channel { id, sequence: 0 });
        Ok(())
    }

    fn write(&mut self, topic: &str, t_s: f64, data: &[u8]) -> Result<(), LogError> {
        self.write_at(topic, nanos(t_s), data)
    }

    fn write_at(&mut self, topic: &str, log_time_ns: u64, data: &[u8]) -> Result<(), LogError> {
        let c = self.channels.get_mut(topic).expect("the channel was added");
        let header = MessageHeader {
            channel_id: c.id,
            sequence: c.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        c.sequence += 1;
        self.written.fetch_add(data.len() as u64, Ordering::Relaxed);
        self.writer.write_to_known_channel(&header, data)?;
        Ok(())
    }

    /// Runs the jobs as they come until the queue closes or one fails, then finishes the
    /// file (what was written before a failure stays readable). Returns the first error.
    fn serve(mut self, jobs: Receiver<Job>) -> Result<(), LogError> {
        let ran = jobs.iter().try_for_each(|job| job(&mut self));
        drop(jobs); // a failed writer refuses further work
        let finished = self.writer.finish().map(|_| ()).map_err(LogError::from);
        // On the disk before anyone renames it into place (`output::atomic`).
        let synced = match self.writer.into_inner().into_inner() {
            Ok(file) => file.sync_all().map_err(LogError::Sync),
            Err(e) => Err(LogError::Sync(e.into_error())),
        };
        ran.and(finished).and(synced)
    }
}

impl McapLog {
    pub fn create(path: &Path) -> Result<Self, LogError> {
        let sink = Sink::create(path)?;
        let written = Arc::clone(&sink.written);
        let (queue, jobs) = sync_channel::<Job>(QUEUE / BATCH);
        let writer = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || sink.serve(jobs))
            .map_err(|_| LogError::Writer("could not start"))?;
        Ok(Self {
            queue: Some(queue),
            pending: Vec::with_capacity(BATCH),
            writer: Some(writer),
            path: path.to_owned(),
            written,
            records: 0,
        })
    }

    /// Queues `job`, handing a batch over when it is full; if the writer has stopped, its
    /// error.
    fn send(&mut self, job: Job) -> Result<(), LogError> {
        self.records += 1;
        self.pending.push(job);
        if self.pending.len() < BATCH || self.hand_over() {
            Ok(())
        } else {
            Err(self.join().err().unwrap_or(LogError::Writer("has stopped")))
        }
    }

    /// Hands the pending messages over as one job; false if the writer has stopped.
    fn hand_over(&mut self) -> bool {
        if self.pending.is_empty() {
            return true;
        }
        let batch = std::mem::replace(&mut self.pending, Vec::with_capacity(BATCH));
        let job: Job = Box::new(move |sink| batch.into_iter().try_for_each(|job| job(sink)));
        self.queue.as_ref().is_some_and(|q| q.send(job).is_ok())
    }

    /// Message payload the writer has written so far [bytes] (behind what was handed over
    /// by the queue's length).
    pub fn payload_so_far(&self) -> u64 {
        self.written.load(Ordering::Relaxed)
    }

    /// Closes the queue and waits for the writer to finish the file; its error, once.
    fn join(&mut self) -> Result<(), LogError> {
        // The writer's own error, if it stopped, is what the join below reports.
        self.hand_over();
        self.queue = None;
        let Some(w) = self.writer.take() else {
            return Ok(());
        };
        let result = w.join().unwrap_or(Err(LogError::Writer("panicked")));
        result.map_err(|error| LogError::At {
            path: self.path.clone(),
            error: Box::new(error),
        })
    }

    /// Writes a Foxglove message (`foxglove.FrameTransforms`, `SceneUpdate`, `Log`, ...).
    pub fn write_typed<M: Encode + Send + 'static>(
        &mut self,
        topic: &'static str,
        t_s: f64,
        message: M,
    ) -> Result<(), LogError> {
        self.send(Box::new(move |sink| {
            sink.channel(topic, || {
                let schema = M::get_schema().ok_or(LogError::Encode("schemaless"))?;
                Ok((
                    schema.name,
                    schema.encoding,
                    schema.data.into_owned(),
                    M::get_message_encoding(),
                ))
            })?;
            let mut buf = Vec::with_capacity(message.encoded_len().unwrap_or(256));
            message
                .encode(&mut buf)
                .map_err(|_| LogError::Encode("protobuf"))?;
            sink.write(topic, t_s, &buf)
        }))
    }

    /// Writes a JSON message on a channel whose JSON Schema is generated from the message's
    /// type (once, with the first message, registered under `schema_name`).
    pub fn write_json<T: serde::Serialize + schemars::JsonSchema + Send + 'static>(
        &mut self,
        topic: &'static str,
        schema_name: &'static str,
        t_s: f64,
        message: T,
    ) -> Result<(), LogError> {
        self.send(Box::new(move |sink| {
            sink.channel(topic, || {
                let schema = serde_json::to_vec(&super::signals::schema::<T>())
                    .map_err(|_| LogError::Encode("JSON Schema"))?;
                Ok((
                    schema_name.into(),
                    "jsonschema".into(),
                    schema,
                    "json".into(),
                ))
            })?;
            let data = serde_json::to_vec(&message).map_err(|_| LogError::Encode("JSON"))?;
            sink.write(topic, t_s, &data)
        }))
    }

    /// A line on `/log`.
    pub fn log(&mut self, t_s: f64, level: Level, message: &str) -> Result<(), LogError> {
        let m = Log {
            timestamp: Some(timestamp(t_s)),
            level: level as i32,
            message: message.to_string(),
            name: "trackdyn".into(),
            file: String::new(),
            line: 0,
        };
        self.write_typed("/log", t_s, m)
    }

    /// Attaches a file (a road profile, a modal table) under `name`.
    pub fn attach(
        &mut self,
        t_s: f64,
        name: &str,
        media_type: &str,
        data: Vec<u8>,
    ) -> Result<(), LogError> {
        self.attach_at(nanos(t_s), name, media_type, data)
    }

    fn attach_at(
        &mut self,
        log_time_ns: u64,
        name: &str,
        media_type: &str,
        data: Vec<u8>,
    ) -> Result<(), LogError> {
        let (name, media_type) = (name.to_string(), media_type.to_string());
        self.send(Box::new(move |sink| {
            sink.writer.attach(&mcap::Attachment {
                log_time: log_time_ns,
                create_time: log_time_ns,
                name,
                media_type,
                data: std::borrow::Cow::Owned(data),
            })?;
            Ok(())
        }))
    }

    /// A metadata record of string pairs.
    pub fn metadata(
        &mut self,
        name: &str,
        pairs: BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        let name = name.to_string();
        self.send(Box::new(move |sink| {
            sink.writer.write_metadata(&mcap::records::Metadata {
                name,
                metadata: pairs,
            })?;
            Ok(())
        }))
    }

    /// Records (messages, attachments, metadata) handed over so far: where a checkpoint
    /// cuts the log.
    pub fn records(&self) -> u64 {
        self.records
    }

    /// Waits until every record handed over is in the file, in complete chunks, and the
    /// file is on the disk: a reader of the file as it is (a run killed after this) reads
    /// them all.
    pub fn flush_to_disk(&mut self) -> Result<(), LogError> {
        let (done, flushed) = std::sync::mpsc::sync_channel(1);
        self.pending.push(Box::new(move |sink| {
            sink.writer.flush()?;
            let _ = done.send(());
            Ok(())
        }));
        if !self.hand_over() || flushed.recv().is_err() {
            return Err(self.join().err().unwrap_or(LogError::Writer("has stopped")));
        }
        // fsync through a handle of our own: the writer's is inside mcap's writer.
        File::open(&self.path)
            .and_then(|f| f.sync_all())
            .map_err(LogError::Sync)
    }

    /// Writes the first `records` records of the log at `source` (messages on their
    /// channels and schemas, attachments, metadata, in file order) as this log's, so
    /// the resumed run's log holds what the interrupted one had written before its
    /// checkpoint. Returns the records the source had, if fewer than `records`.
    pub fn copy_prefix(&mut self, source: &Path, records: u64) -> Result<(), CopyError> {
        use super::log_stream::{Item, scan};
        use std::ops::ControlFlow;
        let mut copied = 0u64;
        let mut failed = None;
        let scanned = scan(source, |item| {
            if copied == records {
                return ControlFlow::Break(());
            }
            copied += 1;
            let sent = match item {
                Item::Message {
                    channel,
                    log_time,
                    data,
                } => self.copy_message(channel, log_time, data.to_vec()),
                Item::Attachment {
                    name,
                    media_type,
                    log_time,
                    data,
                } => self.attach_at(log_time, name, media_type, data.to_vec()),
                Item::Metadata { name, metadata } => self.metadata(name, metadata.clone()),
            };
            match sent {
                Ok(()) => ControlFlow::Continue(()),
                Err(e) => {
                    failed = Some(e);
                    ControlFlow::Break(())
                }
            }
        })
        .map_err(|e| CopyError::Read(e.to_string()))?;
        if let Some(e) = failed {
            return Err(CopyError::Write(e));
        }
        if copied < records {
            return Err(CopyError::Short {
                found: copied,
                needed: records,
                damage: scanned.damage().map(|d| d.to_string()),
            });
        }
        Ok(())
    }

    fn copy_message(
        &mut self,
        channel: &super::log_stream::Channel,
        log_time_ns: u64,
        data: Vec<u8>,
    ) -> Result<(), LogError> {
        let topic = channel.topic.clone();
        let encoding = channel.message_encoding.clone();
        let schema = channel.schema_record.clone();
        self.send(Box::new(move |sink| {
            sink.channel(&topic, || {
                let s = schema.ok_or(LogError::Encode("schemaless"))?;
                Ok((s.name.clone(), s.encoding.clone(), s.data.clone(), encoding))
            })?;
            sink.write_at(&topic, log_time_ns, &data)
        }))
    }

    /// Waits for the queued messages, writes the summary section and the footer; the file
    /// is complete after this. Returns the message payload written [bytes]; an error the
    /// writer met is returned here unless a write already reported it.
    pub fn finish(mut self) -> Result<u64, LogError> {
        self.join().map(|()| self.payload_so_far())
    }
}

impl Drop for McapLog {
    /// Finishes the file if [`McapLog::finish`] was not reached (an error on the way).
    fn drop(&mut self) {
        let _ = self.join();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize, schemars::JsonSchema)]
    struct Sample {
        t: f64,
    }

    /// A message whose serialization fails, as a writer error.
    #[derive(schemars::JsonSchema)]
    struct Unwritable;

    impl serde::Serialize for Unwritable {
        fn serialize<S: serde::Serializer>(&self, _: S) -> Result<S::Ok, S::Error> {
            Err(serde::ser::Error::custom("refused"))
        }
    }

    fn path(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join("trackdyn-mcap-log-tests");
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// The messages of `path`'s `/s` channel, the summary's count of them, in log time.
    fn read_back(path: &Path) -> (Vec<u64>, u64) {
        let bytes = std::fs::read(path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
        let stats = summary.stats.expect("statistics");
        let times = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap().log_time)
            .collect();
        (times, stats.message_count)
    }

    /// More messages than the queue holds, then `finish`: all of them, in order, and the
    /// payload count is theirs.
    #[test]
    fn finish_writes_every_queued_message_in_order() {
        let p = path("finish.mcap");
        let mut log = McapLog::create(&p).unwrap();
        for i in 0..3 * QUEUE {
            log.write_json("/s", "Sample", i as f64, Sample { t: i as f64 })
                .unwrap();
        }
        let payload = log.finish().unwrap();
        let (times, count) = read_back(&p);
        assert_eq!(count, 3 * QUEUE as u64);
        assert_eq!(
            times,
            (0..3 * QUEUE).map(|i| nanos(i as f64)).collect::<Vec<_>>()
        );
        let expected: usize = (0..3 * QUEUE)
            .map(|i| serde_json::to_vec(&Sample { t: i as f64 }).unwrap().len())
            .sum();
        assert_eq!(payload, expected as u64);
    }

    /// Dropped without `finish` (an error or a panic on the way out), the log is still
    /// complete: summary and footer after the messages given.
    #[test]
    fn a_dropped_log_is_finished() {
        let p = path("dropped.mcap");
        let mut log = McapLog::create(&p).unwrap();
        for i in 0..10 {
            log.write_json("/s", "Sample", i as f64, Sample { t: i as f64 })
                .unwrap();
        }
        drop(log);
        assert_eq!(read_back(&p).1, 10);
    }

    /// A message the writer cannot encode stops it: the next call reports why, and the
    /// messages before it are in the finished file.
    #[test]
    fn a_writer_error_reaches_the_simulation_and_keeps_what_was_written() {
        let p = path("failed.mcap");
        let mut log = McapLog::create(&p).unwrap();
        log.write_json("/s", "Sample", 0.0, Sample { t: 0.0 })
            .unwrap();
        log.write_json("/u", "Unwritable", 1.0, Unwritable).unwrap();
        let mut error = None;
        for i in 2..2 * QUEUE {
            if let Err(e) = log.write_json("/s", "Sample", i as f64, Sample { t: i as f64 }) {
                error = Some(e);
                break;
            }
        }
        assert!(
            matches!(&error, Some(LogError::At { error, path: at })
                if matches!(**error, LogError::Encode("JSON")) && at == &p),
            "{error:?}"
        );
        assert!(log.finish().is_ok(), "the error is reported once");
        let (times, _) = read_back(&p);
        assert_eq!(times.first(), Some(&0));
    }
}
