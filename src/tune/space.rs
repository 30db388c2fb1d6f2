//! The search space of a tune, as its RON file states it (`qdsega tune NAME --space FILE`):
//! the parameters (a dotted config field, its kind, why it is open), the base config every
//! trial's values are merged onto, the sampler's seed, the budget, the batch size, the rungs
//! of successive halving and the development seeds (spec/tune.md, TUNE.R1).
//!
//! A parameter's value is drawn as a *coordinate* in the interval the sampler sees
//! ([`Kind::interval`]) and mapped to a config value ([`Kind::value`]): a float range is its
//! own coordinate, a log-float range is drawn in ln, an integer range `low..=high` as
//! `[low, high + 1)` floored, a categorical list as the index `[0, n)` floored. A trial's
//! config is the base with every parameter's value set at its field path
//! ([`qdsega_runset::ronmerge::nest`], merged like a study arm's changes).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::Family;
use qdsega::config::{RangeError, Validate};
use qdsega_runset::config::{self as runset_config, line_of_field, ConfigError, SeedRange};
use qdsega_runset::ronmerge;

/// A search space (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchSpace {
    /// The objective the trials are judged by: one of the family's.
    pub objective: String,
    /// A partial config (RON text) merged onto the family's built-in base: the config every
    /// trial starts from.
    pub base: String,
    /// The sampler's seed.
    pub seed: u64,
    /// How many trials are asked in all (the budget).
    pub trials: usize,
    /// How many trials are asked together, before any of them is told.
    pub batch: usize,
    /// The first trials (by id) are drawn uniformly in their coordinates, not by TPE.
    pub random_trials: usize,
    /// Successive halving: rung `r` runs a trial on the first `rungs[r]` seeds of `seeds`
    /// (strictly increasing).
    pub rungs: Vec<usize>,
    /// The fraction of the trials finished at a rung that go on to the next, as
    /// (numerator, denominator).
    pub keep: (usize, usize),
    /// The seeds the rungs take theirs from: within the family's development seeds.
    pub seeds: SeedRange,
    /// The parameters, in the order of `trials.csv`'s columns.
    pub parameters: Vec<Parameter>,
}

/// One parameter of a space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// The config field it sets, as a dotted path (`qdsega.ga.population`).
    pub name: String,
    /// Its values.
    pub kind: Kind,
    /// Why it is open, in one line.
    pub why: String,
}

/// The values of a parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Kind {
    /// A float in `[low, high)`.
    Float {
        /// Least value.
        low: f64,
        /// Bound, never drawn.
        high: f64,
    },
    /// A float in `[low, high)`, drawn uniformly in its logarithm (`low > 0`).
    LogFloat {
        /// Least value.
        low: f64,
        /// Bound, never drawn.
        high: f64,
    },
    /// An integer in `low..=high`.
    Int {
        /// Least value.
        low: i64,
        /// Largest value.
        high: i64,
    },
    /// One of these RON values (each as its text, e.g. `"Tournament(size: 4)"`).
    Categorical(Vec<String>),
}

/// A float as RON text that reads back as the same float (always with a point or an
/// exponent, so that RON parses it as a float).
pub fn float_text(x: f64) -> String {
    format!("{x:?}")
}

impl Kind {
    /// The interval `[start, end)` of the coordinate the sampler draws.
    pub fn interval(&self) -> (f64, f64) {
        match self {
            Kind::Float { low, high } => (*low, *high),
            Kind::LogFloat { low, high } => (qdsega::math::ln(*low), qdsega::math::ln(*high)),
            Kind::Int { low, high } => (*low as f64, *high as f64 + 1.0),
            Kind::Categorical(choices) => (0.0, choices.len() as f64),
        }
    }

    /// Whether the sampler models the coordinate as a category (a histogram) rather than a
    /// number (a Parzen estimator).
    pub fn categorical(&self) -> bool {
        matches!(self, Kind::Categorical(_))
    }

    /// The config value (RON text) of coordinate `x`.
    pub fn value(&self, x: f64) -> String {
        match self {
            Kind::Float { .. } => float_text(x),
            Kind::LogFloat { low, high } => float_text(qdsega::math::exp(x).clamp(*low, *high)),
            Kind::Int { low, high } => (x.floor() as i64).clamp(*low, *high).to_string(),
            Kind::Categorical(choices) => {
                let i = (x.floor().max(0.0) as usize).min(choices.len().saturating_sub(1));
                choices.get(i).cloned().unwrap_or_default()
            }
        }
    }

