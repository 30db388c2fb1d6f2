//! The study's round-2 claims (spec/study.md, *Round 2*), judged from the rows of
//! `round2_runs.csv` alone so that `verify` re-judges them: H1r–H6r of one run under a
//! reading of the table's size ([`judge_r2`]), every arm's rates ranked by the selection rule
//! fixed before screening ([`summaries`]), and the claims `SEL-r2`, `H<k>-r2`,
//! `H<k>-r2-literal` and `H<k>-r2-first-reading` ([`judge`]).

use std::path::Path;

use super::config::{R2Claims, R2Stage, SizeReading, StudyRound2Config, HELDOUT_BESIDE};
use super::rows::{R2Row, R2Summary};
use qdsega_runset::claims::Claim;
use qdsega_runset::stats::{quantile, Rate};
use qdsega_runset::{read_csv, ReproError};

/// What the judge finds in round 2's rows.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRound2Judgement {
    /// `SEL-r2` and the held-out claims (none before an arm is chosen).
    pub claims: Vec<Claim>,
    /// Every arm's summary (`round2.csv`), development arms ranked.
    pub summaries: Vec<R2Summary>,
}

/// H1r–H6r of one run under a reading of the table's size (spec/study.md, *Round 2*).
pub fn judge_r2(row: &R2Row, c: &R2Claims, reading: SizeReading) -> [bool; 6] {
    let (first, at_success, peak, peak_from, last) = row.sizes(reading);
    let h1 = row.first_gain == 0.0 && row.first_goal_episodes == 0;
    // A run that never succeeds has no generation of first success: it fails H2r.
    let h2 = at_success.is_some_and(|s| s as f64 >= c.h2_min_growth * first as f64);
    let h3 = row.first_success.is_some_and(|g| g <= c.h3_latest_generation);
    let h4 = row.max_gain > 0.0
        && peak_from > 0
        && last as f64 <= c.h4_max_final_size_ratio * peak_from as f64
        && row
            .mean_gain_from
            .is_some_and(|m| m >= c.h4_min_gain_ratio * row.max_gain);
    let (lo, hi) = c.h5_size_range;
    let h5 = (lo..=hi).contains(&(peak as f64));
    [h1, h2, h3, h4, h5, row.success]
}

/// The claims' wording: (source, what the paper says, tolerance) of H1r–H6r.
pub fn wording(c: &R2Claims) -> [(&'static str, &'static str, String); 6] {
    let (lo, hi) = c.h5_size_range;
    [
        ("Fig. 7", "at first the gain is 0: the task has not been realised", "generation 1: gain 0 and no goal episode".into()),
        (
            "Fig. 7",
            "then the size of subset increases automatically (while the gain is 0)",
            format!(
                "the task is realised and the table at the generation of first success ≥ {} × generation 1's (never realised: fail)",
                c.h2_min_growth
            ),
        ),
        (
            "Fig. 7",
            "in the 2nd generation the task is realised",
            format!("first goal episode in generation ≤ {}", c.h3_latest_generation),
        ),
        (
            "Fig. 7",
            "after the 3rd generation the size of subset is decreased to necessary size but the gain is kept at a high level",
            format!(
                "from generation {} on: final / peak table ≤ {}, mean gain ≥ {} × the best gain (never realised: fail)",
                c.h4_from_generation, c.h4_max_final_size_ratio, c.h4_min_gain_ratio
            ),
        ),
        ("§6.3", "the maximum size of the subset is about 10000", format!("peak table in [{lo}, {hi}]")),
        (
            "Fig. 6",
            "the acquired behaviour accomplishes the task using realisable actions only",
            "the final greedy behaviour reaches the goal, no penalty, every move re-checked".into(),
        ),
    ]
}

