//! REPORT.md's generated parts agree with the committed results: every table block with its
//! CSV file, every claims table with the `claims.csv` files of its root.

use std::path::{Path, PathBuf};

use qdsega_harness::registry::REPRODUCTIONS;
use qdsega_runset::claims;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_table_block_of_the_report_matches_its_file() {
    // TAB.R3: a typed or stale number in a generated table fails here, naming the line.
    let stale = qdsega_runset::tables::stale(&root().join("REPORT.md")).unwrap();
    assert!(
        stale.is_empty(),
        "regenerate with `qdsega verify DIR --report REPORT.md`:\n{}",
        stale.join("\n")
    );
}

#[test]
fn every_claims_table_of_the_report_matches_its_claims_files() {
    // TAB.R4: the default claims table and each root's keyed one are what `verify --report`
    // writes from the committed claims.csv files (the reproductions present under the root).
    let text = std::fs::read_to_string(root().join("REPORT.md")).unwrap();
    let mut roots = vec![claims::DEFAULT_ROOT.to_owned()];
    roots.extend(text.match_indices("<!-- claims:begin ").filter_map(|(i, m)| {
        let key = text[i + m.len()..].split_whitespace().next()?;
        (key != "(generated").then(|| key.to_owned())
    }));
    for key in roots {
        let dir = root().join(&key);
        let names: Vec<&str> = REPRODUCTIONS
            .iter()
            .map(|r| r.name())
            .filter(|n| dir.join(n).join("claims.csv").is_file())
            .collect();
        assert!(!names.is_empty(), "{key}: no claims.csv under it");
        let (begin, end) = claims::markers(Path::new(&key));
        let b = text.find(&begin).unwrap_or_else(|| panic!("REPORT.md lacks `{begin}`")) + begin.len() + 1;
        let e = b + text[b..].find(&end).unwrap();
        assert_eq!(
            &text[b..e],
            claims::markdown(&claims::collect(&dir, &names)),
            "REPORT.md's claims table of {key} is stale: `qdsega verify {key} --report REPORT.md`"
        );
    }
}

#[test]
fn every_front_page_row_links_a_section_of_the_report() {
    // FRONT.R3: each row's section is a heading of REPORT.md, so its link resolves.
    let text = std::fs::read_to_string(root().join("REPORT.md")).unwrap();
    let file = root().join("reproductions/front.ron");
    let front = qdsega_runset::front::Front::parse(&file, &std::fs::read_to_string(&file).unwrap()).unwrap();
    assert!(text.contains("<!-- table:begin front reproductions/front.ron -->"));
    let headings: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix('#').map(|h| h.trim_start_matches('#').trim()))
        .collect();
    for r in &front.rows {
        assert!(
            headings.contains(&r.section.as_str()),
            "front.ron's row `{}` links `{}`, which is no heading of REPORT.md",
            r.result,
            r.section
        );
    }
}
