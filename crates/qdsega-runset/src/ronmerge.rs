//! Merging a partial RON config onto a preset, field by field.
//!
//! A config file gives only what it changes. Serde's `#[serde(default)]` fills what a file
//! leaves out from the *struct's own* `Default`, which for a nested block is not the
//! reproduction's preset (the snake's `qdsega` block differs from the engine's defaults). So a
//! partial file is merged onto the preset's text first: wherever both sides hold an unnamed
//! struct `( field: value, … )`, the merge recurses field by field; any other value in the
//! partial file — a number, a list, a tuple, `Some(…)`, an enum variant such as
//! `Tournament(size: 4)` — replaces the preset's value whole (so a variant can switch to
//! another variant). The merged text is then parsed as usual.
//!
//! The parser knows just enough RON for this: comments (`//`, nested `/* */`), strings
//! (`"…"` with escapes, raw `r#"…"#`), chars, and the brackets; everything else is kept as
//! its text. Errors in the partial file itself are reported by the typed parser, which runs
//! on the partial file first (see [`crate::config::load_onto`]), so positions name the
//! user's file.

use std::fmt::Write as _;

/// A RON value, as far as the merge needs to know it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    /// `Name?( field: value, … )`.
    Struct {
        name: Option<String>,
        fields: Vec<(String, Node)>,
    },
    /// Anything else, as its source text (comments dropped).
    Text(String),
}

