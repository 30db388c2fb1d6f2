//! Summaries of committed per-run CSV files, for REPORT's tables: per group, each column's
//! median and largest value (numbers) or its count of `true` (booleans).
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

use anyhow::{bail, ensure, Context};
use qdsega_runset::stats::quantile;

/// One group's summary of one column.
#[derive(Debug)]
struct Row {
    source: String,
    /// The `--by` columns' values.
    group: Vec<String>,
    column: String,
    n: usize,
    median: Option<f64>,
    max: Option<f64>,
    trues: Option<usize>,
}

impl Row {
    fn cells(&self) -> Vec<String> {
        let opt = |x: Option<String>| x.unwrap_or_default();
        let mut v = vec![self.source.clone()];
        v.extend(self.group.iter().cloned());
        v.extend([
            self.column.clone(),
            self.n.to_string(),
            opt(self.median.map(|x| x.to_string())),
            opt(self.max.map(|x| x.to_string())),
            opt(self.trues.map(|x| x.to_string())),
        ]);
        v
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: summarise OUT.csv --by COL,… [--cols COL,…] [--where COL:VALUE]… LABEL=IN.csv…";
    let (out, rest) = args.split_first().context(usage)?;
    let (mut by, mut cols, mut filters, mut inputs) = (Vec::new(), None, Vec::new(), Vec::new());
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        let list = |v: Option<&String>| -> anyhow::Result<Vec<String>> {
            Ok(v.context(usage)?.split(',').map(str::to_owned).collect())
        };
        match a.as_str() {
            "--by" => by = list(it.next())?,
            "--cols" => cols = Some(list(it.next())?),
            "--where" => {
                let f = it.next().context(usage)?;
                let (c, v) = f.split_once(':').with_context(|| format!("`{f}`: --where COL:VALUE"))?;
                filters.push((c.to_owned(), v.to_owned()));
            }
            x => {
                let (label, file) = x.split_once('=').with_context(|| format!("`{x}`: {usage}"))?;
                inputs.push((label.to_owned(), file.to_owned()));
            }
        }
    }
    ensure!(!by.is_empty() && !inputs.is_empty(), "{usage}");
    let mut rows = Vec::new();
    for (label, file) in &inputs {
        summarise(Path::new(file), label, &by, cols.as_deref(), &filters, &mut rows)?;
    }
    let out = Path::new(out);
    let tmp = out.with_extension("csv.tmp");
    {
        let mut w = csv::Writer::from_path(&tmp).with_context(|| tmp.display().to_string())?;
        let mut head = vec!["source".to_owned()];
        head.extend(by.iter().cloned());
        head.extend(["column", "n", "median", "max", "trues"].map(str::to_owned));
        w.write_record(&head)?;
        for r in &rows {
            w.write_record(r.cells())?;
        }
        w.flush()?;
    }
    std::fs::rename(&tmp, out).with_context(|| out.display().to_string())?;
    eprintln!("wrote {} ({} rows)", out.display(), rows.len());
    Ok(())
}

fn summarise(
    file: &Path,
    label: &str,
    by: &[String],
    cols: Option<&[String]>,
    filters: &[(String, String)],
    out: &mut Vec<Row>,
) -> anyhow::Result<()> {
    let mut r = csv::Reader::from_path(file).with_context(|| file.display().to_string())?;
    let header: Vec<String> = r.headers()?.iter().map(str::to_owned).collect();
    let index = |c: &str| {
        header
            .iter()
            .position(|h| h == c)
            .with_context(|| format!("{} has no column `{c}` (it has {})", file.display(), header.join(", ")))
    };
    let by_i = by.iter().map(|c| index(c)).collect::<anyhow::Result<Vec<_>>>()?;
    let filter_i = filters
        .iter()
        .map(|(c, v)| index(c).map(|i| (i, v.as_str())))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let named = cols.is_some();
    let cols: Vec<String> = match cols {
        Some(c) => c.to_vec(),
        None => header.iter().filter(|h| !by.contains(h)).cloned().collect(),
    };
    let col_i = cols.iter().map(|c| index(c)).collect::<anyhow::Result<Vec<_>>>()?;
    let mut records = Vec::new();
    for (k, rec) in r.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: row {}", file.display(), k + 2))?;
        if filter_i.iter().all(|&(i, v)| rec.get(i) == Some(v)) {
            records.push(rec);
        }
    }
    let key = |rec: &csv::StringRecord| {
        by_i.iter()
            .map(|&i| rec.get(i).unwrap_or("").to_owned())
            .collect::<Vec<_>>()
    };
    let mut groups: Vec<Vec<String>> = Vec::new();
    for rec in &records {
        let k = key(rec);
        if !groups.contains(&k) {
            groups.push(k);
        }
    }
    for g in &groups {
        let mine: Vec<&csv::StringRecord> = records.iter().filter(|r| key(r) == *g).collect();
        for (c, &i) in cols.iter().zip(&col_i) {
            let cells: Vec<&str> = mine
                .iter()
                .map(|r| r.get(i).unwrap_or(""))
                .filter(|s| !s.is_empty())
                .collect();
            let row = |median, max, trues| Row {
                source: label.to_owned(),
                group: g.clone(),
                column: c.clone(),
                n: cells.len(),
                median,
                max,
                trues,
            };
            if cells.is_empty() {
                out.push(row(None, None, None));
                continue;
            }
            if cells.iter().all(|s| *s == "true" || *s == "false") {
                out.push(row(None, None, Some(cells.iter().filter(|s| **s == "true").count())));
                continue;
            }
            let nums: Option<Vec<f64>> = cells
                .iter()
                .map(|s| s.parse::<f64>().ok().filter(|x| x.is_finite()))
                .collect();
            match nums {
                Some(v) if !v.is_empty() => {
                    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    out.push(row(quantile(&v, 0.5), Some(max), None));
                }
                _ if named => bail!("{}: column `{c}` is neither numbers nor booleans", file.display()),
                _ => {}
            }
        }
    }
    Ok(())
}
