#!/usr/bin/env bash
# Instruction profiles of the five reproductions under callgrind (valgrind's instruction
# counter: the same binary and inputs give the same counts on a busy machine). Each runs a
# reduced config of this folder (the study: shard 1 of 40 of its run set) on one thread,
# then prints the ten functions of most self instructions, inlined copies summed by name.
#
#   benches/profile/run.sh [OUT [NAME ...]]    (OUT defaults to target/profile)
#
# QDSEGA_BIN=FILE profiles that binary instead of building target/release/qdsega (a copy of a
# committed build, so that building on while the profiles run cannot change what they count).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-target/profile}
shift || true
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(handstand reachable snake study bodyimage)
command -v valgrind >/dev/null || { echo "run.sh: valgrind is not installed (Debian: apt-get install valgrind)" >&2; exit 2; }
bin=${QDSEGA_BIN:-}
if [ -z "$bin" ]; then
  cargo build --release --locked --bin qdsega
  bin=target/release/qdsega
fi
mkdir -p "$out"
for name in "${names[@]}"; do
  case $name in
    study) args=(--shard 1/40) ;;
    handstand | reachable | snake | bodyimage) args=(--config "benches/profile/$name.ron") ;;
    *) echo "run.sh: no profile named $name" >&2; exit 2 ;;
  esac
  rm -rf "$out/runs/$name"
  RAYON_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out/$name.cg" \
    "$bin" reproduce "$name" "${args[@]}" --jobs 1 -q --out "$out/runs" 2>"$out/$name.log"
  # "count (pct) file:function [binary]" lines; summed by function, as inlining splits them by file.
  ann=$(callgrind_annotate --inclusive=no --auto=no --threshold=100 "$out/$name.cg")
  total=$(awk '/PROGRAM TOTALS/ { gsub(",", "", $1); print $1 }' <<<"$ann")
  {
    echo "$name: $total instructions"
    awk '/ \([ 0-9.]+%\)  / && !/PROGRAM TOTALS/ {
           n = $1; gsub(",", "", n)
           f = $0; sub(/^[^)]*\)  /, "", f); sub(/ \[[^]]*\]$/, "", f); sub(/^[^:]*:/, "", f)
           sum[f] += n
         }
         END { for (f in sum) printf "%.0f\t%s\n", sum[f], f }' <<<"$ann" |
      # awk, not head: head's early exit would end sort with SIGPIPE, which pipefail makes fatal.
      sort -t$'\t' -k1,1nr -k2,2 | awk 'NR <= 10' |
      awk -F'\t' -v total="$total" '{ printf "  %16.0f  %6.2f%%  %s\n", $1, 100 * $1 / total, $2 }'
  } | tee "$out/$name.top10.txt"
done
