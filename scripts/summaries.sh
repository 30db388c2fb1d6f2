#!/usr/bin/env bash
# The summaries REPORT.md's tables format: medians, largest values and counts of committed
# per-run CSV files, each made by `examples/summarise.rs` from the files named here, and
# round 3's selection (`examples/tune_select.rs`).
#
#   scripts/summaries.sh           write them
#   scripts/summaries.sh --check   exit 1 when a committed summary differs from its files (.ci/run)
set -euo pipefail
cd "$(dirname "$0")/.."
check=false
[[ "${1:-}" == --check ]] && check=true
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
status=0
summary() {
  local out=$1
  shift
  if $check; then
    cargo run --locked -q --example summarise -- "$tmp/out.csv" "$@" 2>/dev/null
    if ! cmp -s "$tmp/out.csv" "$out"; then
      echo "$out differs from what its files give: run scripts/summaries.sh" >&2
      status=1
    fi
  else
    cargo run --locked -q --example summarise -- "$out" "$@"
  fi
}
snake=reproductions/snake
dev=reproductions/bodyimage/round2-dev
# Round 1's diagnosis of the snake's speed: medians over the 20 held-out seeds.
summary $snake/summaries/diagnosis.csv --by round,rule --where round:1 \
  --cols qdsega_rest_m,qdsega_continuous_m,population_beam_rest_m,best_wave_rest_m,best_wave_continuous_m,best_undulation_m \
  shipped=$snake/diagnosis.csv paper-literal=$snake/variants/paper-literal/snake/diagnosis.csv
# The best wave cycle of each period K.
summary $snake/summaries/cycles.csv --by period --cols rest_progress_m,continuous_progress_m \
  shipped=$snake/cycles.csv
# The snake study of round 1 (development seeds 100-109), per arm.
summary $snake/summaries/study.csv --by arm --cols s2,fraction_of_best_undulation \
  dev=$snake/study/dev.csv continuous=$snake/study/dev-continuous.csv
# What caps the snake's speed: the best wave cycle and the rule's undulation at each step time
# and torque limit, best over the ramps (and via-point slopes), per rule and tolerance.
summary $snake/summaries/grid.csv --by rule,tolerance_deg,step_time,torque_limit \
  --cols best_wave_m_per_s,undulation_rule_m_per_s,undulation_free_m_per_s grid=$snake/rules/grid.csv
# Snake round 2's screening: stage 1 (development seeds 110-119; the continuous arms 110-113)
# and stage 2 (120-139), per arm.
r2=$snake/round2
stage1=(stage1=$r2/stage1.csv combinations=$r2/stage1-combinations.csv
  combinations2=$r2/stage1-combinations2.csv continuous=$r2/stage1-continuous.csv)
summary $r2/summaries/stage1.csv --by arm --cols s1,s2,s3 "${stage1[@]}"
summary $r2/summaries/stage1_speed.csv --by arm --cols fraction_of_rule_undulation "${stage1[@]}"
summary $r2/summaries/stage2.csv --by arm --cols s1,s2,s3 stage2=$r2/stage2.csv
summary $r2/summaries/stage2_speed.csv --by arm --cols fraction_of_rule_undulation stage2=$r2/stage2.csv
# Body image round 2's development runs (seeds 100-104) and its bang-bang gaits at 0.05 s.
summary $dev/learn_summary.csv --by learner,n_links --cols success,progress_m,entries dev=$dev/learn.csv
summary $dev/gaits_summary.csv --by n_links --cols progress_m --where interval_s:0.05 dev=$dev/gaits.csv
# Round 3's F7 search: per rung and promotion, the trials' learning steps (minus the
# measure), runs realising the handstand and episodes a generation.
summary reproductions/study/round3/summaries/trials.csv --by rung,promoted \
  --cols measure,greedy_realised,qdsega.learning.episodes,qdsega.ga.population \
  f7=reproductions/study/round3/handstand/tune/trials.csv
summary reproductions/study/round3b/summaries/trials.csv --by rung,promoted \
  --cols measure,greedy_realised,qdsega.learning.episodes,qdsega.ga.population \
  f7g=reproductions/study/round3b/handstand/tune/trials.csv
# Rounds 3 and 3b's selections: the registered rule applied to each search's trials.csv.
f7_claims=F7,gain0_gen1,grows_to_gen2,first_success_gen2,shrinks_gain_kept,peak_8k_12k,greedy_realised
for r3 in reproductions/study/round3 reproductions/study/round3b; do
  if $check; then
    cargo run --locked -q --example tune_select -- $r3/handstand/tune/trials.csv 2 $f7_claims "$tmp/selection.csv" 2>/dev/null
    if ! cmp -s "$tmp/selection.csv" $r3/selection.csv; then
      echo "$r3/selection.csv differs from what trials.csv gives: run scripts/summaries.sh" >&2
      status=1
    fi
  else
    cargo run --locked -q --example tune_select -- $r3/handstand/tune/trials.csv 2 $f7_claims $r3/selection.csv
  fi
done
exit $status
