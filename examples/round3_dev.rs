//! Development measurements of the body-image measurement's round 3 (spec/bodyimage.md,
//! *Round 3*), on development seeds only: every learning or chance run refuses a seed outside
//! 100–199.
//!
//! ```text
//! cargo run --release --example round3_dev -- gaits  OUT_DIR           # best_gait.csv: v*(N)
//! cargo run --release --example round3_dev -- arms   ARMS.ron OUT_DIR  # arms.csv: every arm, N, seed
//! cargo run --release --example round3_dev -- random OUT_DIR           # random.csv: torque-random, 100-199
//! cargo run --release --example round3_dev -- fall   OUT_DIR           # fall.csv: QDSEGA at 9 links
//! cargo run --release --example round3_dev -- select ARMS.ron OUT_DIR  # selection.csv, chance.csv, random_summary.csv
//! cargo run --release --example round3_dev -- why    ARMS.ron OUT_DIR  # why.csv: where a selected arm did not beat chance
//! cargo run --release --example round3_dev -- why-chance OUT_DIR       # why_chance.csv: why.csv against chance
//! cargo run --release --example round3_dev -- fall-summary OUT_DIR     # fall_summary.csv: fall.csv per variant
//! ```
//!
//! `why` takes each (selected arm, N) of `chance.csv` that did not beat chance and runs it
//! again two ways, each varying one suspected cause: on 20 more seeds (110–129) at the base
//! budget (is ten seeds' test too weak?), and on the same seeds 100–109 at ten times the
//! budget (does it need more experience?).
//!
//! The snake is round 2's (`reproductions/bodyimage/variants/round2.ron`: its torque
//! settings and success threshold, on the shipped snake); N = 3, 5, 7, 9. Runs spread over
//! the cores (rayon); each finished run is appended to `OUT_DIR/.NAME.partial`, so a killed
//! run resumes where it stopped, and the CSV is written whole (temporary file, renamed) in run
//! order. Every file is deterministic but `timing.csv` (wall seconds of this machine).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, ensure, Context};
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use qdsega_harness::reproductions::bodyimage::snake::{best_gait_grid, shipped_snake};
use qdsega_harness::reproductions::bodyimage::BodyImageConfig;
use qdsega_harness::runs::snake::gait::baseline;
use qdsega_robots::bodyimage::policy_arm::{run_policy, PolicyArm, PolicyRunRow};
use qdsega_robots::bodyimage::snake::{run_one, run_qdsega, SnakeDevConfig, SnakeLearner, SnakeRunRow};
use qdsega_robots::snake::body::JointLevels;
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_runset::stats::{beats_chance, fisher_greater, quantile};

const LINKS: [usize; 4] = [3, 5, 7, 9];
/// The arms' development seeds.
const ARM_SEEDS: std::ops::Range<u64> = 100..110;
/// The chance measurements' development seeds.
const RANDOM_SEEDS: std::ops::Range<u64> = 100..200;
/// QDSEGA's fall at 9 links: its development seeds.
const FALL_SEEDS: std::ops::Range<u64> = 100..120;
/// The speed share the level claim BI7 asks for, and the rate of chance runs reaching it above
/// which BI7 is uninformative at that N.
const SHARE: f64 = 0.5;
const CHANCE_RATE: f64 = 0.05;
const ROUND2: &str = "reproductions/bodyimage/variants/round2.ron";

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["gaits", out] => gaits(Path::new(out)),
        ["arms", arms, out] => arms_runs(Path::new(arms), Path::new(out)),
        ["random", out] => random(Path::new(out)),
        ["fall", out] => fall(Path::new(out)),
        ["select", arms, out] => select(Path::new(arms), Path::new(out)),
        ["why", arms, out] => why(Path::new(arms), Path::new(out)),
        ["why-chance", out] => why_chance(Path::new(out)),
        ["fall-summary", out] => fall_summary(Path::new(out)),
        _ => bail!(
            "usage: round3_dev gaits|random|fall|why-chance|fall-summary OUT_DIR, or round3_dev arms|select|why ARMS.ron OUT_DIR"
        ),
    }
}

/// The arms file: the registered hyper-parameter arms, in the spec's order.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Arms {
    arms: Vec<PolicyArm>,
}

