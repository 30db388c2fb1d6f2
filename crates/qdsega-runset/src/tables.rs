//! Tables of a Markdown report generated from the results' CSV files.
//!
//! A block
//!
//! ```text
//! <!-- table:begin FILE.csv cols=a,b,c where=a:x -->
//! | a | b | c |
//! …
//! <!-- table:end -->
//! ```
//!
//! holds the columns `cols` of `FILE.csv` (a path relative to the report's folder), one row
//! per CSV row in file order, kept where every `where=col:value` holds. Two more shapes
//! ([`Kind`]): `FILE.csv pivot=ROW,COL,CELL` lays one column out over two, and
//! `lookup rows=K,… col=LABEL=FILE:PATTERN …` sets the same claims of several `claims.csv`
//! files side by side. The cells are the CSV's text, unchanged, or with `sig=K` each
//! fractional number shown to K significant digits: a table formats what a writer recorded
//! and computes nothing. `qdsega verify DIR --report R` regenerates the blocks whose files
//! all lie under `DIR` once `DIR` has verified, and [`stale`] names every block that
//! differs from its files.

use std::path::{Path, PathBuf};

use crate::reportcsv::{verdict_mark, Csv};

use qdsega::io::{read_text, write_atomic, IoError};

/// The start of a block's first marker.
pub const BEGIN: &str = "<!-- table:begin ";
/// A block's last marker.
pub const END: &str = "<!-- table:end -->";

/// What can go wrong with a table block.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// File I/O.
    #[error(transparent)]
    Io(#[from] IoError),
    /// A block that cannot be read or filled, named by the report's line.
    #[error("{report}:{line}: table block: {message}")]
    Block {
        /// The report.
        report: PathBuf,
        /// The line of the block's first marker (1-based).
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// How a block's rows are formed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Kind {
    /// `FILE.csv cols=A,B,…`: the columns, one row per CSV row.
    Rows {
        /// The columns shown, in order.
        cols: Vec<String>,
    },
    /// `FILE.csv pivot=ROW,COL,CELL`: a row per distinct `ROW` value and a column per
    /// distinct `COL` value (each in order of first appearance), the cell `CELL` of the CSV
    /// row that holds both (`—` where none does; the last one where several do). `CELL`
    /// may name several columns joined by `/` (`trues/n`), shown so joined.
    Pivot {
        /// The column whose values name the rows.
        row: String,
        /// The column whose values name the columns.
        col: String,
        /// The column shown in the cells.
        cell: String,
    },
    /// `lookup rows=K1,K2,… col=LABEL=FILE:PATTERN …`: a row per key (named by the first
    /// column's id) and a column per `col=`, the cell the `measured` (and `verdict`) of the row of FILE whose `id` is
    /// PATTERN with `{}` replaced by the key: the same claims side by side across files.
    Lookup {
        /// The keys, one per row.
        rows: Vec<String>,
        /// `(label, file, pattern)`, one per column.
        cols: Vec<(String, PathBuf, String)>,
        /// Columns of the first file's row shown before the lookups (`lead=paper`).
        lead: Vec<String>,
        /// Columns of the first file's row shown after them (`tail=tolerance`).
        tail: Vec<String>,
        /// Whether a cell drops the text up to the first `": "` (the label the column
        /// heading already states, such as the arm and its seeds).
        trim: bool,
    },
    /// `front FILE.ron`: the report's front page, a row per result of the paper
    /// ([`crate::front`]).
    Front,
}

/// One block's spec: its kind, its CSV file(s), its filters and its digits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Spec {
    /// The CSV file, relative to the report's folder (the first column's for a lookup).
    pub file: PathBuf,
    /// How the rows are formed.
    pub kind: Kind,
    /// `(column, value)`: a row is kept where every one holds.
    pub filters: Vec<(String, String)>,
    /// Significant digits of a fractional number's cell (`None`: the text unchanged).
    pub sig: Option<usize>,
}

/// The words of a marker, split at white space outside double quotes (which are dropped).
fn words(text: &str) -> Result<Vec<String>, String> {
    let (mut out, mut word, mut quoted, mut any) = (Vec::new(), String::new(), false, false);
    for c in text.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut word));
                    any = false;
                }
            }
            c => {
                word.push(c);
                any = true;
            }
        }
    }
    if quoted {
        return Err("a `\"` is not closed".to_owned());
    }
    if any {
        out.push(word);
    }
    Ok(out)
}

fn list(v: &str) -> Vec<String> {
    v.split(',').map(str::to_owned).collect()
}

impl Spec {
    /// Parses the text between [`BEGIN`] and ` -->`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let words = words(text)?;
        let mut words = words.iter();
        let file = words.next().ok_or("no CSV file named")?;
        if file == "front" {
            let ron = words
                .next()
                .ok_or("a front page names its rows' file: front FILE.ron")?;
            if let Some(w) = words.next() {
                return Err(format!("`{w}`: a front page takes only its rows' file"));
            }
            return Ok(Self {
                file: PathBuf::from(ron),
                kind: Kind::Front,
                filters: Vec::new(),
                sig: None,
            });
        }
        let lookup = file == "lookup";
        let (mut cols, mut filters, mut sig, mut pivot) = (Vec::new(), Vec::new(), None, None);
        let (mut rows, mut lcols, mut lead, mut tail, mut trim) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), false);
        for w in words {
            if let Some(c) = w.strip_prefix("cols=").filter(|_| !lookup) {
                cols = list(c);
            } else if let Some(p) = w.strip_prefix("pivot=").filter(|_| !lookup) {
                match list(p).as_slice() {
                    [r, c, v] if ![r, c, v].iter().any(|s| s.is_empty()) => {
                        pivot = Some((r.clone(), c.clone(), v.clone()))
                    }
                    _ => return Err(format!("`{w}`: pivot=ROW,COL,CELL names three columns")),
                }
            } else if let Some(f) = w.strip_prefix("where=").filter(|_| !lookup) {
                let (c, v) = f
                    .split_once(':')
                    .ok_or_else(|| format!("`{w}`: a filter is where=COLUMN:VALUE"))?;
                filters.push((c.to_owned(), v.to_owned()));
            } else if let Some(k) = w.strip_prefix("sig=") {
                sig = Some(
                    k.parse::<usize>()
                        .ok()
                        .filter(|k| (1..=17).contains(k))
                        .ok_or_else(|| format!("`{w}`: sig=K takes K in 1..=17"))?,
                );
            } else if let Some(r) = w.strip_prefix("rows=").filter(|_| lookup) {
                rows = list(r);
            } else if let Some(c) = w.strip_prefix("col=").filter(|_| lookup) {
                let bad = || format!("`{w}`: a lookup column is col=LABEL=FILE:PATTERN");
                // A label may hold `=`; a file name does not.
                let (label, rest) = c.rsplit_once('=').ok_or_else(bad)?;
                let (f, pattern) = rest.rsplit_once(':').ok_or_else(bad)?;
                if label.is_empty() || f.is_empty() || !pattern.contains("{}") {
                    return Err(bad() + " (PATTERN holds `{}`, the row's key)");
                }
                lcols.push((label.to_owned(), PathBuf::from(f), pattern.to_owned()));
            } else if let Some(c) = w.strip_prefix("lead=").filter(|_| lookup) {
                lead = list(c);
            } else if let Some(c) = w.strip_prefix("tail=").filter(|_| lookup) {
                tail = list(c);
            } else if w == "trim" && lookup {
                trim = true;
            } else if lookup {
                return Err(format!(
                    "`{w}`: a lookup takes rows=K,…, col=LABEL=FILE:PATTERN, lead=A,…, tail=A,…, trim or sig=K"
                ));
            } else {
                return Err(format!(
                    "`{w}`: expected cols=A,B,…, pivot=ROW,COL,CELL, where=COLUMN:VALUE or sig=K"
                ));
            }
        }
        let kind = if lookup {
            if rows.is_empty() || rows.iter().any(String::is_empty) {
                return Err("a lookup's rows=K,… names no key".to_owned());
            }
            if lcols.is_empty() {
                return Err("a lookup names no col=LABEL=FILE:PATTERN".to_owned());
            }
            Kind::Lookup {
                rows,
                cols: lcols,
                lead,
                tail,
                trim,
            }
        } else {
            match (pivot, cols.is_empty() || cols.iter().any(String::is_empty)) {
                (Some(_), false) => return Err("a block takes cols= or pivot=, not both".to_owned()),
                (Some((row, col, cell)), true) => Kind::Pivot { row, col, cell },
                (None, false) => Kind::Rows { cols },
                (None, true) => return Err("cols=A,B,… names no column".to_owned()),
            }
        };
        let file = match &kind {
            Kind::Lookup { cols, .. } => cols[0].1.clone(),
            _ => PathBuf::from(file),
        };
        Ok(Self {
            file,
            kind,
            filters,
            sig,
        })
    }

    /// Every CSV file the block reads, relative to the report's folder.
    pub fn files(&self) -> Vec<PathBuf> {
        match &self.kind {
            Kind::Lookup { cols, .. } => {
                let mut out: Vec<PathBuf> = Vec::new();
                for (_, f, _) in cols {
                    if !out.contains(f) {
                        out.push(f.clone());
                    }
                }
                out
            }
            _ => vec![self.file.clone()],
        }
    }

    fn cell(&self, s: &str) -> String {
        match self.sig {
            Some(k) => significant(s, k),
            None => s.to_owned(),
        }
        .replace('|', "\\|")
    }

    /// The Markdown table of this spec, reading each file (relative to the report's folder)
    /// with `read`.
    pub fn render(&self, read: &dyn Fn(&Path) -> Result<String, String>) -> Result<String, String> {
        match &self.kind {
            Kind::Lookup {
                rows,
                cols,
                lead,
                tail,
                trim,
            } => self.render_lookup(read, rows, cols, lead, tail, *trim),
            Kind::Front => crate::front::Front::parse(&self.file, &read(&self.file)?)?.render(read),
            _ => {
                let csv = Csv::parse(&self.file, &read(&self.file)?)?;
                let filters = self
                    .filters
                    .iter()
                    .map(|(c, v)| csv.index(c).map(|i| (i, v.as_str())))
                    .collect::<Result<Vec<_>, _>>()?;
                let kept: Vec<&Vec<String>> = csv
                    .rows
                    .iter()
                    .filter(|row| filters.iter().all(|&(i, v)| row[i] == v))
                    .collect();
                match &self.kind {
                    Kind::Rows { cols } => {
                        let idx = cols.iter().map(|c| csv.index(c)).collect::<Result<Vec<_>, _>>()?;
                        let body: Vec<Vec<String>> = kept
                            .iter()
                            .map(|row| idx.iter().map(|&i| self.cell(&row[i])).collect())
                            .collect();
                        Ok(markdown(cols, &body))
                    }
                    Kind::Pivot { row, col, cell } => {
                        let (r, c) = (csv.index(row)?, csv.index(col)?);
                        // `CELL` may join columns with `/` (`trues/n`): their texts so joined.
                        let v = cell.split('/').map(|x| csv.index(x)).collect::<Result<Vec<_>, _>>()?;
                        let mut heads: Vec<&str> = Vec::new();
                        let mut keys: Vec<&str> = Vec::new();
                        for x in &kept {
                            if !heads.contains(&x[c].as_str()) {
                                heads.push(&x[c]);
                            }
                            if !keys.contains(&x[r].as_str()) {
                                keys.push(&x[r]);
                            }
                        }
                        let body: Vec<Vec<String>> = keys
                            .iter()
                            .map(|k| {
                                let mut line = vec![self.cell(k)];
                                line.extend(heads.iter().map(|h| {
                                    kept.iter()
                                        .rev()
                                        .find(|x| x[r] == *k && x[c] == *h)
                                        .map_or("—".to_owned(), |x| {
                                            v.iter().map(|&i| self.cell(&x[i])).collect::<Vec<_>>().join("/")
                                        })
                                }));
                                line
                            })
                            .collect();
                        let mut head = vec![format!("{row} \\ {col}")];
                        head.extend(heads.iter().map(|h| h.to_string()));
                        Ok(markdown(&head, &body))
                    }
                    Kind::Lookup { .. } | Kind::Front => unreachable!("handled above"),
                }
            }
        }
    }

    fn render_lookup(
        &self,
        read: &dyn Fn(&Path) -> Result<String, String>,
        rows: &[String],
        cols: &[(String, PathBuf, String)],
        lead: &[String],
        tail: &[String],
        trim: bool,
    ) -> Result<String, String> {
        let mut files: Vec<(PathBuf, Csv)> = Vec::new();
        for f in self.files() {
            let csv = Csv::parse(&f, &read(&f)?)?;
            files.push((f, csv));
        }
        let csv_of = |f: &PathBuf| &files.iter().find(|(g, _)| g == f).expect("every file read").1;
        let find = |f: &PathBuf, id: &str| csv_of(f).row_by_id(id);
        let mut head = vec!["claim".to_owned()];
        head.extend(lead.iter().cloned());
        head.extend(cols.iter().map(|(l, _, _)| l.clone()));
        head.extend(tail.iter().cloned());
        let mut body = Vec::new();
        for key in rows {
            let first = &cols[0];
            let first_id = first.2.replace("{}", key);
            let first_row = find(&first.1, &first_id)?;
            let mut line = vec![self.cell(&first_id)];
            for c in lead {
                line.push(self.cell(&first_row[csv_of(&first.1).index(c)?]));
            }
            for (_, f, pattern) in cols {
                let csv = csv_of(f);
                let (shown, verdict) = csv.claim(&pattern.replace("{}", key), trim)?;
                let mark = match verdict.as_deref() {
                    Some(v) => verdict_mark(v),
                    None => String::new(),
                };
                line.push(format!("{}{mark}", self.cell(&shown)));
            }
            for c in tail {
                line.push(self.cell(&first_row[csv_of(&first.1).index(c)?]));
            }
            body.push(line);
        }
        Ok(markdown(&head, &body))
    }
}

