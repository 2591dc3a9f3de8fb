//! `trackdyn inspect`: what an MCAP log holds — channels with their schemas, message
//! counts, time range, and one decoded sample of each JSON channel.

use super::Table;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum InspectError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a readable MCAP log: {source}")]
    Mcap {
        path: String,
        source: mcap::McapError,
    },
}

/// One channel of a log (`inspect --format json`).
#[derive(Debug, Default, serde::Serialize)]
pub struct Topic {
    pub schema: String,
    pub encoding: String,
    pub count: u64,
    /// Log times of the first and last message [ns].
    pub first_ns: u64,
    pub last_ns: u64,
    /// The first message of a JSON channel, as written.
    pub sample: Option<String>,
}

/// What a log holds.
#[derive(Debug, serde::Serialize)]
pub struct Inspection {
    pub log: String,
    pub bytes: usize,
    /// Summary and footer present: the writer finished the file.
    pub finished: bool,
    pub topics: BTreeMap<String, Topic>,
}

/// Reads the channels of the log at `path`.
pub fn read(path: &Path) -> Result<Inspection, InspectError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| InspectError::Io {
        path: name.clone(),
        source,
    })?;
    let mut topics: BTreeMap<String, Topic> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).map_err(|source| InspectError::Mcap {
        path: name.clone(),
        source,
    })? {
        let m = message.map_err(|source| InspectError::Mcap {
            path: name.clone(),
            source,
        })?;
        let t = topics.entry(m.channel.topic.clone()).or_default();
        if t.count == 0 {
            t.schema = m
                .channel
                .schema
                .as_ref()
                .map_or("-".into(), |s| s.name.clone());
            t.encoding = m.channel.message_encoding.clone();
            t.first_ns = m.log_time;
            if t.encoding == "json" {
                t.sample = Some(String::from_utf8_lossy(&m.data).into_owned());
            }
        }
        t.count += 1;
        t.last_ns = m.log_time;
    }
    let finished = mcap::Summary::read(&bytes).ok().flatten().is_some();
    Ok(Inspection {
        log: name,
        bytes: bytes.len(),
        finished,
        topics,
    })
}

impl std::fmt::Display for Inspection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut out = format!(
            "{}: {} bytes, {}\n\n",
            self.log,
            self.bytes,
            if self.finished {
                "finished (summary and footer present)"
            } else {
                "NOT finished (no summary)"
            }
        );
        let mut table = Table::new([
            "topic",
            "schema",
            "encoding",
            "messages",
            "first [s]",
            "last [s]",
        ]);
        for (topic, t) in &self.topics {
            table.row([
                topic.clone(),
                t.schema.clone(),
                t.encoding.clone(),
                t.count.to_string(),
                format!("{:.3}", t.first_ns as f64 * 1e-9),
                format!("{:.3}", t.last_ns as f64 * 1e-9),
            ]);
        }
        let _ = write!(out, "{table}");
        for (topic, t) in self.topics.iter().filter(|(_, t)| t.sample.is_some()) {
            let _ = write!(out, "\n{topic}:\n  {}\n", t.sample.as_deref().unwrap_or(""));
        }
        f.write_str(&out)
    }
}
