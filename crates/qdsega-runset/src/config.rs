//! Reading RON configuration files.
//!
//! A config file may give only the fields it changes: [`parse_onto`] merges it onto the
//! built-in preset field by field ([`crate::ronmerge`]), and [`load`] adds the file's path
//! and the line where a field is set to a range error, so every error names file, line and
//! field.

use std::ops::Range;
use std::path::Path;

use qdsega::config::{clip, require, RangeError, Validate};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// A configuration file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config: {0}")]
    Io(#[from] qdsega::io::IoError),
    /// The file is not valid RON for this configuration.
    #[error("{}: malformed config: {message}", place(path, *line, *column))]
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

/// `path:line:column`, without the parts that are unknown (0).
fn place(path: &str, line: usize, column: usize) -> String {
    match (line, column) {
        (0, _) => path.to_owned(),
        (l, 0) => format!("{path}:{l}"),
        (l, c) => format!("{path}:{l}:{c}"),
    }
}

/// The number that ends just before character `end` of `chars` (or starts there).
fn number_near(chars: &[char], end: usize) -> String {
    let num = |c: &char| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+' | '_');
    let end = end.min(chars.len());
    let start = (0..end).rev().take_while(|&j| num(&chars[j])).last().unwrap_or(end);
    let stop = (end..chars.len())
        .take_while(|&j| num(&chars[j]))
        .last()
        .map_or(end, |j| j + 1);
    chars[start..stop].iter().collect()
}

/// The value that starts at character `at` of `chars` (a token, or a quoted string), short
/// and quoted.
fn token_at(chars: &[char], at: usize) -> String {
    let rest = &chars[at.min(chars.len())..];
    let len = match rest.first() {
        Some('"') => rest
            .iter()
            .skip(1)
            .position(|&c| c == '"')
            .map_or(rest.len(), |p| p + 2),
        _ => rest
            .iter()
            .position(|c| c.is_whitespace() || matches!(c, ',' | ')' | ']' | '}'))
            .unwrap_or(rest.len()),
    };
    let t: String = rest[..len.max(1).min(rest.len())].iter().collect();
    if t.trim().is_empty() {
        return "the end of the line".to_owned();
    }
    format!("`{}`", clip(&t, 24))
}

/// Of `names`, the one `found` most likely misspells: one that contains it or that it
/// contains, else the nearest by edit distance (if near at all).
fn nearest<'a>(found: &str, names: &[&'a str]) -> Option<&'a str> {
    fn distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut prev = row[0];
            row[0] = i + 1;
            for (j, &cb) in b.iter().enumerate() {
                let cur = row[j + 1];
                row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
                prev = cur;
            }
        }
        row[b.len()]
    }
    let (f, n) = (found.to_lowercase(), found.chars().count());
    names
        .iter()
        .map(|&c| {
            let contains = !f.is_empty() && (c.contains(f.as_str()) || f.contains(c));
            (!contains, distance(&f, c), c)
        })
        .filter(|&(far, d, _)| !far || d <= (n / 2).max(2))
        .min()
        .map(|(_, _, c)| c)
}

/// `names` as `a, b, c and N more`.
fn some_of(names: &[&str]) -> String {
    let shown: Vec<&str> = names.iter().take(3).copied().collect();
    match names.len() {
        n if n > 3 => format!("{} and {} more", shown.join(", "), n - 3),
        _ => shown.join(", "),
    }
}

