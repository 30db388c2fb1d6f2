//! Run kinds: the typed runs the reproductions are made of, each a spec ([`qdsega_runset::Run`]:
//! everything one run needs) with its own record; and what the reproductions built on the
//! arm share: the handstand config ([`arm_config`]) and the row of one QDSEGA run of the arm
//! with its claims ([`arm_row`]).
//!
//! | kind | what one run does | used by |
//! |---|---|---|
//! | [`arm::ArmRun`] | QDSEGA on the handstand arm (§6), diagnosed by the lens | handstand, study |
//! | [`witness::WitnessRun`] | the planner's feasibility witness at a limit (§6.1) | handstand, reachable, study |
//! | [`shaped_witness::ShapedWitnessRun`] | a witness, the straight swing-up's check and the reward's returns along the witness | bodyimage |
//! | [`witness::CriticalLimitRun`] | bounds on the critical limit | reachable, study |
//! | [`reduced::BfsRun`] | the exact fewest moves of a reduced arm | reachable, study, bodyimage |
//! | [`reduced::ReducedArmRun`] | QDSEGA on a reduced arm, against that optimum | reachable, study |
//! | [`crosscheck::CrossCheckRun`] | a handstand run checked by the LP and the SOCP bound | reachable |
//! | [`crosscheck::OneMoveRun`] | one-move stepping stones among random configurations | reachable |
//! | [`snake::SnakeSeedRun`] | QDSEGA on the snake (§7) and where its gait stands | snake |
//! | [`snake::WaveCycleRun`], [`snake::PoolBeamRun`] | the best gaits the action set allows | snake |
//! | [`snake::GaitRun`] | one lateral undulation of the baseline grid | snake |
//! | [`snake::RuleDiagnosisRun`] | the best wave cycle and undulation under one realisation rule | snake |
//! | [`learner::LearnerRun`] | one learner of the body-image measurement | bodyimage |
//! | [`snake_learner::SnakeLearnerRun`] | one snake learner of the body-image measurement's snake runs | bodyimage |
//! | [`policy_learner::PolicyLearnerRun`] | one run of a round-3 policy learner (ARS, CMA-ES) on the snake | bodyimage |

pub mod arm;
pub mod arm_config;
pub mod arm_row;
pub mod crosscheck;
pub mod f7;
pub mod learner;
pub mod policy_learner;
pub mod reduced;
pub mod shaped_witness;
pub mod snake;
pub mod snake_learner;
pub mod witness;
