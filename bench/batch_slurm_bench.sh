#!/usr/bin/env bash
# Batch throughput on Slurm (docs/batch.md, "Throughput"): one manifest (the
# shipped example by default: 48 animated jobs) planned afresh and run
#   - locally, `tryon batch run --jobs 1` and `--jobs 2`;
#   - as a job array of 8 tasks (`tryon batch slurm --shards 8`, one CPU each);
#   - as the default layout, one task per job;
# on the single-node Slurm cluster of tests/batch/slurm_local_cluster.sh
# (root, slurm-wlm and munge; exit 77 without them). A cluster run is timed
# from sbatch to the array's end. Every run's report.json must equal the
# local --jobs 2 one. Prints a JSON object on stdout.
#
#   batch_slurm_bench.sh TRYON [MANIFEST]
set -euo pipefail
shopt -s inherit_errexit  # a failing step inside $(...) stops the script too

TRYON=$(readlink -f "$1")
HERE=$(dirname "$(readlink -f "$0")")
MANIFEST=$(readlink -f "${2:-$HERE/../data/examples/batch.json}")
NAME=batch_slurm_bench
TIMEOUT=${TIMEOUT:-1200}
# shellcheck source=../tests/batch/slurm_local_cluster.sh
source "$HERE/../tests/batch/slurm_local_cluster.sh"

now() { date +%s.%N; }
elapsed() { python3 -c "print(round($2 - $1, 2))"; }

local_run() {  # local_run JOBS: seconds
  local dir="$T/local-$1" t0 t1
  "$TRYON" -q batch plan "$MANIFEST" -o "$dir"
  t0=$(now)
  "$TRYON" -q batch run "$dir" --jobs "$1" 2>"$dir.log" || fail "local --jobs $1: batch run failed ($dir.log)"
  t1=$(now)
  "$TRYON" -q batch report "$dir" || true
  elapsed "$t0" "$t1"
}

cluster_run() {  # cluster_run NAME SHARDS: seconds (SHARDS 0: one task per job)
  local dir="$T/$1" script job t0 t1
  "$TRYON" -q batch plan "$MANIFEST" -o "$dir"
  script=$("$TRYON" -q batch slurm "$dir" --partition tryon --shards "$2")
  t0=$(now)
  job=$(sbatch --parsable "$script")
  job=${job%%;*}
  wait_for "array job $job" array_done "$job"
  t1=$(now)
  "$TRYON" -q batch report "$dir" || true
  cmp -s "$T/local-2/report.json" "$dir/report.json" || fail "$1: report.json differs from the local run"
  elapsed "$t0" "$t1"
}

L1=$(local_run 1)
say "local --jobs 1: $L1 s"
L2=$(local_run 2)
cmp -s "$T/local-1/report.json" "$T/local-2/report.json" || fail "local --jobs 1 and --jobs 2 reports differ"
say "local --jobs 2: $L2 s"
S8=$(cluster_run array-8 8)
say "Slurm, 8 tasks: $S8 s"
SN=$(cluster_run array-per-job 0)
say "Slurm, one task per job: $SN s"
JOBS=$(grep -c '"id": "[0-9a-f]\{16\}"' "$T/local-2/plan.json")
python3 - "$JOBS" "$L1" "$L2" "$S8" "$SN" "$(nproc)" <<'PY'
import json, sys
jobs, l1, l2, s8, sn, cpus = int(sys.argv[1]), *map(float, sys.argv[2:6]), int(sys.argv[6])
print(json.dumps({"jobs": jobs, "cpus": cpus, "local_jobs1_s": l1, "local_jobs2_s": l2,
                  "speedup_jobs2_over_jobs1": round(l1 / l2, 2), "slurm_8_tasks_s": s8,
                  "slurm_8_tasks_over_local_jobs2": round(s8 / l2, 2), "slurm_task_per_job_s": sn,
                  "slurm_task_per_job_over_local_jobs2": round(sn / l2, 2)}, indent=2))
PY