/// A merge that could not be done (malformed text).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot merge config text: {what} at byte {at}")]
pub struct RonMergeError {
    /// What is wrong.
    pub what: String,
    /// Where: the byte offset in the text that holds it.
    pub at: usize,
    /// Whether that text is the partial one (else the preset).
    pub over: bool,
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            s: text.as_bytes(),
            i: 0,
        }
    }

    fn err<T>(&self, what: &str) -> Result<T, RonMergeError> {
        Err(RonMergeError {
            what: what.to_owned(),
            at: self.i,
            over: false,
        })
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    /// Skips whitespace and comments.
    fn ws(&mut self) -> Result<(), RonMergeError> {
        loop {
            match (self.peek(), self.s.get(self.i + 1).copied()) {
                (Some(c), _) if c.is_ascii_whitespace() => self.i += 1,
                (Some(b'/'), Some(b'/')) => {
                    while self.peek().is_some_and(|c| c != b'\n') {
                        self.i += 1;
                    }
                }
                (Some(b'/'), Some(b'*')) => {
                    let mut depth = 0usize;
                    loop {
                        match (self.peek(), self.s.get(self.i + 1).copied()) {
                            (Some(b'/'), Some(b'*')) => {
                                depth += 1;
                                self.i += 2;
                            }
                            (Some(b'*'), Some(b'/')) => {
                                depth -= 1;
                                self.i += 2;
                                if depth == 0 {
                                    break;
                                }
                            }
                            (Some(_), _) => self.i += 1,
                            (None, _) => return self.err("unterminated comment"),
                        }
                    }
                }
                _ => return Ok(()),
            }
        }
    }

    /// An identifier at the cursor, if any (not consumed).
    fn ident_len(&self) -> usize {
        let mut j = self.i;
        if self.s.get(j) == Some(&b'r') && self.s.get(j + 1) == Some(&b'#') {
            j += 2;
        }
        let start = j;
        while self.s.get(j).is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_') {
            j += 1;
        }
        if j == start || self.s[start].is_ascii_digit() {
            0
        } else {
            j - self.i
        }
    }

    /// Copies one string or char literal to `out`.
    fn literal(&mut self, out: &mut String) -> Result<(), RonMergeError> {
        let start = self.i;
        match self.peek() {
            Some(b'r') => {
                // r#*"…"#*
                self.i += 1;
                let mut hashes = 0;
                while self.peek() == Some(b'#') {
                    hashes += 1;
                    self.i += 1;
                }
                if self.peek() != Some(b'"') {
                    return self.err("malformed raw string");
                }
                self.i += 1;
                loop {
                    match self.peek() {
                        None => return self.err("unterminated raw string"),
                        Some(b'"')
                            if self.s[self.i + 1..].iter().take(hashes).filter(|&&c| c == b'#').count() == hashes =>
                        {
                            self.i += 1 + hashes;
                            break;
                        }
                        _ => self.i += 1,
                    }
                }
            }
            Some(q @ (b'"' | b'\'')) => {
                self.i += 1;
                loop {
                    match self.peek() {
                        None => return self.err("unterminated literal"),
                        Some(b'\\') => self.i += 2,
                        Some(c) if c == q => {
                            self.i += 1;
                            break;
                        }
                        _ => self.i += 1,
                    }
                }
            }
            _ => return self.err("expected a literal"),
        }
        out.push_str(
            std::str::from_utf8(&self.s[start..self.i.min(self.s.len())]).map_err(|e| RonMergeError {
                what: e.to_string(),
                at: self.i,
                over: false,
            })?,
        );
        Ok(())
    }

    /// One value.
    fn value(&mut self) -> Result<Node, RonMergeError> {
        self.ws()?;
        let id = self.ident_len();
        let name = if id > 0 && !(self.peek() == Some(b'r') && matches!(self.s.get(self.i + 1), Some(b'"' | b'#'))) {
            let n = String::from_utf8_lossy(&self.s[self.i..self.i + id]).into_owned();
            self.i += id;
            Some(n)
        } else {
            None
        };
        let save = self.i;
        self.ws()?;
        if self.peek() == Some(b'(') {
            if let Some(fields) = self.try_struct()? {
                return Ok(Node::Struct { name, fields });
            }
        }
        // Not a struct: copy the value's text (name, then any bracketed part).
        self.i = save;
        let mut out = name.unwrap_or_default();
        self.text_until_delimiter(&mut out)?;
        Ok(Node::Text(out.trim().to_owned()))
    }

    /// At `(`: parses `( ident: value, … )` if the parenthesis holds named fields (or is
    /// empty); otherwise leaves the cursor at `(` and returns `None`.
    fn try_struct(&mut self) -> Result<Option<Vec<(String, Node)>>, RonMergeError> {
        let open = self.i;
        self.i += 1;
        self.ws()?;
        if self.peek() == Some(b')') {
            self.i += 1;
            return Ok(Some(Vec::new()));
        }
        let id = self.ident_len();
        let mut j = self.i + id;
        while self.s.get(j).is_some_and(|c| c.is_ascii_whitespace()) {
            j += 1;
        }
        if id == 0 || self.s.get(j) != Some(&b':') {
            self.i = open;
            return Ok(None);
        }
        let mut fields = Vec::new();
        loop {
            self.ws()?;
            if self.peek() == Some(b')') {
                self.i += 1;
                return Ok(Some(fields));
            }
            let id = self.ident_len();
            if id == 0 {
                return self.err("expected a field name");
            }
            let field = String::from_utf8_lossy(&self.s[self.i..self.i + id]).into_owned();
            self.i += id;
            self.ws()?;
            if self.peek() != Some(b':') {
                return self.err("expected `:`");
            }
            self.i += 1;
            let v = self.value()?;
            fields.push((field, v));
            self.ws()?;
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(b')') => {}
                _ => return self.err("expected `,` or `)`"),
            }
        }
    }

    /// Copies text up to the next `,` or closing bracket at depth 0, comments dropped.
    fn text_until_delimiter(&mut self, out: &mut String) -> Result<(), RonMergeError> {
        let mut depth = 0usize;
        loop {
            let before = self.i;
            self.ws()?;
            if self.i > before && !out.is_empty() {
                out.push(' ');
            }
            match self.peek() {
                None => return Ok(()),
                Some(b'(' | b'[' | b'{') => {
                    depth += 1;
                    out.push(self.s[self.i] as char);
                    self.i += 1;
                }
                Some(b')' | b']' | b'}') => {
                    if depth == 0 {
                        return Ok(());
                    }
                    depth -= 1;
                    out.push(self.s[self.i] as char);
                    self.i += 1;
                }
                Some(b',') if depth == 0 => return Ok(()),
                Some(b'"' | b'\'') => self.literal(out)?,
                Some(b'r') if matches!(self.s.get(self.i + 1), Some(b'"' | b'#')) => self.literal(out)?,
                Some(_) => {
                    // One UTF-8 character.
                    let rest = std::str::from_utf8(&self.s[self.i..]).map_err(|e| RonMergeError {
                        what: e.to_string(),
                        at: self.i,
                        over: false,
                    })?;
                    let c = rest.chars().next().unwrap_or(' ');
                    out.push(c);
                    self.i += c.len_utf8();
                }
            }
        }
    }
}

/// The value `text` holds.
pub(crate) fn parse(text: &str) -> Result<Node, RonMergeError> {
    let mut p = Parser::new(text);
    let v = p.value()?;
    p.ws()?;
    if p.i != p.s.len() {
        return p.err("trailing text");
    }
    Ok(v)
}

fn merge_nodes(base: Node, over: Node) -> Node {
    match (base, over) {
        (
            Node::Struct {
                name: bn,
                fields: mut bf,
            },
            Node::Struct { name: None, fields: of },
        ) => {
            for (k, v) in of {
                match bf.iter_mut().find(|(bk, _)| *bk == k) {
                    Some((_, slot)) => {
                        let old = std::mem::replace(slot, Node::Text(String::new()));
                        *slot = merge_nodes(old, v);
                    }
                    None => bf.push((k, v)),
                }
            }
            Node::Struct { name: bn, fields: bf }
        }
        (_, over) => over,
    }
}

