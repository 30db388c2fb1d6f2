//! The Clarabel cross-check of the handstand statics (`spec/reachable.md`).
//!
//! The laws: the per-link equilibrium LP and the closed-form suffix sums are two
//! formulations of the same statics, so they must give the same torque and the same verdict
//! under a limit (a sign or lever-arm slip in either shows as a value disagreement); the SOCP
//! is a relaxation, so every pose the closed form accepts has its tip inside the bound (a
//! missing cone or a wrong weight shows as a tip outside); the BFS is exact, so its optimal
//! path must consist of moves `check_move` realises and no shorter path may exist.
//!
//! Heavy exhaustive checks are `#[ignore]`d; run them in release:
//! `cargo test --release --test reachable -- --ignored --nocapture`.

use std::sync::OnceLock;
use std::time::Instant;

use proptest::prelude::*;
use qdsega_robots::crosscheck::lp::{
    cross_check_configs, cross_check_move, cross_check_pose, holdable, min_max_torque, verdict_band, CrossCheck,
    HoldVerdict, LpOutcome, T_REL_TOL,
};
use qdsega_robots::crosscheck::socp::{inside, tip_bound, BoundPoint};
use qdsega_robots::handstand::arm::{Arm, ArmParams, MoveCheck, LIMIT_REL_TOL};
use qdsega_robots::handstand::graph::{
    config_count, config_of, explore, explore_with, first_k_limit, index_of, reduced_k, reduced_limit,
    smallest_solvable_k, solvable_threshold, ExploreOptions, MoveTable, ReachableSet,
};

/// Strategies and domain ranges for every property in this file.
mod arm_strategies;
use arm_strategies as strategies;

fn arm(n: usize) -> Arm {
    Arm::new(&ArmParams::with_links(n))
}

fn horizontal_torque(n: usize) -> f64 {
    0.5 * (n * n) as f64
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    // LP.P1: the LP's t equals the closed-form max |tau_i| to 1e-6 relative, with an
    // absolute floor of 1e-6 mgl; its torques equal the closed-form torques likewise.
    #[test]
    fn lp_torque_equals_closed_form((n, q) in strategies::arm_and_pose()) {
        let a = arm(n);
        let closed = a.static_torques(&q);
        let want = a.max_abs_torque(&q);
        match min_max_torque(&a, &q) {
            LpOutcome::Solved { t, torques } => {
                prop_assert!((t - want).abs() <= T_REL_TOL * want.max(a.mgl()),
                    "LP t {t} vs closed form {want}");
                for (x, y) in torques.iter().zip(&closed) {
                    prop_assert!((x - y).abs() <= T_REL_TOL * want.max(a.mgl()));
                }
            }
            other => prop_assert!(false, "LP not solved: {other:?}"),
        }
    }

    // LP.P2: under any limit the LP's verdict equals the closed form's, except inside the
    // documented band, where it says Marginal (and the closed form is within the band too).
    #[test]
    fn lp_verdict_equals_closed_form(
        (n, q) in strategies::arm_and_pose(), frac in strategies::limit_fraction()
    ) {
        let a = arm(n);
        let limit = frac * horizontal_torque(n);
        let closed = a.holds(&q, limit);
        match holdable(&a, &q, limit) {
            HoldVerdict::Holdable => prop_assert!(closed),
            HoldVerdict::NotHoldable => prop_assert!(!closed),
            HoldVerdict::Marginal { .. } => {
                let t = a.max_abs_torque(&q);
                prop_assert!((t - limit).abs() <= 2.0 * verdict_band(&a, limit));
            }
            HoldVerdict::Unresolved(s) => prop_assert!(false, "unresolved: {s}"),
        }
    }

    // LP.P2 (limit at the pose's own torque): the hardest case for the band. A limit equal
    // to the closed-form torque is Marginal, never a disagreement.
    #[test]
    fn lp_verdict_at_the_boundary_is_marginal((n, q) in strategies::arm_and_pose()) {
        let a = arm(n);
        let limit = a.max_abs_torque(&q);
        let mut tally = CrossCheck::default();
        cross_check_pose(&a, &q, limit, &mut tally);
        prop_assert!(tally.is_clean(), "{tally:?}");
        prop_assert_eq!(tally.marginal.len(), 1);
        prop_assert!(tally.marginal[0].closed_form_holds);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    // LP.P4: every sample of a 10-link move (hanging -> random target, up to 181 samples)
    // agrees between LP and closed form under the k = 3 limit.
    #[test]
    fn lp_cross_check_of_ten_link_moves(to in strategies::config(10)) {
        let a = arm(10);
        let limit = first_k_limit(&a, 3);
        let mut tally = CrossCheck::default();
        cross_check_move(&a, &a.hanging(), &to, limit, 1.0, &mut tally);
        prop_assert_eq!(tally.poses as usize, a.move_sample_count(&a.hanging(), &to, 1.0));
        prop_assert!(tally.is_clean(), "{:?}", tally.disagreements);
    }
}

/// The SOCP bound (180 directions) of the 10-link arm under the k = 3 limit, computed once.
fn ten_link_bound() -> &'static [BoundPoint] {
    static BOUND: OnceLock<Vec<BoundPoint>> = OnceLock::new();
    BOUND.get_or_init(|| {
        let a = arm(10);
        tip_bound(&a, first_k_limit(&a, 3), 180).unwrap_or_default()
    })
}

