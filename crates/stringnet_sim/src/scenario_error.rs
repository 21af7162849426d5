//! Why a scenario could not be loaded, as one line naming the file and the full dotted path of the
//! field (`protected_area.radius_m`, `attackers.positions_m[3]`, `attackers.model.kind`), and the
//! TOML reading that finds that path (docs/paper_map.md, "Errors, validation and dominance").
//!
//! The document is deserialised through [`serde_path_to_error`], which tracks the path of the
//! value being read. A missing field or an unknown key is reported by serde at the table that
//! holds it, so its key (named in the message) is appended to the path. The attacker model is an
//! internally tagged enum, which serde buffers before choosing the variant, so an error inside it
//! arrives at `attackers.model`; the offending key is then isolated by reading `kind` alone and
//! `kind` with each other key of the table alone.

use crate::attackers::AttackerModel;
use crate::scenario::ScenarioConfig;
use serde_path_to_error::Segment;
use std::fmt;
use stringnet_math::param::ParamError;

/// Why a scenario could not be loaded. `Display` is one line naming the file and the field.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioError {
    /// The file could not be read.
    Read {
        /// The path as given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The TOML is not valid TOML, or does not fit the schema (unknown key, wrong type, missing
    /// field).
    Parse {
        /// File path or bundled name.
        source_name: String,
        /// Full dotted path of the field (`protected_area.radius_m`); empty for a TOML syntax
        /// error, which has no field.
        field: String,
        /// 1-based line of the offending text, when the field is in the text.
        line: Option<usize>,
        /// What is wrong, one line.
        message: String,
    },
    /// A field is outside its allowed range (its `field` is the full dotted path).
    Invalid {
        /// File path or bundled name.
        source_name: String,
        /// The offending field.
        error: ParamError,
    },
}

impl ScenarioError {
    /// The full dotted path of the offending field; `None` for a read or TOML syntax error.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Read { .. } => None,
            Self::Parse { field, .. } => (!field.is_empty()).then_some(field.as_str()),
            Self::Invalid { error, .. } => Some(error.field.as_str()),
        }
    }

    /// The file path or bundled name the error is about.
    pub fn source_name(&self) -> &str {
        match self {
            Self::Read { path, .. } => path,
            Self::Parse { source_name, .. } | Self::Invalid { source_name, .. } => source_name,
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Read { path, reason } => write!(f, "{path}: cannot read scenario file: {reason}"),
            Self::Parse { source_name, field, line, message } => {
                write!(f, "{source_name}: ")?;
                if !field.is_empty() {
                    write!(f, "{field}: ")?;
                }
                write!(f, "{message}")?;
                match line {
                    Some(l) => write!(f, " (line {l})"),
                    None => Ok(()),
                }
            }
            Self::Invalid { source_name, error } => write!(f, "{source_name}: {error}"),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Reads `text` into a [`ScenarioConfig`]; `source_name` names it in errors.
pub(crate) fn parse_config(source_name: &str, text: &str) -> Result<ScenarioConfig, ScenarioError> {
    let parse_error = |field: String, line: Option<usize>, message: String| ScenarioError::Parse {
        source_name: source_name.to_owned(),
        field,
        line,
        message: one_line(&message),
    };
    let document = toml::Deserializer::parse(text)
        .map_err(|e| parse_error(String::new(), line_of(text, &e), e.message().to_owned()))?;
    let error = match serde_path_to_error::deserialize::<_, ScenarioConfig>(document) {
        Ok(config) => return Ok(config),
        Err(error) => error,
    };
    let field = dotted(error.path());
    let inner = error.into_inner();
    let (field, message, key_in_text) = match named_key(inner.message()) {
        Some((key, rest)) => {
            let unknown = rest.starts_with("unknown");
            (join(&field, &key), rest, unknown)
        }
        None => {
            if field == MODEL_PATH
                && let Some((key, message)) = isolate_model_key(text)
            {
                return Err(parse_error(join(MODEL_PATH, &key), None, message));
            }
            (field, inner.message().to_owned(), true)
        }
    };
    let line = if key_in_text { line_of(text, &inner) } else { None };
    Err(parse_error(field, line, message))
}

/// The dotted path of the attacker model's table.
const MODEL_PATH: &str = "attackers.model";

/// `path.key`, or `key` at the root, or `path` itself when it already ends with `key` (serde's
/// path includes an unknown key, not a missing one).
fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else if path == key || path.ends_with(&format!(".{key}")) {
        path.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

/// `a.b[3].c` from serde's path; the root is the empty string.
fn dotted(path: &serde_path_to_error::Path) -> String {
    let mut out = String::new();
    for segment in path {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            Segment::Map { key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    out
}

/// serde's message names the key of a missing field and of an unknown key: `(key, message without the key)`.
fn named_key(message: &str) -> Option<(String, String)> {
    for (prefix, what) in
        [("missing field `", "missing (a required field)"), ("unknown field `", "unknown key")]
    {
        if let Some(rest) = message.strip_prefix(prefix) {
            let (key, tail) = rest.split_once('`')?;
            let tail = tail.trim_start_matches([',', ' ']);
            let message = if tail.is_empty() { what.to_owned() } else { format!("{what}; {tail}") };
            return Some((key.to_owned(), message));
        }
    }
    None
}

/// The key of `[attackers.model]` that the model cannot read, and why: `kind` alone first, then
/// `kind` with each other key alone. `None` when every key reads alone (or there is no table).
fn isolate_model_key(text: &str) -> Option<(String, String)> {
    let document: toml::Table = toml::from_str(text).ok()?;
    let model = document.get("attackers")?.get("model")?.as_table()?;
    let read = |table: toml::Table| toml::Value::Table(table).try_into::<AttackerModel>().err();
    let mut base = toml::Table::new();
    if let Some(kind) = model.get("kind") {
        base.insert("kind".to_owned(), kind.clone());
    }
    if let Some(e) = read(base.clone()) {
        let message = e.message().to_owned();
        return Some(("kind".to_owned(), named_key(&message).map_or(message, |(_, m)| m)));
    }
    model.iter().filter(|(k, _)| k.as_str() != "kind").find_map(|(k, v)| {
        let mut one = base.clone();
        one.insert(k.clone(), v.clone());
        read(one).map(|e| {
            let message = e.message().to_owned();
            let message = named_key(&message).map_or(message, |(_, m)| m);
            (k.clone(), message)
        })
    })
}

/// The 1-based line where `e`'s span starts.
fn line_of(text: &str, e: &toml::de::Error) -> Option<usize> {
    let start = e.span()?.start.min(text.len());
    Some(text.as_bytes()[..start].iter().filter(|&&b| b == b'\n').count() + 1)
}

/// Newlines (and runs of whitespace) folded into single spaces.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
