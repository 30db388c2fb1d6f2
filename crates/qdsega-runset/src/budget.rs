//! The work's budget: the runs' rough cost ([`crate::Run::cost`]) against the machine's
//! memory and the limit of long work, checked before anything runs; and, for a refusal, the
//! config field that drives the estimate.
//!
//! Memory: the largest runs, as many as there are threads, must fit in 80% of the memory
//! available; time: the runs' seconds on one core, over the threads, must be within
//! [`LONG_WORK_SECONDS`] unless `--allow-long`. The field that drives a refused estimate is
//! found by the estimate itself: of the fields where the effective config differs from the
//! built-in one, the one whose built-in value, put back alone, lowers the estimate most.

use super::error::{gib, ReproError, RunError};
use super::options::{ExecuteOptions, LONG_WORK_SECONDS};
use super::plan::{Group, RunCost};
use crate::ronfields::{differing_fields, transplant, value_of};

/// Memory the machine can give (MemAvailable of `/proc/meminfo`), bytes, where it tells.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Which budget refused the work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Limit {
    /// The memory of the runs at once.
    Memory,
    /// The time of the work.
    Time,
}

/// The estimate of some runs of a run set on some threads.
#[derive(Debug, Clone)]
pub(crate) struct Estimate {
    /// Each run's peak memory, bytes, largest first.
    peaks: Vec<f64>,
    /// Seconds on the threads.
    seconds: f64,
    threads: usize,
    runs: usize,
}

impl Estimate {
    /// The runs `todo` of `runs` on `threads` threads.
    pub(crate) fn of(runs: &[(&dyn Group, usize)], todo: &[usize], threads: usize) -> Self {
        let threads = threads.max(1);
        let costs: Vec<RunCost> = todo.iter().map(|&i| runs[i].0.cost(runs[i].1)).collect();
        let mut peaks: Vec<f64> = costs.iter().map(|c| c.bytes).collect();
        peaks.sort_by(|a, b| b.total_cmp(a));
        Self {
            peaks,
            seconds: costs.iter().map(|c| c.seconds).sum::<f64>() / threads as f64,
            threads,
            runs: todo.len(),
        }
    }

    /// Memory of the largest runs at once, bytes.
    pub(crate) fn need(&self) -> f64 {
        self.peaks.iter().take(self.threads).sum()
    }

    /// What `limit` measures.
    pub(crate) fn measure(&self, limit: Limit) -> f64 {
        match limit {
            Limit::Memory => self.need(),
            Limit::Time => self.seconds,
        }
    }

    /// The most runs at once (at most the threads) whose memory fits in `budget` bytes.
    fn fits(&self, budget: f64) -> usize {
        let mut sum = 0.0;
        self.peaks
            .iter()
            .take(self.threads)
            .take_while(|&&b| {
                sum += b;
                sum.is_finite() && sum <= budget
            })
            .count()
    }
}

/// Checks the runs `todo` of run set `name` against memory and, unless `--allow-long`, the
/// limit of long work; with `print`, prints the estimate of work longer than a minute.
pub(crate) fn check(
    name: &str,
    runs: &[(&dyn Group, usize)],
    todo: &[usize],
    exec: &ExecuteOptions,
    print: bool,
) -> Result<(), ReproError> {
    let e = Estimate::of(runs, todo, rayon::current_num_threads());
    if let Some(have) = available_memory() {
        let need = e.need();
        if !need.is_finite() || need > 0.8 * have {
            return Err(RunError::TooBig {
                need_gib: need / f64::from(1u32 << 30),
                have_gib: have / f64::from(1u32 << 30),
                threads: e.threads,
                fits: e.fits(0.8 * have),
                driver: None,
            }
            .into());
        }
    }
    if !exec.allow_long && (e.seconds.is_nan() || e.seconds > LONG_WORK_SECONDS) {
        return Err(RunError::TooLong {
            estimate: human_duration(e.seconds),
            runs: e.runs,
            threads: e.threads,
            driver: None,
        }
        .into());
    }
    if print && !exec.quiet && e.seconds > 60.0 {
        eprintln!(
            "{name}: {} runs on {} threads: roughly {} (a coarse estimate; --shard K/N splits the work, --resume continues it)",
            e.runs,
            e.threads,
            human_duration(e.seconds)
        );
    }
    Ok(())
}

