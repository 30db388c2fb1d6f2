//! A report's front page: one row per result of the paper, its status derived from the
//! committed verdicts of the claims that decide it.
//!
//! The rows live in a RON file (`reproductions/front.ron`): each names the paper's result,
//! the report's section, the configuration, the claims that *decide* it and those shown
//! *beside* it (the paper-literal configuration, earlier rounds), as `(claims.csv, id)`
//! pairs, or a spec file whose rules `cargo test` checks. [`status`] is the one rule that
//! turns verdicts into the front page's word:
//!
//! | deciding verdicts | status |
//! |---|---|
//! | every one `pass` | yes |
//! | every one `fail` | no |
//! | every one `uninformative` | uninformative |
//! | any other mix | partly |
//!
//! Everything else is the claims' own text, formatted: a front page computes nothing but
//! that word.

use std::path::{Path, PathBuf};

use serde::Deserialize;

/// One result of the paper.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Row {
    /// The paper's result, in its words (with its figure or section).
    pub result: String,
    /// The report's section (its heading's text) that holds the evidence.
    pub section: String,
    /// The configuration the deciding claims were judged on.
    pub config: String,
    /// The claims that decide the status: `(claims.csv, id)`.
    #[serde(default)]
    pub decide: Vec<(PathBuf, String)>,
    /// Claims shown beside them, never deciding: `(label, claims.csv, id)`.
    #[serde(default)]
    pub beside: Vec<(String, PathBuf, String)>,
    /// A spec file whose rules name the tests that check this result (instead of claims).
    #[serde(default)]
    pub tested: Option<PathBuf>,
    /// What a reader must know to read the status (words, no numbers), shown after them.
    #[serde(default)]
    pub note: Option<String>,
    /// Whether each claim's text drops what precedes its first `": "` (where that names the
    /// arm and seeds, which `config` states).
    #[serde(default)]
    pub trim: bool,
}

/// The front page's rows.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Front {
    /// In the order shown.
    pub rows: Vec<Row>,
}

/// The status of a result from the verdicts of the claims that decide it.
pub fn status(verdicts: &[&str]) -> &'static str {
    let all = |v: &str| !verdicts.is_empty() && verdicts.iter().all(|x| *x == v);
    if all("pass") {
        "yes"
    } else if all("fail") {
        "no"
    } else if all("uninformative") {
        "uninformative"
    } else {
        "partly"
    }
}

/// The anchor of a Markdown heading (GitHub's rule: lower case, spaces to `-`, other
/// punctuation but `-` and `_` dropped).
pub fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

impl Front {
    /// Parses the file's text.
    pub fn parse(name: &Path, text: &str) -> Result<Self, String> {
        let front: Front = ron::from_str(text).map_err(|e| format!("{}:{e}", name.display()))?;
        for (i, r) in front.rows.iter().enumerate() {
            if r.decide.is_empty() == r.tested.is_none() {
                return Err(format!(
                    "{}: rows[{i}] (`{}`): give either decide: [(FILE, ID), …] or tested: Some(SPEC)",
                    name.display(),
                    r.result
                ));
            }
        }
        Ok(front)
    }

    /// Every file the page reads, relative to the report's folder: the claims files and
    /// the spec files.
    pub fn files(&self) -> Vec<PathBuf> {
        let mut out: Vec<PathBuf> = Vec::new();
        for r in &self.rows {
            let named = r
                .decide
                .iter()
                .map(|(f, _)| f)
                .chain(r.beside.iter().map(|(_, f, _)| f))
                .chain(r.tested.iter());
            for f in named {
                if !out.contains(f) {
                    out.push(f.clone());
                }
            }
        }
        out
    }

    /// The Markdown table, reading each file with `read`.
    pub fn render(&self, read: &dyn Fn(&Path) -> Result<String, String>) -> Result<String, String> {
        let mut out = String::from(
            "| the paper's result | reproduced | configuration | measured | section |\n|---|---|---|---|---|\n",
        );
        for r in &self.rows {
            let (word, numbers) = match &r.tested {
                Some(spec) => {
                    let text = read(spec)?;
                    let rules = text.lines().filter(|l| is_rule(l)).count();
                    if rules == 0 {
                        return Err(format!("{} names no rule with a test", spec.display()));
                    }
                    (
                        "yes".to_owned(),
                        format!(
                            "{rules} rules of `{}`, each naming its test (`cargo test`)",
                            spec.display()
                        ),
                    )
                }
                None => {
                    let mut verdicts = Vec::new();
                    let mut shown = Vec::new();
                    for (f, id) in &r.decide {
                        let c = claim(read, f, id, r.trim)?;
                        shown.push(format!("{id}: {}", c.cell()));
                        verdicts.push(c.verdict);
                    }
                    for (label, f, id) in &r.beside {
                        let c = claim(read, f, id, r.trim)?;
                        shown.push(format!("beside, {label} ({id}): {}", c.cell()));
                    }
                    let v: Vec<&str> = verdicts.iter().map(String::as_str).collect();
                    (status(&v).to_owned(), shown.join("; "))
                }
            };
            let numbers = match &r.note {
                Some(n) => format!("{numbers}. *{n}*"),
                None => numbers,
            };
            let word = if word == "yes" { word } else { format!("**{word}**") };
            out.push_str(&format!(
                "| {} | {word} | {} | {} | [{}](#{}) |\n",
                esc(&r.result),
                esc(&r.config),
                esc(&numbers),
                esc(&r.section),
                anchor(&r.section)
            ));
        }
        Ok(out)
    }
}

