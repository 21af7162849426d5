//! Random mutations of every bundled scenario (deletions, type swaps, extreme numbers, NaN as a
//! string, huge arrays, unknown keys): reading and validating one never panics, and either
//! succeeds or gives one line that names the file and a full dotted path that exists in the
//! mutated document (or in the original with its defaults filled in: a deleted or defaulted
//! field). A few hundred also go through the built binary: exit 0, or one stderr line and exit 2.

// Test helpers (outside `#[test]` functions) may unwrap too.
#![allow(clippy::unwrap_used)]

mod common;

use common::{stringnet, temp_dir};
use proptest::prelude::*;
use proptest::sample::Index;
use std::sync::OnceLock;
use stringnet_sim::scenario::{BUNDLED, Scenario, ScenarioError};
use toml::{Table, Value};

/// One step into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Item(usize),
}

/// Every value's path in `value` (depth first, the root excluded).
fn paths(value: &Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match value {
        Value::Table(t) => {
            for (k, v) in t {
                prefix.push(Step::Key(k.clone()));
                out.push(prefix.clone());
                paths(v, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                prefix.push(Step::Item(i));
                out.push(prefix.clone());
                paths(v, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(value: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(value, |v, step| match step {
        Step::Key(k) => v.as_table_mut()?.get_mut(k),
        Step::Item(i) => v.as_array_mut()?.get_mut(*i),
    })
}

/// What a mutation does at a path.
#[derive(Debug, Clone, Copy)]
enum Op {
    Delete,
    Replace(Replacement),
    HugeArray,
    UnknownKey,
}

/// The value a path is replaced with: another type or an extreme number.
#[derive(Debug, Clone, Copy)]
enum Replacement {
    Text,
    NanText,
    Integer,
    Bool,
    EmptyArray,
    SmallTable,
    Zero,
    MinusOne,
    Huge,
    MinusHuge,
    Tiny,
    Nan,
    Infinity,
    MaxInteger,
}

impl Replacement {
    const ALL: [Replacement; 14] = [
        Self::Text,
        Self::NanText,
        Self::Integer,
        Self::Bool,
        Self::EmptyArray,
        Self::SmallTable,
        Self::Zero,
        Self::MinusOne,
        Self::Huge,
        Self::MinusHuge,
        Self::Tiny,
        Self::Nan,
        Self::Infinity,
        Self::MaxInteger,
    ];

    fn value(self) -> Value {
        match self {
            Self::Text => Value::String("fast".into()),
            Self::NanText => Value::String("NaN".into()),
            Self::Integer => Value::Integer(7),
            Self::Bool => Value::Boolean(true),
            Self::EmptyArray => Value::Array(Vec::new()),
            Self::SmallTable => Value::Table(Table::from_iter([("a".to_owned(), Value::Integer(1))])),
            Self::Zero => Value::Float(0.0),
            Self::MinusOne => Value::Float(-1.0),
            Self::Huge => Value::Float(1e308),
            Self::MinusHuge => Value::Float(-1e308),
            Self::Tiny => Value::Float(1e-308),
            Self::Nan => Value::Float(f64::NAN),
            Self::Infinity => Value::Float(f64::INFINITY),
            Self::MaxInteger => Value::Integer(i64::MAX),
        }
    }
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => Just(Op::Delete),
        5 => (0..Replacement::ALL.len()).prop_map(|i| Op::Replace(Replacement::ALL[i])),
        1 => Just(Op::HugeArray),
        1 => Just(Op::UnknownKey),
    ]
}

/// Applies `op` at `path` (a path of the document); returns the keys of the path it changed
/// (array indices left out), `None` when it does not apply.
fn apply(doc: &mut Value, path: &[Step], op: Op) -> Option<Vec<String>> {
    let (last, parent_path) = path.split_last()?;
    let keys = |path: &[Step]| -> Vec<String> {
        path.iter().filter_map(|s| if let Step::Key(k) = s { Some(k.clone()) } else { None }).collect()
    };
    let unknown = "zz_unknown".to_owned();
    let applied = match op {
        Op::Delete => match (get_mut(doc, parent_path)?, last) {
            (Value::Table(t), Step::Key(k)) => t.remove(k).is_some(),
            (Value::Array(a), Step::Item(i)) if *i < a.len() => {
                a.remove(*i);
                true
            }
            _ => false,
        },
        Op::Replace(r) => get_mut(doc, path).map(|v| *v = r.value()).is_some(),
        Op::HugeArray => get_mut(doc, path).map(|v| *v = Value::Array(vec![v.clone(); 3000])).is_some(),
        Op::UnknownKey => {
            return match get_mut(doc, path)? {
                Value::Table(t) => t.insert(unknown.clone(), Value::Integer(1)).is_none().then(|| {
                    let mut k = keys(path);
                    k.push(unknown);
                    k
                }),
                _ => match get_mut(doc, parent_path)? {
                    Value::Table(t) => t.insert(unknown.clone(), Value::Float(2.5)).is_none().then(|| {
                        let mut k = keys(parent_path);
                        k.push(unknown);
                        k
                    }),
                    _ => None,
                },
            };
        }
    };
    applied.then(|| keys(path))
}

/// Whether the keys of `dotted` (array indices left out) and `changed` lie on one branch of
/// the document: one is a prefix of the other.
fn on_the_branch_of(dotted: &str, changed: &[String]) -> bool {
    let named: Vec<&str> = dotted.split('.').map(|p| p.split('[').next().unwrap_or(p)).collect();
    named.iter().zip(changed).all(|(a, b)| *a == b.as_str())
}

/// Whether the dotted path `a.b[3][1].c` names a value of `value`.
fn resolves(value: &Value, dotted: &str) -> bool {
    let mut v = value;
    for part in dotted.split('.') {
        let (key, indices) = part.split_once('[').map_or((part, ""), |(k, rest)| (k, rest));
        let Some(next) = v.as_table().and_then(|t| t.get(key)) else { return false };
        v = next;
        for index in indices.split('[').filter(|s| !s.is_empty()) {
            let Some(i) = index.strip_suffix(']').and_then(|i| i.parse::<usize>().ok()) else { return false };
            let Some(next) = v.as_array().and_then(|a| a.get(i)) else { return false };
            v = next;
        }
    }
    true
}

/// A bundled scenario: its document and its resolved configuration (defaults filled in).
struct Original {
    doc: Value,
    resolved: Value,
}

fn originals() -> &'static [Original] {
    static ORIGINALS: OnceLock<Vec<Original>> = OnceLock::new();
    ORIGINALS.get_or_init(|| {
        BUNDLED
            .iter()
            .map(|(name, text)| {
                let doc = Value::Table(toml::from_str::<Table>(text).unwrap());
                let resolved = Value::try_from(Scenario::from_toml(name, text).unwrap().config).unwrap();
                Original { doc, resolved }
            })
            .collect()
    })
}

/// A mutated document.
struct Mutated {
    /// As TOML text.
    text: String,
    /// As a document.
    doc: Value,
    /// The keys of each path a mutation changed.
    changed: Vec<Vec<String>>,
}

/// `original` with `mutations` applied in turn; `None` when none applies.
fn mutate(original: &Original, mutations: &[(Index, Op)]) -> Option<Mutated> {
    let mut doc = original.doc.clone();
    let mut changed = Vec::new();
    for (index, op) in mutations {
        let mut current = Vec::new();
        paths(&doc, &mut Vec::new(), &mut current);
        if current.is_empty() {
            break;
        }
        changed.extend(apply(&mut doc, &current[index.index(current.len())], *op));
    }
    (!changed.is_empty()).then(|| Mutated { text: toml::to_string(&doc).unwrap(), doc, changed })
}

/// Checks one in-process read: `Ok`, or one line naming the file and an existing path; a schema
/// error (missing, unknown, wrong type) names a path on the branch of a change.
fn check_in_process(original: &Original, m: &Mutated) -> Result<(), TestCaseError> {
    let (text, mutated) = (&m.text, &m.doc);
    let Err(e) = Scenario::from_toml("mutated.toml", text) else { return Ok(()) };
    let line = e.to_string();
    prop_assert!(!line.contains('\n'), "not one line: {line}");
    prop_assert!(line.starts_with("mutated.toml: "), "{line}");
    let field = e.field();
    prop_assert!(field.is_some(), "no field named: {line}");
    let field = field.unwrap_or_default();
    prop_assert!(line.contains(field), "{line} does not show {field}");
    prop_assert!(
        resolves(mutated, field) || resolves(&original.doc, field) || resolves(&original.resolved, field),
        "{field} is neither in the mutated document nor in the original: {line}\n{text}"
    );
    if matches!(e, ScenarioError::Parse { .. }) {
        prop_assert!(
            m.changed.iter().any(|c| on_the_branch_of(field, c)),
            "{field} is not on the branch of a change {:?}: {line}",
            m.changed
        );
    }
    Ok(())
}

fn mutations() -> impl Strategy<Value = (usize, Vec<(Index, Op)>)> {
    (0..BUNDLED.len(), proptest::collection::vec((any::<Index>(), op()), 1..=3))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2400, failure_persistence: None, ..ProptestConfig::default() })]

    /// Parse and validate in-process: never a panic; `Ok` or a one-line error naming the file
    /// and a field of the document.
    #[test]
    fn mutated_scenarios_validate_or_name_an_existing_field((k, muts) in mutations()) {
        let original = &originals()[k];
        let mutated = mutate(original, &muts);
        prop_assume!(mutated.is_some(), "no mutation applied");
        check_in_process(original, &mutated.unwrap())?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    /// Through the built binary (`dominance`, which reads and validates the scenario and then
    /// computes from it): exit 0, or exit 2 with one stderr line naming the file; never a panic.
    #[test]
    fn mutated_scenarios_through_the_binary_exit_0_or_2((k, muts) in mutations()) {
        let mutated = mutate(&originals()[k], &muts);
        prop_assume!(mutated.is_some(), "no mutation applied");
        let text = mutated.unwrap().text;
        let dir = temp_dir("mutation");
        let path = dir.join("mutated.toml");
        std::fs::write(&path, &text).unwrap();
        let out = stringnet(&["dominance", path.to_str().unwrap(), "--directions", "1", "--json"]);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        std::fs::remove_dir_all(&dir).unwrap();
        prop_assert!(!err.contains("panicked"), "{err}\n{text}");
        match out.status.code() {
            Some(0) => {}
            Some(2) => {
                prop_assert_eq!(err.trim_end().lines().count(), 1, "not one line: {}", err);
                prop_assert!(err.contains("mutated.toml: "), "does not name the file: {}", err);
            }
            code => prop_assert!(false, "exit {:?}: {}\n{}", code, err, text),
        }
    }
}
