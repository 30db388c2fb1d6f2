//! Reading and checking RON configuration files.
//!
//! Every configuration struct derives `Default` and `#[serde(default)]`, so a file may give
//! only the fields it changes, and has a `validate()` that reports an out-of-range value as
//! a [`RangeError`] naming the field and its allowed range. [`load`] adds the file's path and
//! the line where the field is set, so every error names file, line and field.

use std::path::Path;

use serde::de::DeserializeOwned;

/// A value outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field `{field}` = {value} is out of range: must be {allowed}")]
pub struct RangeError {
    /// Dotted path of the field, e.g. `learning.alpha`.
    pub field: String,
    /// The offending value, as written by `Debug`.
    pub value: String,
    /// The allowed range, in words, e.g. `in (0, 1]`.
    pub allowed: String,
}

impl RangeError {
    /// A new error for `field` holding `value`, which must be `allowed`.
    pub fn new(field: impl Into<String>, value: impl std::fmt::Debug, allowed: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: format!("{value:?}"),
            allowed: allowed.into(),
        }
    }

    /// The same error with `prefix.` put before the field name (for nested structs).
    pub fn within(mut self, prefix: &str) -> Self {
        self.field = format!("{prefix}.{}", self.field);
        self
    }
}

/// Fails with a [`RangeError`] unless `ok`.
pub fn require(ok: bool, field: &str, value: impl std::fmt::Debug, allowed: &str) -> Result<(), RangeError> {
    if ok {
        Ok(())
    } else {
        Err(RangeError::new(field, value, allowed))
    }
}

/// Fails unless `value` is finite and lies in `[lo, hi]`.
pub fn in_closed(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), RangeError> {
    require(
        value.is_finite() && lo <= value && value <= hi,
        field,
        value,
        &format!("finite, in [{lo}, {hi}]"),
    )
}

/// Fails unless `value` is finite and lies in `(lo, hi]`.
pub fn in_open_closed(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), RangeError> {
    require(
        value.is_finite() && lo < value && value <= hi,
        field,
        value,
        &format!("finite, in ({lo}, {hi}]"),
    )
}

/// Fails unless `value` is finite and lies in `[lo, hi)`.
pub fn in_closed_open(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), RangeError> {
    require(
        value.is_finite() && lo <= value && value < hi,
        field,
        value,
        &format!("finite, in [{lo}, {hi})"),
    )
}

/// Fails unless `value` is finite and lies in `(lo, hi)`.
pub fn in_open(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), RangeError> {
    require(
        value.is_finite() && lo < value && value < hi,
        field,
        value,
        &format!("finite, in ({lo}, {hi})"),
    )
}

/// Fails unless `value` is finite and `> 0`.
pub fn positive(field: &str, value: f64) -> Result<(), RangeError> {
    require(value.is_finite() && value > 0.0, field, value, "finite and > 0")
}

/// Fails unless `value` is finite and `>= 0`.
pub fn non_negative(field: &str, value: f64) -> Result<(), RangeError> {
    require(value.is_finite() && value >= 0.0, field, value, "finite and >= 0")
}

/// Fails unless `value >= min`.
pub fn at_least(field: &str, value: usize, min: usize) -> Result<(), RangeError> {
    require(value >= min, field, value, &format!(">= {min}"))
}

/// A configuration that can check its own ranges.
pub trait Validate {
    /// `Ok` when every field is in range; otherwise the first field that is not.
    fn validate(&self) -> Result<(), RangeError>;
}

/// A configuration file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config: {0}")]
    Io(#[from] crate::io::IoError),
    /// The file is not valid RON for this configuration.
    #[error("{path}:{line}:{column}: malformed config: {message}")]
    Parse {
        /// The file.
        path: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// What the parser found wrong.
        message: String,
    },
    /// The file parsed, but a value is out of range.
    #[error("{path}:{line}: {error}")]
    Range {
        /// The file (or `<built-in>` for an embedded config).
        path: String,
        /// 1-based line where the field is set, or 0 when the file leaves it at its default.
        line: usize,
        /// The field and its allowed range.
        error: RangeError,
    },
}

/// The parser's message, in plainer words where RON's is misleading: a fraction where a
/// whole number is expected stops the integer parser at the `.`, which RON reports as a
/// missing comma.
fn explain(text: &str, line: usize, column: usize, message: String) -> String {
    let chars: Vec<char> = text.lines().nth(line.saturating_sub(1)).unwrap_or("").chars().collect();
    let i = column.saturating_sub(1);
    let digit = |j: usize| chars.get(j).is_some_and(|c| c.is_ascii_digit());
    if chars.get(i) == Some(&'.') && i > 0 && digit(i - 1) && digit(i + 1) {
        let start = (0..i).rev().take_while(|&j| digit(j)).last().unwrap_or(i);
        let end = (i + 1..chars.len()).take_while(|&j| digit(j)).last().unwrap_or(i);
        let number: String = chars[start..=end].iter().collect();
        format!("a whole number is expected here, found the fraction {number}")
    } else {
        message
    }
}

