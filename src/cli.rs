//! The command line: `qdsega reproduce`, `qdsega merge` and `qdsega verify`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};

use crate::claims::{self, Claim, Verdict};
use crate::repro::{parse_seed_range, ReproError, RunOptions};
use crate::runset::{self, Outcome, Verified};

/// QDSEGA reproduction harness (Ito & Matsuno, "Necessity of Body Image in Applying
/// Reinforcement Learning to Redundant Robots").
#[derive(Debug, Parser)]
#[command(name = "qdsega", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// A reproduction, or all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Name {
    /// §6, Figs. 6–7: the 10-link handstand.
    Handstand,
    /// The Clarabel cross-check, reduced-arm optima and the feasibility witness.
    Reachable,
    /// §7, Figs. 9–10: the 5-link snake.
    Snake,
    /// The pre-registered study of the paper's open choices (spec/study.md).
    Study,
    /// The paper's title claim measured: learning with and without a body image on 2–10
    /// links (spec/bodyimage.md).
    Bodyimage,
    /// Every reproduction above, in order.
    All,
}

/// The reproductions `reproduce all` runs, `verify` checks and `merge` merges, in order.
pub const NAMES: [Name; 5] = [
    Name::Handstand,
    Name::Reachable,
    Name::Snake,
    Name::Study,
    Name::Bodyimage,
];

