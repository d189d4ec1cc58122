#!/usr/bin/env bash
# One run of a study (a Snakemake job): continues RUN_DIR from its checkpoint when it has
# one, else starts the scene afresh in an empty RUN_DIR; then dem-analyze and the figures
# when asked for. At the end it writes META: where and when it ran, under which load.
# Usage: run_one.sh APP SCENE RUN_DIR THREADS ANALYZER FIGURES META
#   ANALYZER: the dem-analyze binary, or - for none; FIGURES: 1 to draw scripts/figures.py
set -euo pipefail
app=$1 scene=$2 dir=$3 threads=$4 analyzer=$5 figures=$6 meta=${7:-/dev/null}
root=$(cd "$(dirname "$0")/.." && pwd)
load() { cut -d' ' -f1 /proc/loadavg; }
start=$(date -u +%FT%TZ) load_start=$(load) t0=$(date +%s.%N)
echo "[study] $(hostname -s) $start ${SLURM_JOB_ID:+slurm job $SLURM_JOB_ID, }run $dir, $threads threads"
if [ -f "$dir/checkpoint.bin" ]; then
  echo "[study] resuming from $dir/checkpoint.bin"
  "$app" --resume "$dir" --threads "$threads" --no-figures
else
  rm -rf "$dir"
  "$app" "$scene" -o "$dir" --threads "$threads" --no-figures
fi
# The app wrote summary.json last; the analysis merges into it.
if [ "$analyzer" != - ]; then "$analyzer" "$dir" --quiet --no-vtk; fi
if [ "$figures" = 1 ]; then DEM_ANALYZE=$analyzer /usr/bin/python3 "$root/scripts/figures.py" "$dir" --no-analyze; fi
end=$(date -u +%FT%TZ)
printf '{"host": "%s", "slurm_job": "%s", "threads": %s, "start": "%s", "end": "%s", "wall": %.3f, "load_start": %s, "load_end": %s}\n' \
  "$(hostname -s)" "${SLURM_JOB_ID:-}" "$threads" "$start" "$end" "$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')" "$load_start" "$(load)" > "$meta"
echo "[study] done $end"