fn load_arms(path: &Path) -> anyhow::Result<Vec<PolicyArm>> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let a: Arms = ron::from_str(&text).with_context(|| format!("{}: malformed arms file", path.display()))?;
    for (i, arm) in a.arms.iter().enumerate() {
        ensure!(
            a.arms.iter().filter(|b| b.name == arm.name).count() == 1,
            "{}: arms[{i}].name `{}` is not unique",
            path.display(),
            arm.name
        );
    }
    Ok(a.arms)
}

/// Round 2's snake runs' settings on the shipped snake.
fn round2_config() -> anyhow::Result<SnakeDevConfig> {
    let cfg: BodyImageConfig = qdsega_runset::config::load_onto(
        Path::new(ROUND2),
        qdsega_harness::reproductions::bodyimage::DEFAULT_CONFIG,
    )?;
    let r2 = cfg.round2.context("round2.ron has no round2 section")?;
    Ok(SnakeDevConfig {
        base: Some(shipped_snake()),
        torque: r2.torque,
        success_progress: r2.success_progress,
        budget_factor: r2.budget_factor,
        ..SnakeDevConfig::default()
    })
}

fn development(seeds: &std::ops::Range<u64>) -> anyhow::Result<()> {
    ensure!(
        seeds.start >= 100 && seeds.end <= 200,
        "seeds {seeds:?} lie outside the development seeds 100-199"
    );
    Ok(())
}

/// Writes `rows` to `path` whole: a temporary file, renamed.
fn write_rows<T: Serialize>(path: &Path, rows: &[T]) -> anyhow::Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut w = csv::Writer::from_path(&tmp).with_context(|| tmp.display().to_string())?;
        for r in rows {
            w.serialize(r)?;
        }
        w.flush()?;
    }
    std::fs::rename(&tmp, path).with_context(|| path.display().to_string())?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn read_rows<T: DeserializeOwned>(path: &Path) -> anyhow::Result<Vec<T>> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("{} (run its subcommand first)", path.display()))?;
    r.deserialize()
        .enumerate()
        .map(|(i, row)| row.with_context(|| format!("{}: row {}", path.display(), i + 2)))
        .collect()
}

/// One run's wall time.
#[derive(Debug, Serialize, Deserialize)]
struct Timing {
    run: usize,
    label: String,
    wall_s: f64,
}

/// Runs `f` over `runs` on every core, resuming from `OUT/.NAME.partial` (one finished run a
/// line: its index, label and row), and returns the rows in run order with their wall times.
fn run_resumable<K: Sync, R: Serialize + DeserializeOwned + Send>(
    out: &Path,
    name: &str,
    runs: &[K],
    label: impl Fn(&K) -> String + Sync,
    f: impl Fn(&K) -> anyhow::Result<R> + Sync,
) -> anyhow::Result<Vec<(R, Timing)>> {
    std::fs::create_dir_all(out)?;
    let partial: PathBuf = out.join(format!(".{name}.partial"));
    let mut done: Vec<Option<(R, Timing)>> = (0..runs.len()).map(|_| None).collect();
    if let Ok(text) = std::fs::read_to_string(&partial) {
        // A line cut short by a kill is dropped and its run made again.
        for line in text.lines() {
            let Ok((t, row)) = ron::from_str::<(Timing, R)>(line) else {
                continue;
            };
            if t.run < runs.len() && t.label == label(&runs[t.run]) {
                let i = t.run;
                done[i] = Some((row, t));
            }
        }
    }
    let todo: Vec<usize> = (0..runs.len()).filter(|&i| done[i].is_none()).collect();
    eprintln!(
        "{name}: {} runs, {} done before, {} to run",
        runs.len(),
        runs.len() - todo.len(),
        todo.len()
    );
    let file = Mutex::new(std::fs::OpenOptions::new().create(true).append(true).open(&partial)?);
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let t0 = Instant::now();
    let new: Vec<anyhow::Result<(usize, R, Timing)>> = todo
        .par_iter()
        .map(|&i| {
            let t = Instant::now();
            let row = f(&runs[i]).with_context(|| label(&runs[i]))?;
            let timing = Timing {
                run: i,
                label: label(&runs[i]),
                wall_s: t.elapsed().as_secs_f64(),
            };
            let line = ron::to_string(&(&timing, &row))?;
            let mut w = file.lock().expect("the partial file's lock");
            writeln!(w, "{line}")?;
            w.flush()?;
            let k = finished.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
            eprintln!(
                "[{k}/{}] {} in {:.1} s ({:.0} s so far)",
                todo.len(),
                timing.label,
                timing.wall_s,
                t0.elapsed().as_secs_f64()
            );
            Ok((i, row, timing))
        })
        .collect();
    for r in new {
        let (i, row, t) = r?;
        done[i] = Some((row, t));
    }
    let rows = done.into_iter().map(|d| d.expect("every run done")).collect();
    Ok(rows)
}

