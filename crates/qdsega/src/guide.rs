//! The user's guide: QDSEGA on a robot of your own.
//!
//! This page is for a researcher who has a robot (simulated or modelled) and wants to try
//! QDSEGA on it. It maps the paper's algorithm onto the crate's types, gives every
//! equation the engine evaluates, walks through a complete body that the documentation
//! tests run, and shows how to watch, stop, save and resume a run. A study of many seeds,
//! in shards, with a manifest and `verify`, is the `qdsega-runset` crate's guide. A longer example, a 3-link planar arm reaching a box past an
//! obstacle, is `examples/custom_body.rs` (`cargo run --release --example custom_body`).
//!
//! Everything used below comes from one import, `use qdsega::prelude::*;`
//! ([`prelude`](crate::prelude)).
//!
//! # The loop of the paper's Fig. 3, in types
//!
//! QDSEGA splits a redundant robot into an **upper agent**, which learns which *desired
//! interior state* (one level per joint) to ask for next, and **lower agents**, one per
//! joint, which try to realise it and answer with a penalty when they cannot (§4.3). The
//! upper agent cannot learn over all desired states (for the paper's 10-link arm
//! 19¹⁰ states × 19¹⁰ actions), so a genetic algorithm keeps a small subset of them as
//! the selectable actions and Q-learning runs on that subset only (§4.4–4.7). Each
//! generation:
//!
//! | step of Fig. 3 | paper | in the crate |
//! |---|---|---|
//! | an individual = a selectable action = a desired interior state | §4.6 | [`Levels`] (`Vec<u8>`, one level in `0..Body::levels()` per joint) |
//! | the first population, "structured randomly" | §4.5 | [`GaParams::initial`] ([`InitialPopulation`]), drawn in [`Qdsega::new`] |
//! | the Q-table of the phenotypes: actions = distinct phenotypes, states = the initial state and the states the actions lead to | §4.7 | [`Space::new`], [`QTable`] |
//! | the lower agents realise a desired state, or the upper agent is penalised and the trial ends | §4.3 | [`Body::try_move`] → [`MoveResult::Realised`] / [`MoveResult::Penalty`]; [`LearningParams::penalty`] |
//! | reward and goal (the task's own) | §6.1, §7.1 | [`Task::reward`] → [`Reward`] (`task` + `shaping`), [`Task::is_goal`] |
//! | Q-learning on the subset, eq. (1) | §4.8 | [`LearningParams`]: `alpha`, `gamma`, `exploration`, `episodes`, `max_steps` |
//! | fitness of every action, eqs. (2)–(6) | §4.9 | [`LearningParams`]: `p`, `weights`, `k_f`; [`fitness_of_table`] |
//! | selection and reproduction: the next population | §4.10 | [`GaParams`]: `selection`, `elite`, `crossover`, `mutation_rate`, `mutation`, `keep_greedy`, `immigrants` |
//! | one generation | Fig. 3 | [`Qdsega::generation`] → [`GenerationOutcome`], its row [`GenerationRecord`] |
//! | repeat; the acquired behaviour | Fig. 3, §6.3 | [`Qdsega::run`] with [`Observer`]s; [`Qdsega::final_behaviour`] → [`Behaviour`] |
//!
//! A state of the Q-table is a level vector too: an action realised from any state leads
//! to the state of its own levels (position control), so the table has at most one state
//! more than it has actions. The physical state ([`Body::Physical`]) carries what the
//! levels do not (velocities, the exterior state of §4.2); the upper agent never sees it,
//! the lower agents and the task do.
//!
//! # The equations
//!
//! The learning and the fitness are the paper's six equations, each its own module of
//! [`equations`](crate::equations) with its edge cases and tests (`spec/equations.md`); the
//! exploration rule and the GA operators, which the paper leaves open ("conventional",
//! §4.10), are [`LearningParams::exploration`] and the fields of [`GaParams`].
//!
//! **Eq. (1), Q-learning** ([`eq1_update`]): after action $a$ in state $s$ led to $s^\prime$
//! with reward $r$,
//!
//! $$ Q(s, a) \leftarrow (1 - \alpha)\thinspace Q(s, a) + \alpha \left\lbrace r(s, a) + \gamma \max_{a^\prime} Q(s^\prime, a^\prime) \right\rbrace\qquad (1) $$
//!
//! with $\alpha$ = [`LearningParams::alpha`] and $\gamma$ = [`LearningParams::gamma`]. A
//! penalty or the goal ends the trial and the target is $r$ alone (no $s^\prime$ to bootstrap
//! from); $r$ is [`Reward::total`] for a realised move and [`LearningParams::penalty`] for
//! a refused one.
//!
//! **Eqs. (2)–(3), the regulated table** ([`eq23_normalise`]): each state's row is mapped
//! onto $[0, 1]$, with $V_{\max}(s) = \max_{a^\prime} Q(s, a^\prime)$, $V_{\min}(s) = \min_{a^\prime} Q(s, a^\prime)$
//! and $p$ = [`LearningParams::p`],
//!
//! $$ Q^\prime(s, a) = \begin{cases} \dfrac{1 - p}{V_{\max}(s)}\thinspace Q(s, a) + p & Q(s, a) \ge 0 \qquad (2) \\\\ -\dfrac{p}{V_{\min}(s)}\thinspace Q(s, a) + p & Q(s, a) < 0 \qquad (3) \end{cases} $$
//!
//! **Eq. (4), the fitness of the Q-table** ([`eq4_fit_q`]): sort the action's regulated
//! values over the $N_s$ states from high to low, $Q^\prime_s(1, a_i) \ge \dots \ge Q^\prime_s(N_s, a_i)$;
//! with the weights $w_j$ = [`LearningParams::weights`] ([`WeightScheme`]),
//!
//! $$ \mathit{fit}\_Q(a_i) = \sum_{j=1}^{N_s} w_j\thinspace\frac{1}{j} \sum_{k=1}^{j} Q^\prime_s(k, a_i) \qquad (4) $$
//!
//! **Eq. (5), the fitness of use** ([`eq5_fit_u`]), with $N_u(a_i)$ the times $a_i$ was
//! chosen in this generation's learning and $N_a$ the number of actions,
//!
//! $$ \mathit{fit}\_u(a_i) = \frac{N_u(a_i)}{\sum_{j=1}^{N_a} N_u(a_j)} \qquad (5) $$
//!
//! **Eq. (6), the gene's fitness** ([`eq6_fitness`]), with $k_f$ = [`LearningParams::k_f`],
//!
//! $$ \mathit{fit}(a_i) = \mathit{fit}\_Q(a_i) + k_f\thinspace\mathit{fit}\_u(a_i) \qquad (6) $$
//!
//! Every individual of the population gets the fitness of its phenotype's action.
//!
//! The formulas are typeset by KaTeX in the HTML documentation: `cargo doc --no-deps
//! --open` adds its header (`docs/katex-header.html`, through `.cargo/config.toml`). A
//! build with `RUSTDOCFLAGS` set replaces that setting, so give the header there too:
//! `RUSTDOCFLAGS="--html-in-header docs/katex-header.html" cargo doc --no-deps --open`.
//! Without it (or offline: the header loads KaTeX from a CDN) the formulas show as their
//! TeX source.
//!
//! # Which parameters the paper fixes and which are ours
//!
//! The paper fixes the algorithm: the loop of Fig. 3, the penalty that ends a trial, and
//! the form of eqs. (1)–(6), and its robots (link counts, joint levels). It states **no
//! value** for any parameter of the learner or the GA: $\alpha$, $\gamma$, the exploration,
//! the episodes and their length, the penalty, $p$, the weights $w_j$, $k_f$, the number of
//! generations and every GA operator are ours, and the handstand's population of 100 is
//! our reading of its Q-table size (Fig. 7).
//! [`LearningParams`] and [`GaParams`] document each field's meaning, range and default;
//! the defaults and the reason for each are the table *Defaults* of `spec/engine.md` and
//! the modules of [`equations`](crate::equations), which name the defaults of α, γ, p and
//! $k_f$ as constants (`DEFAULT_ALPHA`, …) that `LearningParams::default()` takes. Where
//! our choices depart from a reading of the paper (the GA operators, the eq. (4) weights,
//! inherited Q-values, shaping) the audit list of `REPORT.md` (*Deviations and
//! interpretations*) says so, and the handstand's `reproductions/handstand/variants/literal.ron` marks
//! every value with its source in the paper or `ours: reason`. Defaults that suit the
//! handstand need not suit your body: `examples/custom_body.rs` keeps the defaults but for
//! `keep_greedy`, and `spec/engine.md` (*The example body*) shows how that was chosen.
//!
//! # A body of your own
//!
//! You write two things: a [`Body`], the lower agents, and a [`Task`]. The body says how
//! many joints it has, how many levels each joint has, where every trial starts, and — the
//! heart of it — whether its lower agents can realise a desired state from the current
//! one ([`Body::try_move`]). The task rewards a realised move and says when the goal is
//! reached. A refused move is the *incomplete body image* of the paper's §5: the upper
//! agent does not know in advance which moves its body can make, it learns that from the
//! penalties.
//!
//! The trait's contract, in short: [`Body::initial`] gives the levels and the physical
//! state every trial starts from (the two must agree, with one level per joint);
//! [`Body::try_move`] gets the levels the trial is at, its physical state and the desired
//! levels (one per joint, each below [`Body::levels`], at most 256 since a level is a
//! `u8`; [`Qdsega::new`] returns a [`QdsegaError`] naming what is wrong for a body that
//! breaks this, as for a parameter out of range), and returns the physical state reached
//! or a penalty. For a run to repeat from its seed, a move may depend only on its
//! arguments and on what the body holds: a body with noise draws it from a seeded stream of its own ([`rng::stream`]), which a checkpoint
//! must then keep. [`Task::reward`] gets the physical states before and after a realised
//! move; its `task` part is what the paper's gain counts ([`GenerationRecord::gain`]), its
//! `shaping` part only steers the learner. [`Task::is_goal`] ends the trial when it holds.
//!
//! The body below is a pan–tilt camera head: two joints of five levels each, whose servos
//! turn at most two levels per move; asked for more, they refuse. The task is to look at a
//! target at levels `[4, 4]` from the rest pose `[0, 0]`, which takes two moves at least
//! (only `[2, 2]` lies two levels from both ends). This example runs as a test
//! (`cargo test --doc`; spec/engine.md ENG.R17) and takes well under a second.
//!
//! ```
//! use qdsega::prelude::*;
//!
//! /// Two servos, levels 0..5 each; a servo turns at most two levels per move.
//! struct PanTilt;
//!
//! impl Body for PanTilt {
//!     // What a trial carries from move to move. The head moves slowly, so its physical
//!     // state is just where it points; a dynamic body would keep velocities here.
//!     type Physical = [u8; 2];
//!
//!     fn n_joints(&self) -> usize {
//!         2
//!     }
//!     fn levels(&self) -> usize {
//!         5
//!     }
//!     fn initial(&self) -> (Levels, [u8; 2]) {
//!         (vec![0, 0], [0, 0])
//!     }
//!     // The lower agents: realise `desired` from `now`, or refuse (a penalty ends the trial).
//!     fn try_move(&mut self, _current: &[u8], now: &[u8; 2], desired: &[u8]) -> MoveResult<[u8; 2]> {
//!         if now.iter().zip(desired).all(|(&a, &b)| a.abs_diff(b) <= 2) {
//!             MoveResult::Realised([desired[0], desired[1]])
//!         } else {
//!             MoveResult::Penalty
//!         }
//!     }
//! }
//!
//! /// Look at the target: reward 1 on reaching it, which ends the trial.
//! struct LookAt;
//!
//! impl Task<PanTilt> for LookAt {
//!     fn reward(&self, _from: &[u8; 2], to: &[u8; 2], _to_levels: &[u8]) -> Reward {
//!         // `task` is what the paper's gain counts; `shaping` would be an extra term the
//!         // learner sees but the gain does not.
//!         Reward { task: if *to == [4, 4] { 1.0 } else { 0.0 }, shaping: 0.0 }
//!     }
//!     fn is_goal(&self, _levels: &[u8], now: &[u8; 2]) -> bool {
//!         *now == [4, 4]
//!     }
//! }
//!
//! # // ENG.R17: this doc-test runs the guide's body end to end (spec/engine.md).
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // The parameters, in code: a subset of 20 individuals out of the 25 desired states,
//! // 100 trials of at most 10 moves per generation, 10 generations, and two GA options
//! // (below); every other value is the engine's default.
//! let params = QdsegaParams {
//!     learning: LearningParams { episodes: 100, max_steps: 10, ..LearningParams::default() },
//!     ga: GaParams {
//!         population: 20,
//!         generations: 10,
//!         initial: InitialPopulation::Uniform, // any desired state, not only near the start
//!         keep_greedy: true,                   // the greedy path's actions survive
//!         immigrants: 0.25,                    // a quarter of each population drawn afresh
//!         ..GaParams::default()
//!     },
//! };
//! params.validate()?; // a value out of range names its field, e.g. `ga.elite`
//!
//! // Every random draw comes from ChaCha streams of the seed: the same seed, the same run.
//! // `new` checks the parameters and the body's contract first.
//! let mut run = Qdsega::new(PanTilt, LookAt, params, 7)?;
//! // An observer that prints a line per generation (gain, Q-table size, penalties).
//! let mut log = Progress::new(std::io::stderr());
//! run.run(&mut [&mut log])?;
//!
//! // One record per generation: the paper's gain and the size of the Q-table (Fig. 7).
//! let records = &run.state().records;
//! assert_eq!(records.len(), 10);
//! assert!(records.iter().all(|r| r.q_size == r.q_states * r.q_actions));
//!
//! // The acquired behaviour: the greedy rollout of the last generation's Q-table.
//! let b = run.final_behaviour().expect("a generation ran");
//! assert!(b.reached_goal && b.penalised.is_none());
//! assert_eq!((b.states.first(), b.states.last()), (Some(&vec![0, 0]), Some(&vec![4, 4])));
//! assert!(b.states.len() >= 3, "two moves at least: {:?}", b.states);
//! # Ok(())
//! # }
//! ```
//!
//! The two GA options are the point where a body of your own needs its own choices. A
//! subset that lacks the goal earns no reward, so nothing tells the GA what to keep, and
//! a small population soon converges on what it has. Over seeds 1–20 this body reaches the
//! goal after 10 generations on 4 seeds with neither option, 11 with `keep_greedy`, 11 with
//! immigrants alone and 20 with both (the arms and their counts: spec/engine.md ENG.R18,
//! regenerated by `cargo test --release --test prelude -- --ignored --nocapture`).
//!
//! A few rules keep results reproducible. Draw every random number of your own from a
//! seeded stream ([`rng::stream`]`(seed, k)`), never from a global generator. Take `sin`,
//! `cos`, `exp`, `hypot`, … from [`math`] rather than `f64`'s methods, whose last bits
//! differ between platforms. A body may keep memos (`try_move` takes `&mut self`), but a
//! memo must not change what a move returns, or a resumed run would differ.
//!
//! **Errors.** Each fallible function returns its own error type ([`RangeError`] for a
//! parameter out of range, [`QdsegaError`] for a run that cannot be made from its body,
//! parameters or saved state, [`ObserverError`] for an observer that failed,
//! [`CheckpointError`]); none of them panics on what it is given. All are
//! `std::error::Error + Send + Sync + 'static`, so `?` turns them into
//! `Box<dyn std::error::Error>` (as here and in `examples/custom_body.rs`) or an
//! `anyhow::Error`. The crate has no umbrella error type:
//! a program that uses it has errors of its own as well, and whichever type it collects
//! them in takes ours unchanged; anyhow stays the caller's choice, not a dependency.
//!
//! # Observers: logging, early stopping, checkpoints
//!
//! The loop prints nothing and stops only after [`GaParams::generations`]. An
//! [`Observer`] sees every generation's [`GenerationOutcome`] (its record, the space, the
//! learned table, the fitness and usage of every action, the greedy behaviour) and the
//! [`RunState`] after it, and may ask the run to stop before the next generation
//! ([`Observer::stop`]; spec/engine.md ENG.R16); one that needs the body too (a memo to
//! save) implements [`Observer::observe_body`]. Every method has a default that does
//! nothing, so an observer writes only the ones it needs. The engine ships two:
//! [`Progress`] logs a line per generation, [`Checkpoint`] saves the run after every
//! generation. Observers only read: a watched run learns exactly what an unwatched one
//! does.
//!
//! ```
//! # use qdsega::prelude::*;
//! # struct PanTilt;
//! # impl Body for PanTilt {
//! #     type Physical = [u8; 2];
//! #     fn n_joints(&self) -> usize { 2 }
//! #     fn levels(&self) -> usize { 5 }
//! #     fn initial(&self) -> (Levels, [u8; 2]) { (vec![0, 0], [0, 0]) }
//! #     fn try_move(&mut self, _c: &[u8], now: &[u8; 2], d: &[u8]) -> MoveResult<[u8; 2]> {
//! #         if now.iter().zip(d).all(|(&a, &b)| a.abs_diff(b) <= 2) { MoveResult::Realised([d[0], d[1]]) } else { MoveResult::Penalty }
//! #     }
//! # }
//! # struct LookAt;
//! # impl Task<PanTilt> for LookAt {
//! #     fn reward(&self, _f: &[u8; 2], to: &[u8; 2], _l: &[u8]) -> Reward { Reward { task: if *to == [4, 4] { 1.0 } else { 0.0 }, shaping: 0.0 } }
//! #     fn is_goal(&self, _l: &[u8], now: &[u8; 2]) -> bool { *now == [4, 4] }
//! # }
//! # fn params(generations: usize) -> QdsegaParams {
//! #     QdsegaParams {
//! #         learning: LearningParams { episodes: 100, max_steps: 10, ..LearningParams::default() },
//! #         ga: GaParams {
//! #             population: 20, generations, initial: InitialPopulation::Uniform, keep_greedy: true, immigrants: 0.25,
//! #             ..GaParams::default()
//! #         },
//! #     }
//! # }
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! /// Early stopping: stop once the greedy policy has reached the goal in `k` generations
//! /// in a row.
//! struct Solved {
//!     k: usize,
//! }
//!
//! // It does not look at the body, so it observes a run on any body `B`; all it needs is
//! // in the state `stop` is given.
//! impl<B> Observer<B> for Solved {
//!     fn stop(&self, state: &RunState) -> bool {
//!         let r = &state.records;
//!         r.len() >= self.k && r[r.len() - self.k..].iter().all(|r| r.greedy_goal)
//!     }
//! }
//!
//! // `params(g)`: the parameters of the example above with `g` generations.
//! let mut run = Qdsega::new(PanTilt, LookAt, params(30), 7)?;
//! run.run(&mut [&mut Solved { k: 3 }])?;
//! let done = run.state().records.len();
//! assert!(done < 30, "stopped early, after {done} generations");
//!
//! // Checkpoints: save after every generation before `until` (here 4: after generations
//! // 1, 2 and 3 of 10), with what the body must keep for the rest of the run to be the
//! // same (nothing here: `()`), under a tag naming the config and seed, so that a resume
//! // refuses another run's file.
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("checkpoint.ron");
//! let mut save = Checkpoint::new(&path, "pan-tilt seed 7", 4, |_: &PanTilt| ());
//! let mut whole = Qdsega::new(PanTilt, LookAt, params(10), 7)?;
//! whole.run(&mut [&mut save])?;
//!
//! // ... later, or after a crash: load the last saved state and continue from it.
//! let saved: Saved<()> = save.load()?.expect("a checkpoint was written");
//! assert_eq!(saved.state.generation, 3);
//! let mut resumed = Qdsega::resume(PanTilt, LookAt, params(10), saved.state)?;
//! resumed.run(&mut [])?;
//! assert_eq!(resumed.state(), whole.state()); // the same records, population and streams
//! # Ok(())
//! # }
//! ```
//!
//! A run resumes exactly because its whole state — the population, both random streams,
//! the records — is in [`RunState`], which serialises to RON. A run with a lens
//! ([`Qdsega::with_lens`], [`engine::lens`](crate::engine::lens)) also records, every
//! generation, whether its subset of actions holds a path to the goal at all (the
//! closed-subset check of §4.4), from a move oracle of your own; it changes no learning
//! result.
//!
//! [`Levels`]: crate::engine::Levels
//! [`GaParams::initial`]: crate::engine::GaParams::initial
//! [`GaParams::generations`]: crate::engine::GaParams::generations
//! [`InitialPopulation`]: crate::engine::InitialPopulation
//! [`Qdsega::new`]: crate::engine::Qdsega::new
//! [`Space::new`]: crate::engine::Space::new
//! [`QTable`]: crate::qtable::QTable
//! [`Body`]: crate::engine::Body
//! [`Body::try_move`]: crate::engine::Body::try_move
//! [`Body::Physical`]: crate::engine::Body::Physical
//! [`Body::initial`]: crate::engine::Body::initial
//! [`Body::levels`]: crate::engine::Body::levels
//! [`GenerationRecord::gain`]: crate::engine::GenerationRecord::gain
//! [`MoveResult::Realised`]: crate::engine::MoveResult::Realised
//! [`MoveResult::Penalty`]: crate::engine::MoveResult::Penalty
//! [`LearningParams`]: crate::engine::LearningParams
//! [`LearningParams::penalty`]: crate::engine::LearningParams::penalty
//! [`LearningParams::exploration`]: crate::engine::LearningParams::exploration
//! [`LearningParams::alpha`]: crate::engine::LearningParams::alpha
//! [`LearningParams::gamma`]: crate::engine::LearningParams::gamma
//! [`LearningParams::p`]: crate::engine::LearningParams::p
//! [`LearningParams::weights`]: crate::engine::LearningParams::weights
//! [`LearningParams::k_f`]: crate::engine::LearningParams::k_f
//! [`GaParams`]: crate::engine::GaParams
//! [`Task`]: crate::engine::Task
//! [`Task::reward`]: crate::engine::Task::reward
//! [`Task::is_goal`]: crate::engine::Task::is_goal
//! [`Reward`]: crate::engine::Reward
//! [`Reward::total`]: crate::engine::Reward::total
//! [`fitness_of_table`]: crate::equations::fitness_of_table
//! [`Qdsega::generation`]: crate::engine::Qdsega::generation
//! [`Qdsega::run`]: crate::engine::Qdsega::run
//! [`Qdsega::final_behaviour`]: crate::engine::Qdsega::final_behaviour
//! [`Qdsega::with_lens`]: crate::engine::Qdsega::with_lens
//! [`GenerationOutcome`]: crate::engine::GenerationOutcome
//! [`GenerationRecord`]: crate::engine::GenerationRecord
//! [`Observer`]: crate::engine::Observer
//! [`Observer::stop`]: crate::engine::Observer::stop
//! [`Observer::observe_body`]: crate::engine::Observer::observe_body
//! [`QdsegaError`]: crate::engine::QdsegaError
//! [`ObserverError`]: crate::engine::ObserverError
//! [`Behaviour`]: crate::engine::Behaviour
//! [`RunState`]: crate::engine::RunState
//! [`Progress`]: crate::engine::Progress
//! [`Checkpoint`]: crate::engine::Checkpoint
//! [`CheckpointError`]: crate::engine::CheckpointError
//! [`WeightScheme`]: crate::engine::WeightScheme
//! [`RangeError`]: crate::config::RangeError
//! [`Validate`]: crate::config::Validate
//! [`rng::stream`]: crate::rng::stream
//! [`math`]: crate::math
//! [`eq1_update`]: crate::equations::eq1_update
//! [`eq23_normalise`]: crate::equations::eq23_normalise
//! [`eq4_fit_q`]: crate::equations::eq4_fit_q
//! [`eq5_fit_u`]: crate::equations::eq5_fit_u
//! [`eq6_fitness`]: crate::equations::eq6_fitness