/// The per-arm summaries, development arms ranked by the selection rule (spec/study.md):
/// most claims passing, then the larger sum of rates, then the fewer learning steps, then
/// the earlier arm.
pub fn summaries(rows: &[R2Row], order: &[(String, R2Stage)], c: &R2Claims, reading: SizeReading) -> Vec<R2Summary> {
    let other = match reading {
        SizeReading::Dense => SizeReading::Visited,
        SizeReading::Visited => SizeReading::Dense,
    };
    let mut out: Vec<R2Summary> = order
        .iter()
        .map(|(name, stage)| {
            let mine: Vec<&R2Row> = rows.iter().filter(|r| &r.arm == name && r.stage == *stage).collect();
            let n = mine.len();
            let v: Vec<[bool; 6]> = mine.iter().map(|r| judge_r2(r, c, reading)).collect();
            let o: Vec<[bool; 6]> = mine.iter().map(|r| judge_r2(r, c, other)).collect();
            let rate = |k: usize| Rate::wilson(v.iter().filter(|x| x[k]).count(), n);
            let share = |k: usize, w: &[[bool; 6]]| w.iter().filter(|x| x[k]).count() as f64 / n.max(1) as f64;
            let by = |g: usize| {
                mine.iter().filter(|r| r.first_success.is_some_and(|f| f <= g)).count() as f64 / n.max(1) as f64
            };
            let med = |xs: Vec<f64>| quantile(&xs, 0.5);
            let rates: Vec<Rate> = (0..6).map(rate).collect();
            R2Summary {
                arm: name.clone(),
                stage: *stage,
                runs: n,
                h1: rates[0].rate,
                h1_lo: rates[0].lo,
                h2: rates[1].rate,
                h2_lo: rates[1].lo,
                h3: rates[2].rate,
                h3_lo: rates[2].lo,
                h4: rates[3].rate,
                h4_lo: rates[3].lo,
                h5: rates[4].rate,
                h5_lo: rates[4].lo,
                h6: rates[5].rate,
                h6_lo: rates[5].lo,
                passing: rates.iter().filter(|r| r.lo >= c.min_rate).count(),
                rate_sum: rates.iter().map(|r| r.rate).sum(),
                h2_other: share(1, &o),
                h4_other: share(3, &o),
                h5_other: share(4, &o),
                success_by_1: by(1),
                success_by_2: by(2),
                success_by_3: by(3),
                success_by_4: by(4),
                first_success_median: med(mine.iter().filter_map(|r| r.first_success).map(|g| g as f64).collect()),
                size_first_median: med(mine.iter().map(|r| r.size_first as f64).collect()),
                growth_median: med(mine
                    .iter()
                    .filter_map(|r| r.size_at_success.map(|s| s as f64 / r.size_first.max(1) as f64))
                    .collect()),
                size_peak_median: med(mine.iter().map(|r| r.size_peak as f64).collect()),
                actions_first_median: med(mine.iter().map(|r| r.actions_first as f64).collect()),
                actions_second_median: med(mine.iter().filter_map(|r| r.actions_second).map(|a| a as f64).collect()),
                unused_first_median: med(mine.iter().map(|r| r.unused_first as f64).collect()),
                learning_steps_per_run: mine.iter().map(|r| r.learning_steps as f64).sum::<f64>() / n.max(1) as f64,
                rank: None,
            }
        })
        .collect();
    let mut dev: Vec<usize> = (0..out.len()).filter(|&i| out[i].stage == R2Stage::Dev).collect();
    dev.sort_by(|&a, &b| {
        let (x, y) = (&out[a], &out[b]);
        y.passing
            .cmp(&x.passing)
            .then(y.rate_sum.total_cmp(&x.rate_sum))
            .then(x.learning_steps_per_run.total_cmp(&y.learning_steps_per_run))
            .then(a.cmp(&b))
    });
    for (k, &i) in dev.iter().enumerate() {
        out[i].rank = Some(k + 1);
    }
    out
}