fn finish<R: Serialize>(out: &Path, name: &str, rows: Vec<(R, Timing)>) -> anyhow::Result<()> {
    let (rows, timing): (Vec<R>, Vec<Timing>) = rows.into_iter().unzip();
    write_rows(&out.join(format!("{name}.csv")), &rows)?;
    write_rows(&out.join(format!("{name}_timing.csv")), &timing)?;
    std::fs::remove_file(out.join(format!(".{name}.partial")))?;
    Ok(())
}

/// v*(N): the fastest gait of the baseline grid at N links.
#[derive(Debug, Serialize, Deserialize)]
struct BestGait {
    n_links: usize,
    torque_limit_nm: f64,
    grid_points: usize,
    speed_m_per_s: f64,
    amplitude_deg: f64,
    phase_offset_deg: f64,
    frequency: f64,
    max_tracking_error_deg: f64,
}

fn gaits(out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let rows: Vec<anyhow::Result<BestGait>> = LINKS
        .par_iter()
        .map(|&n| {
            let (setup, grid) = best_gait_grid(n)?;
            let g = baseline(&setup, &grid)?;
            let b = g.best_point().context("no finite gait")?;
            Ok(BestGait {
                n_links: n,
                torque_limit_nm: setup.lower.torque_limit,
                grid_points: g.points.len(),
                speed_m_per_s: b.speed,
                amplitude_deg: b.undulation.amplitude.to_degrees(),
                phase_offset_deg: b.undulation.phase_offset.to_degrees(),
                frequency: b.undulation.frequency,
                max_tracking_error_deg: b.max_tracking_error.to_degrees(),
            })
        })
        .collect();
    let rows: Vec<BestGait> = rows.into_iter().collect::<anyhow::Result<_>>()?;
    write_rows(&out.join("best_gait.csv"), &rows)
}

fn arms_runs(arms_file: &Path, out: &Path) -> anyhow::Result<()> {
    development(&ARM_SEEDS)?;
    let arms = load_arms(arms_file)?;
    let cfg = round2_config()?;
    let mut runs = Vec::new();
    for arm in &arms {
        for n in LINKS {
            for seed in ARM_SEEDS {
                runs.push((arm, n, seed));
            }
        }
    }
    let rows = run_resumable(
        out,
        "arms",
        &runs,
        |(a, n, s)| format!("{} N {n} seed {s}", a.name),
        |&(a, n, s)| Ok(run_policy(&cfg, n, a, s)?),
    )?;
    finish(out, "arms", rows)
}

fn random(out: &Path) -> anyhow::Result<()> {
    development(&RANDOM_SEEDS)?;
    let cfg = round2_config()?;
    let runs: Vec<(usize, u64)> = LINKS.iter().flat_map(|&n| RANDOM_SEEDS.map(move |s| (n, s))).collect();
    let rows = run_resumable(
        out,
        "random",
        &runs,
        |(n, s)| format!("torque-random N {n} seed {s}"),
        |&(n, s)| Ok(run_one(&cfg, n, SnakeLearner::TorqueRandom, s)?),
    )?;
    finish(out, "random", rows)
}

/// QDSEGA's fall at 9 links: each suspected cause varied alone.
const FALL: [&str; 5] = ["shipped", "episodes-x9/5", "levels-5", "levels-9", "limit-x1.5"];