fn parse_error(path: &str, text: &str, e: ron::error::SpannedError) -> ConfigError {
    let (line, column) = (e.position.line, e.position.col);
    ConfigError::Parse {
        path: path.to_owned(),
        line,
        column,
        message: explain(text, line, column, e.code.to_string()),
    }
}

/// Parses `text` (from `path`, used in messages) as a `T` and validates it.
pub fn parse<T: DeserializeOwned + Validate>(path: &str, text: &str) -> Result<T, ConfigError> {
    let value: T = ron::from_str(text).map_err(|e| parse_error(path, text, e))?;
    value.validate().map_err(|error| ConfigError::Range {
        path: path.to_owned(),
        line: line_of_field(text, &error.field),
        error,
    })?;
    Ok(value)
}

/// Reads, parses and validates the RON file at `path`.
pub fn load<T: DeserializeOwned + Validate>(path: &Path) -> Result<T, ConfigError> {
    let text = crate::io::read_text(path)?;
    parse(&path.display().to_string(), &text)
}

/// Parses `text` (from `path`) merged onto the preset `preset` ([`crate::ronmerge`]): every
/// field the text leaves out, at any depth, keeps the preset's value. Syntax errors and
/// unknown fields are found in `text` itself, so their positions are the file's; a range
/// error names the line of the file that sets the field (0 if the preset's value is out of
/// range together with one the file sets).
pub fn parse_onto<T: DeserializeOwned + Validate>(path: &str, text: &str, preset: &str) -> Result<T, ConfigError> {
    // The file alone: its own syntax, field names and types.
    let _: T = ron::from_str(text).map_err(|e| parse_error(path, text, e))?;
    let merged = crate::ronmerge::merge(preset, text).map_err(|e| ConfigError::Parse {
        path: path.to_owned(),
        line: 0,
        column: 0,
        message: e.to_string(),
    })?;
    let value: T = ron::from_str(&merged).map_err(|e| ConfigError::Parse {
        path: path.to_owned(),
        line: 0,
        column: 0,
        message: format!("merged onto the preset: {}", e.code),
    })?;
    value.validate().map_err(|error| ConfigError::Range {
        path: path.to_owned(),
        line: line_of_field(text, &error.field),
        error,
    })?;
    Ok(value)
}

/// Reads the RON file at `path` and merges it onto `preset` ([`parse_onto`]).
pub fn load_onto<T: DeserializeOwned + Validate>(path: &Path, preset: &str) -> Result<T, ConfigError> {
    let text = crate::io::read_text(path)?;
    parse_onto(&path.display().to_string(), &text, preset)
}

/// The 1-based line where the last component of the dotted `field` is set (`name:`), or 0.
///
/// A heuristic, good enough for messages: it takes the first line whose code (before any
/// `//`) has the field name followed by a colon.
pub fn line_of_field(text: &str, field: &str) -> usize {
    let leaf = field.rsplit('.').next().unwrap_or(field);
    let leaf = leaf.split('[').next().unwrap_or(leaf);
    for (i, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(pos) = rest.find(leaf) {
            let before_ok = rest[..pos]
                .chars()
                .next_back()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
            let after = rest[pos + leaf.len()..].trim_start();
            if before_ok && after.starts_with(':') {
                return i + 1;
            }
            rest = &rest[pos + leaf.len()..];
        }
    }
    0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_line_of_a_nested_field() {
        // CFG.R7
        let text = "(\n  learning: (\n    alpha: 2.0, // too big\n  ),\n)";
        assert_eq!(line_of_field(text, "learning.alpha"), 3);
        assert_eq!(line_of_field(text, "learning.gamma"), 0);
        // `salpha:` is another field, not `alpha`.
        assert_eq!(line_of_field("(salpha: 1,\n alpha: 2)", "alpha"), 2);
    }

    #[test]
    fn ranges_reject_nan() {
        assert!(in_closed("x", f64::NAN, 0.0, 1.0).is_err());
        assert!(positive("x", f64::INFINITY).is_err());
        assert!(in_open_closed("x", 1.0, 0.0, 1.0).is_ok());
        assert!(in_open_closed("x", 0.0, 0.0, 1.0).is_err());
    }
}
