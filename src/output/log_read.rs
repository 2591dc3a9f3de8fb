//! Reading signals back from a trackdyn log: a JSON channel's field as a time series
//! (dotted paths, array indices as numbers: `sprockets.0.omega_radps`), attachments and
//! metadata records. Each read streams the file in record order ([`super::log_stream`]),
//! so a log cut short or damaged still reads up to its first damage, which
//! [`Log::damage`] then names.

use super::log_stream::{self, Damage, End, Item, StreamError};
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

#[derive(Debug, thiserror::Error)]
pub enum LogReadError {
    #[error(transparent)]
    Stream(#[from] StreamError),
    #[error("{}: no messages on topic `{topic}` (see `trackdyn inspect`)", path.display())]
    NoTopic { path: PathBuf, topic: String },
    #[error("{}: topic `{topic}` is not JSON", path.display())]
    NotJson { path: PathBuf, topic: String },
    // The parser's message is in ours, not chained: `error: {e:#}` would print it twice.
    #[error("{}: the message on `{topic}` at log time {t_s} s is not valid JSON: {error}", path.display())]
    BadJson {
        path: PathBuf,
        topic: String,
        t_s: f64,
        error: String,
    },
    #[error("{}: `{topic}` has no numeric field `{field}` (first message: {sample})", path.display())]
    NoField {
        path: PathBuf,
        topic: String,
        field: String,
        sample: String,
    },
}

/// A logged signal: log times [s] and values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    pub t_s: Vec<f64>,
    pub values: Vec<f64>,
}

impl Series {
    /// Samples per second, from the mean spacing.
    pub fn rate_hz(&self) -> f64 {
        let n = self.t_s.len();
        if n < 2 {
            return 0.0;
        }
        (n - 1) as f64 / (self.t_s[n - 1] - self.t_s[0])
    }

    /// The series on a uniform grid at its median spacing, each grid time taking the
    /// sample nearest to it (the grid ends on the last sample); itself when its spacing is
    /// uniform already (to 1e-6 of it). Welch's PSD and the Wk filter take a sample rate:
    /// on a log whose rate changed part way (logs written before the logger kept to its
    /// grid sampled the ride's first seconds at every step), the mean spacing would scale
    /// every frequency (+6.7 % on `meshing_flat`'s 6–24 s). Nearest samples, not
    /// interpolation: halfway between two samples an interpolation averages them, a
    /// low-pass that took 2.2 % off a ride's RMS where the samples sat off the grid.
    pub fn uniform(&self) -> Series {
        let n = self.t_s.len();
        if n < 3 {
            return self.clone();
        }
        let mut spacing: Vec<f64> = self.t_s.windows(2).map(|w| w[1] - w[0]).collect();
        spacing.sort_by(f64::total_cmp);
        let h = spacing[spacing.len() / 2];
        let uniform = |d: f64| (d - h).abs() <= 1e-6 * h;
        if h.is_nan() || h <= 0.0 || (uniform(spacing[0]) && uniform(spacing[spacing.len() - 1])) {
            return self.clone();
        }
        let (t0, t_end) = (self.t_s[0], self.t_s[n - 1]);
        let count = ((t_end - t0) / h + 1e-9).floor() as usize + 1;
        let mut out = Series::default();
        let mut k = 0;
        for i in 0..count {
            let t = t_end - (count - 1 - i) as f64 * h;
            while k + 1 < n && self.t_s[k + 1] <= t {
                k += 1;
            }
            let nearest = if k + 1 < n && self.t_s[k + 1] - t < t - self.t_s[k] {
                k + 1
            } else {
                k
            };
            out.t_s.push(t);
            out.values.push(self.values[nearest]);
        }
        out
    }

    /// The samples with `t ≥ from_s`.
    pub fn from(&self, from_s: f64) -> Series {
        let k = self.t_s.partition_point(|&t| t < from_s);
        Series {
            t_s: self.t_s[k..].to_vec(),
            values: self.values[k..].to_vec(),
        }
    }
}

/// A log on disk, read again by each query (nothing of it is held in memory).
pub struct Log {
    pub path: PathBuf,
    /// Where the log is damaged, once a read has gone through it (`None` inside: intact).
    damage: OnceLock<Option<Damage>>,
}

