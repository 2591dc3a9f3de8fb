//! `trackdyn inspect`: what an MCAP log holds — channels with their schemas, message
//! counts, time range, and one decoded sample of each JSON channel; of a damaged log,
//! what comes before the damage.

use super::Table;
use super::log_stream::{self, Damage, End, Item, StreamError};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::ops::ControlFlow;
use std::path::Path;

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
    /// Read through to a footer that points at a summary: the writer finished the file.
    pub finished: bool,
    /// Where the log is damaged (cut short, corrupt): the topics are what comes before it.
    /// Absent from the JSON of an intact log.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damaged: Option<Damage>,
    pub topics: BTreeMap<String, Topic>,
}

/// Reads the channels of the log at `path`, up to its first damage if it has one.
pub fn read(path: &Path) -> Result<Inspection, StreamError> {
    let mut topics: BTreeMap<String, Topic> = BTreeMap::new();
    let scan = log_stream::scan(path, |item| {
        if let Item::Message {
            channel,
            log_time,
            data,
        } = item
        {
            let t = topics.entry(channel.topic.clone()).or_default();
            if t.count == 0 {
                t.schema = channel.schema.clone().unwrap_or_else(|| "-".into());
                t.encoding = channel.message_encoding.clone();
                t.first_ns = log_time;
                if t.encoding == "json" {
                    t.sample = Some(String::from_utf8_lossy(data).into_owned());
                }
            }
            t.count += 1;
            t.last_ns = log_time;
        }
        ControlFlow::Continue(())
    })?;
    Ok(Inspection {
        log: path.display().to_string(),
        bytes: scan.bytes as usize,
        finished: scan.end == End::Complete { summary: true },
        damaged: scan.damage().cloned(),
        topics,
    })
}

impl std::fmt::Display for Inspection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut out = format!(
            "{}: {} bytes, {}\n\n",
            self.log,
            self.bytes,
            match (&self.damaged, self.finished) {
                (Some(d), _) => format!("NOT finished: {d} (the table covers the log up to there)"),
                (None, true) => "finished (summary and footer present)".into(),
                (None, false) => "NOT finished (no summary)".into(),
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