    /// The coordinates of the extreme values: the least and the largest the sampler can
    /// draw (every choice of a categorical list).
    fn extremes(&self) -> Vec<f64> {
        let (a, b) = self.interval();
        match self {
            Kind::Categorical(choices) => (0..choices.len()).map(|i| i as f64).collect(),
            Kind::Int { high, .. } => vec![a, *high as f64],
            _ => vec![a, b.next_down()],
        }
    }
}

impl Validate for Kind {
    fn validate(&self) -> Result<(), RangeError> {
        let finite_below = |low: f64, high: f64| {
            qdsega::config::require(
                low.is_finite() && high.is_finite() && low < high,
                "high",
                high,
                &format!("finite and above low ({low})"),
            )
        };
        match self {
            Kind::Float { low, high } => finite_below(*low, *high),
            Kind::LogFloat { low, high } => {
                qdsega::config::require(*low > 0.0, "low", low, "> 0 (it is drawn in its logarithm)")?;
                finite_below(*low, *high)
            }
            Kind::Int { low, high } => qdsega::config::require(low <= high, "high", high, &format!(">= low ({low})")),
            Kind::Categorical(choices) => {
                qdsega::config::require(!choices.is_empty(), "Categorical", choices.len(), "at least one value")
            }
        }
    }
}

impl Validate for SearchSpace {
    fn validate(&self) -> Result<(), RangeError> {
        use qdsega::config::{at_least, require};
        at_least("trials", self.trials, 1)?;
        at_least("batch", self.batch, 1)?;
        self.seeds.validate().map_err(|e| e.within("seeds"))?;
        require(!self.rungs.is_empty(), "rungs", &self.rungs, "at least one rung")?;
        require(
            self.rungs[0] >= 1 && self.rungs.windows(2).all(|w| w[0] < w[1]),
            "rungs",
            &self.rungs,
            "strictly increasing seed counts, the first at least 1",
        )?;
        let last = self.rungs[self.rungs.len() - 1];
        require(
            last <= self.seeds.count,
            "rungs",
            &self.rungs,
            &format!(
                "at most the {} seeds of `seeds` (the last rung's seeds are its first {last})",
                self.seeds.count
            ),
        )?;
        let (p, q) = self.keep;
        require(
            p >= 1 && p < q,
            "keep",
            self.keep,
            "a fraction (numerator, denominator) with 1 <= numerator < denominator",
        )?;
        require(
            !self.parameters.is_empty(),
            "parameters",
            self.parameters.len(),
            "at least one parameter",
        )?;
        for (i, p) in self.parameters.iter().enumerate() {
            let within = |e: RangeError| e.within(&format!("parameters[{i}]"));
            require(
                !p.name.is_empty() && p.name.split('.').all(is_ident),
                "name",
                &p.name,
                "a dotted path of field names",
            )
            .map_err(within)?;
            require(!p.why.trim().is_empty(), "why", &p.why, "a reason, in one line").map_err(within)?;
            p.kind.validate().map_err(|e| within(e.within("kind")))?;
            for q in &self.parameters[..i] {
                let nested = |a: &str, b: &str| a == b || a.starts_with(&format!("{b}."));
                require(
                    !nested(&p.name, &q.name) && !nested(&q.name, &p.name),
                    "name",
                    &p.name,
                    &format!("a field no other parameter sets (`{}` does)", q.name),
                )
                .map_err(within)?;
            }
        }
        Ok(())
    }
}

fn is_ident(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|f| f.is_ascii_alphabetic() || f == '_') && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

/// The 1-based line of parameter `i` of the space file `text` (where its `i + 1`-th `name:`
/// after `parameters:` is, outside comments), or 0.
fn parameter_line(text: &str, i: usize) -> usize {
    let mut seen = 0;
    let mut inside = false;
    for (n, line) in text.lines().enumerate() {
        let mut code = line.split("//").next().unwrap_or("");
        if !inside {
            match code.find("parameters") {
                Some(at) if code[at + "parameters".len()..].trim_start().starts_with(':') => {
                    inside = true;
                    code = &code[at..];
                }
                _ => continue,
            }
        }
        let mut rest = code;
        while let Some(at) = rest.find("name") {
            let before = rest[..at].chars().next_back();
            let after = rest[at + 4..].trim_start();
            if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_')) && after.starts_with(':') {
                if seen == i {
                    return n + 1;
                }
                seen += 1;
            }
            rest = &rest[at + 4..];
        }
    }
    0
}