/// A Markdown table of `head` and `body` (cells already escaped).
fn markdown(head: &[String], body: &[Vec<String>]) -> String {
    let mut out = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for line in body {
        out.push_str(&format!("| {} |\n", line.join(" | ")));
    }
    out
}

/// `cell` with `k` significant digits if it is a finite fractional number (it holds a `.`
/// or an exponent); any other cell unchanged.
fn significant(cell: &str, k: usize) -> String {
    let fractional = cell.contains(['.', 'e', 'E']);
    match cell.parse::<f64>() {
        Ok(x) if fractional && x.is_finite() && x != 0.0 => {
            // The exponent of x rounded to k digits, from Rust's exact formatting (no log10,
            // whose last bit is the platform's).
            let sci = format!("{:.*e}", k - 1, x);
            let magnitude: i64 = sci[sci.find('e').map_or(sci.len(), |e| e + 1)..].parse().unwrap_or(0);
            let decimals = (k as i64 - 1 - magnitude).max(0) as usize;
            format!("{x:.decimals$}")
        }
        _ => cell.to_owned(),
    }
}

/// A block found in a report: its spec, where its table starts and ends (byte offsets of
/// the text between the markers) and its first marker's line.
#[derive(Debug, Clone)]
pub struct Block {
    /// Its spec.
    pub spec: Spec,
    /// The table's text range in the report.
    pub range: std::ops::Range<usize>,
    /// The line of its first marker (1-based).
    pub line: usize,
}

