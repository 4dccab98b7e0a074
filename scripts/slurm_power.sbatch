#!/usr/bin/env bash
# A Z-COACH power study as a Slurm job array (issue 24): array task K of N runs shard K/N,
# the same shards scripts/ray_study.py gives Ray, so the merged result is byte for byte one
# machine's. For labs on an HPC cluster without Ray.
#
#   export ZCOACH=/shared/bin/zcoach OUT=/shared/power-1
#   jobid=$(sbatch --parsable --array=1-16 --export=ALL,SHARDS=16 scripts/slurm_power.sbatch \
#             --studies 100 --sizes 10,20,50,100 --models none,practice,proximal)
#   sbatch --dependency=afterok:$jobid --wrap "$ZCOACH study power --merge $OUT > $OUT/power.txt"
#
# OUT must be a filesystem every node reaches. Each task writes into an attempt directory of
# its own (OUT/.attempts/shard-K-of-N/job-JOB) and moves only a finished file into OUT, so a
# task that fails, times out or is preempted (--requeue) leaves nothing the merge reads; a
# shard already in OUT is not run again. The merge names any shard still missing.
#
# Not run here: this machine has no Slurm. Its logic was run by hand with SLURM_ARRAY_TASK_ID
# and SLURM_JOB_ID set (README, "Studies beyond one machine").
#SBATCH --job-name=zcoach-power
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --requeue
set -euo pipefail
: "${ZCOACH:?set ZCOACH to the zcoach binary every node reaches}"
: "${OUT:?set OUT to the shared directory the shards go to}"
: "${SHARDS:?set SHARDS to the array size (--export=ALL,SHARDS=N)}"
k="${SLURM_ARRAY_TASK_ID:?not a Slurm array task}"
name="power-shard-$k-of-$SHARDS.parquet"
if [ -f "$OUT/$name" ]; then
  echo "shard $k/$SHARDS: kept ($OUT/$name)"
  exit 0
fi
work="$OUT/.attempts/shard-$k-of-$SHARDS/job-${SLURM_JOB_ID:-0}-${SLURM_RESTART_COUNT:-0}"
mkdir -p "$work"
"$ZCOACH" study power "$@" --shard "$k/$SHARDS" --out "$work" --jobs "${SLURM_CPUS_PER_TASK:-1}"
mv "$work/$name" "$OUT/$name"
rm -rf "$work"
echo "shard $k/$SHARDS: $OUT/$name"
