#!/usr/bin/env bash
# Run one reproduction as a Slurm job array: array task K of N runs the K-th of N slices of
# the reproduction's runs (`qdsega reproduce NAME --shard K/N`); every run is seeded from
# its own spec, so the slices do not depend on N or on the machine they land on. When all
# tasks are done, merge the shards into exactly the files of a single run:
#
#   jobid=$(sbatch --parsable --array=1-8 scripts/slurm-shards.sbatch study)
#   sbatch --dependency=afterok:$jobid --wrap "qdsega merge --out reproductions shards/study/*"
#
# NAME defaults to `study`; the shards go to shards/NAME/K.
#SBATCH --job-name=qdsega-shard
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=qdsega-shard-%A-%a.log
set -euo pipefail
name=${1:-study}
k=${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=1-N}
n=${SLURM_ARRAY_TASK_COUNT:?submit with sbatch --array=1-N}
min=${SLURM_ARRAY_TASK_MIN:-1}
if [ "$min" != 1 ]; then
    echo "the array must start at 1 (--array=1-N), it starts at $min" >&2
    exit 2
fi
exec qdsega reproduce "$name" --shard "$k/$n" --out "shards/$name/$k" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet
