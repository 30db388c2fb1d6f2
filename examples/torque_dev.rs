//! Development measurements of the round-2 snake learners (spec/bodyimage.md, *Round 2*):
//! the per-N rule, the torque learner's integration step, control interval and state bins,
//! and the learners' development runs. No held-out seed is touched: learning runs refuse any
//! seed outside 100–199.
//!
//! ```text
//! cargo run --release --example torque_dev -- rule     OUT_DIR   # per_n.csv
//! cargo run --release --example torque_dev -- step     OUT_DIR   # step.csv
//! cargo run --release --example torque_dev -- interval OUT_DIR   # waves.csv, bins.csv (open loop)
//! cargo run --release --example torque_dev -- gaits    OUT_DIR   # gaits.csv, gait_bins.csv
//! cargo run --release --example torque_dev -- policies OUT_DIR   # policies.csv
//! cargo run --release --example torque_dev -- learn    CONFIG.ron OUT.csv
//! ```
//!
//! Every file is deterministic but for the `*_s` timing columns (wall time of this
//! machine, noisy under load).

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context};
use rand::Rng as _;
use rayon::prelude::*;
use serde::Serialize;

use qdsega_harness::reproductions::bodyimage::snake::shipped_snake;
use qdsega_robots::bodyimage::snake::{run_one, SnakeDevConfig, SnakeRunRow};
use qdsega_robots::snake::body::{GoalParams, JointLevels};
use qdsega_robots::snake::dynamics::{SnakeModel, SnakeParams, SnakeState};
use qdsega_robots::snake::gait::Undulation;
use qdsega_robots::snake::gait::{grid_search, simulate_gait, GaitGrid, GaitParams};
use qdsega_robots::snake::links::{reference_tracking, threshold_bracket, torque_limit};
use qdsega_robots::snake::lower::{execute_move, LowerAgentParams};
use qdsega_robots::snake::setup::SnakeSetup;
use qdsega_robots::snake::torque_env::{Bins, TorqueEnvParams, TorqueSnake};
use qdsega_robots::snake::torque_patterns::{
    determinacy, run_bang_bang, run_wave, search_policy, BangBang, TorqueWave,
};

const LINKS: [usize; 4] = [3, 5, 7, 9];

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["rule", out] => rule(Path::new(out)),
        ["step", out] => step(Path::new(out)),
        ["interval", out] => interval(Path::new(out)),
        ["gaits", out] => gaits(Path::new(out)),
        ["policies", out] => policies(Path::new(out)),
        ["learn", config, out] => learn(Path::new(config), Path::new(out)),
        _ => bail!("usage: torque_dev rule|step|interval OUT_DIR, or torque_dev learn CONFIG.ron OUT.csv"),
    }
}

fn write_rows<T: Serialize>(path: &Path, rows: &[T]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| path.display().to_string())?;
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn model(n: usize) -> SnakeModel {
    SnakeModel::new(&SnakeParams {
        n_links: n,
        ..SnakeParams::default()
    })
    .expect("valid robot")
}

#[derive(Serialize)]
struct RuleRow {
    n_links: usize,
    reference_peak_unlimited_nm: f64,
    threshold_lo_nm: f64,
    threshold_hi_nm: f64,
    torque_limit_nm: f64,
    reference_max_error_deg: f64,
    reference_saturated_fraction: f64,
    reference_speed_m_per_s: f64,
    reference_speed_half_step_m_per_s: f64,
    best_undulation_speed_m_per_s: f64,
    best_amplitude_deg: f64,
    best_phase_offset_deg: f64,
    best_frequency: f64,
    best_max_error_deg: f64,
    random_moves: usize,
    random_moves_realised: usize,
    small_moves: usize,
    small_moves_realised: usize,
}

/// The per-N rule: the reference undulation's torque with no limit, and under the rule its
/// tracking, the best undulation of the shipped grid within the levels' range, and the share
/// of random level-to-level moves the lower agents realise.
fn rule(out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let base = shipped_snake();
    let rows: Vec<RuleRow> = (3..=9)
        .into_par_iter()
        .map(|n| {
            let setup = SnakeSetup::for_links(&base, n).expect("valid");
            let m = model(n);
            let lp = &setup.lower;
            let reference = simulate_gait(&m, lp, &GaitParams::default()).expect("valid");
            let half = LowerAgentParams {
                dt: lp.dt / 2.0,
                ..lp.clone()
            };
            let reference_half = simulate_gait(&m, &half, &GaitParams::default()).expect("valid");
            let levels = &setup.levels;
            let range = GaitParams {
                joint_range: [levels.angle(0), levels.angle((levels.levels - 1) as u8)],
                ..GaitParams::default()
            };
            let grid = GaitGrid {
                parallel: false,
                ..GaitGrid::default()
            };
            let g = grid_search(&m, lp, &range, &grid).expect("valid");
            let best = g.best_point().expect("a finite gait").clone();
            let (moves, realised, small, small_realised) = random_moves(&m, lp, levels, n);
            let (lo, hi) = threshold_bracket(n).expect("valid");
            RuleRow {
                n_links: n,
                reference_peak_unlimited_nm: reference_tracking(n, f64::MAX).expect("valid").1,
                threshold_lo_nm: lo,
                threshold_hi_nm: hi,
                torque_limit_nm: torque_limit(n).expect("valid"),
                reference_max_error_deg: reference.max_tracking_error.to_degrees(),
                reference_saturated_fraction: reference.saturated_fraction,
                reference_speed_m_per_s: reference.speed,
                reference_speed_half_step_m_per_s: reference_half.speed,
                best_undulation_speed_m_per_s: best.speed,
                best_amplitude_deg: best.undulation.amplitude.to_degrees(),
                best_phase_offset_deg: best.undulation.phase_offset.to_degrees(),
                best_frequency: best.undulation.frequency,
                best_max_error_deg: best.max_tracking_error.to_degrees(),
                random_moves: moves,
                random_moves_realised: realised,
                small_moves: small,
                small_moves_realised: small_realised,
            }
        })
        .collect();
    write_rows(&out.join("per_n.csv"), &rows)?;
    // The tracking error against the limit, on a geometric grid (is it monotone near τ_c?).
    let grid: Vec<(usize, f64)> = (3..=9)
        .flat_map(|n| (0..=48).map(move |k| (n, 0.05 * qdsega::math::pow(10.0, f64::from(k) / 24.0))))
        .collect();
    let scan: Vec<TrackingRow> = grid
        .par_iter()
        .map(|&(n, limit)| {
            let (e, u) = reference_tracking(n, limit).expect("valid");
            TrackingRow {
                n_links: n,
                limit_nm: limit,
                max_error_deg: e,
                max_torque_nm: u,
                tracked: e <= qdsega_robots::snake::links::TRACKED_DEG,
            }
        })
        .collect();
    write_rows(&out.join("tracking.csv"), &scan)
}

#[derive(Serialize)]
struct TrackingRow {
    n_links: usize,
    limit_nm: f64,
    max_error_deg: f64,
    max_torque_nm: f64,
    tracked: bool,
}

/// 400 moves between uniformly random level vectors (seed 1, stream N), each from rest; and
/// how many of those whose largest joint jump is at most 2 levels (40°) are realised.
fn random_moves(m: &SnakeModel, lp: &LowerAgentParams, levels: &JointLevels, n: usize) -> (usize, usize, usize, usize) {
    let mut rng = qdsega::rng::stream(1, n as u64);
    let (mut realised, mut small, mut small_realised) = (0, 0, 0);
    let total = 400;
    for _ in 0..total {
        let from: Vec<u8> = (0..n - 1).map(|_| rng.random_range(0..levels.levels) as u8).collect();
        let to: Vec<u8> = (0..n - 1).map(|_| rng.random_range(0..levels.levels) as u8).collect();
        let (a, b) = (levels.angles(&from), levels.angles(&to));
        let mut s = SnakeState::at_rest(&a, 0.0, [0.0, 0.0]);
        let ok = execute_move(m, lp, &mut s, &a, &b, 0.0, None)
            .expect("valid input")
            .is_realised();
        let jump = from.iter().zip(&to).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        realised += usize::from(ok);
        if jump <= 2 {
            small += 1;
            small_realised += usize::from(ok);
        }
    }
    (total, realised, small, small_realised)
}

