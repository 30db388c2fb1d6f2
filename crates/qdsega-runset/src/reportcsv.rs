//! A committed CSV file as the report's generators read it: its header, its rows, a claim's
//! row by id, and how a verdict is shown beside a claim's text. [`crate::tables`] and
//! [`crate::front`] both read through it.

use std::path::{Path, PathBuf};

/// A claim's verdict as a cell shows it after its text: ` · pass`, or the other verdicts in
/// bold.
pub(crate) fn verdict_mark(verdict: &str) -> String {
    match verdict {
        "pass" => " · pass".to_owned(),
        v => format!(" · **{v}**"),
    }
}

/// A CSV file's header and rows, every row as long as the header.
pub(crate) struct Csv {
    name: PathBuf,
    header: Vec<String>,
    /// The rows, in file order.
    pub(crate) rows: Vec<Vec<String>>,
}

impl Csv {
    /// Parses `text`, the file `name`'s.
    pub(crate) fn parse(name: &Path, text: &str) -> Result<Self, String> {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = r
            .headers()
            .map_err(|e| e.to_string())?
            .iter()
            .map(str::to_owned)
            .collect();
        let mut rows = Vec::new();
        for (k, row) in r.records().enumerate() {
            let row = row.map_err(|e| format!("{} row {}: {e}", name.display(), k + 2))?;
            let mut v: Vec<String> = row.iter().map(str::to_owned).collect();
            v.resize(header.len(), String::new());
            rows.push(v);
        }
        Ok(Self {
            name: name.to_path_buf(),
            header,
            rows,
        })
    }

    /// The row whose `id` is `id`.
    pub(crate) fn row_by_id(&self, id: &str) -> Result<&Vec<String>, String> {
        let i = self.index("id")?;
        self.rows
            .iter()
            .find(|r| r[i] == id)
            .ok_or_else(|| format!("{} has no row with id `{id}`", self.name.display()))
    }

    /// Claim `id`'s `measured` text (with `trim`, after its first `": "`) and its `verdict`
    /// (`None` where the file has no such column).
    pub(crate) fn claim(&self, id: &str, trim: bool) -> Result<(String, Option<String>), String> {
        let row = self.row_by_id(id)?;
        let measured = &row[self.index("measured")?];
        let shown = match measured.find(": ") {
            Some(at) if trim => &measured[at + 2..],
            _ => measured.as_str(),
        };
        let verdict = self.index("verdict").ok().map(|i| row[i].clone());
        Ok((shown.to_owned(), verdict))
    }

    /// The index of column `c`.
    pub(crate) fn index(&self, c: &str) -> Result<usize, String> {
        self.header.iter().position(|h| h == c).ok_or_else(|| {
            format!(
                "{} has no column `{c}` (it has {})",
                self.name.display(),
                self.header.join(", ")
            )
        })
    }
}
