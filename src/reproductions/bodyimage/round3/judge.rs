//! The claims of the body-image measurement's round 3 — BI6 (a trend) and BI7 (a level) for
//! each judged learner without a body image — judged from `snake.csv` and `chance.csv`
//! alone, so `qdsega verify` re-judges them. Each claim carries a chance control: where its
//! learner does not beat the chance reference (one-sided Fisher exact p < 0.05 on the
//! held-out seeds at that N), the verdict is `uninformative`.
//!
//! **BI6-L** (§5, "increase of DOF makes it difficult to learn"): with $k_N$ of $m_N$ runs of
//! a learner succeeding at N links, its slope is the least-squares slope over the N of the
//! empirical logit $\ln\frac{k_N + 0.5}{m_N - k_N + 0.5}$; $D = \text{slope}_L -
//! \text{slope}_{\text{QDSEGA}}$. Its 95% interval is the 2.5–97.5% quantiles
//! ([`quantile`]) of `bootstrap` resamples: in each, for L then QDSEGA, for each N in turn,
//! $m_N$ runs drawn with replacement from that learner's runs at that N (in seed order), by
//! `rng.random_range(0..m_N)` on the stream [`STREAM_BOOTSTRAP`] of `bootstrap_seed`, one
//! stream per claim. **Pass** when the upper end is below 0; **uninformative** when L does
//! not beat chance at the smallest N.
//!
//! **BI7-L-N**: L's median speed share at N is at least `share`; **uninformative** where L does
//! not beat chance at N, or where the chance runs on the development seeds (`chance.csv`)
//! reach `share` in `chance_share_rate` of their runs or more.

use std::path::Path;

use rand::Rng as _;

use super::config::BodyImageRound3Config;
use super::rows::{at, chance_summary, rate, summary, ChanceSummaryRow, Round3Row, Round3SummaryRow};
use qdsega_runset::claims::Claim;
use qdsega_runset::stats::quantile;
use qdsega_runset::{read_csv, ReproError};

/// The stream of BI6's bootstrap (of the seed `claims.bootstrap_seed`).
pub const STREAM_BOOTSTRAP: u64 = 20;

/// The claims again, from `snake.csv` and `chance.csv` in `dir` alone.
pub fn rejudge(cfg: &BodyImageRound3Config, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let snake: Vec<Round3Row> = read_csv(&dir.join("snake.csv"))?;
    let chance: Vec<Round3Row> = read_csv(&dir.join("chance.csv"))?;
    Ok(judge(cfg, &snake, &chance))
}

/// The least-squares slope of `y` on `x`.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// The empirical logit of `k` successes of `m`.
pub fn logit(k: usize, m: usize) -> f64 {
    qdsega::math::ln((k as f64 + 0.5) / ((m - k) as f64 + 0.5))
}

/// The per-link logit slope of success of `learner` over `links`, from its success flags per N.
fn slope_of(links: &[usize], flags: &[Vec<bool>]) -> f64 {
    let x: Vec<f64> = links.iter().map(|&n| n as f64).collect();
    let y: Vec<f64> = flags
        .iter()
        .map(|f| logit(f.iter().filter(|&&s| s).count(), f.len()))
        .collect();
    slope(&x, &y)
}

/// D = slope_L − slope_QDSEGA and its bootstrap interval (module docs).
pub fn slope_difference(
    links: &[usize],
    learner: &[Vec<bool>],
    qdsega: &[Vec<bool>],
    resamples: usize,
    seed: u64,
) -> (f64, f64, f64) {
    let d = slope_of(links, learner) - slope_of(links, qdsega);
    let mut rng = qdsega::rng::stream(seed, STREAM_BOOTSTRAP);
    let mut draws = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        let mut resample = |flags: &[Vec<bool>]| -> Vec<Vec<bool>> {
            flags
                .iter()
                .map(|f| (0..f.len()).map(|_| f[rng.random_range(0..f.len())]).collect())
                .collect()
        };
        let (l, q) = (resample(learner), resample(qdsega));
        draws.push(slope_of(links, &l) - slope_of(links, &q));
    }
    let lo = quantile(&draws, 0.025).unwrap_or(f64::NAN);
    let hi = quantile(&draws, 0.975).unwrap_or(f64::NAN);
    (d, lo, hi)
}