fn torque_env(n: usize, interval: f64, dt: f64) -> TorqueSnake {
    let params = TorqueEnvParams {
        torque_limit: torque_limit(n).expect("valid"),
        interval,
        dt,
        ..TorqueEnvParams::default()
    };
    TorqueSnake::new(model(n), params, &GoalParams::default()).expect("valid")
}

#[derive(Serialize)]
struct StepRow {
    n_links: usize,
    interval_s: f64,
    dt_s: f64,
    samples: usize,
    max_reward_error_m: f64,
    mean_abs_reward_m: f64,
    max_angle_error_deg: f64,
    max_rate_error: f64,
    wave_progress_m: f64,
    wave_progress_reference_m: f64,
    cost_us_per_simulated_s: f64,
}

/// The integration step: from 400 states of exploration-like trajectories (random actions,
/// and a torque wave), one interval at h against h = 0.25 ms; the 20-s progress of the wave
/// at h against 0.25 ms; and the cost per simulated second (noisy).
fn step(out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let wave = TorqueWave {
        period: 10,
        phase_deg: 90.0,
        direction: 1,
        dead_zone: 0.0,
    };
    let mut rows = Vec::new();
    for &interval in &[0.05, 0.1, 0.2] {
        for &n in &LINKS {
            let fine = 0.00025;
            // Start states: 200 intervals of uniformly random actions, then 200 of the wave.
            let mut env = torque_env(n, interval, fine);
            let mut rng = qdsega::rng::stream(2, n as u64);
            let mut s = env.initial();
            let mut starts = Vec::new();
            let mut levels = vec![0u8; n - 1];
            for k in 0..400 {
                if k < 200 {
                    levels.iter_mut().for_each(|l| *l = rng.random_range(0..3u8));
                } else {
                    wave.levels(k, &mut levels);
                }
                starts.push((s.clone(), levels.clone()));
                env.step(&mut s, &levels);
                if k == 199 {
                    s = env.initial();
                }
            }
            let reference: Vec<(SnakeState, f64)> = starts
                .iter()
                .map(|(s0, l)| {
                    let mut s = s0.clone();
                    let r = env.step(&mut s, l).unwrap_or(f64::NAN);
                    (s, r)
                })
                .collect();
            let intervals = (20.0 / interval).round() as usize;
            let wave_reference = run_wave(&mut env, &wave, intervals, 0, false).progress;
            for &dt in &[0.001, 0.002, 0.005, 0.01, 0.02] {
                if dt > interval {
                    continue;
                }
                let mut e = torque_env(n, interval, dt);
                let (mut max_r, mut sum_r, mut max_a, mut max_w) = (0.0_f64, 0.0, 0.0_f64, 0.0_f64);
                for ((s0, l), (s_ref, r_ref)) in starts.iter().zip(&reference) {
                    let mut s = s0.clone();
                    let r = e.step(&mut s, l).unwrap_or(f64::NAN);
                    max_r = max_r.max((r - r_ref).abs());
                    sum_r += r_ref.abs();
                    for i in 0..n - 1 {
                        let da = (s.theta[i] - s.theta[i + 1]) - (s_ref.theta[i] - s_ref.theta[i + 1]);
                        let dw = (s.theta_dot[i] - s.theta_dot[i + 1]) - (s_ref.theta_dot[i] - s_ref.theta_dot[i + 1]);
                        max_a = max_a.max(da.abs().to_degrees());
                        max_w = max_w.max(dw.abs());
                    }
                }
                let progress = run_wave(&mut e, &wave, intervals, 0, false).progress;
                // Cost: 200 s of random actions at h.
                let t = Instant::now();
                let mut s = e.initial();
                let k = (200.0 / interval).round() as usize;
                for _ in 0..k {
                    levels.iter_mut().for_each(|l| *l = rng.random_range(0..3u8));
                    e.step(&mut s, &levels);
                }
                let cost = t.elapsed().as_secs_f64() / (k as f64 * interval) * 1e6;
                rows.push(StepRow {
                    n_links: n,
                    interval_s: interval,
                    dt_s: dt,
                    samples: starts.len(),
                    max_reward_error_m: max_r,
                    mean_abs_reward_m: sum_r / starts.len() as f64,
                    max_angle_error_deg: max_a,
                    max_rate_error: max_w,
                    wave_progress_m: progress,
                    wave_progress_reference_m: wave_reference,
                    cost_us_per_simulated_s: cost,
                });
                eprintln!("step: N {n} interval {interval} dt {dt}: reward err {max_r:.2e}, angle err {max_a:.2e}°, wave {progress:.4} vs {wave_reference:.4} m, {cost:.0} µs/s");
            }
        }
    }
    write_rows(&out.join("step.csv"), &rows)
}

