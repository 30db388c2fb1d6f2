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
//! per CSV row in file order, kept where every `where=col:value` holds. The cells are the
//! CSV's text, unchanged, or with `sig=K` each fractional number shown to K significant
//! digits: a table formats what a writer recorded and computes nothing.
//! `qdsega verify DIR --report R` regenerates the blocks whose file lies under `DIR` once
//! `DIR` has verified, and [`stale`] names every block that differs from its file.

use std::path::{Path, PathBuf};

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

/// One block's spec: its CSV file, its columns and its filters.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Spec {
    /// The CSV file, relative to the report's folder.
    pub file: PathBuf,
    /// The columns shown, in order.
    pub cols: Vec<String>,
    /// `(column, value)`: a row is kept where every one holds.
    pub filters: Vec<(String, String)>,
    /// Significant digits of a fractional number's cell (`None`: the text unchanged).
    pub sig: Option<usize>,
}

impl Spec {
    /// Parses the text between [`BEGIN`] and ` -->`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut words = text.split_whitespace();
        let file = words.next().ok_or("no CSV file named")?;
        let (mut cols, mut filters, mut sig) = (Vec::new(), Vec::new(), None);
        for w in words {
            if let Some(c) = w.strip_prefix("cols=") {
                cols = c.split(',').map(str::to_owned).collect();
            } else if let Some(f) = w.strip_prefix("where=") {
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
            } else {
                return Err(format!("`{w}`: expected cols=A,B,…, where=COLUMN:VALUE or sig=K"));
            }
        }
        if cols.is_empty() || cols.iter().any(String::is_empty) {
            return Err("cols=A,B,… names no column".to_owned());
        }
        Ok(Self {
            file: PathBuf::from(file),
            cols,
            filters,
            sig,
        })
    }

    /// The Markdown table of `csv` (the file's text) under this spec.
    pub fn render(&self, csv: &str) -> Result<String, String> {
        let mut r = csv::Reader::from_reader(csv.as_bytes());
        let header = r.headers().map_err(|e| e.to_string())?.clone();
        let index = |c: &str| {
            header.iter().position(|h| h == c).ok_or_else(|| {
                format!(
                    "{} has no column `{c}` (it has {})",
                    self.file.display(),
                    header.iter().collect::<Vec<_>>().join(", ")
                )
            })
        };
        let cols = self.cols.iter().map(|c| index(c)).collect::<Result<Vec<_>, _>>()?;
        let filters = self
            .filters
            .iter()
            .map(|(c, v)| index(c).map(|i| (i, v.as_str())))
            .collect::<Result<Vec<_>, _>>()?;
        let esc = |s: &str| {
            match self.sig {
                Some(k) => significant(s, k),
                None => s.to_owned(),
            }
            .replace('|', "\\|")
        };
        let mut out = format!("| {} |\n|{}\n", self.cols.join(" | "), "---|".repeat(cols.len()));
        for (k, row) in r.records().enumerate() {
            let row = row.map_err(|e| format!("{} row {}: {e}", self.file.display(), k + 2))?;
            if filters.iter().all(|&(i, v)| row.get(i) == Some(v)) {
                let cells: Vec<String> = cols.iter().map(|&i| esc(row.get(i).unwrap_or(""))).collect();
                out.push_str(&format!("| {} |\n", cells.join(" | ")));
            }
        }
        Ok(out)
    }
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
    let csv = read_text(&base(report).join(&block.spec.file))?;
    block.spec.render(&csv).map_err(|message| TableError::Block {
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
        if !under(report, &b.spec.file, dir) {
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
            Err(e) => out.push(format!("{name}: {e}")),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "learner,n_links,successes,note\nars,3,12,\"a, b\"\nars,5,7,x|y\ncma,3,9,\n";

    #[test]
    fn a_block_shows_the_csv_text_unchanged() {
        // TAB.R1: the chosen columns in order, rows in file order, filtered, cells verbatim
        // (a `|` escaped); nothing is computed.
        let spec = Spec::parse("t.csv cols=n_links,successes,note where=learner:ars").unwrap();
        assert_eq!(
            spec.render(CSV).unwrap(),
            "| n_links | successes | note |\n|---|---|---|\n| 3 | 12 | a, b |\n| 5 | 7 | x\\|y |\n"
        );
        let err = Spec::parse("t.csv cols=learner,speed")
            .unwrap()
            .render(CSV)
            .unwrap_err();
        assert!(err.contains("no column `speed`") && err.contains("n_links"), "{err}");
        assert!(Spec::parse("t.csv").unwrap_err().contains("cols="));
        assert!(Spec::parse("t.csv cols=a where=b")
            .unwrap_err()
            .contains("where=COLUMN:VALUE"));
        assert!(Spec::parse("t.csv cols=a sig=0").unwrap_err().contains("1..=17"));
    }

    #[test]
    fn sig_shows_fractional_numbers_to_k_significant_digits_and_nothing_else() {
        // TAB.R5: `sig=3` rounds 0.05524500615870888 to 0.0552 and 127.89 to 128; integers,
        // words, empty cells and non-finite numbers stay as they are.
        let csv = "x,y\n0.05524500615870888,a\n127.89210822900868,a\n59.99999999999999,a\n-0.0061,a\n36,a\ntrue,a\n,a\nNaN,a\n0.0,a\n1e-7,a\n0.09996,a\n";
        let t = Spec::parse("t.csv cols=x sig=3").unwrap().render(csv).unwrap();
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