fn fall_setup(variant: &str) -> anyhow::Result<SnakeSetup> {
    let mut base = shipped_snake();
    match variant {
        "episodes-x9/5" => base.qdsega.learning.episodes = base.qdsega.learning.episodes * 9 / 5,
        "levels-5" => {
            base.levels = JointLevels {
                levels: 5,
                min_deg: -60.0,
                step_deg: 30.0,
            }
        }
        "levels-9" => {
            base.levels = JointLevels {
                levels: 9,
                min_deg: -60.0,
                step_deg: 15.0,
            }
        }
        _ => {}
    }
    let mut s = SnakeSetup::for_links(&base, 9)?;
    if variant == "limit-x1.5" {
        s.lower.torque_limit *= 1.5;
    }
    Ok(s)
}

fn fall(out: &Path) -> anyhow::Result<()> {
    development(&FALL_SEEDS)?;
    let success = round2_config()?.success_progress;
    let runs: Vec<(&str, u64)> = FALL.iter().flat_map(|&v| FALL_SEEDS.map(move |s| (v, s))).collect();
    let rows = run_resumable(
        out,
        "fall",
        &runs,
        |(v, s)| format!("snake-qdsega/{v} N 9 seed {s}"),
        |&(v, s)| {
            let setup = fall_setup(v)?;
            let mut row = SnakeRunRow::before(SnakeLearner::Qdsega, 9, s, setup.lower.torque_limit);
            run_qdsega(&setup, &mut row, s)?;
            row.learner = format!("snake-qdsega/{v}");
            row.speed_m_per_s = row.progress_m / setup.episode_seconds();
            row.success = row.progress_m >= success;
            Ok(row)
        },
    )?;
    finish(out, "fall", rows)
}

/// One variant of QDSEGA's fall at 9 links (`fall.csv`): its successes and median progress.
#[derive(Debug, Serialize)]
struct FallSummary {
    learner: String,
    n_links: usize,
    runs: usize,
    successes: usize,
    progress_median_m: f64,
}

fn fall_summary(out: &Path) -> anyhow::Result<()> {
    let rows: Vec<SnakeRunRow> = read_rows(&out.join("fall.csv"))?;
    let mut table: Vec<FallSummary> = Vec::new();
    for r in &rows {
        if !table.iter().any(|t| t.learner == r.learner) {
            let mine: Vec<&SnakeRunRow> = rows.iter().filter(|x| x.learner == r.learner).collect();
            let progress: Vec<f64> = mine.iter().map(|x| x.progress_m).collect();
            table.push(FallSummary {
                learner: r.learner.clone(),
                n_links: r.n_links,
                runs: mine.len(),
                successes: mine.iter().filter(|x| x.success).count(),
                progress_median_m: quantile(&progress, 0.5).unwrap_or(f64::NAN),
            });
        }
    }
    write_rows(&out.join("fall_summary.csv"), &table)
}

/// One arm's development result: successes and median speed share at each N.
#[derive(Debug, Serialize)]
struct Selection {
    arm: String,
    learner: String,
    successes_3: usize,
    successes_5: usize,
    successes_7: usize,
    successes_9: usize,
    successes: usize,
    median_share_3: f64,
    median_share_5: f64,
    median_share_7: f64,
    median_share_9: f64,
    median_share_sum: f64,
    selected: bool,
}

/// A selected arm against chance on the same development seeds.
#[derive(Debug, Serialize)]
struct Chance {
    arm: String,
    n_links: usize,
    successes: usize,
    runs: usize,
    random_successes: usize,
    random_runs: usize,
    fisher_p: f64,
    beats_chance: bool,
}

/// torque-random at each N on 100–199: its success rate and how often it reaches BI7's share.
#[derive(Debug, Serialize)]
struct RandomSummary {
    n_links: usize,
    runs: usize,
    successes: usize,
    share_at_least_half: usize,
    share_rate: f64,
    bi7_informative: bool,
    best_gait_m_per_s: f64,
}

