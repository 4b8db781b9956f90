#!/usr/bin/env bash
# Plan every job in a folder and collect the KRL programs as artefacts.
#
#   examples/plan_all.sh [JOBS_DIR] [OUT_DIR] [WORKERS]
#
# JOBS_DIR  folder searched for */job.aml            (default: jobs)
# OUT_DIR   where each job's outputs go, OUT_DIR/<job name>/   (default: build)
# WORKERS   parallel worker processes                  (default: number of CPUs)
# RMP_PLAN_ARGS  extra options for `rmp plan`, e.g. "--objective mean --time-limit 30"
#
# Exit code: rmp's worst exit code over all jobs (0 all planned, 2 a bad job, 3 an infeasible
# job, 1 an internal error); every good job's outputs are written even when another job fails.
# A JSON Lines summary (one line per job) is kept in OUT_DIR/summary.jsonl, and every job's
# program is checked with `rmp verify` before it counts as an artefact.
set -uo pipefail

jobs_dir=${1:-jobs}
out_dir=${2:-build}
workers=${3:-$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)}
rmp_cmd=${RMP:-rmp}

shopt -s nullglob
jobs=("$jobs_dir"/*/job.aml)
if [ ${#jobs[@]} -eq 0 ]; then
  echo "plan_all: no */job.aml under $jobs_dir" >&2
  exit 2
fi
mkdir -p "$out_dir"

# shellcheck disable=SC2086  # RMP_PLAN_ARGS is a list of options
$rmp_cmd plan "${jobs[@]}" --out "$out_dir" --workers "$workers" --json --quiet ${RMP_PLAN_ARGS:-} \
  >"$out_dir/summary.jsonl"
status=$?

# Verify every program that was written (a program that fails verification fails the batch).
for job in "${jobs[@]}"; do
  while IFS= read -r src; do
    if ! $rmp_cmd verify "$src" --job "$job" >/dev/null; then
      echo "plan_all: verification failed: $src" >&2
      [ "$status" -eq 0 ] && status=3
    fi
  done < <(python3 - "$out_dir/summary.jsonl" "$job" <<'PY'
import json, sys
from pathlib import Path
summary, job = sys.argv[1], Path(sys.argv[2]).resolve()
for line in Path(summary).read_text().splitlines():
    rec = json.loads(line)
    if Path(rec.get("job_file", "")).resolve() == job and rec.get("exit_code") == 0:
        print(Path(rec["out_dir"]) / (rec["program"] + ".src"))
PY
)
done

echo "plan_all: exit code $status ($(wc -l <"$out_dir/summary.jsonl") jobs, outputs in $out_dir)" >&2
exit "$status"
