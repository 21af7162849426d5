//! Checked parameters: the one error type for a value outside its allowed range.

use std::fmt;

/// A parameter outside its allowed range. `Display` names the field, the value and the range,
/// e.g. `max_accel_mps2 = -1: must be > 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The parameter's name as the user writes it (scenario field or argument).
    pub field: String,
    /// The rejected value, as text.
    pub value: String,
    /// What would have been accepted, e.g. `> 0` or `in (0, 1)`.
    pub allowed: String,
}

impl ParamError {
    /// A new error for `field` holding `value`, which must satisfy `allowed`.
    pub fn new(field: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Self { field: field.into(), value: value.to_string(), allowed: allowed.into() }
    }

    /// The same error with its field renamed, e.g. to prefix the scenario section
    /// (`defenders.max_accel_mps2`).
    #[must_use]
    pub fn within(mut self, section: &str) -> Self {
        self.field = format!("{section}.{}", self.field);
        self
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: must be {}", self.field, self.value, self.allowed)
    }
}

impl std::error::Error for ParamError {}

/// `Ok(value)` when `value` is finite and `> 0`, else an error naming `field`.
pub fn positive(field: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "finite and > 0"))
    }
}

/// `Ok(value)` when `value` is finite and `>= 0`, else an error naming `field`.
pub fn non_negative(field: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, "finite and >= 0"))
    }
}

/// `Ok(value)` when `value` is finite and in the open interval `(lo, hi)`, else an error naming `field`.
pub fn in_open_interval(field: &str, value: f64, lo: f64, hi: f64) -> Result<f64, ParamError> {
    if value.is_finite() && value > lo && value < hi {
        Ok(value)
    } else {
        Err(ParamError::new(field, value, format!("in ({lo}, {hi})")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_field_and_range() {
        let e = positive("max_accel_mps2", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "max_accel_mps2 = -1: must be finite and > 0");
        assert!(positive("x", f64::NAN).is_err());
        assert_eq!(in_open_interval("alpha", 0.5, 0.0, 1.0), Ok(0.5));
        assert!(in_open_interval("alpha", 1.0, 0.0, 1.0).is_err());
        assert_eq!(non_negative("b", 0.0), Ok(0.0));
        assert_eq!(e.within("defenders").field, "defenders.max_accel_mps2");
    }
}
