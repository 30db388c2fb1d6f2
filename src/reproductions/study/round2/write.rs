//! The study's round-2 files: `round2_runs.csv` (one row per run: what H1r–H6r are judged
//! from), `round2.csv` (one row per arm: the judge's rates, the selection rule's rank, growth
//! and early-success measurements) and `round2_generations.csv` (one row per arm and
//! generation 1–10).

use super::rows::{R2Summary, Round2Rows};
use qdsega_runset::{ReproError, Sink};

/// Round 2's files, through `out`; `summaries` are the judge's.
pub fn write(rows: &Round2Rows, summaries: &[R2Summary], out: &mut Sink) -> Result<(), ReproError> {
    out.csv("round2_runs.csv", &rows.runs)?;
    out.csv("round2.csv", summaries)?;
    out.csv("round2_generations.csv", &rows.generations)
}
