//! Fields of a RON text, found without its types: the dotted field a position lies in (for
//! the messages of parse errors), the fields where two texts differ (for configs that should
//! be one), and one field's value moved from one text into another (for what drives a run
//! set's cost).
//!
//! [`field_at`] scans the text itself, tolerantly, up to the position: brackets, field
//! names (`name:`), list elements, strings and comments; so it works on the malformed text
//! a parse error is about. The others parse both texts with [`crate::ronmerge`]'s parser.

use crate::ronmerge::{parse, render, Node};

/// One step of a dotted field: a field name or a list element.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Field(String),
    Index(usize),
}

/// `steps` as `a.b[2].c`.
fn dotted(steps: &[Step]) -> String {
    let mut out = String::new();
    for s in steps {
        match s {
            Step::Field(f) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(f);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// An open bracket of the scan.
struct Frame {
    /// `(`, `[` or `{`.
    open: char,
    /// What this bracket is the value of (a field of the enclosing struct, an element of the
    /// enclosing list), if anything.
    step: Option<Step>,
    /// In a `( … )`: the field whose value comes next or is under way.
    field: Option<String>,
    /// In a `[ … ]`: the element under way.
    index: usize,
}

/// Where a position of a RON text lies: the block (struct) it is in and, inside it, the
/// field whose value is under way there.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FieldAt {
    block: Vec<Step>,
    field: Option<String>,
}

impl FieldAt {
    /// The dotted field whose value holds the position (`qdsega.ga.population`), or the
    /// block when no field of it is under way there; `None` at the top level.
    pub fn field(&self) -> Option<String> {
        let mut steps = self.block.clone();
        steps.extend(self.field.clone().map(Step::Field));
        (!steps.is_empty()).then(|| dotted(&steps))
    }

    /// Whether a field of the block is under way at the position (else it lies between
    /// fields, e.g. after a comma).
    pub fn in_field(&self) -> bool {
        self.field.is_some()
    }

    /// The dotted block (struct) the position lies in (`qdsega.ga`), `None` at the top level.
    pub fn block(&self) -> Option<String> {
        (!self.block.is_empty()).then(|| dotted(&self.block))
    }
}

/// The character offset of 1-based `line` and `column` (in characters) in `chars`.
fn offset(chars: &[char], line: usize, column: usize) -> usize {
    let mut at = 0;
    for _ in 1..line {
        match chars[at..].iter().position(|&c| c == '\n') {
            Some(p) => at += p + 1,
            None => return chars.len(),
        }
    }
    (at + column.saturating_sub(1)).min(chars.len())
}

/// Where 1-based `line` and `column` (in characters, as RON's errors count) of `text` lie
/// (module docs).
pub fn field_at(text: &str, line: usize, column: usize) -> FieldAt {
    let chars: Vec<char> = text.chars().collect();
    let end = offset(&chars, line, column);
    let mut frames: Vec<Frame> = Vec::new();
    let mut i = 0;
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    while i < end {
        let c = chars[i];
        match c {
            '/' if chars.get(i + 1) == Some(&'/') => {
                while i < end && chars[i] != '\n' {
                    i += 1;
                }
            }
            '/' if chars.get(i + 1) == Some(&'*') => {
                let mut depth = 0usize;
                while i < end {
                    if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                        depth += 1;
                        i += 2;
                    } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                        depth = depth.saturating_sub(1);
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            }
            '"' => {
                i += 1;
                while i < end && chars[i] != '"' {
                    i += if chars[i] == '\\' { 2 } else { 1 };
                }
                i += 1;
            }
            '(' | '[' | '{' => {
                let step = frames.last().and_then(|f| match f.open {
                    '(' => f.field.clone().map(Step::Field),
                    '[' => Some(Step::Index(f.index)),
                    _ => None,
                });
                frames.push(Frame {
                    open: c,
                    step,
                    field: None,
                    index: 0,
                });
                i += 1;
            }
            ')' | ']' | '}' => {
                frames.pop();
                i += 1;
            }
            ',' => {
                if let Some(f) = frames.last_mut() {
                    f.field = None;
                    f.index += 1;
                }
                i += 1;
            }
            c if ident(c) && !c.is_ascii_digit() => {
                let start = i;
                while i < chars.len() && ident(chars[i]) {
                    i += 1;
                }
                let name: String = chars[start..i].iter().collect();
                let name = name.strip_prefix("r#").unwrap_or(&name).to_owned();
                // A field name is followed by `:` (looked for past the position too: the
                // error may be at the name itself).
                let mut j = i;
                while j < chars.len() && chars[j].is_whitespace() {
                    j += 1;
                }
                if chars.get(j) == Some(&':') {
                    if let Some(f) = frames.last_mut().filter(|f| f.open == '(') {
                        f.field = Some(name);
                    }
                    i = j + 1;
                }
            }
            c if c.is_ascii_digit() => {
                // A number (its `e`, `_` and suffixes are not names).
                while i < chars.len() && (ident(chars[i]) || chars[i] == '.') {
                    i += 1;
                }
            }
            _ => i += 1,
        }
    }
    let mut block = Vec::new();
    for f in &frames {
        block.extend(f.step.clone());
    }
    let field = frames
        .last()
        .and_then(|f| if f.open == '(' { f.field.clone() } else { None });
    // Inside a list, the element under way is part of where the position is.
    if let Some(f) = frames.last().filter(|f| f.open == '[') {
        block.push(Step::Index(f.index));
    }
    FieldAt { block, field }
}

/// The dotted fields where the RON texts `a` and `b` differ, in `a`'s order (then fields
/// only `b` has); a struct is compared field by field, anything else as its text (a list
/// that differs is one field). `None` if either does not parse.
pub fn differing_fields(a: &str, b: &str) -> Option<Vec<String>> {
    fn walk(a: &Node, b: &Node, at: &mut Vec<Step>, out: &mut Vec<String>) {
        match (a, b) {
            (Node::Struct { name: na, fields: fa }, Node::Struct { name: nb, fields: fb }) if na == nb => {
                for (k, va) in fa {
                    at.push(Step::Field(k.clone()));
                    match fb.iter().find(|(kb, _)| kb == k) {
                        Some((_, vb)) => walk(va, vb, at, out),
                        None => out.push(dotted(at)),
                    }
                    at.pop();
                }
                for (k, _) in fb.iter().filter(|(k, _)| !fa.iter().any(|(ka, _)| ka == k)) {
                    at.push(Step::Field(k.clone()));
                    out.push(dotted(at));
                    at.pop();
                }
            }
            _ if a == b => {}
            _ => out.push(if at.is_empty() {
                "(the whole config)".to_owned()
            } else {
                dotted(at)
            }),
        }
    }
    let (a, b) = (parse(a).ok()?, parse(b).ok()?);
    let mut out = Vec::new();
    walk(&a, &b, &mut Vec::new(), &mut out);
    Some(out)
}

/// The value of the dotted `field` (struct fields only, as [`differing_fields`] names them)
/// in the RON text `text`, as text.
pub fn value_of(text: &str, field: &str) -> Option<String> {
    let node = parse(text).ok()?;
    let mut out = String::new();
    render(find(&node, field)?, &mut out);
    Some(out)
}

fn find<'a>(node: &'a Node, field: &str) -> Option<&'a Node> {
    field.split('.').try_fold(node, |n, k| match n {
        Node::Struct { fields, .. } => fields.iter().find(|(f, _)| f == k).map(|(_, v)| v),
        Node::Text(_) => None,
    })
}

