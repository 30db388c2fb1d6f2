//! The command line: `qdsega reproduce <name|all>` and `qdsega verify [DIR]`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::claims;
use crate::repro::{parse_seed_range, ReproError, RunOptions, NAMES};

/// QDSEGA reproduction harness (Ito & Matsuno, "Necessity of Body Image in Applying
/// Reinforcement Learning to Redundant Robots").
#[derive(Debug, Parser)]
#[command(name = "qdsega", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a reproduction (handstand, reachable, snake, or all) and write its results,
    /// figures and claims under OUT/NAME/.
    Reproduce {
        /// handstand | reachable | snake | all
        name: String,
        /// A RON config replacing the built-in one (reproductions/NAME/config.ron); it may
        /// give only the fields it changes.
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
        /// Resume the figure run from OUT/NAME/checkpoint.ron if it is there.
        #[arg(long)]
        resume: bool,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
        /// Threads for the parallel runs (seeds, sweeps, enumerations), at least 1. Default:
        /// all cores. Results do not depend on it.
        #[arg(long, value_name = "N", value_parser = parse_jobs)]
        jobs: Option<usize>,
    },
    /// Print every reproduction's claims; exit non-zero if any fails or is missing.
    Verify {
        /// The output root the reproductions wrote to.
        #[arg(default_value = "reproductions")]
        dir: PathBuf,
        /// Also regenerate the claims table between the markers of this Markdown file.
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
pub fn reproduce_one(name: &str, opts: &RunOptions) -> Result<Vec<claims::Claim>, ReproError> {
    match name {
        "handstand" => crate::handstand::repro::reproduce(opts),
        "reachable" => crate::reachable::repro::reproduce(opts),
        "snake" => crate::snake::repro::reproduce(opts),
        other => Err(ReproError::Other(format!(
            "unknown reproduction `{other}`: expected one of {} or all",
            NAMES.join(", ")
        ))),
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
            quiet,
            jobs,
        } => {
            // Built once, before anything runs: every parallel loop uses the global pool.
            if let Some(n) = jobs {
                if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
                    eprintln!("error: --jobs {n}: {e}");
                    return ExitCode::from(2);
                }
            }
            let names: Vec<&str> = if name == "all" {
                NAMES.to_vec()
            } else {
                vec![name.as_str()]
            };
            if name == "all" && config.is_some() {
                eprintln!("error: --config names one reproduction's file; use it with a single name");
                return ExitCode::from(2);
            }
            let opts = RunOptions {
                out,
                config,
                seed,
                seeds,
                resume,
                quiet,
            };
            let mut failed = false;
            for n in names {
                match reproduce_one(n, &opts) {
                    Ok(claims) => {
                        let fails = claims.iter().filter(|c| c.verdict == claims::Verdict::Fail).count();
                        println!(
                            "{n}: {} claims, {} pass, {fails} fail → {}",
                            claims.len(),
                            claims.len() - fails,
                            opts.dir(n).join("claims.csv").display()
                        );
                    }
                    Err(e) => {
                        eprintln!("error: {n}: {e}");
                        failed = true;
                    }
                }
            }
            if failed {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            }
        }
        Command::Verify { dir, report } => {
            let sections = claims::collect(&dir, &NAMES);
            print!("{}", claims::text_table(&sections));
            if let Some(report) = report {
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
            let fails: usize = sections.iter().filter(|s| !s.passes()).count();
            if fails > 0 {
                eprintln!(
                    "verify: {fails} of {} reproductions have failing or missing claims",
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
