//! Reading RON input files with errors a user can act on: syntax and type errors carry
//! file:line:col, physical nonsense names the field's path and the rule it breaks.

use serde::de::DeserializeOwned;
use std::fmt;
use std::path::{Path, PathBuf};

/// One broken rule of a file's content.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Dotted path of the field, e.g. `rig.shoe.mass_kg`.
    pub field: String,
    /// What the field must be, and what it was.
    pub rule: String,
}

/// Why an input file was refused.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    // The cause is in the message, not chained (a field named `source` would be):
    // `error: {e:#}` would print it twice.
    #[error("{}: cannot read: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{}:{line}:{col}: {message}", path.display())]
    Syntax {
        path: PathBuf,
        line: usize,
        col: usize,
        message: String,
    },
    #[error(
        "{}: larger than {} MiB, the most an input file may hold (is it the right file?)",
        path.display(), MAX_INPUT_BYTES >> 20
    )]
    TooLarge { path: PathBuf },
    #[error("{}: {}", path.display(), Violations(violations))]
    Invalid {
        path: PathBuf,
        violations: Vec<Violation>,
    },
}

impl InputError {
    /// The file at `path` breaks one rule, at `field`.
    pub fn invalid(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        rule: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            path: path.into(),
            violations: vec![Violation {
                field: field.into(),
                rule: rule.into(),
            }],
        }
    }
}

struct Violations<'a>(&'a [Violation]);

impl fmt::Display for Violations<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let [v] = self.0 {
            return write!(f, "{}: {}", v.field, v.rule);
        }
        write!(f, "{} problems", self.0.len())?;
        for v in self.0 {
            write!(f, "\n  {}: {}", v.field, v.rule)?;
        }
        Ok(())
    }
}

/// The most an input file (model, road, scenario, profile CSV) may hold [bytes]: 64 MiB,
/// a profile CSV of about 1.5 million rows (15 km at 1 cm). The shipped files are a few
/// kB; a larger one is a wrong path (`/dev/zero`) or a unit mistake, and reading it
/// whole would take the memory.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The text of the input file at `path`, refused past [`MAX_INPUT_BYTES`] (an endless
/// file included) before more is read.
pub fn read_text(path: &Path) -> Result<String, InputError> {
    use std::io::Read;
    let io = |error| InputError::Io {
        path: path.to_owned(),
        error,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut text = String::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(InputError::TooLarge {
            path: path.to_owned(),
        });
    }
    Ok(text)
}

/// Parses a RON file into `T`. Enum variants holding one struct may be written
/// `Variant(field: ..)` (RON's `unwrap_variant_newtypes`) and optional values without
/// `Some(..)` (`implicit_some`).
pub fn parse_ron<T: DeserializeOwned>(path: &Path) -> Result<T, InputError> {
    parse_ron_str(&read_text(path)?, path)
}

/// Parses RON text; `path` only names the source in errors.
pub fn parse_ron_str<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T, InputError> {
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES
            | ron::extensions::Extensions::IMPLICIT_SOME,
    );
    options.from_str(text).map_err(|e| InputError::Syntax {
        path: path.to_owned(),
        line: e.position.line,
        col: e.position.col,
        message: e.code.to_string(),
    })
}

/// Collects violations of physical rules while a file's content is checked.
#[derive(Debug, Default)]
pub struct Checker {
    pub violations: Vec<Violation>,
}

impl Checker {
    pub fn fail(&mut self, field: impl Into<String>, rule: impl Into<String>) {
        self.violations.push(Violation {
            field: field.into(),
            rule: rule.into(),
        });
    }

    /// A finite number > 0.
    pub fn positive(&mut self, field: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.fail(field, format!("must be a positive number, got {v}"));
        }
    }

    /// A finite number ≥ 0.
    pub fn non_negative(&mut self, field: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.fail(field, format!("must be zero or positive, got {v}"));
        }
    }

    /// A finite number.
    pub fn finite(&mut self, field: &str, v: f64) {
        if !v.is_finite() {
            self.fail(field, format!("must be a finite number, got {v}"));
        }
    }

    /// `Ok` when nothing was violated, else the error for `path`.
    pub fn finish(self, path: &Path) -> Result<(), InputError> {
        if self.violations.is_empty() {
            Ok(())
        } else {
            Err(InputError::Invalid {
                path: path.to_owned(),
                violations: self.violations,
            })
        }
    }
}

/// The name of a RON file's top-level value (`Scenario`, `Vehicle`, ...), skipping
/// comments; `None` if the file does not start with a name.
pub fn top_level_name(text: &str) -> Option<&str> {
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.split_once('\n').map_or("", |(_, after)| after);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.split_once("*/").map_or("", |(_, after)| after);
        } else {
            break;
        }
    }
    let end = rest
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    (end > 0).then(|| &rest[..end])
}
