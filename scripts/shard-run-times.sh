#!/usr/bin/env bash
# Per shard of a sharded run: when it started (its shard.ron) and when its runs below and
# from index FIRST finished (each record's file time in work/runs/), as CSV on stdout, to
# split a run set's cost between its parts (e.g. a budget arm planned last). Times are
# seconds since the shard's start. Read the shards before anything touches their files.
#   scripts/shard-run-times.sh FIRST SHARD_DIR...   (SHARD_DIR: a shard's <out>/<name>/)
set -euo pipefail
if [[ $# -lt 2 || ! "$1" =~ ^[0-9]+$ ]]; then
    echo "usage: $0 FIRST SHARD_DIR..." >&2
    exit 2
fi
first=$1
shift
echo "shard,runs_before,runs_from,before_done_s,from_done_s,wall_s"
for dir in "$@"; do
    manifest="$dir/shard.ron"
    [[ -f "$manifest" ]] || { echo "$0: $manifest: no shard manifest (a finished shard?)" >&2; exit 1; }
    [[ -d "$dir/work/runs" ]] || { echo "$0: $dir/work/runs: no records" >&2; exit 1; }
    shard=$(grep -m1 -o 'shard: [0-9]*' <(sed -n '/ran: (/,$p' "$manifest") | grep -o '[0-9]*')
    started=$(grep -o 'started: "[^"]*"' "$manifest" | tail -1 | cut -d'"' -f2)
    wall=$(grep -o 'wall_seconds: [0-9.]*' "$manifest" | tail -1 | cut -d' ' -f2)
    t0=$(date -u -d "$started" +%s)
    for f in "$dir"/work/runs/*.ron; do
        i=$(basename "$f" .ron)
        echo "$((10#$i)) $(stat -c %Y "$f")"
    done | awk -v first="$first" -v t0="$t0" -v shard="$shard" -v wall="$wall" '
        { if ($1 < first) { nb++; if ($2 > b) b = $2 } else { nf++; if ($2 > f) f = $2 } }
        END { printf "%s,%d,%d,%d,%s,%s\n", shard, nb, nf, b - t0, (nf ? f - t0 : ""), wall }'
done
