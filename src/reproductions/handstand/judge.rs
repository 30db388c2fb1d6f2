//! The claims H1–H6 (spec/handstand.md), judged from the summary rows of `runs.csv` alone,
//! so that `qdsega verify` re-judges from the written rows exactly what the run judged:
//! the figure run's claims ([`arm_claims`]), each one's rate over the seeds, and every
//! seed's verdicts for `seeds.csv`.

use std::path::Path;

use super::config::ClaimThresholds;
use super::error::HandstandError;
use crate::runs::arm_config::F7Claims;
use crate::runs::arm_row::{arm_claims, arm_verdicts, ArmRunRow};
use crate::runs::f7::{F7Row, F7_CLAIMS};
use qdsega_runset::claims::{rate_claims, Claim};
use qdsega_runset::stats::Rate;
use qdsega_runset::{read_csv, ReproError};

/// What the judge finds in the rows.
#[derive(Debug, Clone, PartialEq)]
pub struct HandstandJudgement {
    /// The claims: the figure run's H1–H6, then their rates over the seeds.
    pub claims: Vec<Claim>,
    /// Every seed's verdicts on H1–H6, in the order of the seed rows.
    pub seed_verdicts: Vec<[bool; 6]>,
}

/// The judgement of the summary rows.
pub fn judge(c: &ClaimThresholds, rows: &[ArmRunRow]) -> Result<HandstandJudgement, ReproError> {
    let figure = rows
        .iter()
        .find(|r| r.role == "figure")
        .ok_or_else(|| ReproError::domain(HandstandError::NoFigureRun))?;
    let mut claims = arm_claims(figure, c);
    let seeds: Vec<&ArmRunRow> = rows.iter().filter(|r| r.role == "seed").collect();
    let per_seed: Vec<Vec<Claim>> = seeds.iter().map(|r| arm_claims(r, c)).collect();
    let refs: Vec<&[Claim]> = per_seed.iter().map(Vec::as_slice).collect();
    claims.extend(rate_claims(&claims.clone(), &refs, c.min_rate));
    // The source names the claims' round (spec/handstand.md); the study's H1-r2 … H6-r2 are
    // the claims in the paper's words.
    for x in &mut claims {
        x.source = format!("{} · round 1", x.source);
    }
    Ok(HandstandJudgement {
        claims,
        seed_verdicts: seeds.iter().map(|r| arm_verdicts(r, c)).collect(),
    })
}

/// The claims again, from `runs.csv` (and with an `f7` section `f7.csv`) in `dir` alone.
pub fn rejudge(c: &ClaimThresholds, f7: Option<&F7Claims>, dir: &Path) -> Result<Vec<Claim>, ReproError> {
    let mut claims = judge(c, &read_csv(&dir.join("runs.csv"))?)?.claims;
    if let Some(f) = f7 {
        claims.push(f7_claim(f, &read_csv(&dir.join("f7.csv"))?));
    }
    Ok(claims)
}