/// Control intervals compared.
const INTERVALS: [f64; 5] = [0.025, 0.05, 0.1, 0.2, 0.4];
/// Wave periods compared, s.
const PERIODS: [f64; 11] = [0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0];
/// The integration step of the interval search: the PD agents' 1 ms, whatever `step` allows.
const SEARCH_DT: f64 = 0.001;

#[derive(Serialize, Clone)]
struct WaveRow {
    n_links: usize,
    interval_s: f64,
    period: usize,
    period_s: f64,
    phase_deg: f64,
    dead_zone: f64,
    progress_m: f64,
    steady_speed_m_per_s: f64,
    max_angle_deg: f64,
}

#[derive(Serialize)]
struct BinsRow {
    n_links: usize,
    interval_s: f64,
    period: usize,
    phase_deg: f64,
    dead_zone: f64,
    wave_progress_m: f64,
    wave_progress_half_step_m: f64,
    angle_bins: usize,
    angle_limit_deg: f64,
    rate_bins: usize,
    rate_limit: f64,
    states_per_joint: usize,
    determinacy: f64,
    states_visited: usize,
}

/// Every torque wave of the family at every control interval on every N (20-s progress from
/// rest, the episode's measure), and for the best wave of each (interval, N) how well each
/// candidate discretisation determines its actions.
fn interval(out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let mut cases = Vec::new();
    for &interval in &INTERVALS {
        for &n in &LINKS {
            let mut ks: Vec<usize> = PERIODS
                .iter()
                .map(|t| (t / interval).round() as usize)
                .filter(|&k| k >= 2)
                .collect();
            ks.dedup();
            for &k in &ks {
                for d in 1..12 {
                    for &z in &[0.0, 0.5] {
                        cases.push((interval, n, k, f64::from(d) * 30.0, z));
                    }
                }
            }
        }
    }
    let t = Instant::now();
    let waves: Vec<WaveRow> = cases
        .par_iter()
        .map(|&(interval, n, k, phase, z)| {
            let mut env = torque_env(n, interval, SEARCH_DT);
            let wave = TorqueWave {
                period: k,
                phase_deg: phase,
                direction: 1,
                dead_zone: z,
            };
            let intervals = (20.0 / interval).round() as usize;
            let r = run_wave(&mut env, &wave, intervals, (5.0 / interval).round() as usize, false);
            WaveRow {
                n_links: n,
                interval_s: interval,
                period: k,
                period_s: k as f64 * interval,
                phase_deg: phase,
                dead_zone: z,
                progress_m: r.progress,
                steady_speed_m_per_s: r.steady_speed,
                max_angle_deg: r.max_angle_deg,
            }
        })
        .collect();
    eprintln!("interval: {} waves in {:.0} s", waves.len(), t.elapsed().as_secs_f64());
    write_rows(&out.join("waves.csv"), &waves)?;
    let mut bins = Vec::new();
    for &interval in &INTERVALS {
        for &n in &LINKS {
            let best = waves
                .iter()
                .filter(|w| w.interval_s == interval && w.n_links == n && w.progress_m.is_finite())
                .fold(None::<&WaveRow>, |b, w| match b {
                    Some(b) if b.progress_m >= w.progress_m => Some(b),
                    _ => Some(w),
                })
                .expect("a finite wave")
                .clone();
            let wave = TorqueWave {
                period: best.period,
                phase_deg: best.phase_deg,
                direction: 1,
                dead_zone: best.dead_zone,
            };
            let intervals = (20.0 / interval).round() as usize;
            let transient = (5.0 / interval).round() as usize;
            let r = run_wave(
                &mut torque_env(n, interval, SEARCH_DT),
                &wave,
                intervals,
                transient,
                true,
            );
            let fine = run_wave(
                &mut torque_env(n, interval, SEARCH_DT / 2.0),
                &wave,
                intervals,
                transient,
                false,
            );
            for &ab in &[3usize, 5, 7] {
                for &al in &[30.0, 60.0, 90.0] {
                    for &rb in &[1usize, 3, 5] {
                        for &rl in &[2.0, 5.0, 10.0] {
                            if rb == 1 && rl != 2.0 {
                                continue;
                            }
                            let d = determinacy(
                                &r.samples,
                                &Bins { count: ab, limit: al },
                                &Bins { count: rb, limit: rl },
                            );
                            bins.push(BinsRow {
                                n_links: n,
                                interval_s: interval,
                                period: best.period,
                                phase_deg: best.phase_deg,
                                dead_zone: best.dead_zone,
                                wave_progress_m: r.progress,
                                wave_progress_half_step_m: fine.progress,
                                angle_bins: ab,
                                angle_limit_deg: al,
                                rate_bins: rb,
                                rate_limit: rl,
                                states_per_joint: ab * rb,
                                determinacy: d.share,
                                states_visited: d.states,
                            });
                        }
                    }
                }
            }
            eprintln!(
                "interval {interval} N {n}: best wave K {} δ {}° z {} → {:.3} m in 20 s ({:.3} at half the step), max angle {:.0}°",
                best.period, best.phase_deg, best.dead_zone, r.progress, fine.progress, best.max_angle_deg
            );
        }
    }
    write_rows(&out.join("bins.csv"), &bins)
}

