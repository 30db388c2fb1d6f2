//! Summaries of per-run CSV files, recorded before a report shows them: per group (the
//! distinct values of the `by` columns, in order of first appearance), each column's median
//! ([`crate::stats::quantile`] at 0.5, linear between the middle two) and largest value when
//! its cells are numbers, or its count of `true` when they are booleans. `scripts/summaries.sh`
//! names each summary's inputs (through `examples/summarise.rs`); a report's tables format
//! the files it writes.

use std::path::Path;

use crate::stats::quantile;

/// What to summarise.
#[derive(Debug, Clone, Default)]
pub struct SummarySpec {
    /// The columns whose values form the groups.
    pub by: Vec<String>,
    /// The columns summarised (`None`: every column but the `by` ones, those that are
    /// numbers or booleans).
    pub cols: Option<Vec<String>>,
    /// `(column, value)`: a row counts where every one holds.
    pub filters: Vec<(String, String)>,
}

/// One group's summary of one column.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// The input's label.
    pub source: String,
    /// The `by` columns' values.
    pub group: Vec<String>,
    /// The column summarised.
    pub column: String,
    /// Its non-empty cells in the group.
    pub n: usize,
    /// Their median (numbers).
    pub median: Option<f64>,
    /// Their largest value (numbers).
    pub max: Option<f64>,
    /// How many are `true` (booleans).
    pub trues: Option<usize>,
}

/// The summary rows of `text` (the CSV file `name`'s), labelled `label`.
pub fn summarise(name: &Path, text: &str, label: &str, spec: &SummarySpec) -> Result<Vec<SummaryRow>, String> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map_err(|e| format!("{}: {e}", name.display()))?
        .iter()
        .map(str::to_owned)
        .collect();
    let index = |c: &str| {
        header
            .iter()
            .position(|h| h == c)
            .ok_or_else(|| format!("{} has no column `{c}` (it has {})", name.display(), header.join(", ")))
    };
    let by_i = spec.by.iter().map(|c| index(c)).collect::<Result<Vec<_>, _>>()?;
    let filter_i = spec
        .filters
        .iter()
        .map(|(c, v)| index(c).map(|i| (i, v.as_str())))
        .collect::<Result<Vec<_>, _>>()?;
    let named = spec.cols.is_some();
    let cols: Vec<String> = match &spec.cols {
        Some(c) => c.clone(),
        None => header.iter().filter(|h| !spec.by.contains(h)).cloned().collect(),
    };
    let col_i = cols.iter().map(|c| index(c)).collect::<Result<Vec<_>, _>>()?;
    let mut records = Vec::new();
    for (k, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| format!("{}: row {}: {e}", name.display(), k + 2))?;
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
    let mut out = Vec::new();
    for g in &groups {
        let mine: Vec<&csv::StringRecord> = records.iter().filter(|r| key(r) == *g).collect();
        for (c, &i) in cols.iter().zip(&col_i) {
            let cells: Vec<&str> = mine
                .iter()
                .map(|r| r.get(i).unwrap_or(""))
                .filter(|s| !s.is_empty())
                .collect();
            let row = |median, max, trues| SummaryRow {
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
                Some(v) => {
                    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    out.push(row(quantile(&v, 0.5), Some(max), None));
                }
                None if named => {
                    return Err(format!(
                        "{}: column `{c}` is neither numbers nor booleans",
                        name.display()
                    ))
                }
                None => {}
            }
        }
    }
    Ok(out)
}

/// The summary file's text: `source`, the `by` columns, `column`, `n`, `median`, `max`,
/// `trues`, a row per [`SummaryRow`] in order.
pub fn to_csv(by: &[String], rows: &[SummaryRow]) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head = vec!["source".to_owned()];
    head.extend(by.iter().cloned());
    head.extend(["column", "n", "median", "max", "trues"].map(str::to_owned));
    w.write_record(&head).map_err(|e| e.to_string())?;
    let opt = |x: Option<String>| x.unwrap_or_default();
    for r in rows {
        let mut v = vec![r.source.clone()];
        v.extend(r.group.iter().cloned());
        v.extend([
            r.column.clone(),
            r.n.to_string(),
            opt(r.median.map(|x| x.to_string())),
            opt(r.max.map(|x| x.to_string())),
            opt(r.trues.map(|x| x.to_string())),
        ]);
        w.write_record(&v).map_err(|e| e.to_string())?;
    }
    String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_summary_is_the_groups_medians_largest_values_and_counts() {
        // SUM.R1: groups in order of first appearance; a number column's median (linear
        // between the middle two of an even count) and largest value, a boolean column's
        // count of true; empty cells left out (a group with none shows none); filters first;
        // a named column of text is refused, an unnamed one skipped.
        let csv =
            "arm,seed,x,ok,note\nb,1,4,true,u\na,1,1,false,v\nb,2,,false,w\nb,3,2,true,x\na,2,3,true,y\nc,1,,,z\n";
        let spec = |cols: Option<&[&str]>, filters: &[(&str, &str)]| SummarySpec {
            by: vec!["arm".into()],
            cols: cols.map(|c| c.iter().map(|s| s.to_string()).collect()),
            filters: filters.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect(),
        };
        let rows = summarise(Path::new("t.csv"), csv, "dev", &spec(Some(&["x", "ok"]), &[])).unwrap();
        type Got<'a> = (String, &'a str, usize, Option<f64>, Option<f64>, Option<usize>);
        let got: Vec<Got> = rows
            .iter()
            .map(|r| (r.group[0].clone(), r.column.as_str(), r.n, r.median, r.max, r.trues))
            .collect();
        assert_eq!(
            got,
            [
                ("b".into(), "x", 2, Some(3.0), Some(4.0), None),
                ("b".into(), "ok", 3, None, None, Some(2)),
                ("a".into(), "x", 2, Some(2.0), Some(3.0), None),
                ("a".into(), "ok", 2, None, None, Some(1)),
                ("c".into(), "x", 0, None, None, None),
                ("c".into(), "ok", 0, None, None, None),
            ]
        );
        let filtered = summarise(Path::new("t.csv"), csv, "dev", &spec(Some(&["x"]), &[("seed", "1")])).unwrap();
        assert_eq!(
            filtered.iter().map(|r| r.median).collect::<Vec<_>>(),
            [Some(4.0), Some(1.0), None]
        );
        let err = summarise(Path::new("t.csv"), csv, "dev", &spec(Some(&["note"]), &[])).unwrap_err();
        assert!(err.contains("`note` is neither numbers nor booleans"), "{err}");
        let all = summarise(Path::new("t.csv"), csv, "dev", &spec(None, &[])).unwrap();
        assert!(all.iter().all(|r| r.column != "note"));
        assert!(summarise(Path::new("t.csv"), csv, "dev", &spec(Some(&["y"]), &[]))
            .unwrap_err()
            .contains("no column `y`"));
        let text = to_csv(&["arm".into()], &rows[..2]).unwrap();
        assert_eq!(
            text,
            "source,arm,column,n,median,max,trues\ndev,b,x,2,3,4,\ndev,b,ok,3,,,2\n"
        );
    }
}