/// The index `i` of a field `parameters[i]…`.
fn parameter_index(field: &str) -> Option<usize> {
    field.strip_prefix("parameters[")?.split(']').next()?.parse().ok()
}

/// A range error of field `field` at `line` of the space file `path`.
fn at_line(path: &str, line: usize, error: RangeError) -> ConfigError {
    ConfigError::Range {
        path: path.to_owned(),
        line,
        error,
    }
}

/// The base's value of the dotted field `name`: its text, or `None` for an optional field the
/// base's text leaves out.
fn base_value(base: &str, name: &str) -> String {
    ronmerge::field(base, name)
        .ok()
        .flatten()
        .unwrap_or_else(|| "None".to_owned())
}

impl SearchSpace {
    /// The seeds of rung `r`: the first `rungs[r]` of `seeds`.
    pub fn rung_seeds(&self, r: usize) -> std::ops::Range<u64> {
        self.seeds.first..self.seeds.first + self.rungs[r] as u64
    }

    /// The seeds rung `r` adds to rung `r - 1`'s (all of rung 0's): a promoted trial's
    /// earlier runs are the same spec and seed, so they are reused, not run again.
    pub fn new_seeds(&self, r: usize) -> std::ops::Range<u64> {
        let from = if r == 0 { 0 } else { self.rungs[r - 1] };
        self.seeds.first + from as u64..self.seeds.first + self.rungs[r] as u64
    }

    /// The config values (RON text) of the coordinates `point`, one per parameter.
    pub fn values(&self, point: &[f64]) -> Vec<String> {
        self.parameters
            .iter()
            .zip(point)
            .map(|(p, &x)| p.kind.value(x))
            .collect()
    }

    /// The family's base with this space's `base` merged on, as its canonical text.
    pub fn base_text<F: Family>(&self, label: &str) -> Result<String, ConfigError> {
        let cfg: F::Config = runset_config::parse_onto(label, &self.base, F::BASE)?;
        Ok(runset_config::config_text(&cfg))
    }

    /// The config of a trial: `base` (from [`SearchSpace::base_text`]) with `values` set at the
    /// parameters' fields, parsed and validated (`label` names it in errors).
    pub fn trial_config<F: Family>(
        &self,
        base: &str,
        values: &[String],
        label: &str,
    ) -> Result<F::Config, ConfigError> {
        let mut text = base.to_owned();
        for (p, v) in self.parameters.iter().zip(values) {
            text = ronmerge::merge(&text, &ronmerge::nest(&p.name, v)).map_err(|e| ConfigError::Parse {
                path: label.to_owned(),
                line: 0,
                column: 0,
                message: e.to_string(),
            })?;
        }
        runset_config::parse(label, &text)
    }

    /// Whether parameter `i`, which names no field of `base`'s text, sets a field of the
    /// config: some value of it other than `None`, the others at the base's values, parses
    /// to a config whose text holds the field.
    fn sets_absent_field<F: Family>(&self, base: &str, i: usize, label: &str) -> bool {
        let name = &self.parameters[i].name;
        let kind = &self.parameters[i].kind;
        kind.extremes()
            .into_iter()
            .map(|x| kind.value(x))
            .filter(|v| v != "None")
            .any(|v| {
                let values: Vec<String> = self
                    .parameters
                    .iter()
                    .enumerate()
                    .map(|(j, q)| if j == i { v.clone() } else { base_value(base, &q.name) })
                    .collect();
                self.trial_config::<F>(base, &values, label).is_ok_and(|cfg| {
                    let text = runset_config::config_text(&cfg);
                    matches!(ronmerge::field(&text, name), Ok(Some(_)))
                })
            })
    }

    /// Reads the space file `path` and checks it against family `F`: its own ranges, the
    /// objective's name, the base (its errors at the file's lines), every parameter naming
    /// a field of the base whose extreme values give a valid config, and the seeds within
    /// the family's development seeds. Every error names the file, the line and the field.
    pub fn load<F: Family>(path: &Path) -> Result<SearchSpace, ConfigError> {
        let text = qdsega::io::read_text(path)?;
        Self::parse::<F>(&path.display().to_string(), &text)
    }