#[derive(Serialize, Clone)]
struct GaitRow {
    n_links: usize,
    interval_s: f64,
    amplitude_deg: f64,
    phase_offset_deg: f64,
    frequency: f64,
    damping_s: f64,
    dead_zone_deg: f64,
    progress_m: f64,
    steady_speed_m_per_s: f64,
    max_angle_deg: f64,
}

/// Every bang–bang tracking gait of the family (undulations α 15°–60°, δ 30°–120°, ω 1.5–6
/// rad/s, 4 points each; damping 0.05 or 0.1 s; dead zone 0 or 3°) at every control interval
/// on every N, at the PD agents' 1-ms step (20-s progress from rest); for the best of each
/// (interval, N): its progress at half the step, and how well each candidate discretisation
/// determines its actions.
fn gaits(out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let axis = |lo: f64, hi: f64| (0..4).map(move |k| lo + (hi - lo) * f64::from(k) / 3.0);
    let mut cases = Vec::new();
    for &interval in &INTERVALS {
        for &n in &LINKS {
            for a in axis(15.0, 60.0) {
                for d in axis(30.0, 120.0) {
                    for w in axis(1.5, 6.0) {
                        for &c in &[0.05, 0.1] {
                            for &z in &[0.0, 3.0] {
                                cases.push((interval, n, a, d, w, c, z));
                            }
                        }
                    }
                }
            }
        }
    }
    let gait_of = |a: f64, d: f64, w: f64, c: f64, z: f64| BangBang {
        undulation: Undulation {
            amplitude: a.to_radians(),
            frequency: w,
            phase_offset: d.to_radians(),
        },
        damping: c,
        dead_zone_deg: z,
    };
    let t = Instant::now();
    let rows: Vec<GaitRow> = cases
        .par_iter()
        .map(|&(interval, n, a, d, w, c, z)| {
            let mut env = torque_env(n, interval, SEARCH_DT);
            let intervals = (20.0 / interval).round() as usize;
            let r = run_bang_bang(
                &mut env,
                &gait_of(a, d, w, c, z),
                intervals,
                (5.0 / interval).round() as usize,
                false,
            );
            GaitRow {
                n_links: n,
                interval_s: interval,
                amplitude_deg: a,
                phase_offset_deg: d,
                frequency: w,
                damping_s: c,
                dead_zone_deg: z,
                progress_m: r.progress,
                steady_speed_m_per_s: r.steady_speed,
                max_angle_deg: r.max_angle_deg,
            }
        })
        .collect();
    eprintln!("gaits: {} gaits in {:.0} s", rows.len(), t.elapsed().as_secs_f64());
    write_rows(&out.join("gaits.csv"), &rows)?;
    let mut bins = Vec::new();
    for &interval in &INTERVALS {
        for &n in &LINKS {
            let best = rows
                .iter()
                .filter(|g| g.interval_s == interval && g.n_links == n && g.progress_m.is_finite())
                .fold(None::<&GaitRow>, |b, g| match b {
                    Some(b) if b.progress_m >= g.progress_m => Some(b),
                    _ => Some(g),
                })
                .expect("a finite gait")
                .clone();
            let gait = gait_of(
                best.amplitude_deg,
                best.phase_offset_deg,
                best.frequency,
                best.damping_s,
                best.dead_zone_deg,
            );
            let intervals = (20.0 / interval).round() as usize;
            let transient = (5.0 / interval).round() as usize;
            let r = run_bang_bang(
                &mut torque_env(n, interval, SEARCH_DT),
                &gait,
                intervals,
                transient,
                true,
            );
            let half = run_bang_bang(
                &mut torque_env(n, interval, SEARCH_DT / 2.0),
                &gait,
                intervals,
                transient,
                false,
            );
            let coarse = run_bang_bang(&mut torque_env(n, interval, 0.002), &gait, intervals, transient, false);
            for &ab in &[3usize, 5, 7, 9] {
                for &al in &[30.0, 60.0, 90.0] {
                    for &rb in &[1usize, 2, 3, 5] {
                        for &rl in &[1.0, 2.0, 5.0] {
                            if rb <= 2 && rl != 1.0 {
                                continue;
                            }
                            let d = determinacy(
                                &r.samples,
                                &Bins { count: ab, limit: al },
                                &Bins { count: rb, limit: rl },
                            );
                            bins.push(GaitBinsRow {
                                n_links: n,
                                interval_s: interval,
                                amplitude_deg: best.amplitude_deg,
                                phase_offset_deg: best.phase_offset_deg,
                                frequency: best.frequency,
                                damping_s: best.damping_s,
                                dead_zone_deg: best.dead_zone_deg,
                                progress_m: r.progress,
                                progress_half_step_m: half.progress,
                                progress_2ms_m: coarse.progress,
                                max_angle_deg: r.max_angle_deg,
                                angle_bins: ab,
                                angle_limit_deg: al,
                                rate_bins: rb,
                                rate_limit: rl,
                                states_per_joint: ab * rb,
                                determinacy: d.share,
                                recurrent: d.recurrent,
                                states_visited: d.states,
                            });
                        }
                    }
                }
            }
            eprintln!(
                "gaits {interval} N {n}: best α {:.0}° δ {:.0}° ω {:.1} c {} z {} → {:.3} m in 20 s ({:.3} at half the step, {:.3} at 2 ms), max angle {:.0}°",
                best.amplitude_deg, best.phase_offset_deg, best.frequency, best.damping_s, best.dead_zone_deg, r.progress, half.progress, coarse.progress, r.max_angle_deg
            );
        }
    }
    write_rows(&out.join("gait_bins.csv"), &bins)
}

