//! What every reproduction shares: options, errors, config loading and output writers.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::claims::{self, Claim, ClaimsError};
use crate::config::{self, ConfigError, RangeError, Validate};
use crate::engine::{GenerationRecord, ObserverError};
use crate::io::{write_atomic, IoError};
use crate::plot::PlotError;

/// How a reproduction is run (from the command line).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Output root; results go to `<out>/<name>/`.
    pub out: PathBuf,
    /// A config file replacing the embedded default.
    pub config: Option<PathBuf>,
    /// Overrides the config's figure seed.
    pub seed: Option<u64>,
    /// Overrides the config's multi-seed range.
    pub seeds: Option<Range<u64>>,
    /// Continue an interrupted run from its work directory.
    pub resume: bool,
    /// Run only the K-th of N slices of the run set (1-based K).
    pub shard: Option<(usize, usize)>,
    /// No progress output.
    pub quiet: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out: PathBuf::from("reproductions"),
            config: None,
            seed: None,
            seeds: None,
            resume: false,
            shard: None,
            quiet: false,
        }
    }
}

impl RunOptions {
    /// `<out>/<name>`.
    pub fn dir(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }

    /// How the run set is executed.
    pub fn execution(&self) -> crate::runset::Execution {
        crate::runset::Execution {
            resume: self.resume,
            shard: self.shard,
            quiet: self.quiet,
        }
    }
}