/// Tolerance of the inside test: Clarabel's 1e-8 tolerances on an h of order n l = 10.
const INSIDE_TOL: f64 = 1e-6;

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    // SOCP.P1 (random): every 10-link pose the closed form accepts under the k = 3 limit,
    // on the grid or off it, has its tip inside the SOCP bound.
    #[test]
    fn accepted_poses_lie_inside_the_bound(
        c in strategies::config(10), q in strategies::pose(10)
    ) {
        let a = arm(10);
        let limit = first_k_limit(&a, 3);
        let bound = ten_link_bound();
        prop_assert_eq!(bound.len(), 180);
        for pose in [a.angles(&c), q] {
            if a.holds(&pose, limit) {
                prop_assert!(inside(bound, a.tip(&pose), INSIDE_TOL), "tip {:?}", a.tip(&pose));
            }
        }
    }
}

// SOCP.P1 (enumerated): every 3-link configuration the closed form accepts under the
// reduced limit (2.5 mgl), and every 2-link one under 1.5 and 1.6, lies inside its bound.
#[test]
fn accepted_configurations_lie_inside_the_bound() {
    for (n, limit) in [(3, reduced_limit(&arm(3))), (2, 1.5), (2, 1.6)] {
        let a = arm(n);
        let bound = tip_bound(&a, limit, 180).unwrap_or_default();
        assert_eq!(bound.len(), 180);
        let mut accepted = 0;
        for i in 0..config_count(&a).unwrap_or(0) {
            let q = a.angles(&config_of(&a, i));
            if a.holds(&q, limit) {
                accepted += 1;
                assert!(inside(&bound, a.tip(&q), INSIDE_TOL), "n={n} config {i}");
            }
        }
        assert!(accepted > 0);
    }
}

// SOCP.P2: the bound is non-trivial and monotone: the straight horizontal tip (10, 0) is
// outside at the k = 3 limit (it needs 50 mgl); the handstand and hanging tips are on it;
// h grows with the limit; at limit >= n^2/2 every pose is holdable and the bound is the
// disc of radius n l.
#[test]
fn bound_is_monotone_and_exact_at_full_torque() {
    let a = arm(10);
    let b = ten_link_bound();
    assert!(!inside(b, [10.0, 0.0], INSIDE_TOL));
    assert!(inside(b, [0.0, 10.0], INSIDE_TOL));
    assert!(inside(b, [0.0, -10.0], INSIDE_TOL));
    let lo = tip_bound(&a, 10.0, 36).unwrap_or_default();
    let hi = tip_bound(&a, 40.0, 36).unwrap_or_default();
    let full = tip_bound(&a, 50.0, 36).unwrap_or_default();
    assert_eq!((lo.len(), hi.len(), full.len()), (36, 36, 36));
    for ((l, h), f) in lo.iter().zip(&hi).zip(&full) {
        assert!(l.h <= h.h + 1e-6 && h.h <= f.h + 1e-6);
        assert!((f.h - 10.0).abs() < 1e-6, "full-torque bound {}", f.h);
    }
}

/// Naive BFS over all pairs with `check_move` only (the reference for BFS.P2).
fn naive_distances(a: &Arm, limit: f64) -> Vec<Option<u32>> {
    let c = config_count(a).unwrap_or(0);
    let configs: Vec<Vec<u8>> = (0..c).map(|i| config_of(a, i)).collect();
    let mut dist = vec![None; c];
    let start = index_of(a, &a.hanging()).unwrap_or(0);
    if !a.holds(&a.angles(&a.hanging()), limit) {
        return dist;
    }
    dist[start] = Some(0);
    let mut frontier = vec![start];
    let mut d = 0;
    while !frontier.is_empty() {
        d += 1;
        let mut next = Vec::new();
        for &f in &frontier {
            for t in 0..c {
                if dist[t].is_none() && a.check_move(&configs[f], &configs[t], limit, 1.0) == MoveCheck::Realised {
                    dist[t] = Some(d);
                    next.push(t);
                }
            }
        }
        frontier = next;
    }
    dist
}

