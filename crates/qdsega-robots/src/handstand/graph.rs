//! Reachable configurations of reduced arms: exhaustive holdability, the graph of
//! realisable stepping-motor moves and the exact fewest moves to the handstand (MODEL.md §4).
//!
//! # Graph
//!
//! Nodes are all $L^n$ configurations ($L$ levels, $n$ links; $19^3 = 6859$ for 3 links).
//! There is an edge $c \to c^\prime$ ($c \ne c^\prime$) iff
//! [`Arm::check_move`]`(c, c', limit, h)` is `Realised` — as in the 10-link task, an action
//! is any target configuration, reached by one stepping-motor move. Breadth-first search from
//! the hanging pose gives the fewest moves to every configuration, hence the exact optimum
//! $d^\star$ = moves from hanging to handstand, or proves the handstand unreachable.
//!
//! # Fast, exact move test
//!
//! Every integer level step of a move ends on a grid configuration, and the samples between
//! two grid configurations depend only on the first one and on which joints move in which
//! direction ([`Arm::check_step`]). So a move is realised iff every grid configuration along
//! it is holdable (a table, [`ReachableSet::holdable`]) and every level step passes
//! [`Arm::check_step`] (cached per (grid configuration, direction vector) on 2–4 links).
//! These are exactly the samples of [`Arm::check_move`], computed by the same formulas, so the
//! two agree bit for bit (test `fast_move_test_equals_check_move`).
//!
//! # Torque rule for reduced arms
//!
//! The 10-link limit is the joint-1 torque of the reference pose "first $k$ links
//! horizontal, the rest hanging", $\tau(k) = m g l\thinspace k\thinspace(n - k/2)$, with $k = 3$ chosen so that
//! the straight swing-up (one move, peak $\tfrac12 n^2\thinspace mgl$ at the horizontal) is impossible
//! while the task stays solvable. Reduced arms keep the reference family and the fraction of
//! links: $k = \operatorname{round}(3n/10)$ ([`reduced_k`]), i.e. $k = 1$ for 2–4 links, and
//! [`reduced_limit`] $= \tau(k)$: 1.5, 2.5, 3.5 $mgl$ on 2, 3, 4 links. For 3 and 4 links this
//! is also the $k$ the 10-link criterion picks (the smallest $k < n$ that keeps the task
//! solvable, [`smallest_solvable_k`]; optimum 2 moves on both). On 2 links no integer $k$ meets
//! the criterion: $k = 1$ is impossible, $k = 2$ trivial; the task is solvable and non-trivial
//! only for limits in $[\sqrt{2.5}, 2)\thinspace mgl$ ([`solvable_threshold`]). Scaling the limit as
//! the 10-link ratio $25.5/50$ of $\tfrac12 n^2$ instead would make the 3-link task impossible
//! ($2.295 < 2.5$), so that rule is rejected. Measured sweeps are in `spec/reachable.md`.
//!
//! # Determinism
//!
//! Work is split by configuration index in fixed-size chunks, never by thread count;
//! per-target parents are the first frontier configuration (in index order) with a realised
//! move, so results do not depend on the number of threads (test
//! `results_independent_of_thread_count`).

use std::sync::atomic::{AtomicU8, Ordering};

use rayon::prelude::*;

use super::arm::{Arm, ReferencePose};
use super::work::{self, Work};

/// Largest configuration space [`explore`] accepts ($2^{24}$ configurations).
pub const MAX_CONFIGS: usize = 1 << 24;

/// Most links [`explore`] handles ($2^{24}$ configurations allow at most 24 with 2 levels).
pub const MAX_GRAPH_LINKS: usize = 24;

/// Largest step cache (entries, one byte each) before [`explore`] checks steps uncached.
pub const MAX_STEP_CACHE: usize = 1 << 26;

/// Chunk size of the parallel loops (fixed, so results never depend on thread count).
pub(crate) const CHUNK: usize = 256;

/// Why a configuration space cannot be enumerated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// More than [`MAX_CONFIGS`] configurations.
    #[error("{levels}^{n_links} configurations exceed the limit of {max}")]
    TooManyConfigs {
        /// Links.
        n_links: usize,
        /// Levels per joint.
        levels: usize,
        /// [`MAX_CONFIGS`].
        max: usize,
    },
    /// The arm has no links or fewer than 2 levels.
    #[error("the arm must have at least one link and two levels")]
    Degenerate,
}