/// The value at a dotted path of a JSON document.
fn field<'a>(v: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    path.split('.').try_fold(v, |v, key| match v {
        serde_json::Value::Array(a) => key.parse::<usize>().ok().and_then(|i| a.get(i)),
        _ => v.get(key),
    })
}

/// Why a message holds no JSON document.
enum Unreadable {
    NotJson,
    BadJson(String),
}

/// The JSON document of a message.
fn parse(channel: &log_stream::Channel, data: &[u8]) -> Result<serde_json::Value, Unreadable> {
    if channel.message_encoding != "json" {
        return Err(Unreadable::NotJson);
    }
    serde_json::from_slice(data).map_err(|e| Unreadable::BadJson(e.to_string()))
}

impl Log {
    /// The log at `path`, checked to open and to start as an MCAP file.
    pub fn open(path: &Path) -> Result<Self, LogReadError> {
        log_stream::check(path)?;
        Ok(Self {
            path: path.to_owned(),
            damage: OnceLock::new(),
        })
    }

    /// Where the log is damaged (cut short, corrupt), if it is and a read went through it:
    /// the reads return what comes before it.
    pub fn damage(&self) -> Option<&Damage> {
        self.damage.get().and_then(Option::as_ref)
    }

    /// Streams the log through `visit`, noting its damage when the scan reaches it.
    fn scan(&self, visit: impl FnMut(Item<'_>) -> ControlFlow<()>) -> Result<(), LogReadError> {
        let scan = log_stream::scan(&self.path, visit)?;
        if scan.end != End::Stopped {
            let _ = self.damage.set(scan.damage().cloned());
        }
        Ok(())
    }

    /// In one pass over the log: the numeric fields `series` (topic, dotted field path) of
    /// every message on their JSON channels, and the attachments and metadata records named.
    pub fn read<const S: usize, const A: usize, const M: usize>(
        &self,
        wanted_series: [(&str, &str); S],
        wanted_attachments: [&str; A],
        wanted_metadata: [&str; M],
    ) -> Result<Contents<S, A, M>, LogReadError> {
        let mut series = std::array::from_fn(|_| Ok(Series::default()));
        let mut attachments = std::array::from_fn(|_| None);
        let mut metadata = std::array::from_fn(|_| None);
        self.scan(|item| {
            match item {
                Item::Message {
                    channel,
                    log_time,
                    data,
                } => {
                    // Parsed once for all the series of its topic.
                    let mut doc = None;
                    for (k, (topic, field_path)) in wanted_series.iter().enumerate() {
                        let Ok(out): &mut Result<Series, _> = &mut series[k] else {
                            continue;
                        };
                        if channel.topic != *topic {
                            continue;
                        }
                        let doc = doc.get_or_insert_with(|| parse(channel, data));
                        match self.number(doc, channel, log_time, field_path) {
                            Ok(value) => {
                                out.t_s.push(log_time as f64 * 1e-9);
                                out.values.push(value);
                            }
                            // The first bad message settles the series.
                            Err(e) => series[k] = Err(e),
                        }
                    }
                }
                Item::Attachment { name, data, .. } => {
                    for (k, wanted) in wanted_attachments.iter().enumerate() {
                        if name == *wanted && attachments[k].is_none() {
                            attachments[k] = Some(data.to_vec());
                        }
                    }
                }
                Item::Metadata { name, metadata: m } => {
                    for (k, wanted) in wanted_metadata.iter().enumerate() {
                        if name == *wanted && metadata[k].is_none() {
                            metadata[k] = Some(m.clone());
                        }
                    }
                }
            }
            ControlFlow::Continue(())
        })?;
        for (s, (topic, _)) in series.iter_mut().zip(wanted_series) {
            if s.as_ref().is_ok_and(|s| s.t_s.is_empty()) {
                *s = Err(LogReadError::NoTopic {
                    path: self.path.clone(),
                    topic: topic.to_string(),
                });
            }
        }
        Ok(Contents {
            series,
            attachments,
            metadata,
        })
    }

    /// The numeric field `field_path` of a message, `doc` as [`parse`] made it.
    fn number(
        &self,
        doc: &Result<serde_json::Value, Unreadable>,
        channel: &log_stream::Channel,
        log_time: u64,
        field_path: &str,
    ) -> Result<f64, LogReadError> {
        let (path, topic) = (|| self.path.clone(), || channel.topic.clone());
        let doc = match doc {
            Ok(doc) => doc,
            Err(Unreadable::NotJson) => {
                return Err(LogReadError::NotJson {
                    path: path(),
                    topic: topic(),
                });
            }
            Err(Unreadable::BadJson(error)) => {
                return Err(LogReadError::BadJson {
                    path: path(),
                    topic: topic(),
                    t_s: log_time as f64 * 1e-9,
                    error: error.clone(),
                });
            }
        };
        field(doc, field_path)
            .and_then(|v| v.as_f64())
            .ok_or_else(|| LogReadError::NoField {
                path: path(),
                topic: topic(),
                field: field_path.into(),
                sample: doc.to_string().chars().take(300).collect(),
            })
    }

    /// The numeric field `field_path` of every message on the JSON channel `topic`.
    pub fn series(&self, topic: &str, field_path: &str) -> Result<Series, LogReadError> {
        let [series] = self.read([(topic, field_path)], [], [])?.series;
        series
    }

    /// The data of the attachment `name`, if the log has one.
    pub fn attachment(&self, name: &str) -> Result<Option<Vec<u8>>, LogReadError> {
        let [data] = self.read([], [name], [])?.attachments;
        Ok(data)
    }

    /// The metadata record `name`, if the log has one.
    pub fn metadata(&self, name: &str) -> Result<Option<BTreeMap<String, String>>, LogReadError> {
        let [metadata] = self.read([], [], [name])?.metadata;
        Ok(metadata)
    }
}

/// What [`Log::read`] found, in the order asked: each series or why it could not be read,
/// each attachment's data and each metadata record (the first of its name).
#[derive(Debug)]
pub struct Contents<const S: usize, const A: usize, const M: usize> {
    pub series: [Result<Series, LogReadError>; S],
    pub attachments: [Option<Vec<u8>>; A],
    pub metadata: [Option<BTreeMap<String, String>>; M],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dotted_paths_reach_objects_and_arrays() {
        let v =
            serde_json::json!({"acceleration": {"z": -1.5}, "sprockets": [{"omega_radps": 5.5}]});
        assert_eq!(
            field(&v, "acceleration.z").and_then(|v| v.as_f64()),
            Some(-1.5)
        );
        assert_eq!(
            field(&v, "sprockets.0.omega_radps").and_then(|v| v.as_f64()),
            Some(5.5)
        );
        assert!(field(&v, "sprockets.1.omega_radps").is_none());
        assert!(field(&v, "acceleration.w").is_none());
    }