// BFS.P1: the fast move table equals check_move, move by move (random 3-link pairs under
// the reduced limit, and 2-link pairs under several limits), and the 2-link edge count equals
// the brute-force count of realised moves.
#[test]
fn fast_move_test_equals_check_move() {
    let a3 = arm(3);
    let limit = reduced_limit(&a3);
    let table = MoveTable::new(&a3, limit, 1.0).ok();
    let table = table.as_ref();
    let mut rng = qdsega::rng::stream(11, 0);
    use rand::Rng as _;
    for _ in 0..4000 {
        let from: Vec<u8> = (0..3).map(|_| rng.random_range(0..19)).collect();
        let to: Vec<u8> = (0..3).map(|_| rng.random_range(0..19)).collect();
        let want = a3.check_move(&from, &to, limit, 1.0).is_realised();
        assert_eq!(table.map(|t| t.realised(&from, &to)), Some(want), "{from:?} -> {to:?}");
    }
    let a2 = arm(2);
    for limit in [1.5, 1.6, 2.0] {
        let set = explore(&a2, limit, 1.0).ok();
        let mut brute = 0u64;
        for i in 0..361 {
            for j in 0..361 {
                if i != j
                    && a2
                        .check_move(&config_of(&a2, i), &config_of(&a2, j), limit, 1.0)
                        .is_realised()
                {
                    brute += 1;
                }
            }
        }
        assert_eq!(set.and_then(|s| s.edges), Some(brute), "limit {limit}");
    }
}

// BFS.P2: BFS distances equal a naive all-pairs BFS with check_move (2 links, several
// limits), and the optimal path is hanging -> handstand in `optimum` realised moves.
#[test]
fn bfs_is_exact_and_its_path_is_realised() {
    let a = arm(2);
    for limit in [1.5, 1.6, 2.0] {
        let set = explore(&a, limit, 1.0).ok();
        let set = set.as_ref();
        assert_eq!(set.map(|s| s.distance.clone()), Some(naive_distances(&a, limit)));
        check_path(&a, set, limit);
    }
    // 3 links under the reduced limit, path only (the naive BFS is slow in debug).
    let a3 = arm(3);
    let limit = reduced_limit(&a3);
    let set = explore_with(&a3, limit, 1.0, ExploreOptions::default()).ok();
    check_path(&a3, set.as_ref(), limit);
}

fn check_path(a: &Arm, set: Option<&ReachableSet>, limit: f64) {
    let Some(set) = set else { panic!("explore failed") };
    match set.optimum {
        Some(opt) => {
            let p = &set.optimal_path;
            assert_eq!(p.len(), opt + 1);
            assert_eq!(p.first(), Some(&a.hanging()));
            assert_eq!(p.last(), Some(&a.handstand()));
            for w in p.windows(2) {
                assert_eq!(a.check_move(&w[0], &w[1], limit, 1.0), MoveCheck::Realised);
            }
        }
        None => assert!(set.optimal_path.is_empty()),
    }
}

// BFS.P3: results do not depend on the number of threads (1 vs 3).
#[test]
fn results_independent_of_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().ok();
        pool.map(|p| {
            p.install(|| {
                let a2 = arm(2);
                let a3 = arm(3);
                (
                    explore(&a2, 1.6, 1.0).ok(),
                    explore_with(&a3, reduced_limit(&a3), 1.0, ExploreOptions::default()).ok(),
                    cross_check_configs(&a2, 1.5).ok(),
                )
            })
        })
    };
    let one = run(1);
    assert!(one.is_some());
    assert_eq!(one, run(3));
}

// BFS.P4: the reduced-arm torque rule. k = round(3n/10) = 1 on 2-4 links. On 2 links no
// k < n is solvable (k = 1, 1.5 mgl: impossible; k = 2: the straight swing, 1 move); on 3
// links k = 1 (2.5 mgl) is the smallest solvable k, the straight swing is blocked and the
// optimum is 2 moves; k = 0 leaves only the hanging pose reachable.
#[test]
fn reduced_arm_torque_rule() {
    assert_eq!([2, 3, 4, 5, 10].map(reduced_k), [1, 1, 1, 2, 3], "round(3n/10)");
    let a2 = arm(2);
    assert_eq!(smallest_solvable_k(&a2, 1.0).ok(), Some(None));
    let trivial = explore(&a2, first_k_limit(&a2, 2), 1.0).ok();
    assert_eq!(trivial.and_then(|s| s.optimum), Some(1));
    let a3 = arm(3);
    let limit = reduced_limit(&a3);
    assert!((limit - 2.5).abs() < 1e-12);
    assert!(!a3.check_move(&a3.hanging(), &a3.handstand(), limit, 1.0).is_realised());
    let found = smallest_solvable_k(&a3, 1.0).ok().flatten();
    assert_eq!(found.map(|(k, _, opt)| (k, opt)), Some((1, 2)));
    let none = explore(&a3, first_k_limit(&a3, 0), 1.0).ok();
    assert_eq!(none.map(|s| (s.reachable, s.optimum)), Some((1, None)));
}