fn select(arms_file: &Path, out: &Path) -> anyhow::Result<()> {
    let arms = load_arms(arms_file)?;
    let gaits: Vec<BestGait> = read_rows(&out.join("best_gait.csv"))?;
    let best = |n: usize| -> anyhow::Result<f64> {
        let g = gaits
            .iter()
            .find(|g| g.n_links == n)
            .with_context(|| format!("best_gait.csv has no N = {n}"))?;
        ensure!(
            g.speed_m_per_s > 0.0,
            "best_gait.csv: v*({n}) = {} is not positive",
            g.speed_m_per_s
        );
        Ok(g.speed_m_per_s)
    };
    let rows: Vec<PolicyRunRow> = read_rows(&out.join("arms.csv"))?;
    let random: Vec<SnakeRunRow> = read_rows(&out.join("random.csv"))?;
    let mut sel = Vec::new();
    for arm in &arms {
        let mine: Vec<&PolicyRunRow> = rows.iter().filter(|r| r.arm == arm.name).collect();
        ensure!(
            mine.len() == LINKS.len() * ARM_SEEDS.count(),
            "arms.csv has {} rows of arm {}, not {}",
            mine.len(),
            arm.name,
            LINKS.len() * ARM_SEEDS.count()
        );
        let mut k = [0; 4];
        let mut m = [0.0; 4];
        for (i, n) in LINKS.iter().enumerate() {
            let at: Vec<&&PolicyRunRow> = mine.iter().filter(|r| r.n_links == *n).collect();
            k[i] = at.iter().filter(|r| r.success).count();
            let v = best(*n)?;
            let shares: Vec<f64> = at.iter().map(|r| r.speed_m_per_s / v).collect();
            m[i] = quantile(&shares, 0.5).context("no shares")?;
        }
        sel.push(Selection {
            arm: arm.name.clone(),
            learner: arm.learner.label().to_owned(),
            successes_3: k[0],
            successes_5: k[1],
            successes_7: k[2],
            successes_9: k[3],
            successes: k.iter().sum(),
            median_share_3: m[0],
            median_share_5: m[1],
            median_share_7: m[2],
            median_share_9: m[3],
            median_share_sum: m.iter().sum(),
            selected: false,
        });
    }
    // The rule: most pooled successes; then the larger sum of median shares; then the first.
    for learner in ["ars", "cma"] {
        let mut pick: Option<usize> = None;
        for (i, s) in sel.iter().enumerate().filter(|(_, s)| s.learner == learner) {
            let better = match pick {
                None => true,
                Some(j) => {
                    let b = &sel[j];
                    s.successes > b.successes || (s.successes == b.successes && s.median_share_sum > b.median_share_sum)
                }
            };
            if better {
                pick = Some(i);
            }
        }
        if let Some(i) = pick {
            sel[i].selected = true;
        }
    }
    let random_at = |n: usize, seeds: &std::ops::Range<u64>| -> Vec<&SnakeRunRow> {
        random
            .iter()
            .filter(|r| r.n_links == n && seeds.contains(&r.seed))
            .collect()
    };
    let mut chance = Vec::new();
    for s in sel.iter().filter(|s| s.selected) {
        for (i, n) in LINKS.iter().enumerate() {
            let k = [s.successes_3, s.successes_5, s.successes_7, s.successes_9][i];
            let r = random_at(*n, &ARM_SEEDS);
            let kr = r.iter().filter(|r| r.success).count();
            let p = fisher_greater((k, ARM_SEEDS.count()), (kr, r.len()));
            chance.push(Chance {
                arm: s.arm.clone(),
                n_links: *n,
                successes: k,
                runs: ARM_SEEDS.count(),
                random_successes: kr,
                random_runs: r.len(),
                fisher_p: p,
                beats_chance: beats_chance((k, ARM_SEEDS.count()), (kr, r.len())),
            });
        }
    }
    let mut summary = Vec::new();
    for n in LINKS {
        let r = random_at(n, &RANDOM_SEEDS);
        ensure!(
            r.len() == RANDOM_SEEDS.count(),
            "random.csv has {} rows at N = {n}",
            r.len()
        );
        let v = best(n)?;
        let hits = r.iter().filter(|r| r.speed_m_per_s / v >= SHARE).count();
        let rate = hits as f64 / r.len() as f64;
        summary.push(RandomSummary {
            n_links: n,
            runs: r.len(),
            successes: r.iter().filter(|r| r.success).count(),
            share_at_least_half: hits,
            share_rate: rate,
            bi7_informative: rate < CHANCE_RATE,
            best_gait_m_per_s: v,
        });
    }
    write_rows(&out.join("selection.csv"), &sel)?;
    write_rows(&out.join("chance.csv"), &chance)?;
    write_rows(&out.join("random_summary.csv"), &summary)
}