/// Number of configurations $L^n$, if enumerable.
pub fn config_count(arm: &Arm) -> Result<usize, GraphError> {
    let (n, levels) = (arm.n_links(), arm.levels());
    if n == 0 || levels < 2 {
        return Err(GraphError::Degenerate);
    }
    let too_many = GraphError::TooManyConfigs {
        n_links: n,
        levels,
        max: MAX_CONFIGS,
    };
    let mut count: usize = 1;
    for _ in 0..n {
        count = count.checked_mul(levels).ok_or(too_many.clone())?;
        if count > MAX_CONFIGS {
            return Err(too_many);
        }
    }
    Ok(count)
}

/// Index of `config` (joint 1 most significant: index order is lexicographic), if valid.
pub fn index_of(arm: &Arm, config: &[u8]) -> Option<usize> {
    if !arm.is_valid_config(config) {
        return None;
    }
    Some(
        config
            .iter()
            .fold(0usize, |acc, &l| acc * arm.levels() + usize::from(l)),
    )
}

/// The configuration with index `index` (inverse of [`index_of`] below $L^n$).
pub fn config_of(arm: &Arm, index: usize) -> Vec<u8> {
    let mut c = vec![0u8; arm.n_links()];
    decode(arm.levels(), index, &mut c);
    c
}

/// Writes the configuration with index `index` into `out` (one level per slot).
fn decode(levels: usize, mut index: usize, out: &mut [u8]) {
    let levels = levels.max(1);
    for slot in out.iter_mut().rev() {
        // levels <= 256, so the remainder fits in u8.
        *slot = u8::try_from(index % levels).unwrap_or(u8::MAX);
        index /= levels;
    }
}

/// What [`explore_with`] computes beyond the BFS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExploreOptions {
    /// Count every realisable move of the whole graph ([`ReachableSet::edges`]); about
    /// $H^2$ move tests for $H$ holdable configurations.
    pub count_edges: bool,
    /// Stop the BFS after the layer that reaches the handstand (then
    /// [`ReachableSet::reachable`] and `distance` cover only the layers searched).
    pub stop_at_goal: bool,
}

/// Everything [`explore`] finds about one arm under one limit.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReachableSet {
    /// Links $n$.
    pub n_links: usize,
    /// The torque limit.
    pub limit: f64,
    /// Sampling resolution of moves, degrees.
    pub max_step_deg: f64,
    /// $L^n$.
    pub configs: usize,
    /// By configuration index: can the pose be held ([`Arm::holds`])?
    pub holdable: Vec<bool>,
    /// Number of holdable configurations.
    pub holdable_count: usize,
    /// By configuration index: fewest moves from hanging, if reachable.
    pub distance: Vec<Option<u32>>,
    /// Configurations reachable from hanging (hanging included, if holdable).
    pub reachable: usize,
    /// Fewest moves from hanging to handstand; `None` proves it unreachable (unless
    /// `stop_at_goal` cut the search, which only happens after the goal was found).
    pub optimum: Option<usize>,
    /// One optimal sequence of configurations, hanging first, handstand last (empty if none).
    pub optimal_path: Vec<Vec<u8>>,
    /// Realisable moves $c \to c^\prime$, $c \ne c^\prime$, in the whole graph (if counted).
    pub edges: Option<u64>,
    /// Move tests the BFS made.
    pub moves_checked: u64,
    /// BFS layer sizes: `layers[d]` configurations at distance `d`.
    pub layers: Vec<usize>,
}

/// The exact move test of the module docs, with tables: the holdable table of every
/// configuration and a lazily filled per-(grid configuration, direction) step cache.
///
/// Thread-safe (`Sync`): the cache holds pure function values, so filling it in any order
/// gives the same answers.
pub struct MoveTable<'a> {
    arm: &'a Arm,
    limit: f64,
    max_step_deg: f64,
    n: usize,
    /// `pow[i]` = $L^{n-1-i}$: index weight of joint `i`.
    pow: Vec<usize>,
    /// $3^n$.
    dirs: usize,
    holdable: Vec<bool>,
    /// 0 unknown, 1 passes, 2 blocked; index `grid * 3^n + dir_code`.
    steps: Option<Vec<AtomicU8>>,
}

