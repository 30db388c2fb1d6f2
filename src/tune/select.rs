//! The selection rule of a study's search (spec/study.md, *Round 3*, fixed before any
//! trial), applied to a tune's `trials.csv` alone: among the trials that reached the last
//! rung, the highest objective rate; ties by the larger sum of the component rates (every
//! claim but the first), then the fewer learning steps per run (the larger measure, which is
//! minus the steps), then the smaller trial id. [`rank`] orders them all; the first is the
//! one selected.

use serde::Serialize;

/// One trial at the last rung, as the rule ranks it (a row of `selection.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranked {
    /// 1 = selected.
    pub rank: usize,
    /// The trial's id.
    pub trial: usize,
    /// Its runs at the last rung.
    pub runs: usize,
    /// The objective's rate (the first claim's).
    pub objective: f64,
    /// The sum of the other claims' rates.
    pub component_sum: f64,
    /// The mean measure of its runs.
    pub measure: f64,
}

/// The index of `trials.csv`'s column `c`.
fn column(header: &csv::StringRecord, c: &str) -> Result<usize, String> {
    header
        .iter()
        .position(|h| h == c)
        .ok_or_else(|| format!("trials.csv has no column `{c}`"))
}

/// The trials of `trials` (a `trials.csv`'s text) that reached rung `last`, ranked by the rule;
/// `claims` are the objective's claim columns, the objective's first.
pub fn rank(trials: &str, claims: &[&str], last: usize) -> Result<Vec<Ranked>, String> {
    let mut r = csv::Reader::from_reader(trials.as_bytes());
    let header = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |c: &str| column(&header, c);
    let (trial_i, rung_i, runs_i, objective_i, measure_i) = (
        col("trial")?,
        col("rung")?,
        col("runs")?,
        col("objective")?,
        col("measure")?,
    );
    let claim_i = claims.iter().map(|c| col(c)).collect::<Result<Vec<_>, _>>()?;
    let mut out = Vec::new();
    for (k, row) in r.records().enumerate() {
        let row = row.map_err(|e| format!("trials.csv row {}: {e}", k + 2))?;
        let num = |i: usize| -> Result<f64, String> {
            row.get(i)
                .unwrap_or("")
                .parse::<f64>()
                .map_err(|_| format!("trials.csv row {}: `{}` is not a number", k + 2, &header[i]))
        };
        if num(rung_i)? as usize != last {
            continue;
        }
        let runs = num(runs_i)? as usize;
        let component_sum = claim_i[1..]
            .iter()
            .map(|&i| num(i).map(|n| n / runs.max(1) as f64))
            .sum::<Result<f64, String>>()?;
        out.push(Ranked {
            rank: 0,
            trial: num(trial_i)? as usize,
            runs,
            objective: num(objective_i)?,
            component_sum,
            measure: num(measure_i)?,
        });
    }
    out.sort_by(|a, b| {
        b.objective
            .total_cmp(&a.objective)
            .then(b.component_sum.total_cmp(&a.component_sum))
            .then(b.measure.total_cmp(&a.measure))
            .then(a.trial.cmp(&b.trial))
    });
    for (i, x) in out.iter_mut().enumerate() {
        x.rank = i + 1;
    }
    Ok(out)
}

/// The config (RON) of trial `trial`: `base` (the tune's base, a whole config's text) with the
/// trial's values from its first row of `trials` (a `trials.csv`'s text) merged as a tune
/// merges them (every column after `runs` up to the first claim column `first_claim` is a
/// parameter, its dotted field, and its value), then `extra`, a partial config.
pub fn trial_config(trials: &str, trial: usize, first_claim: &str, base: &str, extra: &str) -> Result<String, String> {
    let mut r = csv::Reader::from_reader(trials.as_bytes());
    let header = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |c: &str| column(&header, c);
    let (from, to, trial_i) = (col("runs")? + 1, col(first_claim)?, col("trial")?);
    for row in r.records() {
        let row = row.map_err(|e| e.to_string())?;
        if row.get(trial_i) == Some(trial.to_string().as_str()) {
            let mut text = base.to_owned();
            for i in from..to {
                let nested = qdsega_runset::ronmerge::nest(&header[i], row.get(i).unwrap_or(""));
                text = qdsega_runset::ronmerge::merge(&text, &nested).map_err(|e| e.to_string())?;
            }
            return qdsega_runset::ronmerge::merge(&text, extra).map_err(|e| e.to_string());
        }
    }
    Err(format!("trials.csv has no trial {trial}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_ranks_by_objective_then_components_then_steps_then_id() {
        // TUNE.R13: only the last rung's rows count; the higher objective first; ties by
        // the larger sum of component rates, then the larger measure (fewer steps), then
        // the smaller trial id.
        let csv = "trial,rung,runs,A,B,C,objective,measure\n\
                   0,0,10,9,9,9,0.9,-1\n\
                   1,2,40,4,20,20,0.1,-500\n\
                   2,2,40,4,30,20,0.1,-900\n\
                   3,2,40,4,30,20,0.1,-800\n\
                   4,2,40,4,20,30,0.1,-800\n\
                   5,2,40,8,0,0,0.2,-9999\n\
                   6,1,20,20,20,20,1.0,0\n";
        let ranked = rank(csv, &["A", "B", "C"], 2).unwrap();
        let order: Vec<usize> = ranked.iter().map(|r| r.trial).collect();
        assert_eq!(order, [5, 3, 4, 2, 1]);
        assert_eq!(ranked[0].rank, 1);
        assert_eq!(ranked[1].component_sum, 1.25);
        assert!(rank(csv, &["A", "Z"], 2).unwrap_err().contains("no column `Z`"));
    }

    #[test]
    fn the_selected_trials_config_sets_its_values_and_then_the_extra() {
        // TUNE.R13: the trial's parameter columns nested at their fields and merged onto the
        // base (a struct variant's field reached in it), then the extra partial config over
        // them.
        let csv = "trial,rung,runs,ga.population,ga.selection,learning.eps,A,objective\n\
                   3,0,10,40,Tournament(size: 4),0.25,1,0.1\n";
        let text = trial_config(
            csv,
            3,
            "A",
            "(ga: (selection: Tournament(size: 2)))",
            "(seed: 7, ga: (population: 50))",
        )
        .unwrap();
        let field = |f| qdsega_runset::ronmerge::field(&text, f).unwrap();
        assert_eq!(field("ga.population").as_deref(), Some("50"));
        assert_eq!(field("ga.selection.size").as_deref(), Some("4"));
        assert_eq!(field("learning.eps").as_deref(), Some("0.25"));
        assert_eq!(field("seed").as_deref(), Some("7"));
        assert!(trial_config(csv, 4, "A", "()", "()")
            .unwrap_err()
            .contains("no trial 4"));
    }
}