/// The parser's error at `line` and `column` of `text`, in words that say which field, what
/// is wrong and what to write instead. The field comes from the error's position in the
/// text ([`crate::ronfields::field_at`]).
fn explain(text: &str, line: usize, column: usize, code: &ron::Error) -> String {
    use ron::Error as E;
    let at = crate::ronfields::field_at(text, line, column);
    let chars: Vec<char> = text.lines().nth(line.saturating_sub(1)).unwrap_or("").chars().collect();
    let i = column.saturating_sub(1);
    let place = match (&at.field(), at.in_field()) {
        (Some(f), true) => format!("field `{f}`: "),
        (Some(b), false) => format!("in `{b}`: "),
        (None, _) => String::new(),
    };
    let digit = |j: usize| chars.get(j).is_some_and(|c| c.is_ascii_digit());
    if chars.get(i) == Some(&'.') && i > 0 && digit(i - 1) && digit(i + 1) {
        // A fraction where a whole number is expected stops the integer parser at the `.`,
        // which RON reports as a missing comma.
        return format!(
            "{place}a whole number is expected here, found the fraction {}",
            number_near(&chars, i)
        );
    }
    match code {
        E::IntegerOutOfBounds => format!(
            "{place}{} is not a whole number this field can hold (negative, or too large); give one in its range",
            clip(&number_near(&chars, i), 30)
        ),
        E::ExpectedInteger => format!(
            "{place}expected an integer (a whole number, e.g. 20), found {}",
            token_at(&chars, i)
        ),
        E::ExpectedFloat => format!("{place}expected a number (e.g. 0.5), found {}", token_at(&chars, i)),
        E::ExpectedBoolean => format!("{place}expected true or false, found {}", token_at(&chars, i)),
        E::ExpectedString => format!(
            "{place}expected a string in double quotes, found {}",
            token_at(&chars, i)
        ),
        E::NoSuchStructField { expected, found, .. } => {
            let block = at
                .block()
                .map_or("at the top level".to_owned(), |b| format!("in `{b}`"));
            let hint = nearest(found, expected).map_or(String::new(), |n| format!(": did you mean `{n}`?"));
            format!(
                "unknown field `{}` {block}{hint} (its fields: {}; the built-in config shows them all)",
                clip(found, 40),
                some_of(expected)
            )
        }
        E::NoSuchEnumVariant { expected, found, .. } => {
            let hint = nearest(found, expected).map_or(String::new(), |n| format!("did you mean `{n}`? "));
            format!(
                "{place}unknown variant `{}`; {hint}(one of: {})",
                clip(found, 40),
                some_of(expected)
            )
        }
        E::MissingStructField { field, .. } => {
            let block = at.field().map_or(String::new(), |b| format!("{b}."));
            format!("field `{block}{field}` is missing: give it a value")
        }
        E::DuplicateStructField { field, .. } => {
            let block = at.block().map_or(String::new(), |b| format!("{b}."));
            format!("field `{block}{field}` is given twice: keep one")
        }
        E::ExpectedComma => format!(
            "{place}expected `,` or a closing bracket here, found {}",
            token_at(&chars, i)
        ),
        other => format!("{place}{other}"),
    }
}

/// `text` without a leading byte-order mark (which some editors write; RON would stop at it).
fn without_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

fn parse_error(path: &str, text: &str, e: ron::error::SpannedError) -> ConfigError {
    let (line, column) = (e.position.line, e.position.col);
    ConfigError::Parse {
        path: path.to_owned(),
        line,
        column,
        message: clip(&explain(text, line, column, &e.code), 200),
    }
}

/// The 1-based line and column (in characters) of byte `at` of `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Parses `text` (from `path`, used in messages) as a `T` and validates it.
pub fn parse<T: DeserializeOwned + Validate>(path: &str, text: &str) -> Result<T, ConfigError> {
    let text = without_bom(text);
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
    let text = qdsega::io::read_text(path)?;
    parse(&path.display().to_string(), &text)
}

/// Parses `text` (from `path`) merged onto the preset `preset` ([`crate::ronmerge`]): every
/// field the text leaves out, at any depth, keeps the preset's value. Syntax errors and
/// unknown fields are found in `text` itself, so their positions are the file's; a range
/// error names the line of the file that sets the field (0 if the preset's value is out of
/// range together with one the file sets).
pub fn parse_onto<T: DeserializeOwned + Validate>(path: &str, text: &str, preset: &str) -> Result<T, ConfigError> {
    let text = without_bom(text);
    // The file alone: its own syntax, field names and types.
    let _: T = ron::from_str(text).map_err(|e| parse_error(path, text, e))?;
    let merged = crate::ronmerge::merge(preset, text).map_err(|e| {
        // Where in the file (the preset is ours and merges).
        let (line, column) = if e.over { line_column(text, e.at) } else { (0, 0) };
        let place = crate::ronfields::field_at(text, line, column)
            .field()
            .map_or(String::new(), |f| format!("in `{f}`: "));
        ConfigError::Parse {
            path: path.to_owned(),
            line,
            column,
            message: clip(&format!("{place}cannot merge it onto the preset: {}", e.what), 200),
        }
    })?;
    // Each text alone parsed; a value that does not fit where it lands in the preset is
    // named by its field in the merged text.
    let value: T = ron::from_str(&merged).map_err(|e| {
        let field = crate::ronfields::field_at(&merged, e.position.line, e.position.col).field();
        let line = field.as_deref().map_or(0, |f| line_of_field(text, f));
        let place = field.map_or(String::new(), |f| format!("field `{f}`: "));
        ConfigError::Parse {
            path: path.to_owned(),
            line,
            column: 0,
            message: clip(&format!("{place}merged onto the preset: {}", e.code), 200),
        }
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
    let text = qdsega::io::read_text(path)?;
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

/// Seeds run in parallel for the rates.
#[derive(Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SeedRange {
    /// First seed.
    pub first: u64,
    /// Number of seeds, ≥ 1.
    pub count: usize,
}

impl Default for SeedRange {
    fn default() -> Self {
        Self { first: 1, count: 20 }
    }
}

/// In messages: `seeds A..B (N)`, as a config would mean it, not the struct.
impl std::fmt::Debug for SeedRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.first.checked_add(self.count as u64) {
            Some(end) => write!(f, "seeds {}..{} ({} seeds)", self.first, end, self.count),
            None => write!(f, "(first: {}, count: {})", self.first, self.count),
        }
    }
}

