//! Typed reads of a run file's JSON fields that name the file and the full dotted path on failure
//! (`net.json: [3].t_from: expected a number`), so a hand-edited or truncated run folder is bad
//! input with a one-line error, never a panic.

use crate::InputError;
use serde_json::Value;

/// A JSON value with the file it came from and its dotted path in that file.
#[derive(Debug, Clone)]
pub struct Field<'a> {
    /// The file's name (`summary.json`).
    pub file: &'a str,
    /// The value.
    pub value: &'a Value,
    path: String,
}

impl<'a> Field<'a> {
    /// The document root of `file`.
    pub fn root(file: &'a str, value: &'a Value) -> Self {
        Self { file, value, path: String::new() }
    }

    /// The dotted path of this value (`teams[0].phase_times`).
    pub fn path(&self) -> &str {
        if self.path.is_empty() { "(root)" } else { &self.path }
    }

    /// An input error about this value.
    pub fn error(&self, what: &str) -> InputError {
        InputError(format!("{}: {}: {what}", self.file, self.path()))
    }

    /// The member `key` (present or not) as a field `self.key`.
    fn member(&self, key: &str, value: &'a Value) -> Field<'a> {
        let path = if self.path.is_empty() { key.to_owned() } else { format!("{}.{key}", self.path) };
        Field { file: self.file, value, path }
    }

    /// The object member `key`, or `None` when absent or `null`.
    fn get(&self, key: &str) -> Option<&'a Value> {
        self.value.get(key).filter(|v| !v.is_null())
    }

    /// This value as a finite number.
    pub fn f64(&self) -> Result<f64, InputError> {
        self.value.as_f64().filter(|x| x.is_finite()).ok_or_else(|| self.error("expected a finite number"))
    }

    /// This value as a non-negative integer index.
    pub fn usize(&self) -> Result<usize, InputError> {
        self.value
            .as_u64()
            .and_then(|x| usize::try_from(x).ok())
            .ok_or_else(|| self.error("expected a non-negative integer"))
    }

    /// This value as a string.
    pub fn str(&self) -> Result<&'a str, InputError> {
        self.value.as_str().ok_or_else(|| self.error("expected a string"))
    }

    /// This value as an array.
    pub fn array(&self) -> Result<&'a [Value], InputError> {
        self.value.as_array().map(Vec::as_slice).ok_or_else(|| self.error("expected an array"))
    }
}

/// Reads the member `key` of `field` with `read`, naming `file: path.key` on failure; a missing
/// member is an error.
pub fn required<'a, T>(
    field: &Field<'a>,
    key: &str,
    read: impl FnOnce(&Field<'a>) -> Result<T, InputError>,
) -> Result<T, InputError> {
    match field.get(key) {
        Some(value) => read(&field.member(key, value)),
        None => Err(field.member(key, field.value).error("missing")),
    }
}

/// Like [`required`], but a missing (or `null`) member gives `None`.
pub fn optional<'a, T>(
    field: &Field<'a>,
    key: &str,
    read: impl FnOnce(&Field<'a>) -> Result<T, InputError>,
) -> Result<Option<T>, InputError> {
    field.get(key).map(|value| read(&field.member(key, value))).transpose()
}

/// Reads every element of the array `field` with `read`.
pub fn each<'a, T>(
    field: &Field<'a>,
    mut read: impl FnMut(&Field<'a>) -> Result<T, InputError>,
) -> Result<Vec<T>, InputError> {
    field
        .array()?
        .iter()
        .enumerate()
        .map(|(i, value)| read(&Field { file: field.file, value, path: format!("{}[{i}]", field.path) }))
        .collect()
}

/// Reads a fixed-length array of indices (`[j, k]`, `[j, k, l]`).
pub fn indices<const N: usize>(field: &Field<'_>) -> Result<[usize; N], InputError> {
    let v = each(field, Field::usize)?;
    <[usize; N]>::try_from(v).map_err(|_| field.error(&format!("expected {N} indices")))
}

/// Reads a point `[x, y, z]` [m].
pub fn point(field: &Field<'_>) -> Result<[f64; 3], InputError> {
    let v = each(field, Field::f64)?;
    <[f64; 3]>::try_from(v).map_err(|_| field.error("expected [x, y, z]"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn errors_name_the_file_and_the_full_dotted_path() {
        let v = json!({"teams": [{"phase_times": {"seeking": "soon"}}]});
        let root = Field::root("summary.json", &v);
        let e = required(&root, "teams", |teams| {
            each(teams, |team| required(team, "phase_times", |p| required(p, "seeking", Field::f64)))
        })
        .unwrap_err();
        assert_eq!(e.0, "summary.json: teams[0].phase_times.seeking: expected a finite number");
        let e = required(&root, "outcome", Field::str).unwrap_err();
        assert_eq!(e.0, "summary.json: outcome: missing");
        assert_eq!(optional(&root, "outcome", Field::str).unwrap(), None);
    }

    #[test]
    fn index_arrays_have_their_length_checked() {
        let v = json!([[1, 2], [3]]);
        let root = Field::root("net.json", &v);
        let e = each(&root, indices::<2>).unwrap_err();
        assert_eq!(e.0, "net.json: [1]: expected 2 indices");
    }
}
