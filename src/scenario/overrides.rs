//! Parameter overrides: `PATH=VALUE` pairs that change a scenario or its vehicle model
//! before anything is built (`overrides` in a scenario file, `--set` on the command line,
//! the cases of a sweep).
//!
//! A path is dotted field names as the file spells them: `settle.duration_s`,
//! `rig.Vehicle.tensioner_force_n` into the scenario, `model.track.link.unload_angle_deg`
//! into the vehicle model the scenario names. `[i]` picks a list element and `[*]` all of
//! them (`model.stations[*].arm.spring_nm_per_rad`); `.x`/`.y`/`.z` also pick a vector's
//! components. Every name must exist (a field left at its default exists too), so a typo
//! is refused with the names that would have been accepted.
//!
//! The value is applied to the file's content as data and the file is then read again as
//! its type, with every check a file gets: a value of the wrong kind or physical nonsense
//! is refused like the same value written in the file.

use crate::input::{InputError, Violation};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

/// The prefix of paths into the vehicle model.
pub const MODEL_PREFIX: &str = "model.";

/// A value to set: what a scenario file or the command line can write.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum SetValue {
    Bool(bool),
    Int(i64),
    Float(f64),
    /// A name (an enum variant without data, a file path), or JSON text for a structured
    /// value (`{"DesignLength": {"stroke_m": 0.0}}`).
    Text(String),
}

impl SetValue {
    /// Reads a command-line value: a number, `true`/`false`, else text (quotes removed).
    pub fn parse(text: &str) -> Self {
        let t = text.trim();
        if let Ok(i) = t.parse::<i64>() {
            Self::Int(i)
        } else if let Ok(f) = t.parse::<f64>() {
            Self::Float(f)
        } else if let Ok(b) = t.parse::<bool>() {
            Self::Bool(b)
        } else {
            Self::Text(t.trim_matches('"').to_string())
        }
    }

    /// The value as the JSON that replaces `old`: text in braces or brackets is read as
    /// JSON; a number into an integer field must be whole.
    fn to_json(&self, old: &Value) -> Result<Value, String> {
        Ok(match self {
            Self::Bool(b) => Value::Bool(*b),
            Self::Int(i) if old.is_f64() => Value::from(*i as f64),
            Self::Int(i) => Value::from(*i),
            Self::Float(f) if old.is_u64() || old.is_i64() => {
                return Err(format!("expected a whole number, got {f}"));
            }
            Self::Float(f) => serde_json::Number::from_f64(*f)
                .map(Value::Number)
                .ok_or_else(|| format!("expected a finite number, got {f}"))?,
            Self::Text(t) if t.trim_start().starts_with(['{', '[']) => {
                serde_json::from_str(t).map_err(|e| format!("`{t}` is not JSON: {e}"))?
            }
            Self::Text(t) => Value::String(t.clone()),
        })
    }
}

impl std::fmt::Display for SetValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Bool(b) => write!(f, "{b}"),
            Self::Int(i) => write!(f, "{i}"),
            Self::Float(x) => write!(f, "{x}"),
            Self::Text(t) => write!(f, "{t}"),
        }
    }
}

/// One `PATH=VALUE`, and where it was written (for errors: `--set`, `overrides`, a
/// sweep case).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub path: String,
    pub value: SetValue,
    pub origin: String,
}

impl Override {
    /// Reads `PATH=VALUE` (`--set`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (path, value) = text
            .split_once('=')
            .ok_or_else(|| format!("`{text}`: expected PATH=VALUE"))?;
        let path = path.trim();
        if path.is_empty() {
            return Err(format!("`{text}`: the path is empty"));
        }
        Ok(Self {
            path: path.to_string(),
            value: SetValue::parse(value),
            origin: "--set".into(),
        })
    }

    /// `origin path`, as errors name it.
    pub(crate) fn label(&self) -> String {
        format!("{} {}", self.origin, self.path)
    }

    /// The path into the model, if it is one.
    pub fn model_path(&self) -> Option<&str> {
        self.path.strip_prefix(MODEL_PREFIX)
    }
}