impl<'a> MoveTable<'a> {
    /// Builds the holdable table (parallel) for `arm` under `limit`.
    pub fn new(arm: &'a Arm, limit: f64, max_step_deg: f64) -> Result<Self, GraphError> {
        let configs = config_count(arm)?;
        if arm.n_links() > MAX_GRAPH_LINKS {
            return Err(GraphError::TooManyConfigs {
                n_links: arm.n_links(),
                levels: arm.levels(),
                max: MAX_CONFIGS,
            });
        }
        Ok(Self::build(arm, limit, max_step_deg, configs))
    }

    fn build(arm: &'a Arm, limit: f64, max_step_deg: f64, configs: usize) -> Self {
        let n = arm.n_links();
        let levels = arm.levels();
        let mut pow = vec![1usize; n];
        for i in (0..n.saturating_sub(1)).rev() {
            pow[i] = pow[i + 1] * levels;
        }
        let holdable: Vec<bool> = (0..configs.div_ceil(CHUNK))
            .into_par_iter()
            .flat_map_iter(|c| {
                let lo = c * CHUNK;
                let hi = (lo + CHUNK).min(configs);
                (lo..hi).map(|i| arm.holds(&arm.angles(&config_of(arm, i)), limit))
            })
            .collect();
        let dirs = 3usize.checked_pow(u32::try_from(n).unwrap_or(u32::MAX));
        let steps = dirs
            .and_then(|d| d.checked_mul(configs))
            .filter(|&size| size <= MAX_STEP_CACHE)
            .map(|size| (0..size).map(|_| AtomicU8::new(0)).collect());
        Self {
            arm,
            limit,
            max_step_deg,
            n,
            pow,
            dirs: dirs.unwrap_or(0),
            holdable,
            steps,
        }
    }

    fn step_ok(&self, grid_index: usize, grid: &[u8], dir: &[i8]) -> bool {
        let compute = || self.arm.check_step(grid, dir, self.limit, self.max_step_deg).is_none();
        let Some(cache) = &self.steps else {
            return compute();
        };
        let code = dir
            .iter()
            .fold(0usize, |acc, &d| acc * 3 + usize::from((d + 1).unsigned_abs()));
        let slot = &cache[grid_index * self.dirs + code];
        match slot.load(Ordering::Relaxed) {
            1 => true,
            2 => false,
            _ => {
                let ok = compute();
                slot.store(if ok { 1 } else { 2 }, Ordering::Relaxed);
                ok
            }
        }
    }

    /// Exactly `check_move(from, to, limit, h) == Realised` (module docs), for valid
    /// configurations of $n \le$ [`MAX_GRAPH_LINKS`] links; no allocation.
    pub fn realised(&self, from: &[u8], to: &[u8]) -> bool {
        let n = self.n;
        if n > MAX_GRAPH_LINKS || from.len() != n || to.len() != n {
            return false;
        }
        let Some(mut idx) = self.index(from) else {
            return false;
        };
        if !self.holdable[idx] {
            return false;
        }
        let mut grid = [0u8; MAX_GRAPH_LINKS];
        let mut sign = [0i8; MAX_GRAPH_LINKS];
        let mut dist = [0u8; MAX_GRAPH_LINKS];
        let mut dir = [0i8; MAX_GRAPH_LINKS];
        let mut k_max = 0u8;
        for i in 0..n {
            grid[i] = from[i];
            dist[i] = from[i].abs_diff(to[i]);
            sign[i] = match to[i].cmp(&from[i]) {
                std::cmp::Ordering::Greater => 1,
                std::cmp::Ordering::Less => -1,
                std::cmp::Ordering::Equal => 0,
            };
            k_max = k_max.max(dist[i]);
        }
        for k in 0..k_max {
            let start = idx;
            for i in 0..n {
                dir[i] = if k < dist[i] { sign[i] } else { 0 };
                match dir[i] {
                    1 => idx += self.pow[i],
                    -1 => idx -= self.pow[i],
                    _ => {}
                }
            }
            if !self.holdable[idx] || !self.step_ok(start, &grid[..n], &dir[..n]) {
                return false;
            }
            for i in 0..n {
                grid[i] = grid[i].wrapping_add_signed(dir[i]);
            }
        }
        true
    }

    fn index(&self, config: &[u8]) -> Option<usize> {
        index_of(self.arm, config)
    }

