//! Summaries of committed per-run CSV files, for REPORT's tables (`qdsega_runset::summary`):
//! per group, each column's median and largest value (numbers) or its count of `true`
//! (booleans).
//!
//! ```text
//! cargo run --release --example summarise -- OUT.csv --by COL,… [--cols COL,…] [--where COL:VALUE]… LABEL=IN.csv…
//! ```
//!
//! Each input is named by its label (the `source` column). The output has the columns
//! `source`, the `--by` columns, `column`, `n`, `median`, `max` and `trues`. The groups are the distinct values
//! of the `--by` columns in order of first appearance, per input in the order given; the
//! columns are those of `--cols` (default: every column but the `--by` ones), in that order.
//! A column whose cells are all `true`/`false` gets its count of `true` in `trues`; one whose
//! cells all parse as finite numbers gets `median` (the harness's quantile at 0.5, linear
//! between the middle two) and `max`; any other column is refused when named and skipped
//! otherwise. Empty cells are left out (`n` counts the cells used; a group with none shows
//! none of the three). The file is written
//! whole (temporary file, renamed) and is deterministic.

use std::path::Path;

use anyhow::{ensure, Context};
use qdsega_runset::summary::{summarise, to_csv, SummarySpec};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: summarise OUT.csv --by COL,… [--cols COL,…] [--where COL:VALUE]… LABEL=IN.csv…";
    let (out, rest) = args.split_first().context(usage)?;
    let mut spec = SummarySpec::default();
    let mut inputs = Vec::new();
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        let list = |v: Option<&String>| -> anyhow::Result<Vec<String>> {
            Ok(v.context(usage)?.split(',').map(str::to_owned).collect())
        };
        match a.as_str() {
            "--by" => spec.by = list(it.next())?,
            "--cols" => spec.cols = Some(list(it.next())?),
            "--where" => {
                let f = it.next().context(usage)?;
                let (c, v) = f.split_once(':').with_context(|| format!("`{f}`: --where COL:VALUE"))?;
                spec.filters.push((c.to_owned(), v.to_owned()));
            }
            x => {
                let (label, file) = x.split_once('=').with_context(|| format!("`{x}`: {usage}"))?;
                inputs.push((label.to_owned(), file.to_owned()));
            }
        }
    }
    ensure!(!spec.by.is_empty() && !inputs.is_empty(), "{usage}");
    let mut rows = Vec::new();
    for (label, file) in &inputs {
        let path = Path::new(file);
        let text = qdsega::io::read_text(path)?;
        rows.extend(summarise(path, &text, label, &spec).map_err(anyhow::Error::msg)?);
    }
    let out = Path::new(out);
    qdsega::io::write_atomic(out, to_csv(&spec.by, &rows).map_err(anyhow::Error::msg)?.as_bytes())?;
    eprintln!("wrote {} ({} rows)", out.display(), rows.len());
    Ok(())
}