#[derive(Serialize)]
struct GaitBinsRow {
    n_links: usize,
    interval_s: f64,
    amplitude_deg: f64,
    phase_offset_deg: f64,
    frequency: f64,
    damping_s: f64,
    dead_zone_deg: f64,
    progress_m: f64,
    progress_half_step_m: f64,
    progress_2ms_m: f64,
    max_angle_deg: f64,
    angle_bins: usize,
    angle_limit_deg: f64,
    rate_bins: usize,
    rate_limit: f64,
    states_per_joint: usize,
    determinacy: f64,
    recurrent: f64,
    states_visited: usize,
}

#[derive(Serialize)]
struct PolicyRow {
    n_links: usize,
    interval_s: f64,
    angle_bins: usize,
    angle_limit_deg: f64,
    rate_bins: usize,
    rate_limit: f64,
    seed: u64,
    evaluations: usize,
    progress_m: f64,
    entries: usize,
    improvements: usize,
    progress_after_quarter_m: f64,
}

/// The best stationary tabular policy a local search finds (2 000 episodes, 3 changes per
/// round, seeds 1–3), at the development runs' interval (0.05 s, 5-ms step) with their bins
/// and two finer ones, on every N.
fn policies(out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let bins = [
        ((3usize, 90.0), (2usize, 1.0)),
        ((5, 60.0), (3, 2.0)),
        ((7, 90.0), (5, 2.0)),
    ];
    let mut cases = Vec::new();
    for &n in &LINKS {
        for &b in &bins {
            for seed in 1..=3u64 {
                cases.push((n, b, seed));
            }
        }
    }
    let evaluations = 2000;
    let rows: Vec<PolicyRow> = cases
        .par_iter()
        .map(|&(n, ((ab, al), (rb, rl)), seed)| {
            let params = TorqueEnvParams {
                torque_limit: torque_limit(n).expect("valid"),
                interval: 0.05,
                dt: 0.005,
                angle_bins: Bins { count: ab, limit: al },
                rate_bins: Bins { count: rb, limit: rl },
                ..TorqueEnvParams::default()
            };
            let mut env = TorqueSnake::new(model(n), params, &GoalParams::default()).expect("valid");
            let mut rng = qdsega::rng::stream(seed, 100 + n as u64);
            let quarter = {
                let mut e = TorqueSnake::new(model(n), env.params().clone(), &GoalParams::default()).expect("valid");
                search_policy(&mut e, evaluations / 4, 3, &mut rng.clone()).progress
            };
            let r = search_policy(&mut env, evaluations, 3, &mut rng);
            eprintln!(
                "policies N {n} bins {ab}x{rb} seed {seed}: {:.3} m, {} states set",
                r.progress, r.entries
            );
            PolicyRow {
                n_links: n,
                interval_s: 0.05,
                angle_bins: ab,
                angle_limit_deg: al,
                rate_bins: rb,
                rate_limit: rl,
                seed,
                evaluations,
                progress_m: r.progress,
                entries: r.entries,
                improvements: r.accepted.len() - 1,
                progress_after_quarter_m: quarter,
            }
        })
        .collect();
    write_rows(&out.join("policies.csv"), &rows)
}