    /// By configuration index: is the pose holdable?
    pub fn holdable(&self) -> &[bool] {
        &self.holdable
    }
}

/// [`explore_with`] with the full edge count on and the BFS run to completion.
pub fn explore(arm: &Arm, limit: f64, max_step_deg: f64) -> Result<ReachableSet, GraphError> {
    explore_with(
        arm,
        limit,
        max_step_deg,
        ExploreOptions {
            count_edges: true,
            stop_at_goal: false,
        },
    )
}

/// Enumerates every configuration, BFS from hanging (module docs).
pub fn explore_with(
    arm: &Arm,
    limit: f64,
    max_step_deg: f64,
    options: ExploreOptions,
) -> Result<ReachableSet, GraphError> {
    let oracle = MoveTable::new(arm, limit, max_step_deg)?;
    let configs = oracle.holdable.len();
    let holdable_count = oracle.holdable.iter().filter(|&&h| h).count();
    let start = index_of(arm, &arm.hanging()).ok_or(GraphError::Degenerate)?;
    let goal = index_of(arm, &arm.handstand()).ok_or(GraphError::Degenerate)?;

    let mut distance: Vec<Option<u32>> = vec![None; configs];
    let mut parent: Vec<usize> = vec![usize::MAX; configs];
    let mut layers = Vec::new();
    let mut moves_checked = 0u64;
    if oracle.holdable[start] {
        distance[start] = Some(0);
        layers.push(1);
        let mut frontier = vec![start];
        let mut unvisited: Vec<usize> = (0..configs).filter(|&i| i != start && oracle.holdable[i]).collect();
        let mut depth = 0u32;
        while !frontier.is_empty() && !unvisited.is_empty() {
            if options.stop_at_goal && distance[goal].is_some() {
                break;
            }
            depth += 1;
            let frontier_configs: Vec<Vec<u8>> = frontier.iter().map(|&f| config_of(arm, f)).collect();
            let found: Vec<(Option<usize>, u64)> = unvisited
                .par_chunks(CHUNK)
                .flat_map_iter(|chunk| {
                    chunk.iter().map(|&t| {
                        let mut buf = [0u8; MAX_GRAPH_LINKS];
                        let target = &mut buf[..arm.n_links()];
                        decode(arm.levels(), t, target);
                        let mut checked = 0u64;
                        for (f, fc) in frontier.iter().zip(&frontier_configs) {
                            checked += 1;
                            if oracle.realised(fc, target) {
                                return (Some(*f), checked);
                            }
                        }
                        (None, checked)
                    })
                })
                .collect();
            let mut next = Vec::new();
            let mut still = Vec::with_capacity(unvisited.len());
            for (&t, (p, checked)) in unvisited.iter().zip(found) {
                moves_checked += checked;
                match p {
                    Some(p) => {
                        distance[t] = Some(depth);
                        parent[t] = p;
                        next.push(t);
                    }
                    None => still.push(t),
                }
            }
            if !next.is_empty() {
                layers.push(next.len());
            }
            frontier = next;
            unvisited = still;
        }
    }
    let reachable = distance.iter().filter(|d| d.is_some()).count();
    let optimum = distance[goal].map(|d| d as usize);
    let mut optimal_path = Vec::new();
    if optimum.is_some() {
        let mut at = goal;
        optimal_path.push(config_of(arm, at));
        while at != start {
            at = parent[at];
            optimal_path.push(config_of(arm, at));
        }
        optimal_path.reverse();
    }
    let edges = options.count_edges.then(|| count_edges(arm, &oracle));
    let tested = if options.count_edges {
        holdable_count * holdable_count.saturating_sub(1)
    } else {
        0
    };
    work::add(Work::BfsMoves, moves_checked + tested as u64);
    Ok(ReachableSet {
        n_links: arm.n_links(),
        limit,
        max_step_deg,
        configs,
        holdable: oracle.holdable,
        holdable_count,
        distance,
        reachable,
        optimum,
        optimal_path,
        edges,
        moves_checked,
        layers,
    })
}