/// `n` as compact RON text.
pub(crate) fn render(n: &Node, out: &mut String) {
    match n {
        Node::Text(t) => out.push_str(t),
        Node::Struct { name, fields } => {
            if let Some(name) = name {
                out.push_str(name);
            }
            out.push('(');
            for (i, (k, v)) in fields.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                let _ = write!(out, "{k}: ");
                render(v, out);
            }
            out.push(')');
        }
    }
}

/// `over` merged onto `base` (module docs), as RON text.
pub fn merge(base: &str, over: &str) -> Result<String, RonMergeError> {
    let over = parse(over).map_err(|e| RonMergeError { over: true, ..e })?;
    let merged = merge_nodes(parse(base)?, over);
    let mut out = String::new();
    render(&merged, &mut out);
    Ok(out)
}

/// The partial config that sets the dotted field `path` (`qdsega.ga.population`) to the RON
/// value `value`: `(qdsega: (ga: (population: 40)))`. Merged onto a config, it changes that
/// field alone (a struct variant's fields are reached as [`merge`] reaches them).
pub fn nest(path: &str, value: &str) -> String {
    let parts: Vec<&str> = path.split('.').collect();
    let mut out = value.to_owned();
    for p in parts.iter().rev() {
        out = format!("({p}: {out})");
    }
    out
}

/// The value (RON text, as [`merge`] renders it) of the dotted field `path` of the config
/// `text`, or `None` when `path` names no field of it. A struct variant's fields are fields
/// (`selection.size` of `Tournament(size: 2)`), as [`merge`] reaches them.
pub fn field(text: &str, path: &str) -> Result<Option<String>, RonMergeError> {
    let mut node = parse(text)?;
    for p in path.split('.') {
        let Node::Struct { fields, .. } = node else {
            return Ok(None);
        };
        match fields.into_iter().find(|(k, _)| k == p) {
            Some((_, v)) => node = v,
            None => return Ok(None),
        }
    }
    let mut out = String::new();
    render(&node, &mut out);
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_blocks_merge_and_variants_replace() {
        // CFG.R9: a partial block changes only its fields; a variant replaces the preset's
        // variant whole; lists and tuples replace; comments are dropped.
        let base = "(a: 1, q: (ga: (population: 20, generations: 20, selection: Tournament(size: 2)), x: [1, 2]), t: (1.0, 2.0))";
        let over = "( // mine\n q: (ga: (generations: 5, selection: Roulette), x: [3]), t: (5.0, 6.0))";
        assert_eq!(
            merge(base, over).unwrap(),
            "(a: 1, q: (ga: (population: 20, generations: 5, selection: Roulette), x: [3]), t: (5.0, 6.0))"
        );
        let over = "(q: (ga: (selection: Tournament(size: 8))))";
        assert!(merge(base, over).unwrap().contains("selection: Tournament(size: 8)"));
    }

    #[test]
    fn strings_and_comments_survive() {
        let base = "(name: \"a, (b)\", n: 1)";
        let over = "(n: 2 /* two, (really) */)";
        assert_eq!(merge(base, over).unwrap(), "(name: \"a, (b)\", n: 2)");
        assert_eq!(merge("(s: r#\"x\"y\"#)", "()").unwrap(), "(s: r#\"x\"y\"#)");
        assert!(merge("(a: 1", "()").is_err());
    }

    #[test]
    fn a_field_is_set_and_read_by_its_dotted_path() {
        // TUNE.R2: `nest` sets one dotted field, and merged it changes that field alone;
        // `field` reads it back, is `None` for a path that names no field, and reaches a
        // struct variant's fields as the merge does.
        let base = "(a: 1, q: (ga: (population: 20, selection: Tournament(size: 2)), x: [1, 2]))";
        assert_eq!(nest("q.ga.population", "40"), "(q: (ga: (population: 40)))");
        let set = merge(base, &nest("q.ga.population", "40")).unwrap();
        assert_eq!(
            set,
            "(a: 1, q: (ga: (population: 40, selection: Tournament(size: 2)), x: [1, 2]))"
        );
        assert_eq!(field(&set, "q.ga.population").unwrap().as_deref(), Some("40"));
        assert_eq!(field(base, "q.x").unwrap().as_deref(), Some("[1, 2]"));
        assert_eq!(field(base, "q.ga.selection.size").unwrap().as_deref(), Some("2"));
        let size = merge(base, &nest("q.ga.selection.size", "4")).unwrap();
        assert!(size.contains("selection: Tournament(size: 4)"), "{size}");
        assert_eq!(field(base, "q.ga.populaton").unwrap(), None);
        assert_eq!(field(base, "a.b").unwrap(), None);
        assert_eq!(field(base, "q.x.y").unwrap(), None);
        assert!(field("(a: 1", "a").is_err());
    }
}