/// One step of a path.
#[derive(Debug, Clone, PartialEq)]
enum Step<'a> {
    Field(&'a str),
    Index(usize),
    All,
}

fn steps(path: &str) -> Result<Vec<Step<'_>>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if name.is_empty() && out.is_empty() {
            return Err("a path starts with a field name".into());
        }
        if !name.is_empty() {
            out.push(Step::Field(name));
        }
        while !rest.is_empty() {
            let (inside, after) = rest
                .split_once(']')
                .ok_or_else(|| format!("`[` without `]` in `{part}`"))?;
            out.push(match inside {
                "*" => Step::All,
                i => Step::Index(
                    i.parse()
                        .map_err(|_| format!("`[{i}]`: expected an index or `*`"))?,
                ),
            });
            rest = after.strip_prefix('[').unwrap_or(after);
            if !after.is_empty() && !after.starts_with('[') {
                return Err(format!("unexpected `{after}` after `]` in `{part}`"));
            }
        }
    }
    Ok(out)
}

/// Sets `value` at `path` inside `doc` (every element for `[*]`); errors say which step
/// does not exist and what does.
fn set(doc: &mut Value, path: &[Step], value: &SetValue, at: &str) -> Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        let new = value.to_json(doc)?;
        *doc = new;
        return Ok(());
    };
    let here = if at.is_empty() { "the file" } else { at };
    match (first, doc) {
        (Step::Field(name), Value::Object(map)) => {
            let keys: Vec<String> = map.keys().cloned().collect();
            let next = map.get_mut(*name).ok_or_else(|| {
                format!(
                    "`{name}` is not a field of {here}; it has: {}",
                    keys.join(", ")
                )
            })?;
            set(next, rest, value, &join(at, name))
        }
        (Step::Field(axis @ ("x" | "y" | "z")), Value::Array(items)) if items.len() == 3 => {
            let i = ["x", "y", "z"].iter().position(|a| a == axis).unwrap_or(0);
            set(&mut items[i], rest, value, &join(at, axis))
        }
        (Step::Index(i), Value::Array(items)) => {
            let n = items.len();
            let item = items
                .get_mut(*i)
                .ok_or_else(|| format!("{here} has {n} elements, no [{i}]"))?;
            set(item, rest, value, &format!("{at}[{i}]"))
        }
        (Step::All, Value::Array(items)) => {
            for (i, item) in items.iter_mut().enumerate() {
                set(item, rest, value, &format!("{at}[{i}]"))?;
            }
            Ok(())
        }
        (Step::Field(name), Value::String(v)) => Err(format!(
            "`{name}`: {here} is `{v}`, which has no fields; set the whole of {here} (a variant with data as JSON, e.g. {{\"{name}\": ..}})"
        )),
        (Step::Field(name), other) => Err(format!(
            "`{name}`: {here} is {}, not a structure with fields",
            kind(other)
        )),
        (_, other) => Err(format!("{here} is {}, not a list", kind(other))),
    }
}

fn join(at: &str, name: &str) -> String {
    if at.is_empty() {
        name.to_string()
    } else {
        format!("{at}.{name}")
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "not set (a default of none; set the whole value)",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a name or text",
        Value::Array(_) => "a list",
        Value::Object(_) => "a structure",
    }
}

/// `target` with the overrides applied (each with its path relative to `target`), read
/// back as `T`. Errors name `source` (the file overridden), where each override came from
/// and its full path.
pub fn apply<T: Serialize + DeserializeOwned + Clone>(
    target: &T,
    overrides: &[(&str, &Override)],
    source: &Path,
) -> Result<T, InputError> {
    if overrides.is_empty() {
        return Ok(target.clone());
    }
    let mut doc = serde_json::to_value(target).expect("file content serializes");
    let mut violations = Vec::new();
    for (path, o) in overrides {
        if let Err(rule) = steps(path).and_then(|s| set(&mut doc, &s, &o.value, "")) {
            violations.push(Violation {
                field: o.label(),
                rule,
            });
        }
    }
    let invalid = |violations| InputError::Invalid {
        path: source.to_owned(),
        violations,
    };
    if !violations.is_empty() {
        return Err(invalid(violations));
    }
    serde_path_to_error::deserialize(doc).map_err(|e| {
        let field = e.path().to_string();
        let by =
            set_by(&field, overrides).map_or(String::new(), |o| format!(" (set by {})", o.label()));
        invalid(vec![Violation {
            field,
            rule: format!("{}{by}", plain_types(&e.inner().to_string())),
        }])
    })
}

