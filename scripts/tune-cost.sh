#!/usr/bin/env bash
# A tune's cost, batch by batch, from its committed manifests alone: when each batch
# started, its wall time (run.ron) and its runs (runs.csv), as CSV.
#   scripts/tune-cost.sh TUNE_DIR OUT.csv           write it (TUNE_DIR: <out>/<NAME>/tune)
#   scripts/tune-cost.sh --check TUNE_DIR OUT.csv   exit 1 when OUT.csv is not what the manifests give
set -euo pipefail
check=false
if [[ "${1:-}" == --check ]]; then check=true; shift; fi
if [[ $# -ne 2 || ! -d "$1" ]]; then
    echo "usage: $0 [--check] TUNE_DIR OUT.csv" >&2
    exit 2
fi
dir=$1 out=$2
table() {
    echo "batch,started,wall_seconds,runs"
    for b in "$dir"/batch-*/; do
        manifest="$b/run.ron"
        [[ -f "$manifest" ]] || { echo "$0: $manifest: an unfinished batch" >&2; exit 1; }
        started=$(grep -m1 -o 'started: "[^"]*"' "$manifest" | cut -d'"' -f2)
        wall=$(grep -m1 -o 'wall_seconds: [0-9.]*' "$manifest" | cut -d' ' -f2)
        runs=$(($(wc -l < "$b/runs.csv") - 1))
        echo "$(basename "$b"),$started,$wall,$runs"
    done
}
if $check; then
    if ! cmp -s <(table) "$out"; then
        echo "$out differs from the manifests of $dir: run $0 $dir $out" >&2
        exit 1
    fi
else
    table > "$out.tmp" && mv "$out.tmp" "$out"
fi