/// A reproduction that could not run to the end.
#[derive(Debug, thiserror::Error)]
pub enum ReproError {
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// File I/O.
    #[error(transparent)]
    Io(#[from] IoError),
    /// An observer (writer, checkpoint) failed.
    #[error(transparent)]
    Observer(#[from] ObserverError),
    /// A figure could not be drawn.
    #[error("figure: {0}")]
    Plot(#[from] PlotError),
    /// Claims could not be written.
    #[error(transparent)]
    Claims(#[from] ClaimsError),
    /// A cross-check found the lower agents and the independent check in disagreement.
    #[error("cross-check failed: {0}")]
    CrossCheck(String),
    /// Running, resuming, sharding or merging the run set.
    #[error(transparent)]
    Run(#[from] crate::runset::RunError),
    /// Anything else the run found wrong, in words.
    #[error("{0}")]
    Other(String),
}

/// The config: `opts.config` merged onto the embedded `default_text` if given, else the
/// embedded text itself.
pub fn load_config<T: DeserializeOwned + Validate>(
    opts: &RunOptions,
    default_name: &str,
    default_text: &str,
) -> Result<T, ConfigError> {
    match &opts.config {
        Some(path) => config::load_onto(path, default_text),
        None => config::parse(default_name, default_text),
    }
}

/// Checks that the output root can be a directory (before any computing): it exists as a
/// directory or can be created.
pub fn check_out_dir(out: &Path) -> Result<(), ReproError> {
    if out.exists() && !out.is_dir() {
        return Err(ReproError::Other(format!(
            "--out {}: exists and is not a directory",
            out.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| ReproError::Io(IoError::new(out, e)))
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

/// Reads rows written by [`write_csv`].
pub fn read_csv<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ReproError> {
    let text = crate::io::read_text(path)?;
    let mut r = csv::Reader::from_reader(text.as_bytes());
    r.deserialize()
        .enumerate()
        .map(|(i, row)| row.map_err(|e| ReproError::Other(format!("{}: row {}: {e}", path.display(), i + 2))))
        .collect()
}

/// Seeds run in parallel for the rates.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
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

/// Most seeds a range may hold (a run set of a million runs is a typo, not a plan).
pub const MAX_SEEDS: usize = 1_000_000;

impl Validate for SeedRange {
    fn validate(&self) -> Result<(), RangeError> {
        config::require(
            (1..=MAX_SEEDS).contains(&self.count),
            "count",
            self.count,
            &format!("in 1..={MAX_SEEDS} (0 seeds would run nothing)"),
        )?;
        config::require(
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

/// Writes a text file atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), ReproError> {
    Ok(write_atomic(path, text.as_bytes())?)
}

/// Writes a value as pretty RON, atomically.
pub fn write_ron<T: Serialize>(path: &Path, value: &T) -> Result<(), ReproError> {
    let text = ron::ser::to_string_pretty(value, ron::ser::PrettyConfig::default())
        .map_err(|e| ReproError::Other(format!("{}: {e}", path.display())))?;
    write_text(path, &text)
}

/// Writes rows of serialisable records as CSV (header from the field names), atomically.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), ReproError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)
            .map_err(|e| ReproError::Other(format!("{}: {e}", path.display())))?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| ReproError::Other(format!("{}: {e}", path.display())))?;
    Ok(write_atomic(path, &bytes)?)
}

/// Writes `claims.csv` and returns the claims.
pub fn write_claims(dir: &Path, claims: Vec<Claim>) -> Result<Vec<Claim>, ReproError> {
    claims::write(&dir.join("claims.csv"), &claims)?;
    Ok(claims)
}

/// Each claim's rate over seeds: one `<id>-rate` claim per claim of `figure`, passing when
/// the 95% Wilson interval's lower end is at least `min_rate`. `per_seed[k]` holds seed k's
/// claims in the same order as `figure`.
pub fn rate_claims(figure: &[Claim], per_seed: &[&[Claim]], min_rate: f64) -> Vec<Claim> {
    figure
        .iter()
        .enumerate()
        .map(|(i, base)| {
            let passed = per_seed
                .iter()
                .filter(|c| c.get(i).is_some_and(|c| c.verdict == claims::Verdict::Pass))
                .count();
            let rate = crate::stats::Rate::wilson(passed, per_seed.len());
            Claim::new(
                &format!("{}-rate", base.id),
                &base.source,
                &base.paper,
                format!("{rate}"),
                format!("95% CI lower end ≥ {min_rate}"),
                rate.lo >= min_rate,
            )
        })
        .collect()
}

/// Median line and interquartile band across runs of `value(run, generation)`, over the
/// generations every run has.
pub fn median_band(
    name: &str,
    runs: &[&[GenerationRecord]],
    value: &dyn Fn(&GenerationRecord) -> f64,
) -> (crate::plot::Series, crate::plot::Band) {
    use crate::stats::quantile;
    let gens = runs.iter().map(|r| r.len()).min().unwrap_or(0);
    let x: Vec<f64> = (1..=gens).map(|g| g as f64).collect();
    let column = |g: usize| -> Vec<f64> { runs.iter().map(|r| value(&r[g])).collect() };
    let q = |g: usize, p: f64| quantile(&column(g), p).unwrap_or(0.0);
    let med = (0..gens).map(|g| [x[g], q(g, 0.5)]).collect();
    let band = crate::plot::Band {
        name: format!("{name} (interquartile)"),
        x: x.clone(),
        lo: (0..gens).map(|g| q(g, 0.25)).collect(),
        hi: (0..gens).map(|g| q(g, 0.75)).collect(),
    };
    (
        crate::plot::Series {
            name: format!("{name} (median)"),
            points: med,
            style: crate::plot::Style::Line,
        },
        band,
    )
}

/// Fig. 7-style chart of one run: gain (left) and Q-table size (right) against generation.
pub fn gain_size_chart(title: &str, records: &[GenerationRecord]) -> Result<String, ReproError> {
    gain_size_chart_over(title, records, &[])
}

/// [`gain_size_chart`] over shaded `bands` on the gain axis.
pub fn gain_size_chart_over(
    title: &str,
    records: &[GenerationRecord],
    bands: &[crate::plot::Band],
) -> Result<String, ReproError> {
    use crate::plot::{two_axis_chart, Axis, Series, Style};
    let gain = Series {
        name: "gain (task reward per step)".into(),
        points: records.iter().map(|r| [r.generation as f64, r.gain]).collect(),
        style: Style::LineWithCircles,
    };
    let size = Series {
        name: "Q-table size N_s × N_a".into(),
        points: records.iter().map(|r| [r.generation as f64, r.q_size as f64]).collect(),
        style: Style::Dashed,
    };
    Ok(two_axis_chart(
        title,
        &Axis::auto("generation"),
        &Axis::auto("gain"),
        &Axis::auto("Q-table size"),
        &[gain],
        &[size],
        bands,
        &[],
    )?)
}

/// The same across runs: medians with interquartile bands.
pub fn gain_size_bands(title: &str, runs: &[&[GenerationRecord]]) -> Result<String, ReproError> {
    use crate::plot::{two_axis_chart, Axis};
    let (gs, gb) = median_band("gain", runs, &|r| r.gain);
    let (ss, sb) = median_band("Q-table size", runs, &|r| r.q_size as f64);
    Ok(two_axis_chart(
        title,
        &Axis::auto("generation"),
        &Axis::auto("gain"),
        &Axis::auto("Q-table size"),
        &[gs],
        &[ss],
        &[gb],
        &[sb],
    )?)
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
}