/// The override that set the value at `field` (or inside it, or the value holding it):
/// the last one of its path, the one that took effect.
pub(crate) fn set_by<'a>(field: &str, overrides: &[(&str, &'a Override)]) -> Option<&'a Override> {
    let within = |inner: &str, outer: &str| {
        inner
            .strip_prefix(outer)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
    };
    overrides
        .iter()
        .rev()
        .find(|(p, _)| within(field, p) || within(p, field))
        .map(|(_, o)| *o)
}

/// serde's message with the Rust type it expected in words: `expected f64` → `expected
/// a number`, `expected struct OutputSection` → `expected a section `(...)``.
fn plain_types(message: &str) -> String {
    let Some((head, expected)) = message.split_once("expected ") else {
        return message.to_string();
    };
    let words = match expected {
        "f32" | "f64" => "a number".to_string(),
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number, zero or more".to_string(),
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number".to_string(),
        other => match other.strip_prefix("struct ") {
            Some(_) => "a section `(field: value, ...)`".to_string(),
            None => other.to_string(),
        },
    };
    format!("{head}expected {words}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Rig, Scenario};

    #[test]
    fn rust_type_names_are_said_in_words() {
        assert_eq!(
            plain_types("invalid type: string \"x\", expected f64"),
            "invalid type: string \"x\", expected a number"
        );
        assert_eq!(
            plain_types("invalid type: integer `3`, expected struct OutputSection"),
            "invalid type: integer `3`, expected a section `(field: value, ...)`"
        );
        assert_eq!(plain_types("missing field `x`"), "missing field `x`");
    }
    use std::path::PathBuf;

    fn root(rel: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
    }

    fn set(text: &str) -> Override {
        Override::parse(text).unwrap()
    }

    fn refusal(path: &str, sets: &[&str]) -> String {
        let sets: Vec<Override> = sets.iter().map(|s| set(s)).collect();
        Scenario::load_with(&root(path), &sets)
            .unwrap_err()
            .to_string()
    }

    /// Every shipped file reads back from the data overrides work on unchanged, so an
    /// override changes what it names and nothing else.
    #[test]
    fn shipped_files_survive_the_round_trip() {
        for dir in ["scenarios", "scenarios/studies", "models"] {
            for entry in std::fs::read_dir(root(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_none_or(|e| e != "ron") {
                    continue;
                }
                let first = if dir == "models" {
                    let spec = crate::model::vehicle::VehicleSpec::load(&path).unwrap();
                    serde_json::to_value(&spec).unwrap()
                } else {
                    serde_json::to_value(Scenario::load(&path).unwrap()).unwrap()
                };
                let again: Value = match dir {
                    "models" => serde_json::to_value(
                        serde_json::from_value::<crate::model::vehicle::VehicleSpec>(first.clone())
                            .unwrap(),
                    ),
                    _ => serde_json::to_value(
                        serde_json::from_value::<Scenario>(first.clone()).unwrap(),
                    ),
                }
                .unwrap();
                assert_eq!(first, again, "{}", path.display());
            }
        }
    }

    #[test]
    fn sets_scenario_and_model_fields_lists_and_vector_components() {
        let s = Scenario::load_with(
            &root("scenarios/atv_default_static_15kN.ron"),
            &[
                set("rig.Vehicle.tensioner_force_n=30000"),
                set("settle.dynamics_s=2.5"),
                set("model.stations[*].arm_angle_deg=28"),
                set("model.stations[2].arm_angle_deg=31.5"),
                set("model.track.link.rot_damping_nms_per_rad.z=0.5"),
                set(r#"model.track.shoes={"Count": 74}"#),
            ],
        )
        .unwrap();
        let Rig::Vehicle(rig) = &s.rig else { panic!() };
        assert_eq!(rig.tensioner_force_n, Some(30000.0));
        assert_eq!(s.settle.dynamics_s, 2.5);
        let spec = &rig.model().1;
        let angles: Vec<f64> = spec.stations.iter().map(|s| s.arm_angle_deg).collect();
        assert_eq!(angles, [28.0, 28.0, 31.5, 28.0, 28.0]);
        assert_eq!(spec.track.link.rot_damping_nms_per_rad.z, 0.5);
        assert_eq!(serde_json::to_value(spec.track.shoes).unwrap()["Count"], 74);
    }

    #[test]
    fn unknown_fields_are_refused_with_what_exists() {
        let e = refusal(
            "scenarios/atv_default_static_15kN.ron",
            &["model.track.link.unload_angle=24"],
        );
        assert!(e.contains("atv_default_tank.ron"), "{e}");
        assert!(e.contains("--set model.track.link.unload_angle"), "{e}");
        assert!(
            e.contains("`unload_angle` is not a field of track.link"),
            "{e}"
        );
        assert!(e.contains("unload_angle_deg"), "{e}");
        let e = refusal("scenarios/atv_default_static_15kN.ron", &["settle.bogus=1"]);
        assert!(
            e.contains("atv_default_static_15kN.ron") && e.contains("`bogus`"),
            "{e}"
        );
        let e = refusal(
            "scenarios/atv_default_static_15kN.ron",
            &["model.stations[9].arm_angle_deg=1"],
        );
        assert!(e.contains("stations has 5 elements, no [9]"), "{e}");
    }

    #[test]
    fn values_of_the_wrong_kind_or_out_of_range_are_refused() {
        let e = refusal(
            "scenarios/atv_default_static_15kN.ron",
            &["settle.duration_s=long"],
        );
        assert!(
            e.contains("settle.duration_s: invalid type")
                && e.contains("(set by --set settle.duration_s)"),
            "{e}"
        );
        let e = refusal(
            "scenarios/chain_span1.ron",
            &["rig.StraightChain.shoes=12.5"],
        );
        assert!(e.contains("expected a whole number"), "{e}");
        let e = refusal(
            "scenarios/atv_default_static_15kN.ron",
            &["model.track.shoes.Count=74"],
        );
        assert!(
            e.contains("track.shoes is `Auto`, which has no fields"),
            "{e}"
        );
        // The model's own checks still apply to an overridden value.
        let e = refusal(
            "scenarios/atv_default_static_15kN.ron",
            &["model.hull.mass_kg=-1"],
        );
        assert!(e.contains("hull.mass_kg: must be a positive number"), "{e}");
        let e = refusal(
            "scenarios/chain_span1.ron",
            &["model.track.link.unload_angle_deg=3"],
        );
        assert!(e.contains("no model file"), "{e}");
    }

    #[test]
    fn scenario_overrides_come_first_then_the_command_line() {
        let text = std::fs::read_to_string(root("scenarios/chain_span1.ron"))
            .unwrap()
            .replace(
                "gravity_mps2: 0.0,",
                "gravity_mps2: 0.0,\n    overrides: {\"rig.StraightChain.tension_n\": 5000.0, \"rig.StraightChain.shoes\": 12},",
            );
        let dir = std::env::temp_dir().join(format!("trackdyn-overrides-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("chain.ron");
        std::fs::write(&path, text).unwrap();
        let s = Scenario::load_with(&path, &[set("rig.StraightChain.tension_n=7000")]).unwrap();
        let Rig::StraightChain(c) = &s.rig else {
            panic!()
        };
        assert_eq!((c.tension_n, c.shoes), (7000.0, 12));
    }
}