impl Name {
    /// The directory name under the output root.
    pub fn dir(self) -> &'static str {
        match self {
            Name::Handstand => "handstand",
            Name::Reachable => "reachable",
            Name::Snake => "snake",
            Name::Study => "study",
            Name::Bodyimage => "bodyimage",
            Name::All => "all",
        }
    }
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a reproduction and write its results, figures, claims and manifest under
    /// OUT/NAME/. Exit codes: 0 done (claims may still fail: see `verify`), 1 error, 2 usage.
    Reproduce {
        /// Which reproduction.
        name: Name,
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
        #[arg(long, value_parser = runset::parse_shard)]
        shard: Option<(usize, usize)>,
        /// Threads for the independent runs, at least 1. Default: all cores. Results do
        /// not depend on it.
        #[arg(long, value_name = "N", value_parser = parse_jobs)]
        jobs: Option<usize>,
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
    /// Check every reproduction's results: the manifest, every file's SHA-256, and every
    /// claim re-judged from the records. Exit codes: 0 every claim passes; 1 some claim
    /// fails; 2 usage; 3 results missing, incomplete, corrupt or tampered.
    Verify {
        /// The output root the reproductions wrote to.
        #[arg(default_value = "reproductions")]
        dir: PathBuf,
        /// Also regenerate the claims table between the markers of this Markdown file
        /// (refused when any result is missing or broken).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

/// `--jobs`: a thread count of at least 1.
pub fn parse_jobs(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1 (the number of threads)".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("not a thread count: {e}")),
    }
}

/// Runs the reproduction `name` (not `all`).
pub fn reproduce_one(name: Name, opts: &RunOptions) -> Result<Outcome, ReproError> {
    match name {
        Name::Handstand => crate::handstand::repro::reproduce(opts),
        Name::Reachable => crate::reachable::repro::reproduce(opts),
        Name::Snake => crate::snake::repro::reproduce(opts),
        Name::Study => crate::study::reproduce(opts),
        Name::Bodyimage => crate::bodyimage::reproduce(opts),
        Name::All => Err(ReproError::Other("`all` is not one reproduction".into())),
    }
}

/// The claims of `dir/<name>/`, re-judged (see [`runset::verify_dir`]).
pub fn verify_one(name: Name, root: &Path) -> Verified {
    let dir = root.join(name.dir());
    match name {
        Name::Handstand => runset::verify_dir(&dir, crate::handstand::repro::plan_of),
        Name::Reachable => runset::verify_dir(&dir, crate::reachable::repro::plan_of),
        Name::Snake => runset::verify_dir(&dir, crate::snake::repro::plan_of),
        Name::Study => runset::verify_dir(&dir, crate::study::plan_of),
        Name::Bodyimage => runset::verify_dir(&dir, crate::bodyimage::plan_of),
        Name::All => Verified::Broken("`all` is not one reproduction".into()),
    }
}

/// The summary of `reproduce all`: per reproduction its wall time and claims, then the
/// total.
pub fn summary_lines(rows: &[(&str, usize, usize, f64)], total_seconds: f64) -> Vec<String> {
    let mut out = vec!["summary:".to_owned()];
    for (n, pass, fail, secs) in rows {
        out.push(format!("  {n:<10} {secs:>7.1} s  {pass} pass, {fail} fail"));
    }
    let (p, f) = rows.iter().fold((0, 0), |a, s| (a.0 + s.1, a.1 + s.2));
    out.push(format!("  {:<10} {total_seconds:>7.1} s  {p} pass, {f} fail", "total"));
    out
}

fn tally(claims: &[Claim]) -> (usize, usize) {
    let fails = claims.iter().filter(|c| c.verdict == Verdict::Fail).count();
    (claims.len() - fails, fails)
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
            quiet,
        } => {
            if name == Name::All && config.is_some() {
                eprintln!("error: --config names one reproduction's file; use it with a single name");
                return ExitCode::from(2);
            }
            // Built once, before anything runs: every parallel loop uses the global pool.
            if let Some(j) = jobs {
                if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(j).build_global() {
                    eprintln!("error: --jobs {j}: {e}");
                    return ExitCode::from(2);
                }
            }
            if let Err(e) = crate::repro::check_out_dir(&out) {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
            let opts = RunOptions {
                out,
                config,
                seed,
                seeds,
                resume,
                shard,
                quiet,
            };
            let names: Vec<Name> = if name == Name::All { NAMES.to_vec() } else { vec![name] };
            let started = Instant::now();
            let mut failed = false;
            let mut summary = Vec::new();
            for n in names {
                let t = Instant::now();
                match reproduce_one(n, &opts) {
                    Ok(Outcome::Finished(claims)) => {
                        let (pass, fail) = tally(&claims);
                        println!(
                            "{}: {} claims, {pass} pass, {fail} fail → {} ({:.1} s)",
                            n.dir(),
                            claims.len(),
                            opts.dir(n.dir()).join("claims.csv").display(),
                            t.elapsed().as_secs_f64()
                        );
                        summary.push((n, pass, fail, t.elapsed().as_secs_f64()));
                    }
                    Ok(Outcome::AlreadyFinished(claims)) => {
                        let (pass, fail) = tally(&claims);
                        println!(
                            "{}: already finished, nothing to resume ({pass} claims pass, {fail} fail) → {}",
                            n.dir(),
                            opts.dir(n.dir()).display()
                        );
                    }
                    Ok(Outcome::Shard { runs }) => {
                        let (k, total) = opts.shard.unwrap_or((1, 1));
                        println!(
                            "{}: shard {k}/{total}: {runs} runs → {}; combine all {total} shards with `qdsega merge`",
                            n.dir(),
                            opts.dir(n.dir()).display()
                        );
                    }
                    Err(e) => {
                        eprintln!("error: {}: {e}", n.dir());
                        failed = true;
                    }
                }
            }
            if summary.len() > 1 {
                let rows: Vec<(&str, usize, usize, f64)> =
                    summary.iter().map(|(n, p, f, t)| (n.dir(), *p, *f, *t)).collect();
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
        Command::Verify { dir, report } => {
            let mut sections = Vec::new();
            let mut broken = Vec::new();
            for n in NAMES {
                match verify_one(n, &dir) {
                    Verified::Claims(c) => sections.push(claims::Section {
                        name: n.dir().to_owned(),
                        claims: Ok(c),
                    }),
                    Verified::Broken(why) => {
                        broken.push(format!("{}: {why}", n.dir()));
                        sections.push(claims::Section {
                            name: n.dir().to_owned(),
                            claims: Err(claims::ClaimsError::Broken(why)),
                        });
                    }
                }
            }
            print!("{}", claims::text_table(&sections));
            if let Some(report) = report {
                if !broken.is_empty() {
                    eprintln!(
                        "error: {} not updated: results are missing or broken:\n  {}",
                        report.display(),
                        broken.join("\n  ")
                    );
                    return ExitCode::from(3);
                }
                match claims::update_report(&report, &claims::markdown(&sections)) {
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
            }
            if !broken.is_empty() {
                eprintln!("verify: results missing or broken:\n  {}", broken.join("\n  "));
                return ExitCode::from(3);
            }
            let fails: usize = sections.iter().filter(|s| !s.passes()).count();
            if fails > 0 {
                eprintln!(
                    "verify: {fails} of {} reproductions have failing claims",
                    sections.len()
                );
                ExitCode::FAILURE
            } else {
                eprintln!("verify: every claim passes");
                ExitCode::SUCCESS
            }
        }
    }
}

/// `qdsega merge`: every reproduction some shard holds, merged into `out`.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<Vec<String>, ReproError> {
    let mut lines = Vec::new();
    for n in NAMES {
        let found = runset::read_shards(n.dir(), shards)?;
        if found.is_empty() {
            continue;
        }
        if found.len() != shards.len() {
            return Err(runset::RunError::Merge(format!(
                "{} of the {} directories given hold no shard of {}",
                shards.len() - found.len(),
                shards.len(),
                n.dir()
            ))
            .into());
        }
        let config = found[0].1.config.clone();
        let claims = match n {
            Name::Handstand => runset::merge(&crate::handstand::repro::plan_of(&config)?, &found, out)?,
            Name::Reachable => runset::merge(&crate::reachable::repro::plan_of(&config)?, &found, out)?,
            Name::Snake => runset::merge(&crate::snake::repro::plan_of(&config)?, &found, out)?,
            Name::Study => runset::merge(&crate::study::plan_of(&config)?, &found, out)?,
            Name::Bodyimage => runset::merge(&crate::bodyimage::plan_of(&config)?, &found, out)?,
            Name::All => {
                return Err(runset::RunError::Merge("`all` is not one reproduction".into()).into());
            }
        };
        let (pass, fail) = tally(&claims);
        lines.push(format!(
            "{}: merged {} shards → {} ({pass} claims pass, {fail} fail)",
            n.dir(),
            found.len(),
            out.join(n.dir()).display()
        ));
    }
    if lines.is_empty() {
        return Err(runset::RunError::Merge("no shard manifest (shard.ron) in the directories given".into()).into());
    }
    Ok(lines)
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