/// `into` with the value of the dotted `field` replaced by its value in `from`, as RON text
/// (compact); `None` if either does not parse or lacks the field.
pub fn transplant(into: &str, from: &str, field: &str) -> Option<String> {
    let value = find(&parse(from).ok()?, field)?.clone();
    let mut node = parse(into).ok()?;
    let mut slot = &mut node;
    for k in field.split('.') {
        slot = match slot {
            Node::Struct { fields, .. } => fields.iter_mut().find(|(f, _)| f == k).map(|(_, v)| v)?,
            Node::Text(_) => return None,
        };
    }
    *slot = value;
    let mut out = String::new();
    render(&node, &mut out);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_at_a_position_is_found_in_malformed_text() {
        // CFG.R13: the field a position lies in, through nested blocks, enum variants,
        // `Some`, lists, strings and comments; the block of a field being named; a
        // position after a comma is in the block, not in the field before it.
        let text = "(qdsega:(ga:(population:99999999999999999999)))";
        let at = field_at(text, 1, 45);
        assert_eq!(at.field().as_deref(), Some("qdsega.ga.population"));
        assert_eq!(at.block().as_deref(), Some("qdsega.ga"));
        let text = "(\n  // a: (\n  s: \"x(y\",\n  selection: Tournament(size: 4x),\n)";
        assert_eq!(field_at(text, 4, 32).field().as_deref(), Some("selection.size"));
        let text = "(arms: [(name: \"a\"), (name: \"b\", seeds: Some((first: -1)))])";
        let col = text.find("-1").unwrap() + 2;
        assert_eq!(field_at(text, 1, col).field().as_deref(), Some("arms[1].seeds.first"));
        let text = "(qdsega: (learning: (alpha: 0.5,, )))";
        let col = text.find(",,").unwrap() + 2;
        assert_eq!(field_at(text, 1, col).field().as_deref(), Some("qdsega.learning"));
        assert_eq!(field_at("(popul: 3)", 1, 2).block(), None);
        assert_eq!(field_at("(ga: (popul: 3))", 1, 7).block().as_deref(), Some("ga"));
    }

    #[test]
    fn differing_fields_and_transplants() {
        // CFG.R14: two configs are compared field by field (nested blocks, lists whole);
        // one field's value moves from one text into another.
        let a = "(seeds: (first: 1, count: 2), arms: [1, 2], x: Some(3))";
        let b = "(seeds: (first: 1, count: 3), arms: [1, 2], x: Some(4), y: 1)";
        assert_eq!(
            differing_fields(a, b).unwrap(),
            ["seeds.count", "x", "y"].map(String::from).to_vec()
        );
        assert_eq!(differing_fields(a, a).unwrap(), Vec::<String>::new());
        assert_eq!(value_of(b, "seeds.count").as_deref(), Some("3"));
        let t = transplant(a, b, "seeds.count").unwrap();
        assert_eq!(differing_fields(&t, b).unwrap(), ["x", "y"].map(String::from).to_vec());
        assert!(transplant(a, b, "seeds.nothing").is_none());
    }
}