/// The judgement of round 2's rows: every arm's summary in run order (development arms in
/// config order, then — once an arm is chosen — the chosen one, `literal` and
/// `first-reading` on the held-out seeds), and the claims.
pub fn judge(round2: &StudyRound2Config, rows: &[R2Row]) -> StudyRound2Judgement {
    let mut order: Vec<(String, R2Stage)> = round2.arms.iter().map(|a| (a.name.clone(), R2Stage::Dev)).collect();
    if let Some(chosen) = &round2.chosen {
        order.push((chosen.clone(), R2Stage::Heldout));
        order.extend(HELDOUT_BESIDE.iter().map(|(n, _)| ((*n).to_owned(), R2Stage::Heldout)));
    }
    let summaries = summaries(rows, &order, &round2.claims, round2.size_reading);
    StudyRound2Judgement {
        claims: claims(round2, rows, &summaries),
        summaries,
    }
}

/// The claims from the rows and the summaries: `SEL-r2` (the chosen arm is the rule's pick
/// on the development rows), then `H<k>-r2` of the chosen arm and `H<k>-r2-literal`,
/// `H<k>-r2-first-reading` beside it; none before an arm is chosen.
fn claims(round2: &StudyRound2Config, rows: &[R2Row], sums: &[R2Summary]) -> Vec<Claim> {
    let c = &round2.claims;
    let mut out = Vec::new();
    let Some(chosen) = &round2.chosen else {
        return out;
    };
    let pick = sums.iter().find(|s| s.rank == Some(1));
    out.push(Claim::new(
        "SEL-r2",
        "spec/study.md (ours: protocol)",
        "the chosen configuration is the one the pre-registered rule selects on the development seeds",
        format!(
            "rule's pick `{}` ({} claims passing, rate sum {:.3}); chosen `{chosen}`",
            pick.map_or("-", |p| p.arm.as_str()),
            pick.map_or(0, |p| p.passing),
            pick.map_or(0.0, |p| p.rate_sum)
        ),
        "chosen = the rule's pick".into(),
        pick.is_some_and(|p| &p.arm == chosen),
    ));
    let words = wording(c);
    let (lo, hi) = (
        round2.heldout_seeds.first,
        round2.heldout_seeds.first + round2.heldout_seeds.count as u64 - 1,
    );
    let other = match round2.size_reading {
        SizeReading::Dense => "visited",
        SizeReading::Visited => "dense",
    };
    for (suffix, name) in [
        ("", chosen.as_str()),
        ("-literal", "literal"),
        ("-first-reading", "first-reading"),
    ] {
        let mine: Vec<&R2Row> = rows
            .iter()
            .filter(|r| r.arm == name && r.stage == R2Stage::Heldout)
            .collect();
        let v: Vec<[bool; 6]> = mine.iter().map(|r| judge_r2(r, c, round2.size_reading)).collect();
        let s = sums.iter().find(|s| s.arm == name && s.stage == R2Stage::Heldout);
        for (k, (source, paper, tolerance)) in words.iter().enumerate() {
            let rate = Rate::wilson(v.iter().filter(|x| x[k]).count(), v.len());
            let beside = match (k, s) {
                (1, Some(s)) => format!("; {other} reading {:.2}", s.h2_other),
                (3, Some(s)) => format!("; {other} reading {:.2}", s.h4_other),
                (4, Some(s)) => format!("; {other} reading {:.2}", s.h5_other),
                _ => String::new(),
            };
            out.push(Claim::new(
                &format!("H{}-r2{suffix}", k + 1),
                source,
                paper,
                format!("round 2, `{name}`, held-out seeds {lo}–{hi}: {rate}{beside}"),
                format!("{tolerance}; 95% CI lower end ≥ {}", c.min_rate),
                !v.is_empty() && rate.lo >= c.min_rate,
            ));
        }
    }
    out
}

/// Round 2's claims again, from `round2_runs.csv` in `dir` alone.
pub fn rejudge(round2: &StudyRound2Config, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let rows: Vec<R2Row> = read_csv(&dir.join("round2_runs.csv"))?;
    Ok(judge(round2, &rows).claims)
}
