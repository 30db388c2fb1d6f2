//! The reachable reproduction's files: `summary.ron` (everything measured; the claims are
//! judged from it), `reduced.csv`, `witness.csv` and `reachable.svg`; `claims.csv` is the
//! judge's.

use super::rows::ReachableRows;
use qdsega_plot as plot;
use qdsega_robots::crosscheck::socp::BoundPoint;
use qdsega_robots::handstand::planner::Witness;
use qdsega_runset::{ReproError, Sink};

/// Every output but `claims.csv`, through `out`.
pub fn write(rows: &ReachableRows, out: &mut Sink) -> Result<(), ReproError> {
    let s = &rows.summary;
    out.csv("reduced.csv", &s.reduced)?;
    out.text("witness.csv", &witness_csv(rows.witness_links, rows.witness.as_ref()))?;
    out.text(
        "reachable.svg",
        &figure(&s.bound, &rows.samples, &rows.path, s.witness.limit)?,
    )?;
    out.ron("summary.ron", s)
}

/// `witness.csv`: `move,q1,…,qn`, one row per configuration from the start (move 0) to the
/// goal, level indices (0 = −90°); only the header when no witness was found.
pub fn witness_csv(n: usize, w: Option<&Witness>) -> String {
    let mut out = String::from("move");
    for i in 1..=n {
        out.push_str(&format!(",q{i}"));
    }
    out.push('\n');
    for (k, c) in w.map_or(&[][..], |w| &w.moves[..]).iter().enumerate() {
        out.push_str(&k.to_string());
        for l in c {
            out.push_str(&format!(",{l}"));
        }
        out.push('\n');
    }
    out
}

/// The bound polygon (intersections of consecutive support lines), holdable tips and the
/// acquired behaviour's tip path.
fn figure(bound: &[BoundPoint], samples: &[[f64; 2]], path: &[[f64; 2]], limit: f64) -> Result<String, ReproError> {
    let n = bound.len();
    let polygon: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let (a, b) = (&bound[i], &bound[(i + 1) % n]);
            let det = a.d[0] * b.d[1] - a.d[1] * b.d[0];
            if det.abs() < 1e-12 {
                a.tip
            } else {
                [(a.h * b.d[1] - b.h * a.d[1]) / det, (a.d[0] * b.h - b.d[0] * a.h) / det]
            }
        })
        .collect();
    Ok(plot::plane_with_legend(
        &format!("10-link tips, |τ| ≤ {limit} m g l: SOCP bound, holdable samples, acquired path"),
        &[],
        path,
        &[("base".into(), [0.0, 0.0])],
        Some(&polygon),
        samples,
        plot::PlaneLegend {
            polygon: "SOCP bound on holdable tips",
            points: "holdable tips (random samples)",
            path: "acquired behaviour's tip path",
        },
    )?)
}
