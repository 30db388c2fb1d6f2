#!/usr/bin/env bash
# The instruction-count gate: runs the iai-callgrind benches of this folder (the kernels and
# one small reproduction) and compares each benchmark's instruction count with baseline.txt.
# A count more than 3% above its baseline fails; so does a benchmark without a baseline.
#
#   benches/counts/run.sh           compare with baseline.txt (exit 1 on a regression)
#   benches/counts/run.sh --save    write the counts of this build to baseline.txt
#
# Needs valgrind and the runner of the same version as the iai-callgrind dependency:
#   apt-get install valgrind; cargo install iai-callgrind-runner --version 0.16.1 --locked
set -euo pipefail
cd "$(dirname "$0")/../.."
here=benches/counts
command -v valgrind >/dev/null || { echo "run.sh: valgrind is not installed (Debian: apt-get install valgrind)" >&2; exit 2; }
command -v iai-callgrind-runner >/dev/null ||
  { echo "run.sh: iai-callgrind-runner is not installed (cargo install iai-callgrind-runner --version 0.16.1 --locked)" >&2; exit 2; }
cargo build --release --locked --bin qdsega
export QDSEGA_BIN=$PWD/target/release/qdsega
out=$(mktemp)
trap 'rm -f "$out" "$out.counts"' EXIT
cargo bench --locked -p qdsega-counts 2>&1 | tee "$out"
# "group::bench id:args" heads a block; its "  Instructions:  N|..." line holds the count.
awk '/^[^ ]/ { id = $1 " " $2 } /^  Instructions:/ { n = $2; sub(/\|.*/, "", n); print id "\t" n }' "$out" |
  sort > "$out.counts"
[ -s "$out.counts" ] || { echo "run.sh: no instruction counts in the bench output" >&2; exit 2; }
if [ "${1:-}" = --save ]; then
  { echo "# benchmark<TAB>instructions (benches/counts/run.sh --save)"; cat "$out.counts"; } > "$here/baseline.txt.tmp"
  mv "$here/baseline.txt.tmp" "$here/baseline.txt"
  echo "run.sh: $(wc -l < "$out.counts") counts saved to $here/baseline.txt"
  exit 0
fi
awk -F'\t' '
  FNR == NR { if ($0 !~ /^#/) base[$1] = $2; next }
  {
    if (!($1 in base)) { printf "NO BASELINE  %s  %s\n", $1, $2; bad = 1; next }
    change = 100 * ($2 - base[$1]) / base[$1]
    flag = change > 3 ? "REGRESSION" : "ok"
    if (change > 3) bad = 1
    printf "%-10s  %s  %s -> %s (%+.2f%%)\n", flag, $1, base[$1], $2, change
  }
  END { exit bad }' "$here/baseline.txt" "$out.counts"