    /// A series logged at 1 ms with a burst at 0.5 ms comes back at 1 ms, with a linear
    /// signal's values exact; one whose samples sit off the grid keeps its own values
    /// (nothing averaged); a uniform one comes back as it is.
    #[test]
    fn uniform_resamples_at_the_median_spacing() {
        let t_s: Vec<f64> = [0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]
            .iter()
            .map(|ms| 1e-3 * ms)
            .collect();
        let line = |t: f64| 2.0 - 300.0 * t;
        let bursty = Series {
            values: t_s.iter().map(|&t| line(t)).collect(),
            t_s,
        };
        let u = bursty.uniform();
        assert_eq!(u.t_s.len(), 9);
        let odd = Series {
            t_s: vec![0.0, 0.5, 1.5, 2.5, 3.5, 4.5],
            values: vec![1.0, -1.0, 1.0, -1.0, 1.0, -1.0],
        };
        assert_eq!(odd.uniform().values, [-1.0, 1.0, -1.0, 1.0, -1.0]);
        assert!((u.rate_hz() - 1000.0).abs() < 1e-9, "{}", u.rate_hz());
        for (t, v) in u.t_s.iter().zip(&u.values) {
            assert!((v - line(*t)).abs() < 1e-12, "{t}: {v}");
        }
        assert_eq!(u.uniform(), u);
    }
}