/// A row of `chance.csv` as `why` reads it.
#[derive(Debug, Deserialize)]
struct ChanceIn {
    arm: String,
    n_links: usize,
    beats_chance: bool,
}

/// `why`'s seeds: more seeds at the base budget, and the arms' seeds at ten times it.
const WHY_SEEDS: std::ops::Range<u64> = 110..130;
const WHY_FACTOR: f64 = 10.0;

fn why(arms_file: &Path, out: &Path) -> anyhow::Result<()> {
    development(&WHY_SEEDS)?;
    let arms = load_arms(arms_file)?;
    let cfg = round2_config()?;
    let chance: Vec<ChanceIn> = read_rows(&out.join("chance.csv"))?;
    let mut runs: Vec<(PolicyArm, usize, u64)> = Vec::new();
    for c in chance.iter().filter(|c| !c.beats_chance) {
        let arm = arms.iter().find(|a| a.name == c.arm).with_context(|| {
            format!(
                "chance.csv names arm {} that {} does not hold",
                c.arm,
                arms_file.display()
            )
        })?;
        for seed in WHY_SEEDS {
            runs.push((arm.clone(), c.n_links, seed));
        }
        let mut more = arm.clone();
        more.name = format!("{}-x10", arm.name);
        more.budget_factor = WHY_FACTOR;
        for seed in ARM_SEEDS {
            runs.push((more.clone(), c.n_links, seed));
        }
    }
    let rows = run_resumable(
        out,
        "why",
        &runs,
        |(a, n, s)| format!("{} N {n} seed {s}", a.name),
        |(a, n, s)| Ok(run_policy(&cfg, *n, a, *s)?),
    )?;
    finish(out, "why", rows)
}

/// One (arm, N) of `why.csv` against the chance reference on the same seeds.
#[derive(Debug, Serialize)]
struct WhyChance {
    arm: String,
    n_links: usize,
    budget_s: f64,
    first_seed: u64,
    runs: usize,
    successes: usize,
    random_successes: usize,
    random_runs: usize,
    fisher_p: f64,
    beats_chance: bool,
}

fn why_chance(out: &Path) -> anyhow::Result<()> {
    let rows: Vec<PolicyRunRow> = read_rows(&out.join("why.csv"))?;
    let random: Vec<SnakeRunRow> = read_rows(&out.join("random.csv"))?;
    let mut keys: Vec<(String, usize)> = Vec::new();
    for r in &rows {
        if !keys.contains(&(r.arm.clone(), r.n_links)) {
            keys.push((r.arm.clone(), r.n_links));
        }
    }
    let mut table = Vec::new();
    for (arm, n) in keys {
        let mine: Vec<&PolicyRunRow> = rows.iter().filter(|r| r.arm == arm && r.n_links == n).collect();
        let seeds: Vec<u64> = mine.iter().map(|r| r.seed).collect();
        let chance: Vec<&SnakeRunRow> = random
            .iter()
            .filter(|r| r.n_links == n && seeds.contains(&r.seed))
            .collect();
        ensure!(
            chance.len() == seeds.len(),
            "random.csv lacks some of the seeds of {arm} at N = {n}"
        );
        let k = mine.iter().filter(|r| r.success).count();
        let kr = chance.iter().filter(|r| r.success).count();
        table.push(WhyChance {
            arm,
            n_links: n,
            budget_s: mine[0].budget_s,
            first_seed: seeds.iter().copied().min().unwrap_or(0),
            runs: mine.len(),
            successes: k,
            random_successes: kr,
            random_runs: chance.len(),
            fisher_p: fisher_greater((k, mine.len()), (kr, chance.len())),
            beats_chance: beats_chance((k, mine.len()), (kr, chance.len())),
        });
    }
    write_rows(&out.join("why_chance.csv"), &table)
}