/// Every block of `text`, in order.
pub fn blocks(report: &Path, text: &str) -> Result<Vec<Block>, TableError> {
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(b) = text[at..].find(BEGIN).map(|b| at + b) {
        let line = text[..b].matches('\n').count() + 1;
        let bad = |message: String| TableError::Block {
            report: report.to_path_buf(),
            line,
            message,
        };
        let close = text[b..]
            .find(" -->")
            .map(|e| b + e)
            .ok_or_else(|| bad("the marker is not closed by ` -->`".into()))?;
        let spec = Spec::parse(&text[b + BEGIN.len()..close]).map_err(bad)?;
        let start = text[close..].find('\n').map_or(text.len(), |e| close + e + 1);
        let end = text[start..]
            .find(END)
            .map(|e| start + e)
            .ok_or_else(|| bad(format!("no `{END}` after it")))?;
        if text[start..end].contains(BEGIN) {
            return Err(bad(format!("a block starts before its `{END}`")));
        }
        out.push(Block {
            spec,
            range: start..end,
            line,
        });
        at = end + END.len();
    }
    Ok(out)
}

/// The report's folder, against which a block's file is read.
fn base(report: &Path) -> &Path {
    report
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The table a block should hold, from its file.
fn fresh(report: &Path, block: &Block) -> Result<String, TableError> {
    let read = |f: &Path| read_text(&base(report).join(f)).map_err(|e| e.to_string());
    block.spec.render(&read).map_err(|message| TableError::Block {
        report: report.to_path_buf(),
        line: block.line,
        message,
    })
}

/// Whether `file` (relative to `report`'s folder) lies under `dir`.
fn under(report: &Path, file: &Path, dir: &Path) -> bool {
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    match (canon(&base(report).join(file)), canon(dir)) {
        (Some(f), Some(d)) => f.starts_with(d),
        _ => false,
    }
}

/// Regenerates the blocks of `report` whose file lies under `dir`; returns how many there
/// are and whether the report changed.
pub fn update(report: &Path, dir: &Path) -> Result<(usize, bool), TableError> {
    let text = read_text(report)?;
    let mut new = String::with_capacity(text.len());
    let mut at = 0;
    let mut count = 0;
    for b in blocks(report, &text)? {
        if !b.spec.files().iter().all(|f| under(report, f, dir)) {
            continue;
        }
        new.push_str(&text[at..b.range.start]);
        new.push_str(&fresh(report, &b)?);
        at = b.range.end;
        count += 1;
    }
    new.push_str(&text[at..]);
    if new == text {
        return Ok((count, false));
    }
    write_atomic(report, new.as_bytes())?;
    Ok((count, true))
}

/// The blocks of `report` that differ from their files (or cannot be filled), each as
/// `line: file: why`.
pub fn stale(report: &Path) -> Result<Vec<String>, TableError> {
    let text = read_text(report)?;
    let mut out = Vec::new();
    for b in blocks(report, &text)? {
        let name = format!("{}:{}: {}", report.display(), b.line, b.spec.file.display());
        match fresh(report, &b) {
            Ok(t) if t == text[b.range.clone()] => {}
            Ok(_) => out.push(format!("{name}: differs from the file")),
            Err(TableError::Block { message, .. }) => out.push(format!("{name}: {message}")),
            Err(e) => out.push(format!("{name}: {e}")),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "learner,n_links,successes,note\nars,3,12,\"a, b\"\nars,5,7,x|y\ncma,3,9,\n";

    /// A reader that serves `csv` for every file.
    fn serve(csv: &str) -> impl Fn(&Path) -> Result<String, String> + '_ {
        move |_| Ok(csv.to_owned())
    }

    #[test]
    fn a_block_shows_the_csv_text_unchanged() {
        // TAB.R1: the chosen columns in order, rows in file order, filtered, cells verbatim
        // (a `|` escaped); nothing is computed.
        let spec = Spec::parse("t.csv cols=n_links,successes,note where=learner:ars").unwrap();
        assert_eq!(
            spec.render(&serve(CSV)).unwrap(),
            "| n_links | successes | note |\n|---|---|---|\n| 3 | 12 | a, b |\n| 5 | 7 | x\\|y |\n"
        );
        let err = Spec::parse("t.csv cols=learner,speed")
            .unwrap()
            .render(&serve(CSV))
            .unwrap_err();
        assert!(err.contains("no column `speed`") && err.contains("n_links"), "{err}");
        assert!(Spec::parse("t.csv").unwrap_err().contains("cols="));
        assert!(Spec::parse("t.csv cols=a where=b")
            .unwrap_err()
            .contains("where=COLUMN:VALUE"));
        assert!(Spec::parse("t.csv cols=a sig=0").unwrap_err().contains("1..=17"));
    }

    #[test]
    fn a_pivot_lays_one_column_out_over_two_and_marks_what_is_missing() {
        // TAB.R6: rows and columns in order of first appearance, the cell's text unchanged,
        // `—` where no row holds the pair; filters apply before the pivot.
        let spec = Spec::parse("t.csv pivot=learner,n_links,successes").unwrap();
        assert_eq!(
            spec.render(&serve(CSV)).unwrap(),
            "| learner \\ n_links | 3 | 5 |\n|---|---|---|\n| ars | 12 | 7 |\n| cma | 9 | — |\n"
        );
        let spec = Spec::parse("t.csv pivot=learner,n_links,successes/n_links").unwrap();
        assert!(spec.render(&serve(CSV)).unwrap().contains("| ars | 12/3 | 7/5 |"));
        let spec = Spec::parse("t.csv pivot=n_links,learner,note where=n_links:3").unwrap();
        assert_eq!(
            spec.render(&serve(CSV)).unwrap(),
            "| n_links \\ learner | ars | cma |\n|---|---|---|\n| 3 | a, b |  |\n"
        );
        assert!(Spec::parse("t.csv pivot=a,b").unwrap_err().contains("three columns"));
        assert!(Spec::parse("t.csv cols=a pivot=a,b,c")
            .unwrap_err()
            .contains("not both"));
        let err = Spec::parse("t.csv pivot=learner,n,successes")
            .unwrap()
            .render(&serve(CSV))
            .unwrap_err();
        assert!(err.contains("no column `n`"), "{err}");
    }

    #[test]
    fn a_lookup_sets_the_same_claims_of_several_files_side_by_side() {
        // TAB.R7: a row per key, a column per file, the cell the claim's `measured` (after
        // its first ": " with `trim`) and its verdict, a failing one in bold; `lead` and
        // `tail` from the first column's file; a key a file lacks is named.
        let a = "id,paper,measured,tolerance,verdict\nH1-r2,gain 0,\"arm, seeds 1–2: 2/2 = 1.00\",≥ 0.5,pass\nH2-r2,grows,x: 0/2 = 0.00,≥ 0.5,fail\n";
        let b = "id,paper,measured,tolerance,verdict\nH1-lit,gain 0,y: 1/2 = 0.50,≥ 0.5,pass\nH2-lit,grows,y: 1/2 | 0.50,≥ 0.5,uninformative\n";
        let read = |f: &Path| match f.to_str() {
            Some("a.csv") => Ok(a.to_owned()),
            Some("b.csv") => Ok(b.to_owned()),
            _ => Err(format!("{}: no such file", f.display())),
        };
        let spec = Spec::parse(
            "lookup rows=H1,H2 col=\"chosen arm\"=a.csv:{}-r2 col=\"lit = b\"=b.csv:{}-lit lead=paper tail=tolerance trim",
        )
        .unwrap();
        assert_eq!(spec.files(), [PathBuf::from("a.csv"), PathBuf::from("b.csv")]);
        assert_eq!(
            spec.render(&read).unwrap(),
            "| claim | paper | chosen arm | lit = b | tolerance |\n|---|---|---|---|---|\n\
             | H1-r2 | gain 0 | 2/2 = 1.00 · pass | 1/2 = 0.50 · pass | ≥ 0.5 |\n\
             | H2-r2 | grows | 0/2 = 0.00 · **fail** | 1/2 \\| 0.50 · **uninformative** | ≥ 0.5 |\n"
        );
        let untrimmed = Spec::parse("lookup rows=H1 col=a=a.csv:{}-r2").unwrap();
        assert!(untrimmed
            .render(&read)
            .unwrap()
            .contains("| arm, seeds 1–2: 2/2 = 1.00 · pass |"));
        let err = Spec::parse("lookup rows=H3 col=a=a.csv:{}-r2")
            .unwrap()
            .render(&read)
            .unwrap_err();
        assert!(err.contains("a.csv has no row with id `H3-r2`"), "{err}");
        let err = Spec::parse("lookup rows=H1 col=a=c.csv:{}")
            .unwrap()
            .render(&read)
            .unwrap_err();
        assert!(err.contains("c.csv: no such file"), "{err}");
        assert!(Spec::parse("lookup rows=H1 col=a=a.csv:H1")
            .unwrap_err()
            .contains("`{}`"));
        assert!(Spec::parse("lookup col=a=a.csv:{}").unwrap_err().contains("rows="));
        assert!(Spec::parse("lookup rows=H1").unwrap_err().contains("col="));
        assert!(Spec::parse("lookup rows=H1 col=a=a.csv:{} cols=x")
            .unwrap_err()
            .contains("lookup takes"));
        assert!(Spec::parse("lookup rows=H1 col=\"a=a.csv:{}")
            .unwrap_err()
            .contains("not closed"));
    }

    #[test]
    fn sig_shows_fractional_numbers_to_k_significant_digits_and_nothing_else() {
        // TAB.R5: `sig=3` rounds 0.05524500615870888 to 0.0552 and 127.89 to 128; integers,
        // words, empty cells and non-finite numbers stay as they are.
        let csv = "x,y\n0.05524500615870888,a\n127.89210822900868,a\n59.99999999999999,a\n-0.0061,a\n36,a\ntrue,a\n,a\nNaN,a\n0.0,a\n1e-7,a\n0.09996,a\n";
        let t = Spec::parse("t.csv cols=x sig=3").unwrap().render(&serve(csv)).unwrap();
        let cells: Vec<&str> = t.lines().skip(2).map(|l| l.trim_matches(['|', ' '])).collect();
        assert_eq!(
            cells,
            [
                "0.0552",
                "128",
                "60.0",
                "-0.00610",
                "36",
                "true",
                "",
                "NaN",
                "0.0",
                "0.000000100",
                "0.100"
            ]
        );
    }

    #[test]
    fn update_fills_only_blocks_under_the_verified_root_and_stale_names_the_rest() {
        // TAB.R2: `update` rewrites the blocks whose file lies under DIR and leaves others;
        // `stale` names a block that differs from its file by the report's line.
        let root = tempfile::tempdir().unwrap();
        let a = root.path().join("a");
        let b = root.path().join("b");
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        std::fs::write(a.join("t.csv"), CSV).unwrap();
        std::fs::write(b.join("t.csv"), CSV).unwrap();
        let report = root.path().join("REPORT.md");
        let text = format!(
            "# R\n{BEGIN}a/t.csv cols=learner where=learner:cma -->\nold\n{END}\nmid\n{BEGIN}b/t.csv cols=learner -->\nold\n{END}\n"
        );
        std::fs::write(&report, &text).unwrap();
        let stale_now = stale(&report).unwrap();
        assert_eq!(stale_now.len(), 2, "{stale_now:?}");
        assert!(stale_now[0].contains("REPORT.md:2: a/t.csv"), "{stale_now:?}");
        assert_eq!(update(&report, &a).unwrap(), (1, true));
        let after = std::fs::read_to_string(&report).unwrap();
        assert!(
            after.contains("-->\n| learner |\n|---|\n| cma |\n<!-- table:end -->\nmid"),
            "{after}"
        );
        assert!(after.ends_with("-->\nold\n<!-- table:end -->\n"), "{after}");
        assert_eq!(stale(&report).unwrap().len(), 1);
        assert_eq!(update(&report, &a).unwrap(), (1, false));
        assert_eq!(update(&report, &b).unwrap(), (1, true));
        assert!(stale(&report).unwrap().is_empty());
        std::fs::write(b.join("t.csv"), "learner\nars\n").unwrap();
        assert_eq!(stale(&report).unwrap().len(), 1);

        // A lookup over files under two roots is regenerated only from a root holding both.
        let claims = "id,measured,verdict\nX,1/1,pass\n";
        std::fs::write(a.join("c.csv"), claims).unwrap();
        std::fs::write(b.join("c.csv"), claims).unwrap();
        let text = format!("{BEGIN}lookup rows=X col=a=a/c.csv:{{}} col=b=b/c.csv:{{}} -->\nold\n{END}\n");
        std::fs::write(&report, &text).unwrap();
        assert_eq!(update(&report, &a).unwrap(), (0, false));
        assert_eq!(update(&report, &b).unwrap(), (0, false));
        assert_eq!(update(&report, root.path()).unwrap(), (1, true));
        assert!(stale(&report).unwrap().is_empty());
    }

    #[test]
    fn a_broken_block_is_named_by_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let report = dir.path().join("REPORT.md");
        let err = blocks(&report, &format!("x\n\n{BEGIN}t.csv cols=a -->\nno end\n")).unwrap_err();
        assert!(
            err.to_string()
                .contains("REPORT.md:3: table block: no `<!-- table:end -->`"),
            "{err}"
        );
        let err = blocks(&report, &format!("{BEGIN}t.csv -->\n{END}\n")).unwrap_err();
        assert!(err.to_string().contains(":1: table block: cols="), "{err}");
    }
}