/// A spec rule: a table row whose first cell is an id such as `EQ4.P2` and whose last cell
/// names its test.
fn is_rule(line: &str) -> bool {
    let Some(rest) = line.strip_prefix("| ") else {
        return false;
    };
    let id = rest.split(" |").next().unwrap_or("");
    let id_like = id.starts_with(|c: char| c.is_ascii_uppercase())
        && id.ends_with(|c: char| c.is_ascii_digit())
        && id.contains('.')
        && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '.');
    id_like && line.trim_end().ends_with("` |")
}

fn esc(s: &str) -> String {
    s.replace('|', "\\|")
}

/// One claim's measured text and verdict.
struct Claim {
    measured: String,
    verdict: String,
}

impl Claim {
    fn cell(&self) -> String {
        format!("{}{}", self.measured, crate::reportcsv::verdict_mark(&self.verdict))
    }
}

fn claim(read: &dyn Fn(&Path) -> Result<String, String>, file: &Path, id: &str, trim: bool) -> Result<Claim, String> {
    let csv = crate::reportcsv::Csv::parse(file, &read(file)?)?;
    let (measured, verdict) = csv.claim(id, trim)?;
    Ok(Claim {
        measured,
        verdict: verdict.ok_or_else(|| format!("{} has no column `verdict`", file.display()))?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_is_the_deciding_verdicts_word() {
        // FRONT.R1: all pass → yes, all fail → no, all uninformative → uninformative, any
        // other mix (or none) → partly.
        assert_eq!(status(&["pass", "pass"]), "yes");
        assert_eq!(status(&["fail"]), "no");
        assert_eq!(status(&["uninformative", "uninformative"]), "uninformative");
        assert_eq!(status(&["pass", "fail"]), "partly");
        assert_eq!(status(&["pass", "uninformative"]), "partly");
        assert_eq!(status(&["fail", "uninformative"]), "partly");
        assert_eq!(status(&[]), "partly");
    }

    #[test]
    fn a_row_shows_its_claims_text_and_links_its_section() {
        // FRONT.R2: the deciding claims' measured text (with `trim`, after the first ": ") and verdicts,
        // then the ones beside; a tested row counts its spec's rules; a missing claim is
        // named; a row with neither claims nor spec is refused.
        let claims = "id,measured,verdict\nA,arm: 3/4 = 0.75,pass\nB,1/4,fail\nL,0/4,fail\n";
        let spec = "| X.R1 | rule | `t::a` |\n| X.P1 | prop | `t::b` |\n| k_f | a weight | `k_f` |\n| X.R2 | no test |\ntext\n";
        let read = |f: &Path| match f.to_str() {
            Some("c.csv") => Ok(claims.to_owned()),
            Some("s.md") => Ok(spec.to_owned()),
            _ => Err(format!("{}: no such file", f.display())),
        };
        let text = r#"(rows: [
            (result: "Fig. 7: it grows", section: "Handstand (paper §6, Figs. 6–7)", config: "round 2",
             decide: [("c.csv", "A"), ("c.csv", "B")], beside: [("literal", "c.csv", "L")], note: Some("read me"), trim: true),
            (result: "Eqs. (1)–(6)", section: "Claims", config: "-", tested: Some("s.md")),
        ])"#;
        let front = Front::parse(Path::new("front.ron"), text).unwrap();
        assert_eq!(front.files(), [PathBuf::from("c.csv"), PathBuf::from("s.md")]);
        let t = front.render(&read).unwrap();
        assert!(
            t.contains("| Fig. 7: it grows | **partly** | round 2 | A: 3/4 = 0.75 · pass; B: 1/4 · **fail**; beside, literal (L): 0/4 · **fail**. *read me* | [Handstand (paper §6, Figs. 6–7)](#handstand-paper-6-figs-67) |"),
            "{t}"
        );
        assert!(t.contains("| Eqs. (1)–(6) | yes | - | 2 rules of `s.md`"), "{t}");
        let bad = text.replace("\"B\"", "\"Z\"");
        let err = Front::parse(Path::new("front.ron"), &bad)
            .unwrap()
            .render(&read)
            .unwrap_err();
        assert!(err.contains("c.csv has no row with id `Z`"), "{err}");
        let err = Front::parse(
            Path::new("front.ron"),
            r#"(rows: [(result: "r", section: "s", config: "c")])"#,
        )
        .unwrap_err();
        assert!(err.contains("rows[0] (`r`): give either decide"), "{err}");
    }
}