/// The realisable moves between distinct holdable configurations of `oracle`'s arm.
fn count_edges(arm: &Arm, oracle: &MoveTable) -> u64 {
    let sources: Vec<usize> = (0..oracle.holdable.len()).filter(|&i| oracle.holdable[i]).collect();
    sources
        .par_chunks(CHUNK.min(16))
        .map(|chunk| {
            chunk
                .iter()
                .map(|&s| {
                    let from = config_of(arm, s);
                    let mut buf = [0u8; MAX_GRAPH_LINKS];
                    let target = &mut buf[..arm.n_links()];
                    sources
                        .iter()
                        .filter(|&&t| {
                            decode(arm.levels(), t, target);
                            t != s && oracle.realised(&from, target)
                        })
                        .count() as u64
                })
                .sum::<u64>()
        })
        .sum()
}

/// Limit of the reference "first `k` links horizontal, rest hanging" on this arm.
pub fn first_k_limit(arm: &Arm, k: usize) -> f64 {
    arm.torque_limit(&ReferencePose::FirstKHorizontal { k })
}

/// The BFS from hanging, stopped at the layer that reaches the handstand (no edge count):
/// enough for the optimum.
fn optimum_search(arm: &Arm, limit: f64, max_step_deg: f64) -> Result<ReachableSet, GraphError> {
    explore_with(
        arm,
        limit,
        max_step_deg,
        ExploreOptions {
            count_edges: false,
            stop_at_goal: true,
        },
    )
}

/// For each $k = 0..n$: the limit of the first-$k$ reference and the BFS optimum under it.
pub fn sweep_k(arm: &Arm, max_step_deg: f64) -> Result<Vec<(usize, f64, Option<usize>)>, GraphError> {
    (0..=arm.n_links())
        .map(|k| {
            let limit = first_k_limit(arm, k);
            let set = optimum_search(arm, limit, max_step_deg)?;
            Ok((k, limit, set.optimum))
        })
        .collect()
}

/// The 10-link criterion on a reduced arm: the smallest $k < n$ whose first-$k$ limit makes
/// the handstand reachable (the straight swing-up is then impossible, since its peak
/// $\tfrac12 n^2\thinspace mgl$ exceeds $\tau(k)$ for $k < n$), with that limit and the BFS optimum;
/// `None` if no $k < n$ does (2 links).
pub fn smallest_solvable_k(arm: &Arm, max_step_deg: f64) -> Result<Option<(usize, f64, usize)>, GraphError> {
    for k in 0..arm.n_links() {
        let limit = first_k_limit(arm, k);
        let set = optimum_search(arm, limit, max_step_deg)?;
        if let Some(opt) = set.optimum {
            return Ok(Some((k, limit, opt)));
        }
    }
    Ok(None)
}

/// The number of horizontal links of the reduced-arm reference: $k = \operatorname{round}(3n/10)$
/// (the paper's 3 of 10 links, rounded half up), at least 1 and at most $n$.
pub fn reduced_k(n_links: usize) -> usize {
    ((3 * n_links + 5) / 10).clamp(1, n_links.max(1))
}

/// The reduced-arm torque limit: the first-$k$ reference with $k$ = [`reduced_k`]
/// (module docs; 2.5 $mgl$ on 3 links, 3.5 on 4, 1.5 on 2 — where it leaves the task
/// unsolvable).
pub fn reduced_limit(arm: &Arm) -> f64 {
    first_k_limit(arm, reduced_k(arm.n_links()))
}

/// Bisects for the smallest limit under which the handstand is reachable, to relative width
/// `rel_tol` of `hi`: returns `(lo, hi)` with the task unsolvable at `lo`, solvable at `hi`.
/// Starts from `(0, n^2/2 mgl)` (the straight swing-up's peak, always solvable in one move).
pub fn solvable_threshold(arm: &Arm, max_step_deg: f64, rel_tol: f64) -> Result<(f64, f64), GraphError> {
    let n = arm.n_links() as f64;
    let mut lo = 0.0;
    let mut hi = first_k_limit(arm, arm.n_links()).max(0.5 * n * n * arm.mgl());
    let tol = if rel_tol.is_finite() && rel_tol > 0.0 {
        rel_tol
    } else {
        1e-6
    };
    let solvable =
        |limit: f64| -> Result<bool, GraphError> { Ok(optimum_search(arm, limit, max_step_deg)?.optimum.is_some()) };
    while hi - lo > tol * hi {
        let mid = 0.5 * (lo + hi);
        if solvable(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok((lo, hi))
}