// LP.P5: the LP cross-check of every 2-link configuration (361 poses) under 1.5 mgl is
// clean; the exact ties with the limit are reported as marginal, not silently agreed.
#[test]
fn exhaustive_two_link_cross_check() {
    let a = arm(2);
    let tally = cross_check_configs(&a, 1.5).unwrap_or_default();
    assert_eq!(tally.poses, 361);
    assert!(tally.is_clean(), "{:?}", tally.disagreements);
    assert!(!tally.marginal.is_empty(), "the reference pose (0, -90) ties the limit");
    for m in &tally.marginal {
        assert!(m.closed_form_holds && (m.closed_form - 1.5).abs() < 1e-9);
    }
}

// LP.P5 (release): the 3-link exhaustive cross-check, 6859 LPs under 2.5 mgl.
#[test]
#[ignore = "release only: cargo test --release --test reachable -- --ignored"]
fn exhaustive_three_link_cross_check() {
    let a = arm(3);
    let t = Instant::now();
    let tally = cross_check_configs(&a, reduced_limit(&a)).unwrap_or_default();
    println!(
        "3-link cross-check: {} poses, {} marginal, {} unresolved, max rel error {:e}, {:?}",
        tally.poses,
        tally.marginal.len(),
        tally.unresolved,
        tally.max_rel_error,
        t.elapsed()
    );
    assert_eq!(tally.poses, 6859);
    assert!(tally.is_clean(), "{:?}", tally.disagreements);
}

// BFS.P5 (release): pinned exhaustive 3-link numbers (measured; re-mint only when the
// model, the sampling rule or the tolerance changes, with a line in REPORT.md).
#[test]
#[ignore = "release only: cargo test --release --test reachable -- --ignored"]
fn exhaustive_three_link_graph() {
    let a = arm(3);
    // (k, holdable, reachable, optimum, edges)
    let want = [
        (1, 3390, 3390, Some(2), 4_880_398),
        (2, 6240, 6240, Some(2), 23_900_538),
        (3, 6859, 6859, Some(1), 47_039_022),
    ];
    for (k, holdable, reachable, optimum, edges) in want {
        let t = Instant::now();
        let s = explore(&a, first_k_limit(&a, k), 1.0).ok();
        let got = s.as_ref().map(|s| (s.holdable_count, s.reachable, s.optimum, s.edges));
        println!("3 links, k = {k}: {got:?} in {:?}", t.elapsed());
        assert_eq!(got, Some((holdable, reachable, optimum, Some(edges))));
        check_path(&a, s.as_ref(), first_k_limit(&a, k));
    }
}

// BFS.P6 (release, ~1 min): 4 links under the reduced limit (k = 1, 3.5 mgl): 50 330
// holdable configurations, all reachable, optimum 2 moves.
#[test]
#[ignore = "release only, about a minute: cargo test --release --test reachable -- --ignored"]
fn four_link_bfs() {
    let a = arm(4);
    let limit = reduced_limit(&a);
    let t = Instant::now();
    let s = explore_with(&a, limit, 1.0, ExploreOptions::default()).ok();
    println!(
        "4 links: {:?} in {:?}",
        s.as_ref()
            .map(|s| (s.holdable_count, s.reachable, s.optimum, &s.layers)),
        t.elapsed()
    );
    assert_eq!(
        s.as_ref().map(|s| (s.holdable_count, s.reachable, s.optimum)),
        Some((50_330, 50_330, Some(2)))
    );
    check_path(&a, s.as_ref(), limit);
}

// BFS.P7 (release): the smallest solvable limit on 2 and 3 links is the tangency value
// sqrt(c_1^2 + c_2^2) of the critical move: 2 links sqrt(1.5^2 + 0.5^2) = sqrt(2.5) up to
// 1-degree sampling; 3 links 2.5 = sqrt(2^2 + 1.5^2) (the k = 1 limit itself).
#[test]
#[ignore = "release only: cargo test --release --test reachable -- --ignored"]
fn solvable_thresholds() {
    let (lo2, hi2) = solvable_threshold(&arm(2), 1.0, 1e-7).unwrap_or((0.0, 0.0));
    assert!(lo2 < 2.5f64.sqrt() && (hi2 - 2.5f64.sqrt()).abs() < 1e-4, "{lo2} {hi2}");
    let (lo3, hi3) = solvable_threshold(&arm(3), 1.0, 1e-7).unwrap_or((0.0, 0.0));
    assert!(hi3 <= 2.5 * (1.0 + LIMIT_REL_TOL) && 2.5 - lo3 < 1e-5, "{lo3} {hi3}");
}