/// Success flags of `learner` at each of `links`, in seed order.
fn flags(rows: &[Round3Row], learner: &str, links: &[usize]) -> Vec<Vec<bool>> {
    links
        .iter()
        .map(|&n| {
            let mut mine = at(rows, learner, n);
            mine.sort_by_key(|r| r.seed);
            mine.iter().map(|r| r.success).collect()
        })
        .collect()
}

/// Round 3's claims from the held-out rows `snake` and the development chance rows `chance`.
pub fn judge(cfg: &BodyImageRound3Config, snake: &[Round3Row], chance: &[Round3Row]) -> Vec<Claim> {
    let c = &cfg.claims;
    let links = &cfg.snake_links;
    let names: Vec<String> = cfg.arm_names().iter().map(|s| s.to_string()).collect();
    let sum = summary(&names, &c.random, c.share, snake);
    let chance_sum = chance_summary(chance, c.share);
    let row =
        |l: &str, n: usize| -> Option<&Round3SummaryRow> { sum.iter().find(|r| r.learner == l && r.n_links == n) };
    let beats = |l: &str, n: usize| row(l, n).and_then(|r| r.beats_chance).unwrap_or(false);
    let seeds = format!(
        "seeds {}–{}",
        cfg.seeds.first,
        cfg.seeds.first + cfg.seeds.count as u64 - 1
    );
    let at_n = |l: &str, n: usize| -> String {
        let r = rate(snake, l, n);
        let p = row(l, n).and_then(|r| r.chance_p).unwrap_or(f64::NAN);
        format!("N={n} {}/{} (chance p {p:.3})", r.successes, r.runs)
    };
    let per = |l: &str| -> String { links.iter().map(|&n| at_n(l, n)).collect::<Vec<_>>().join("; ") };
    let mut out = Vec::new();
    for l in &c.judged {
        let (d, lo, hi) = slope_difference(
            links,
            &flags(snake, l, links),
            &flags(snake, &c.qdsega, links),
            c.bootstrap,
            c.bootstrap_seed,
        );
        let first = links[0];
        out.push(
            Claim::new(
                &format!("BI6-{l}"),
                "§5",
                "increase of DOF makes it difficult to learn without a body image: success falls with the links faster than with one",
                format!(
                    "{seeds}, snake: {l} {}; {} {}; logit slope difference {d:.3} per link, 95% bootstrap [{lo:.3}, {hi:.3}]",
                    per(l),
                    c.qdsega,
                    per(&c.qdsega)
                ),
                format!(
                    "the upper end < 0 ({} resamples); uninformative unless {l} beats {} at N = {first} (one-sided Fisher p < 0.05)",
                    c.bootstrap, c.random
                ),
                hi < 0.0,
            )
            .against_chance(beats(l, first)),
        );
    }
    for l in &c.judged {
        for &n in links {
            let med = row(l, n).map_or(f64::NAN, |r| r.share_median);
            let ch: Option<&ChanceSummaryRow> = chance_sum.iter().find(|r| r.n_links == n);
            let ch_rate = ch.map_or(f64::NAN, |r| r.share_rate);
            let informative = beats(l, n) && ch_rate < c.chance_share_rate;
            out.push(
                Claim::new(
                    &format!("BI7-{l}-{n}"),
                    "§5",
                    "§5 as a level: does a learner without a body image reach half the best gait's speed at N links? (§5 argues that more DOF make it harder)",
                    format!(
                        "{seeds}, {n} links: {l} median speed share {med:.3}; {}; chance runs reaching a share of {} on the development seeds: {}",
                        at_n(l, n),
                        c.share,
                        ch.map_or("none".to_owned(), |r| format!("{}/{}", r.share_reached, r.runs))
                    ),
                    format!(
                        "median share ≥ {}; uninformative unless {l} beats {} at N = {n} and the chance runs reach the share in < {:.0}% of runs",
                        c.share,
                        c.random,
                        100.0 * c.chance_share_rate
                    ),
                    med >= c.share,
                )
                .against_chance(informative),
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::config::{BodyImageRound3Config, Round3Claims};
    use super::super::rows::Round3Row;
    use super::*;
    use crate::reproductions::bodyimage::round2::config::SnakeArm;
    use qdsega_robots::bodyimage::policy::Inputs;
    use qdsega_robots::bodyimage::policy_arm::{ArsArm, PolicyArm, PolicyLearner};
    use qdsega_robots::bodyimage::snake::{SnakeLearner, TorqueSettings};
    use qdsega_runset::claims::Verdict;
    use qdsega_runset::config::SeedRange;

    fn cfg() -> BodyImageRound3Config {
        let arm = |name: &str, learner| SnakeArm {
            name: name.into(),
            learner,
            alpha: None,
            epsilon: None,
        };
        BodyImageRound3Config {
            snake_links: vec![3, 5, 7, 9],
            seeds: SeedRange { first: 100, count: 20 },
            snake_arms: vec![arm("q", SnakeLearner::Qdsega), arm("r", SnakeLearner::TorqueRandom)],
            policy_arms: vec![PolicyArm {
                name: "a".into(),
                learner: PolicyLearner::Ars(ArsArm {
                    step: 0.02,
                    noise: 0.01,
                    directions: 1,
                    top: 1,
                }),
                inputs: Inputs::State,
                budget_factor: 1.0,
            }],
            chance_seeds: SeedRange { first: 100, count: 20 },
            extra: None,
            torque: TorqueSettings::default(),
            success_progress: 0.1,
            budget_factor: 1.0,
            claims: Round3Claims {
                qdsega: "q".into(),
                random: "r".into(),
                judged: vec!["a".into()],
                share: 0.5,
                chance_share_rate: 0.05,
                bootstrap: 2000,
                bootstrap_seed: 3000,
            },
        }
    }

    /// `k[i]` successes of 20 at N = 3, 5, 7, 9 (the first ones by seed), each run's share `share`.
    fn rows(learner: &str, k: [usize; 4], share: f64) -> Vec<Round3Row> {
        let mut out = Vec::new();
        for (i, n) in [3, 5, 7, 9].into_iter().enumerate() {
            for s in 0..20 {
                out.push(Round3Row {
                    learner: learner.into(),
                    inputs: String::new(),
                    n_links: n,
                    seed: 100 + s,
                    torque_limit_nm: 1.0,
                    learning_s: 0.0,
                    progress_m: 0.0,
                    speed_m_per_s: 0.0,
                    speed_share: share,
                    success: (s as usize) < k[i],
                    curve: String::new(),
                    max_torque_nm: None,
                });
            }
        }
        out
    }

    #[test]
    fn the_summary_counts_runs_reaching_the_share_and_its_quartiles() {
        // BI.R44: snake_summary.csv's share_reached counts the runs at or above BI7's share
        // (spec: torque-random's rate on the held-out seeds is reported beside).
        let mut r = rows("torque-random", [0; 4], 0.1);
        for (i, x) in r.iter_mut().take(4).enumerate() {
            x.speed_share = [0.5, 0.49, 0.9, 0.5][i];
        }
        let s = summary(&["torque-random".to_owned()], "torque-random", 0.5, &r);
        assert_eq!(s[0].n_links, 3);
        assert_eq!(s[0].share_reached, 3);
        assert_eq!(s[1].share_reached, 0);
        assert!(s[0].chance_p.is_none() && (s[1].share_median - 0.1).abs() < 1e-12);
    }

    #[test]
    fn a_repeated_arm_name_is_refused_naming_its_field() {
        // BI.R43: two arms of one name are refused naming the field of the first of them,
        // whichever lists hold them; a ×10 arm at an N outside `snake_links` is refused.
        use qdsega::config::Validate;
        let mut c = cfg();
        c.validate().unwrap();
        c.policy_arms[0].name = "q".into();
        assert_eq!(c.validate().unwrap_err().field, "round3.snake_arms[0].name");
        let mut c = cfg();
        c.policy_arms.push(c.policy_arms[0].clone());
        assert_eq!(c.validate().unwrap_err().field, "round3.policy_arms[0].name");
        // The ×10 arm runs only at N whose v*(N) the run set measures.
        let mut c = cfg();
        c.extra = Some(super::super::config::Round3Extra {
            arms: vec![],
            links: vec![4],
            seeds: SeedRange { first: 100, count: 1 },
        });
        assert_eq!(c.validate().unwrap_err().field, "round3.extra.links");
    }

    #[test]
    fn slopes_logits_and_the_bootstrap_by_hand() {
        // BI.R40: the slope is least squares (hand value), the logit has its 0.5 corrections,
        // the bootstrap is the seed's and brackets a clear difference.
        assert!((slope(&[3.0, 5.0, 7.0, 9.0], &[1.0, 2.0, 3.0, 5.0]) - 0.65).abs() < 1e-12);
        assert!((logit(20, 20) - qdsega::math::ln(20.5 / 0.5)).abs() < 1e-15);
        assert_eq!(logit(10, 20), 0.0);
        let flat = vec![vec![true; 20]; 4];
        let falling: Vec<Vec<bool>> = [20, 12, 4, 0]
            .iter()
            .map(|&k| (0..20).map(|s| s < k).collect())
            .collect();
        let links = [3, 5, 7, 9];
        let (d, lo, hi) = slope_difference(&links, &falling, &flat, 2000, 3000);
        assert!(d < 0.0 && lo <= d && d <= hi && hi < 0.0, "{d} [{lo}, {hi}]");
        assert_eq!((d, lo, hi), slope_difference(&links, &falling, &flat, 2000, 3000));
        assert_ne!((lo, hi), {
            let (_, a, b) = slope_difference(&links, &falling, &flat, 2000, 3001);
            (a, b)
        });
    }

    #[test]
    fn a_claim_is_uninformative_where_its_learner_does_not_beat_chance() {
        // BI.R41: BI6 passes for a learner that falls while QDSEGA holds and that beats chance
        // at the smallest N; the same learner no better than chance at N = 3 is uninformative.
        // BI7 passes at a median share ≥ 0.5 where the learner beats chance; it is
        // uninformative where it does not, or where chance reaches the share in ≥ 5% of runs.
        let c = cfg();
        let mut snake = rows("q", [20; 4], 0.9);
        snake.extend(rows("r", [0, 0, 0, 20], 0.0));
        snake.extend(rows("a", [20, 6, 6, 20], 0.6));
        let chance = rows("r", [0; 4], 0.0);
        let v = |claims: &[Claim], id: &str| claims.iter().find(|c| c.id == id).unwrap().verdict;
        let j = judge(&c, &snake, &chance);
        let ids: Vec<&str> = j.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["BI6-a", "BI7-a-3", "BI7-a-5", "BI7-a-7", "BI7-a-9"]);
        // A dips to 6/20 at 5 and 7 links and is back at 20/20 at 9 (where random also has
        // 20/20): its slope is 0, and the difference's interval is not below 0.
        assert_eq!(v(&j, "BI6-a"), Verdict::Fail);
        assert_eq!(v(&j, "BI7-a-3"), Verdict::Pass);
        assert_eq!(v(&j, "BI7-a-9"), Verdict::Uninformative);
        let mut falling = rows("q", [20; 4], 0.9);
        falling.extend(rows("r", [0; 4], 0.0));
        falling.extend(rows("a", [20, 10, 4, 0], 0.4));
        let j = judge(&c, &falling, &chance);
        assert_eq!(v(&j, "BI6-a"), Verdict::Pass);
        assert_eq!(v(&j, "BI7-a-3"), Verdict::Fail);
        assert_eq!(v(&j, "BI7-a-9"), Verdict::Uninformative);
        // No better than chance at N = 3: BI6 says nothing.
        let mut chancy = rows("q", [20; 4], 0.9);
        chancy.extend(rows("r", [20, 0, 0, 0], 0.0));
        chancy.extend(rows("a", [20, 10, 4, 0], 0.6));
        assert_eq!(v(&judge(&c, &chancy, &chance), "BI6-a"), Verdict::Uninformative);
        // Chance runs reaching the share in 1 of 20 (5%) make BI7 uninformative there.
        let mut lucky = chance.clone();
        lucky.iter_mut().find(|r| r.n_links == 3).unwrap().speed_share = 0.5;
        assert_eq!(v(&judge(&c, &snake, &lucky), "BI7-a-3"), Verdict::Uninformative);
        assert_eq!(v(&judge(&c, &snake, &lucky), "BI7-a-5"), Verdict::Pass);
    }
}