/// F7-r3 (spec/study.md, *Round 3*): F7's rate over the seeds of the rates, its 95% Wilson
/// lower end against `min_rate`; each item's count beside it, never a verdict.
pub fn f7_claim(f: &F7Claims, rows: &[F7Row]) -> Claim {
    let n = rows.len();
    let rate = Rate::wilson(rows.iter().filter(|r| r.f7).count(), n);
    let items: Vec<String> = F7_CLAIMS[1..]
        .iter()
        .enumerate()
        .map(|(i, name)| format!("{name} {}/{n}", rows.iter().filter(|r| r.passes()[i + 1]).count()))
        .collect();
    let seeds = match (rows.first(), rows.last()) {
        (Some(a), Some(b)) => format!("seeds {}–{}", a.seed, b.seed),
        _ => "no seeds".to_owned(),
    };
    Claim::new(
        &f.id,
        &format!("Fig. 7 · round 3, {seeds}"),
        "at first the gain is 0; then the size of subset increases; in 2nd generation the task is realised; after 3rd generation the subset is decreased to necessary size, the gain kept at a high level (the largest about 10000); realisable actions only (Fig. 6): all in one run",
        format!("{}: F7 {rate}; items: {}", f.configuration, items.join(", ")),
        format!("all six items of spec/study.md's F7 in one run; 95% CI lower end ≥ {}", f.min_rate),
        rate.lo >= f.min_rate,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::arm::ArmRecord;
    use crate::runs::arm_config::HandstandConfig;
    use qdsega::engine::GenerationRecord;

    fn row(role: &str, records: &[(usize, f64, usize)], reached: bool) -> ArmRunRow {
        let recs: Vec<GenerationRecord> = records
            .iter()
            .map(|&(generation, gain, q_size)| {
                crate::runs::arm::test_generation(generation, gain, q_size, u64::from(gain > 0.0))
            })
            .collect();
        let arm = qdsega_robots::handstand::arm::Arm::new(&HandstandConfig::default().arm);
        let record = ArmRecord {
            records: recs,
            behaviour: qdsega::engine::Behaviour {
                states: vec![arm.hanging()],
                rewards: vec![],
                reached_goal: reached,
                penalised: None,
            },
            moves_realisable: true,
        };
        ArmRunRow::of(0, role, 1, 25.5, &record)
    }

    #[test]
    fn the_handstands_own_claims_are_labelled_round_1() {
        // HS.R14: the figure run's claims and their rates carry "round 1" in their source, so
        // they are told apart from the study's H1-r2 … H6-r2; every seed has its six verdicts
        // (this one: growth ×2.25, first success in generation 2, final/peak size 1 > 0.7,
        // peak 9 000 in range, goal reached: only H4 fails).
        let seed = row("seed", &[(1, 0.0, 4000), (2, 0.2, 9000)], true);
        let j = judge(
            &ClaimThresholds::default(),
            &[row("figure", &[(1, 0.0, 4000)], false), seed],
        )
        .unwrap();
        assert_eq!(j.claims.len(), 12);
        assert!(
            j.claims.iter().all(|x| x.source.ends_with(" · round 1")),
            "{:?}",
            j.claims
        );
        assert_eq!(j.seed_verdicts, [[true, true, true, false, true, true]]);
    }

    #[test]
    fn f7_r3_is_f7s_rate_over_the_seeds_with_its_items_beside() {
        // HS.R16: with an `f7` section the claim (its id) is F7's rate over the seed rows,
        // passing when the 95% Wilson lower end ≥ min_rate; the items' counts are in its
        // text; the source names round 3 and the seeds.
        let row = |seed, f7: bool, first: bool| F7Row {
            seed,
            f7,
            gain0_gen1: true,
            grows_to_gen2: true,
            first_success_gen2: first,
            shrinks_gain_kept: true,
            peak_8k_12k: f7,
            greedy_realised: true,
            learning_steps: 10,
        };
        let f = F7Claims {
            configuration: "trial 7".into(),
            id: "F7-r3".into(),
            min_rate: 0.5,
        };
        let all: Vec<F7Row> = (0..20).map(|s| row(3000 + s, true, true)).collect();
        let c = f7_claim(&f, &all);
        assert_eq!(
            (c.id.as_str(), c.verdict),
            ("F7-r3", qdsega_runset::claims::Verdict::Pass)
        );
        assert!(c.source.contains("round 3, seeds 3000–3019"), "{}", c.source);
        assert!(c.measured.starts_with("trial 7: F7 20/20 = 1.00"), "{}", c.measured);
        let some: Vec<F7Row> = (0..20).map(|s| row(3000 + s, s < 12, s < 15)).collect();
        let c = f7_claim(&f, &some);
        assert_eq!(
            c.verdict,
            qdsega_runset::claims::Verdict::Fail,
            "12/20 has its lower end below 0.5"
        );
        assert!(
            c.measured
                .contains("first_success_gen2 15/20, shrinks_gain_kept 20/20, peak_8k_12k 12/20"),
            "{}",
            c.measured
        );
    }

    #[test]
    fn a_run_set_without_its_figure_run_is_refused() {
        // HS.R15: rows without the figure run cannot be judged, and the error says so.
        let e = judge(&ClaimThresholds::default(), &[]).unwrap_err();
        assert!(e.to_string().contains("no figure run"), "{e}");
    }
}
