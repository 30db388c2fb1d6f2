//! The spec is the contract: every rule or property row in `spec/*.md` names a test that
//! exists and that carries the row's id (STYLE: spec must not drift from the code).

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The workspace's crates: the directory of each, and the module names its paths may start
/// with (a crate's own name, or the module the crate grew from).
const CRATES: [(&str, &[&str]); 5] = [
    ("crates/qdsega", &["qdsega"]),
    ("crates/qdsega-plot", &["qdsega_plot", "plot"]),
    ("crates/qdsega-runset", &["qdsega_runset", "runset"]),
    ("crates/qdsega-robots", &["qdsega_robots"]),
    (".", &["qdsega_harness"]),
];

/// The file a test lives in and its function name. Accepted forms: `file.rs::…::name`
/// (explicit file, from the workspace root), `bin::name` (an integration test
/// `tests/bin.rs` of any crate), `a::b::tests::name` (a unit test in `src/a/b.rs` or
/// `src/a/b/mod.rs` of any crate, the crate's name or old module name optionally first),
/// or a bare `name` found in exactly one file under a crate's `src/` or `tests/`. Of
/// several files a path can name, the one that defines the test is taken.
fn place(path: &str) -> Option<(PathBuf, String)> {
    let parts: Vec<&str> = path.split("::").collect();
    let (name, modules) = parts.split_last()?;
    let name = (*name).to_owned();
    let defines = |f: &PathBuf| std::fs::read_to_string(f).is_ok_and(|t| t.contains(&format!("fn {name}(")));
    if let Some(file) = modules.first().filter(|m| m.ends_with(".rs")) {
        return Some((root().join(file), name));
    }
    if modules.is_empty() {
        let hits: Vec<PathBuf> = sources().into_iter().filter(defines).collect();
        return (hits.len() == 1).then(|| (hits[0].clone(), name));
    }
    let mut candidates = Vec::new();
    for (dir, names) in CRATES {
        let dir = root().join(dir);
        if modules.len() == 1 {
            candidates.push(dir.join("tests").join(format!("{}.rs", modules[0])));
        }
        let mut mods: Vec<&str> = modules.iter().copied().filter(|m| *m != "tests").collect();
        if mods.first().is_some_and(|m| names.contains(m)) {
            mods.remove(0);
        }
        if mods.is_empty() {
            candidates.push(dir.join("src/lib.rs"));
            continue;
        }
        let base = dir.join("src").join(mods.join("/"));
        candidates.extend([base.with_extension("rs"), base.join("mod.rs")]);
    }
    candidates.into_iter().find(|p| defines(p)).map(|p| (p, name))
}

/// Every `.rs` file under each crate's `src/` and `tests/`, sorted.
fn sources() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    for (dir, _) in CRATES {
        walk(&root().join(dir).join("src"), &mut out);
        walk(&root().join(dir).join("tests"), &mut out);
    }
    out.sort();
    out
}

#[test]
fn every_spec_row_names_an_existing_test_carrying_its_id() {
    // SPEC.R1
    let mut checked = 0;
    let mut errors = Vec::new();
    let mut specs: Vec<PathBuf> = std::fs::read_dir(root().join("spec"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    specs.sort();
    for spec in specs.iter().filter(|p| p.extension().is_some_and(|e| e == "md")) {
        let text = std::fs::read_to_string(spec).unwrap();
        for line in text.lines().filter(|l| l.starts_with('|')) {
            let cells: Vec<&str> = line.split('|').map(str::trim).filter(|c| !c.is_empty()).collect();
            let (Some(id), Some(last)) = (cells.first(), cells.last()) else {
                continue;
            };
            let id = id.trim_matches('`');
            let is_id =
                id.contains('.') && id.chars().next().is_some_and(|c| c.is_ascii_uppercase()) && !id.contains(' ');
            if !is_id || cells.len() < 3 {
                continue;
            }
            for test in last
                .split([',', ';'])
                .map(|t| t.trim().trim_matches('`'))
                .filter(|t| !t.is_empty())
            {
                let test = test.split_whitespace().next().unwrap_or(test).trim_matches('`');
                let Some((file, name)) = place(test) else {
                    errors.push(format!("{}: {id}: cannot place `{test}`", spec.display()));
                    continue;
                };
                let Ok(src) = std::fs::read_to_string(&file) else {
                    errors.push(format!("{}: {id}: no file {}", spec.display(), rel(&file)));
                    continue;
                };
                let Some(at) = src.find(&format!("fn {name}(")) else {
                    errors.push(format!("{}: {id}: no fn {name} in {}", spec.display(), rel(&file)));
                    continue;
                };
                let lo = src[..at].char_indices().rev().nth(1500).map_or(0, |(i, _)| i);
                let hi = src[at..].char_indices().nth(1200).map_or(src.len(), |(i, _)| at + i);
                if !src[lo..hi].contains(id) {
                    errors.push(format!(
                        "{}: {id}: {name} in {} does not carry the id",
                        spec.display(),
                        rel(&file)
                    ));
                }
                checked += 1;
            }
        }
    }
    assert!(errors.is_empty(), "{} problems:\n{}", errors.len(), errors.join("\n"));
    assert!(checked > 100, "only {checked} spec rows checked: table format changed?");
}

fn rel(p: &Path) -> String {
    p.strip_prefix(root()).unwrap_or(p).display().to_string()
}