/// The learners' development runs of `config` (seeds 100–199 only), one row per run.
fn learn(config: &Path, out: &Path) -> anyhow::Result<()> {
    let mut cfg: SnakeDevConfig = qdsega_runset::config::load(config)?;
    cfg.base.get_or_insert_with(shipped_snake);
    for &s in &cfg.seeds {
        if !(100..200).contains(&s) {
            bail!(
                "{}: seed {s} is outside the development seeds 100-199",
                config.display()
            );
        }
    }
    let mut runs = Vec::new();
    for &n in &cfg.links {
        for &learner in &cfg.learners {
            for &seed in &cfg.seeds {
                runs.push((n, learner, seed));
            }
        }
    }
    let t = Instant::now();
    let rows: Vec<anyhow::Result<SnakeRunRow>> = runs
        .par_iter()
        .map(|&(n, learner, seed)| {
            let t = Instant::now();
            let row = run_one(&cfg, n, learner, seed)?;
            eprintln!(
                "{} N {n} seed {seed}: {:.3} m, {} entries, {:.1} s",
                learner.label(),
                row.progress_m,
                row.entries,
                t.elapsed().as_secs_f64()
            );
            Ok(SnakeRunRow {
                wall_s: t.elapsed().as_secs_f64(),
                ..row
            })
        })
        .collect();
    let rows: Vec<SnakeRunRow> = rows.into_iter().collect::<anyhow::Result<_>>()?;
    eprintln!("{} runs in {:.0} s", rows.len(), t.elapsed().as_secs_f64());
    write_rows(out, &rows)
}
