//! Reading signals back from a trackdyn log: a JSON channel's field as a time series
//! (dotted paths, array indices as numbers: `sprockets.0.omega_radps`), attachments and
//! metadata records. Records are scanned in file order, so a log cut short (no summary)
//! still reads up to its last complete record.

use mcap::records::Record;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum LogReadError {
    // The causes are in the message, not chained: `error: {e:#}` would print them twice.
    #[error("{}: cannot read: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{}: not a readable MCAP file: {error}", path.display())]
    Mcap {
        path: PathBuf,
        error: mcap::McapError,
    },
    #[error("{}: no messages on topic `{topic}` (see `trackdyn inspect`)", path.display())]
    NoTopic { path: PathBuf, topic: String },
    #[error("{}: topic `{topic}` is not JSON", path.display())]
    NotJson { path: PathBuf, topic: String },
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

    /// The samples with `t ≥ from_s`.
    pub fn from(&self, from_s: f64) -> Series {
        let k = self.t_s.partition_point(|&t| t < from_s);
        Series {
            t_s: self.t_s[k..].to_vec(),
            values: self.values[k..].to_vec(),
        }
    }
}

/// A log read into memory.
pub struct Log {
    pub path: PathBuf,
    bytes: Vec<u8>,
}

/// The value at a dotted path of a JSON document.
fn field<'a>(v: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    path.split('.').try_fold(v, |v, key| match v {
        serde_json::Value::Array(a) => key.parse::<usize>().ok().and_then(|i| a.get(i)),
        _ => v.get(key),
    })
}

impl Log {
    pub fn open(path: &Path) -> Result<Self, LogReadError> {
        let bytes = std::fs::read(path).map_err(|error| LogReadError::Io {
            path: path.to_owned(),
            error,
        })?;
        Ok(Self {
            path: path.to_owned(),
            bytes,
        })
    }

    fn mcap_error(&self, error: mcap::McapError) -> LogReadError {
        LogReadError::Mcap {
            path: self.path.clone(),
            error,
        }
    }

    /// The numeric field `field_path` of every message on the JSON channel `topic`.
    pub fn series(&self, topic: &str, field_path: &str) -> Result<Series, LogReadError> {
        let mut out = Series::default();
        let mut seen = false;
        let stream = mcap::MessageStream::new(&self.bytes).map_err(|e| self.mcap_error(e))?;
        for message in stream {
            let m = message.map_err(|e| self.mcap_error(e))?;
            if m.channel.topic != topic {
                continue;
            }
            if m.channel.message_encoding != "json" {
                return Err(LogReadError::NotJson {
                    path: self.path.clone(),
                    topic: topic.into(),
                });
            }
            let doc: serde_json::Value = serde_json::from_slice(&m.data).unwrap_or_default();
            let Some(value) = field(&doc, field_path).and_then(|v| v.as_f64()) else {
                return Err(LogReadError::NoField {
                    path: self.path.clone(),
                    topic: topic.into(),
                    field: field_path.into(),
                    sample: doc.to_string().chars().take(300).collect(),
                });
            };
            seen = true;
            out.t_s.push(m.log_time as f64 * 1e-9);
            out.values.push(value);
        }
        if !seen {
            return Err(LogReadError::NoTopic {
                path: self.path.clone(),
                topic: topic.into(),
            });
        }
        Ok(out)
    }

    fn records(&self) -> Result<Vec<Record<'_>>, LogReadError> {
        let reader = mcap::read::LinearReader::new(&self.bytes).map_err(|e| self.mcap_error(e))?;
        reader
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| self.mcap_error(e))
    }

    /// The data of the attachment `name`, if the log has one.
    pub fn attachment(&self, name: &str) -> Result<Option<Vec<u8>>, LogReadError> {
        Ok(self.records()?.into_iter().find_map(|r| match r {
            Record::Attachment { header, data, .. } if header.name == name => {
                Some(data.into_owned())
            }
            _ => None,
        }))
    }

    /// The metadata record `name`, if the log has one.
    pub fn metadata(&self, name: &str) -> Result<Option<BTreeMap<String, String>>, LogReadError> {
        Ok(self.records()?.into_iter().find_map(|r| match r {
            Record::Metadata(m) if m.name == name => Some(m.metadata),
            _ => None,
        }))
    }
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
}