    /// [`SearchSpace::load`] of the text `text` of file `path`.
    pub fn parse<F: Family>(path: &str, text: &str) -> Result<SearchSpace, ConfigError> {
        // A parameter's range error at that parameter's line (the field's leaf, `name` or
        // `kind`, is on every parameter's).
        let space: SearchSpace = runset_config::parse(path, text).map_err(|e| match e {
            ConfigError::Range { path, line, error } => {
                let line = parameter_index(&error.field).map_or(line, |i| parameter_line(text, i));
                ConfigError::Range { path, line, error }
            }
            other => other,
        })?;
        space.check::<F>(path, text)?;
        Ok(space)
    }

    /// The checks of [`SearchSpace::load`] that need the family (`text`, the file's text, gives the
    /// lines of errors; a recorded space has none).
    pub fn check<F: Family>(&self, path: &str, text: &str) -> Result<(), ConfigError> {
        let here = |field: &str| line_of_field(text, field);
        if !F::OBJECTIVES.iter().any(|o| o.name == self.objective) {
            let names: Vec<&str> = F::OBJECTIVES.iter().map(|o| o.name).collect();
            let expected = if names.is_empty() {
                format!(
                    "an objective of {}, which has none yet (a study registers its objectives before any trial)",
                    F::NAME
                )
            } else {
                format!("an objective of {}: {}", F::NAME, names.join(", "))
            };
            return Err(at_line(
                path,
                here("objective"),
                RangeError::new("objective", &self.objective, expected),
            ));
        }
        let dev = F::DEV_SEEDS;
        let end = self.seeds.first.saturating_add(self.seeds.count as u64);
        if self.seeds.first < dev.start || end > dev.end {
            return Err(at_line(
                path,
                here("seeds"),
                RangeError::new(
                    "seeds",
                    &self.seeds,
                    format!(
                        "within {}'s development seeds {}..{} (no tune touches another seed)",
                        F::NAME,
                        dev.start,
                        dev.end
                    ),
                ),
            ));
        }
        // The base's errors at the lines of the space file: its text starts on `base:`'s line,
        // after the string's opening quote.
        let offset = here("base").saturating_sub(1);
        let first_col = text
            .lines()
            .nth(offset)
            .and_then(|l| l.find("base").and_then(|b| l[b..].find('"').map(|q| b + q + 1)))
            .unwrap_or(0);
        let base = self.base_text::<F>(path).map_err(|e| match e {
            ConfigError::Parse {
                path,
                line,
                column,
                message,
            } => ConfigError::Parse {
                path,
                line: line + offset,
                column: if line == 1 { column + first_col } else { column },
                message: format!("in `base`: {message}"),
            },
            ConfigError::Range { path, line, error } => ConfigError::Range {
                path,
                line: if line == 0 { here("base") } else { line + offset },
                error: error.within("base"),
            },
            other => other,
        })?;
        let lines: Vec<usize> = (0..self.parameters.len()).map(|i| parameter_line(text, i)).collect();
        for (i, p) in self.parameters.iter().enumerate() {
            let line = lines[i];
            let exists = ronmerge::field(&base, &p.name).map_err(|e| ConfigError::Parse {
                path: path.to_owned(),
                line,
                column: 0,
                message: e.to_string(),
            })?;
            // An optional field at `None` is left out of the base's text: it is a field when
            // one of the parameter's values sets it (the parsed config shows it).
            if exists.is_none() && !self.sets_absent_field::<F>(&base, i, path) {
                return Err(at_line(
                    path,
                    line,
                    RangeError::new(
                        format!("parameters[{i}].name"),
                        &p.name,
                        format!("a field of {}'s config (the base has no `{}`)", F::NAME, p.name),
                    ),
                ));
            }
        }
        // Every name is a field: each parameter's extremes, the others at the base's values.
        for (i, p) in self.parameters.iter().enumerate() {
            let line = lines[i];
            for x in p.kind.extremes() {
                let v = p.kind.value(x);
                let mut values: Vec<String> = Vec::new();
                // Every other parameter at its base value: only this one changes.
                for (j, q) in self.parameters.iter().enumerate() {
                    values.push(if j == i { v.clone() } else { base_value(&base, &q.name) });
                }
                if let Err(e) = self.trial_config::<F>(&base, &values, path) {
                    let why = match e {
                        ConfigError::Range { error, .. } => error.to_string(),
                        ConfigError::Parse { message, .. } => message,
                        other => other.to_string(),
                    };
                    return Err(at_line(
                        path,
                        line,
                        RangeError::new(
                            format!("parameters[{i}].kind"),
                            &v,
                            format!("a value that gives a valid config; `{}` = {v} does not: {why}", p.name),
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}