/// Most seeds a range may hold (a run set of a million runs is a typo, not a plan).
pub const MAX_SEEDS: usize = 1_000_000;

impl Validate for SeedRange {
    fn validate(&self) -> Result<(), RangeError> {
        require(
            (1..=MAX_SEEDS).contains(&self.count),
            "count",
            self.count,
            &format!("in 1..={MAX_SEEDS} (0 seeds would run nothing)"),
        )?;
        require(
            self.first.checked_add(self.count as u64).is_some(),
            "first",
            self.first,
            &format!(
                "such that first + count ({}) does not overflow a 64-bit seed",
                self.count
            ),
        )
    }
}

impl SeedRange {
    /// The seeds, in order (saturating at the largest seed; [`Validate`] refuses ranges
    /// that would overflow).
    pub fn seeds(&self) -> Vec<u64> {
        (self.first..self.first.saturating_add(self.count as u64)).collect()
    }

    /// The range given on the command line.
    pub fn from_range(r: &Range<u64>) -> Self {
        Self {
            first: r.start,
            count: (r.end - r.start) as usize,
        }
    }
}

/// Parses a seed range `A..B` (B exclusive) or `A..=B`.
pub fn parse_seed_range(text: &str) -> Result<Range<u64>, String> {
    let bad = || format!("`{text}` is not a seed range: write A..B (B exclusive) or A..=B, e.g. 1..21");
    let (a, b, inclusive) = if let Some((a, b)) = text.split_once("..=") {
        (a, b, true)
    } else if let Some((a, b)) = text.split_once("..") {
        (a, b, false)
    } else {
        return Err(bad());
    };
    let num = |t: &str| -> Result<u64, String> {
        t.trim().parse::<u64>().map_err(|e| match e.kind() {
            std::num::IntErrorKind::PosOverflow => {
                format!("`{text}`: {} is larger than the largest seed, {}", t.trim(), u64::MAX)
            }
            _ => bad(),
        })
    };
    let a = num(a)?;
    let mut b = num(b)?;
    if inclusive {
        b = b.checked_add(1).ok_or_else(|| {
            format!(
                "`{text}`: a range that includes {} ends past the largest seed; write A..{} instead",
                u64::MAX,
                u64::MAX
            )
        })?;
    }
    if b <= a {
        return Err(format!("seed range `{text}` is empty"));
    }
    if b - a > MAX_SEEDS as u64 {
        return Err(format!(
            "seed range `{text}` holds {} seeds, more than {MAX_SEEDS}",
            b - a
        ));
    }
    Ok(a..b)
}

/// The canonical RON text of an effective config (what the manifest records and hashes).
pub fn config_text<T: Serialize>(cfg: &T) -> String {
    ron::ser::to_string_pretty(cfg, ron::ser::PrettyConfig::default())
        .unwrap_or_else(|e| format!("unserialisable config: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_ranges() {
        assert_eq!(parse_seed_range("1..21"), Ok(1..21));
        assert_eq!(parse_seed_range("1..=20"), Ok(1..21));
        assert!(parse_seed_range("5..5").is_err());
        assert!(parse_seed_range("x..3").unwrap_err().contains("x..3"));
    }

    #[test]
    fn finds_the_line_of_a_nested_field() {
        // CFG.R7
        let text = "(\n  learning: (\n    alpha: 2.0, // too big\n  ),\n)";
        assert_eq!(line_of_field(text, "learning.alpha"), 3);
        assert_eq!(line_of_field(text, "learning.gamma"), 0);
        // `salpha:` is another field, not `alpha`.
        assert_eq!(line_of_field("(salpha: 1,\n alpha: 2)", "alpha"), 2);
    }
}