/// The limit a refusal is of, if `e` is one.
pub(crate) fn refused(e: &ReproError) -> Option<Limit> {
    match e {
        ReproError::Run(RunError::TooBig { .. }) => Some(Limit::Memory),
        ReproError::Run(RunError::TooLong { .. }) => Some(Limit::Time),
        _ => None,
    }
}

/// The refusal `e` (of `limit`) with the field that drives it named (module docs): `text`
/// is the effective config, `preset` the built-in one, `file` the config file's path and
/// text (for the line), `measure` the estimate of a config text (`None` where it does not
/// make a plan).
pub(crate) fn with_driver(
    mut e: ReproError,
    limit: Limit,
    text: &str,
    preset: &str,
    file: Option<(&str, &str)>,
    measure: impl Fn(&str) -> Option<f64>,
) -> ReproError {
    let Some(now) = measure(text) else { return e };
    let best = differing_fields(text, preset)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|f| Some((measure(&transplant(text, preset, &f)?)?, f)))
        .filter(|(m, _)| !m.is_nan())
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let Some((at_preset, field)) = best.filter(|(m, _)| *m < now || !now.is_finite()) else {
        return e;
    };
    let clip = |v: Option<String>| qdsega::config::clip(&v.unwrap_or_default(), 30);
    let line = file
        .map(|(path, t)| (path, crate::config::line_of_field(t, &field)))
        .filter(|(_, l)| *l > 0)
        .map_or(String::new(), |(path, l)| format!(" ({path}:{l})"));
    let gives = match limit {
        Limit::Memory => format!("about {}", gib(at_preset / f64::from(1u32 << 30))),
        Limit::Time => format!("roughly {}", human_duration(at_preset)),
    };
    let driver = format!(
        "`{field}` = {}{line} drives the estimate (the built-in {} gives {gives})",
        clip(value_of(text, &field)),
        clip(value_of(preset, &field))
    );
    if let ReproError::Run(RunError::TooBig { driver: d, .. } | RunError::TooLong { driver: d, .. }) = &mut e {
        *d = Some(driver);
    }
    e
}

/// `seconds` in minutes, hours, days or years, to one decimal.
pub(crate) fn human_duration(seconds: f64) -> String {
    let (v, unit) = if !seconds.is_finite() {
        return "forever".to_owned();
    } else if seconds > 2.0 * 365.0 * 86_400.0 {
        (seconds / (365.0 * 86_400.0), "years")
    } else if seconds > 2.0 * 86_400.0 {
        (seconds / 86_400.0, "days")
    } else if seconds > 2.0 * 3600.0 {
        (seconds / 3600.0, "hours")
    } else {
        (seconds / 60.0, "minutes")
    };
    if v >= 1e6 {
        format!("{v:.1e} {unit}")
    } else {
        format!("{v:.1} {unit}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::memory_advice;

    #[test]
    fn fewer_runs_at_once_are_suggested_only_where_they_fit() {
        // BAD.R10: the memory refusal suggests --jobs K only where the K largest runs fit
        // and K is fewer than the threads; at one thread, or where not even one run fits,
        // it does not.
        let e = Estimate {
            peaks: vec![4.0, 3.0, 2.0],
            seconds: 1.0,
            threads: 3,
            runs: 3,
        };
        assert_eq!(e.need(), 9.0);
        assert_eq!(e.fits(7.5), 2);
        assert_eq!(e.fits(3.0), 0);
        assert!(memory_advice(&None, 2, 3).contains("--jobs 2"));
        assert!(!memory_advice(&None, 0, 3).contains("--jobs"));
        assert!(!memory_advice(&None, 1, 1).contains("--jobs"));
        let d = Some("`a.b` = 9 drives the estimate".to_owned());
        assert!(memory_advice(&d, 0, 1).starts_with("`a.b` = 9 drives the estimate: make it smaller"));
        assert_eq!(gib(2.5e16), "2.5e16 GiB");
    }
}
