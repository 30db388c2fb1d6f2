//! The command line: `qdsega reproduce`, `qdsega tune`, `qdsega merge` and `qdsega verify`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

use crate::registry::{find, find_tune, REPRODUCTIONS, TUNES};
use qdsega_runset::claims::{self, Claim, Verdict};
use qdsega_runset::config::parse_seed_range;
use qdsega_runset::{Entry, MergeError, Outcome, ReproError, Rerun, RunOptions, Verified, VerifyOptions};

/// `--version`: the crate version and the commit the binary was built from.
static VERSION: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| format!("{} ({})", env!("CARGO_PKG_VERSION"), qdsega_runset::build_description()));

/// QDSEGA reproduction harness (Ito & Matsuno, "Necessity of Body Image in Applying
/// Reinforcement Learning to Redundant Robots").
#[derive(Debug, Parser)]
#[command(name = "qdsega", version = VERSION.as_str(), about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The names `reproduce` takes: every reproduction of the registry, and `all` (each in
/// turn).
fn name_parser() -> clap::builder::PossibleValuesParser {
    let mut names: Vec<clap::builder::PossibleValue> = REPRODUCTIONS
        .iter()
        .map(|e| clap::builder::PossibleValue::new(e.name()).help(e.about()))
        .collect();
    names.push(clap::builder::PossibleValue::new(ALL).help("Every reproduction above, in order."));
    clap::builder::PossibleValuesParser::new(names)
}

/// The names `verify --only` takes: every reproduction and every tune family of the
/// registry.
fn only_parser() -> clap::builder::PossibleValuesParser {
    let mut names: Vec<&str> = REPRODUCTIONS.iter().map(|e| e.name()).collect();
    for t in TUNES.iter().map(|t| t.name()) {
        if !names.contains(&t) {
            names.push(t);
        }
    }
    clap::builder::PossibleValuesParser::new(names)
}

/// The names `tune` takes: every tune family of the registry.
fn tune_parser() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(
        TUNES
            .iter()
            .map(|t| clap::builder::PossibleValue::new(t.name()).help(t.about())),
    )
}

