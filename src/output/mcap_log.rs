//! The MCAP log of a run: chunked, zstd-compressed, with simulation time (nanoseconds
//! from the run's start) as log and publish time. Foxglove's typed protobuf messages for
//! the well-known channels (`/tf`, `/scene`, `/road`, `/log`), JSON with a JSON Schema for
//! the plot channels. [`McapLog::finish`] writes the summary and footer; the run calls it
//! on every exit path so an early stop still leaves a complete, readable file.

use foxglove::Encode;
use foxglove::messages::{Log, Timestamp};
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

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

pub struct McapLog {
    writer: mcap::Writer<BufWriter<File>>,
    channels: BTreeMap<String, Channel>,
    /// Bytes of message payload written, for the run statistics.
    pub payload_bytes: u64,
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
    #[error("encoding a {0} message failed")]
    Encode(&'static str),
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

impl McapLog {
    pub fn create(path: &Path) -> Result<Self, LogError> {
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
            payload_bytes: 0,
        })
    }

    fn channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema: &[u8],
        message_encoding: &str,
    ) -> Result<u16, LogError> {
        if let Some(c) = self.channels.get(topic) {
            return Ok(c.id);
        }
        let sid = self
            .writer
            .add_schema(schema_name, schema_encoding, schema)?;
        let id = self
            .writer
            .add_channel(sid, topic, message_encoding, &BTreeMap::new())?;
        self.channels
            .insert(topic.to_string(), Channel { id, sequence: 0 });
        Ok(id)
    }

    fn write(&mut self, topic: &str, t_s: f64, data: &[u8]) -> Result<(), LogError> {
        let c = self.channels.get_mut(topic).expect("the channel was added");
        let header = MessageHeader {
            channel_id: c.id,
            sequence: c.sequence,
            log_time: nanos(t_s),
            publish_time: nanos(t_s),
        };
        c.sequence += 1;
        self.payload_bytes += data.len() as u64;
        self.writer.write_to_known_channel(&header, data)?;
        Ok(())
    }

    /// Writes a Foxglove message (`foxglove.FrameTransforms`, `SceneUpdate`, `Log`, ...).
    pub fn write_typed<M: Encode>(
        &mut self,
        topic: &str,
        t_s: f64,
        message: &M,
    ) -> Result<(), LogError> {
        if !self.channels.contains_key(topic) {
            let schema = M::get_schema().ok_or(LogError::Encode("schemaless"))?;
            self.channel(
                topic,
                &schema.name,
                &schema.encoding,
                &schema.data,
                &M::get_message_encoding(),
            )?;
        }
        let mut buf = Vec::with_capacity(message.encoded_len().unwrap_or(256));
        message
            .encode(&mut buf)
            .map_err(|_| LogError::Encode("protobuf"))?;
        self.write(topic, t_s, &buf)
    }

    /// Writes a JSON message on a channel whose JSON Schema is generated from the message's
    /// type (once, with the first message, registered under `schema_name`).
    pub fn write_json<T: serde::Serialize + schemars::JsonSchema>(
        &mut self,
        topic: &str,
        schema_name: &str,
        t_s: f64,
        message: &T,
    ) -> Result<(), LogError> {
        if !self.channels.contains_key(topic) {
            let schema = serde_json::to_vec(&super::signals::schema::<T>())
                .map_err(|_| LogError::Encode("JSON Schema"))?;
            self.channel(topic, schema_name, "jsonschema", &schema, "json")?;
        }
        let data = serde_json::to_vec(message).map_err(|_| LogError::Encode("JSON"))?;
        self.write(topic, t_s, &data)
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
        self.write_typed("/log", t_s, &m)
    }

    /// Attaches a file (a road profile, a modal table) under `name`.
    pub fn attach(
        &mut self,
        t_s: f64,
        name: &str,
        media_type: &str,
        data: &[u8],
    ) -> Result<(), LogError> {
        self.writer.attach(&mcap::Attachment {
            log_time: nanos(t_s),
            create_time: nanos(t_s),
            name: name.into(),
            media_type: media_type.into(),
            data: std::borrow::Cow::Borrowed(data),
        })?;
        Ok(())
    }

    /// A metadata record of string pairs.
    pub fn metadata(
        &mut self,
        name: &str,
        pairs: BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        self.writer.write_metadata(&mcap::records::Metadata {
            name: name.into(),
            metadata: pairs,
        })?;
        Ok(())
    }

    /// Writes the summary section and the footer; the file is complete after this.
    pub fn finish(mut self) -> Result<(), LogError> {
        self.writer.finish()?;
        Ok(())
    }
}