/// The name that runs every reproduction.
pub const ALL: &str = "all";

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a reproduction and write its results, figures, claims and manifest under
    /// OUT/NAME/. Exit codes: 0 done (claims may still fail: see `verify`), 1 error, 2 usage.
    Reproduce {
        /// Which reproduction.
        #[arg(value_parser = name_parser())]
        name: String,
        /// A RON config: the fields it gives replace those of the built-in one
        /// (reproductions/NAME/config.ron).
        #[arg(long)]
        config: Option<PathBuf>,
        /// The seed of the figure run (overrides the config).
        #[arg(long)]
        seed: Option<u64>,
        /// Seeds for the rates, as A..B (B exclusive) or A..=B (overrides the config).
        #[arg(long, value_parser = parse_seed_range)]
        seeds: Option<std::ops::Range<u64>>,
        /// Output root.
        #[arg(long, default_value = "reproductions")]
        out: PathBuf,
        /// Continue an interrupted run from OUT/NAME/work/ (finished runs are skipped; a
        /// finished reproduction is left as it is). Refused if the work belongs to another
        /// config or seed.
        #[arg(long)]
        resume: bool,
        /// Run only the K-th of N disjoint slices of the runs (e.g. 3/8) and keep their
        /// records for `qdsega merge`.
        #[arg(long, value_parser = qdsega_runset::parse_shard)]
        shard: Option<(usize, usize)>,
        /// Threads for the independent runs, at least 1 and at most 4 × the cores (unless
        /// --jobs-max says otherwise). Default: all cores. Results do not depend on it.
        #[arg(long, value_name = "N", value_parser = parse_jobs)]
        jobs: Option<usize>,
        /// The most threads --jobs may ask for (default: 4 × the cores).
        #[arg(long, value_name = "N", value_parser = parse_jobs)]
        jobs_max: Option<usize>,
        /// Run work whose estimate exceeds 24 hours (refused otherwise, also with -q).
        #[arg(long)]
        allow_long: bool,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Search a family's config space with TPE in batches of run sets; every trial goes to
    /// OUT/NAME/tune/trials.csv (spec/tune.md).
    #[command(long_about = crate::tune::LONG_ABOUT)]
    Tune {
        /// NAME is the family: which config and run kind the space varies.
        #[arg(value_parser = tune_parser())]
        name: String,
        /// The space (RON): objective, base, seed, trials, batch, random_trials, rungs,
        /// keep, seeds and parameters.
        #[arg(long, value_name = "FILE")]
        space: PathBuf,
        /// Output root: the tune goes to OUT/NAME/tune/.
        #[arg(long, default_value = "reproductions")]
        out: PathBuf,
        /// Continue the batch under way from its work directory (finished batches are
        /// never run again, with or without it).
        #[arg(long)]
        resume: bool,
        /// Run only the K-th of N slices of the next batch into
        /// OUT/NAME/tune/shards/K-of-N/; merge the N with `qdsega merge`, then tune again.
        #[arg(long, value_parser = qdsega_runset::parse_shard)]
        shard: Option<(usize, usize)>,
        /// Threads for the independent runs (as for `reproduce`). Results do not depend on it.
        #[arg(long, value_name = "N", value_parser = parse_jobs)]
        jobs: Option<usize>,
        /// The most threads --jobs may ask for (default: 4 × the cores).
        #[arg(long, value_name = "N", value_parser = parse_jobs)]
        jobs_max: Option<usize>,
        /// Run a batch whose estimate exceeds 24 hours.
        #[arg(long)]
        allow_long: bool,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Combine the shards of one reproduction (directories written with --shard K/N) into
    /// exactly the files a single run writes.
    Merge {
        /// Output root of the merged results.
        #[arg(long)]
        out: PathBuf,
        /// The shards' output roots, all N of them.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
    /// Check every reproduction's results: the manifest, every file's SHA-256, every claim
    /// re-judged from the records, every table and figure re-derived from the records file
    /// and compared byte for byte, where the results were made (commit, dirty flag, host,
    /// beside this binary's), and with --rerun K, K runs re-executed and their records
    /// compared byte for byte. Exit codes: 0 every claim passes; 1 some claim fails; 2
    /// usage; 3 results missing, incomplete, corrupt, tampered, of shards of different
    /// commits, or made by a dirty build without --allow-dirty (the message names the file
    /// and its first differing line).
    Verify {
        /// The output root the reproductions wrote to.
        #[arg(default_value = "reproductions")]
        dir: PathBuf,
        /// Check only these reproductions (repeatable); the others' absence is not an error.
        #[arg(long, value_name = "NAME", value_parser = only_parser())]
        only: Vec<String>,
        /// Re-execute K runs of each reproduction (the figure run always among them, the
        /// others drawn at random), or `all` of them, and compare their records byte for
        /// byte.
        #[arg(long, value_name = "K|all", default_value = "0", value_parser = parse_rerun)]
        rerun: usize,
        /// Seed of the --rerun draw, to repeat one (default: from the operating system's
        /// entropy, printed).
        #[arg(long, value_name = "S", requires = "rerun")]
        rerun_seed: Option<u64>,
        /// Check results made by a dirty build (uncommitted changes) too, instead of exit 3.
        #[arg(long)]
        allow_dirty: bool,
        /// Also regenerate the claims table between the markers of this Markdown file
        /// (refused when any result is missing or broken).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

/// `--rerun`: a number of runs, or `all`.
pub fn parse_rerun(s: &str) -> Result<usize, String> {
    match s {
        "all" => Ok(Rerun::ALL),
        _ => s
            .parse::<usize>()
            .map_err(|e| format!("not a number of runs (or `all`): {e}")),
    }
}

/// `--jobs`: a thread count of at least 1.
pub fn parse_jobs(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1 (the number of threads)".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("not a thread count: {e}")),
    }
}

/// `--jobs` within its bound: at most `jobs_max`, by default 4 × `cores`.
pub fn check_jobs(jobs: usize, jobs_max: Option<usize>, cores: usize) -> Result<(), String> {
    let max = jobs_max.unwrap_or(4 * cores.max(1));
    if jobs > max {
        return Err(match jobs_max {
            Some(m) => format!("--jobs {jobs}: more than --jobs-max {m}"),
            None => format!(
                "--jobs {jobs}: more than 4 × the {cores} cores ({max} threads); give --jobs-max N to allow more"
            ),
        });
    }
    Ok(())
}

/// What became of one reproduction of `reproduce all`, for the summary.
#[derive(Debug, Clone, PartialEq)]
pub enum ReproductionStatus {
    /// Finished: claims passing and failing, wall time in seconds.
    Done {
        /// Claims that pass.
        pass: usize,
        /// Claims that fail.
        fail: usize,
        /// Claims that are uninformative (their learner does not beat chance).
        uninformative: usize,
        /// Wall time, seconds.
        seconds: f64,
    },
    /// Not run or not finished, and why (e.g. its directory is locked by another run).
    Skipped(String),
}

/// The summary of `reproduce all`: per reproduction its wall time and claims, or why it was
/// skipped, then the total (and how many were skipped).
pub fn summary_lines(rows: &[(&str, ReproductionStatus)], total_seconds: f64) -> Vec<String> {
    let mut out = vec!["summary:".to_owned()];
    let (mut p, mut f, mut u, mut skipped) = (0, 0, 0, 0);
    for (n, row) in rows {
        match row {
            ReproductionStatus::Done {
                pass,
                fail,
                uninformative,
                seconds,
            } => {
                out.push(format!(
                    "  {n:<10} {seconds:>7.1} s  {}",
                    verdicts(*pass, *fail, *uninformative)
                ));
                p += pass;
                f += fail;
                u += uninformative;
            }
            ReproductionStatus::Skipped(why) => {
                out.push(format!("  {n:<10} SKIPPED: {}", short(why, 200)));
                skipped += 1;
            }
        }
    }
    let tail = if skipped > 0 {
        format!(", {skipped} of {} reproductions skipped", rows.len())
    } else {
        String::new()
    };
    out.push(format!(
        "  {:<10} {total_seconds:>7.1} s  {}{tail}",
        "total",
        verdicts(p, f, u)
    ));
    out
}

/// `text` cut to at most `max` characters (with `…` where cut).
fn short(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        text.to_owned()
    } else {
        format!("{}…", text.chars().take(max).collect::<String>())
    }
}

/// Claims passing, failing and uninformative.
fn tally(claims: &[Claim]) -> (usize, usize, usize) {
    let count = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    (
        count(Verdict::Pass),
        count(Verdict::Fail),
        count(Verdict::Uninformative),
    )
}

/// "P pass, F fail", and ", U uninformative" when there are any.
pub fn verdicts(pass: usize, fail: usize, uninformative: usize) -> String {
    if uninformative > 0 {
        format!("{pass} pass, {fail} fail, {uninformative} uninformative")
    } else {
        format!("{pass} pass, {fail} fail")
    }
}

/// Runs the command line; the process exit code.
pub fn main_with(cli: Cli) -> ExitCode {
    match cli.command {
        Command::Reproduce {
            name,
            config,
            seed,
            seeds,
            out,
            resume,
            shard,
            jobs,
            jobs_max,
            allow_long,
            quiet,
        } => {
            let opts = RunOptions {
                out,
                config,
                seed,
                seeds,
                resume,
                shard,
                quiet,
                allow_long,
            };
            reproduce_command(&name, opts, jobs, jobs_max)
        }
        Command::Tune {
            name,
            space,
            out,
            resume,
            shard,
            jobs,
            jobs_max,
            allow_long,
            quiet,
        } => {
            let opts = crate::tune::TuneOptions {
                out,
                space,
                resume,
                shard,
                quiet,
                allow_long,
            };
            tune(&name, &opts, jobs, jobs_max)
        }
        Command::Merge { out, shards } => match merge(&out, &shards) {
            Ok(lines) => {
                for l in lines {
                    println!("{l}");
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Command::Verify {
            dir,
            only,
            rerun,
            rerun_seed,
            allow_dirty,
            report,
        } => {
            let rerun = match rerun_seed {
                Some(seed) => Rerun { count: rerun, seed },
                None => Rerun::drawn(rerun),
            };
            verify_command(&dir, &only, VerifyOptions { rerun, allow_dirty }, report.as_deref())
        }
    }
}

/// `qdsega reproduce NAME`: checks every config and plan first, then runs each in turn and
/// prints its claims (and a summary for more than one).
fn reproduce_command(name: &str, opts: RunOptions, jobs: Option<usize>, jobs_max: Option<usize>) -> ExitCode {
    if name == ALL && opts.config.is_some() {
        eprintln!("error: --config names one reproduction's file; use it with a single name");
        return ExitCode::from(2);
    }
    // Built once, before anything runs: every parallel loop uses the global pool.
    if let Some(j) = jobs {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        if let Err(e) = check_jobs(j, jobs_max, cores) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(j).build_global() {
            eprintln!("error: --jobs {j}: {e}");
            return ExitCode::from(2);
        }
    }
    if let Err(e) = qdsega_runset::check_out_dir(&opts.out) {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    let entries: Vec<&dyn Entry> = match find(name) {
        Some(e) => vec![e],
        None => REPRODUCTIONS.to_vec(),
    };
    // Every config and plan first, so that options one of them refuses (e.g. --seed
    // for reachable) stop `all` before anything runs.
    let refused: Vec<String> = entries
        .iter()
        .filter_map(|n| n.check(&opts).err().map(|e| format!("{}: {e}", n.name())))
        .collect();
    if !refused.is_empty() {
        eprintln!("error: nothing was run:\n  {}", refused.join("\n  "));
        return ExitCode::FAILURE;
    }
    let started = Instant::now();
    let mut failed = false;
    let mut summary = Vec::new();
    for n in entries {
        let t = Instant::now();
        match n.reproduce(&opts) {
            Ok(Outcome::Finished(claims)) => {
                let (pass, fail, uninformative) = tally(&claims);
                println!(
                    "{}: {} claims, {} → {} ({:.1} s)",
                    n.name(),
                    claims.len(),
                    verdicts(pass, fail, uninformative),
                    opts.dir(n.name()).join("claims.csv").display(),
                    t.elapsed().as_secs_f64()
                );
                summary.push((
                    n,
                    ReproductionStatus::Done {
                        pass,
                        fail,
                        uninformative,
                        seconds: t.elapsed().as_secs_f64(),
                    },
                ));
            }
            Ok(Outcome::AlreadyFinished(claims)) => {
                let (pass, fail, uninformative) = tally(&claims);
                println!(
                    "{}: already finished, nothing to resume (claims: {}) → {}",
                    n.name(),
                    verdicts(pass, fail, uninformative),
                    opts.dir(n.name()).display()
                );
            }
            Ok(Outcome::Shard { runs }) => {
                let (k, total) = opts.shard.unwrap_or((1, 1));
                println!(
                    "{}: shard {k}/{total}: {runs} runs → {}; combine all {total} shards with `qdsega merge`",
                    n.name(),
                    opts.dir(n.name()).display()
                );
            }
            Err(e) => {
                eprintln!("error: {}: {e}", n.name());
                summary.push((n, ReproductionStatus::Skipped(e.to_string())));
                failed = true;
            }
        }
    }
    if summary.len() > 1 {
        let rows: Vec<(&str, ReproductionStatus)> = summary.iter().map(|(n, r)| (n.name(), r.clone())).collect();
        for line in summary_lines(&rows, started.elapsed().as_secs_f64()) {
            println!("{line}");
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// `qdsega verify DIR`: every reproduction's (and tune's) results checked, re-judged and
/// re-derived, the claims printed, REPORT.md's table regenerated with `report`.
fn verify_command(dir: &Path, only: &[String], opts: VerifyOptions, report: Option<&Path>) -> ExitCode {
    let mut sections = Vec::new();
    let mut broken = Vec::new();
    let rerun = opts.rerun;
    if rerun.count > 0 && rerun.count != Rerun::ALL {
        eprintln!(
            "verify: reruns drawn with seed {} (repeat this draw with --rerun-seed {})",
            rerun.seed, rerun.seed
        );
    }
    // A tune's root (a tune's directory and no reproduction's results) checks its tunes
    // alone: the reproductions' absence there is not an error.
    let tune_root = only.is_empty()
        && TUNES
            .iter()
            .any(|t| dir.join(t.name()).join(crate::tune::drive::TUNE_DIR).is_dir())
        && REPRODUCTIONS
            .iter()
            .all(|n| !dir.join(n.name()).join(qdsega_runset::MANIFEST).exists());
    if tune_root {
        eprintln!(
            "verify: {} holds tunes and no reproduction's results: checking the tunes",
            dir.display()
        );
    }
    for n in REPRODUCTIONS
        .iter()
        .filter(|n| only.is_empty() || only.iter().any(|o| o == n.name()))
        .filter(|_| !tune_root)
    {
        let v = n.verify_with(dir, &opts);
        if let Some(p) = &v.provenance {
            eprintln!("{}: {}", n.name(), p.line());
            if let Some(w) = p.warning() {
                eprintln!("warning: {}: {w}", n.name());
            }
        }
        for note in &v.notes {
            eprintln!("note: {}: {note}", n.name());
        }
        if !v.reran.is_empty() {
            eprintln!("{}: reran {}: records identical", n.name(), v.reran.join(", "));
        }
        match v.verified {
            Verified::Claims(c) => sections.push(claims::Section {
                name: n.name().to_owned(),
                claims: Ok(c),
            }),
            Verified::Broken(why) => {
                broken.push(format!("{}: {why}", n.name()));
                sections.push(claims::Section {
                    name: n.name().to_owned(),
                    claims: Err(claims::ClaimsError::Broken(why)),
                });
            }
        }
    }
    for t in TUNES
        .iter()
        .filter(|t| only.is_empty() || only.iter().any(|o| o == t.name()))
    {
        match t.verify(dir, &opts) {
            crate::tune::TuneVerified::Absent => {}
            crate::tune::TuneVerified::Ok { batches, trials, reran } => eprintln!(
                "{} tune: {batches} batches, {trials} trials verified, each batch re-planned, trials.csv re-derived{}",
                t.name(),
                if reran.is_empty() {
                    String::new()
                } else {
                    format!("; reran {}: records identical", reran.join(", "))
                }
            ),
            crate::tune::TuneVerified::Broken(why) => broken.push(format!("{} tune: {why}", t.name())),
        }
    }
    print!("{}", claims::text_table(&sections));
    if let Some(report) = report {
        // A table of the --only sections alone would drop the others' claims from REPORT.
        let left_out: Vec<&str> = REPRODUCTIONS
            .iter()
            .map(|n| n.name())
            .filter(|n| !sections.iter().any(|s| s.name == *n) && dir.join(n).join("claims.csv").is_file())
            .collect();
        if !left_out.is_empty() {
            eprintln!(
                "error: {} not updated: --only leaves out {} whose results are under {}, and the table would lose their claims; run --report without --only, or add --only {}",
                report.display(),
                left_out.join(", "),
                dir.display(),
                left_out.join(" --only ")
            );
            return ExitCode::from(2);
        }
        if !broken.is_empty() {
            eprintln!(
                "error: {} not updated: results are missing or broken:\n  {}",
                report.display(),
                broken.join("\n  ")
            );
            return ExitCode::from(3);
        }
        match claims::update_report(report, dir, &claims::markdown(&sections)) {
            Ok(changed) => eprintln!(
                "{}: claims table {}",
                report.display(),
                if changed { "regenerated" } else { "already up to date" }
            ),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
        match qdsega_runset::tables::update(report, dir) {
            Ok((0, _)) => {}
            Ok((n, changed)) => eprintln!(
                "{}: {n} tables from {} {}",
                report.display(),
                dir.display(),
                if changed { "regenerated" } else { "already up to date" }
            ),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    if !broken.is_empty() {
        eprintln!("verify: results missing or broken:\n  {}", broken.join("\n  "));
        return ExitCode::from(3);
    }
    let fails: usize = sections.iter().filter(|s| !s.passes()).count();
    if fails > 0 {
        eprintln!(
            "verify: {fails} of {} reproductions have failing or uninformative claims",
            sections.len()
        );
        ExitCode::FAILURE
    } else {
        eprintln!("verify: every claim passes");
        ExitCode::SUCCESS
    }
}

/// `qdsega merge`: every reproduction some shard holds, merged into `out`.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<Vec<String>, ReproError> {
    let mut lines = Vec::new();
    for n in REPRODUCTIONS {
        let found = qdsega_runset::read_shards(n.name(), shards)?;
        if found.is_empty() {
            continue;
        }
        if found.len() != shards.len() {
            let without: Vec<String> = shards
                .iter()
                .filter(|s| !found.iter().any(|(d, _)| *d == s.join(n.name())))
                .map(|s| s.display().to_string())
                .collect();
            return Err(MergeError::NotShards {
                name: n.name().to_owned(),
                given: shards.len(),
                without,
            }
            .into());
        }
        let claims = n.merge(&found, out)?;
        let (pass, fail, uninformative) = tally(&claims);
        lines.push(format!(
            "{}: merged {} shards → {} (claims: {})",
            n.name(),
            found.len(),
            out.join(n.name()).display(),
            verdicts(pass, fail, uninformative)
        ));
    }
    if lines.is_empty() {
        lines = crate::tune::merge(&TUNES, out, shards)?;
    }
    if lines.is_empty() {
        return Err(MergeError::NoShardManifest.into());
    }
    Ok(lines)
}

/// `qdsega tune NAME`: the pool for `jobs`, then the tune.
fn tune(name: &str, opts: &crate::tune::TuneOptions, jobs: Option<usize>, jobs_max: Option<usize>) -> ExitCode {
    let Some(entry) = find_tune(name) else {
        eprintln!("error: no tune family `{name}`");
        return ExitCode::from(2);
    };
    if let Some(j) = jobs {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        if let Err(e) = check_jobs(j, jobs_max, cores) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(j).build_global() {
            eprintln!("error: --jobs {j}: {e}");
            return ExitCode::from(2);
        }
    }
    match entry.tune(opts) {
        Ok(crate::tune::TuneOutcome::Finished { batches, trials, ran }) => {
            println!(
                "{name} tune: {trials} trials in {batches} batches ({ran} run now) → {}",
                opts.out.join(name).join("tune").join("trials.csv").display()
            );
            ExitCode::SUCCESS
        }
        Ok(crate::tune::TuneOutcome::Shard { batch, runs, merge }) => {
            println!("{name} tune: batch {batch}: this shard's {runs} runs are in; when all shards are in: {merge}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {name} tune: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // CLI.R1: `--jobs` takes a thread count of at least 1; 0 and non-numbers are rejected
    // with a message naming the option; leaving it out keeps rayon's default (all cores).
    #[test]
    fn jobs_must_be_at_least_one() {
        assert_eq!(parse_jobs("1"), Ok(1));
        assert_eq!(parse_jobs("8"), Ok(8));
        assert!(parse_jobs("0").unwrap_err().contains("at least 1"));
        assert!(parse_jobs("-2").is_err() && parse_jobs("two").is_err());
        let jobs = |args: &[&str]| match Cli::try_parse_from(args).map(|c| c.command) {
            Ok(Command::Reproduce { jobs, .. }) => Ok(jobs),
            Ok(other) => panic!("parsed as {other:?}"),
            Err(e) => Err(e.to_string()),
        };
        assert_eq!(jobs(&["qdsega", "reproduce", "handstand", "--jobs", "2"]), Ok(Some(2)));
        assert_eq!(jobs(&["qdsega", "reproduce", "handstand"]), Ok(None));
        let err = jobs(&["qdsega", "reproduce", "handstand", "--jobs", "0"]).unwrap_err();
        assert!(err.contains("--jobs") && err.contains("at least 1"), "{err}");
    }
}
