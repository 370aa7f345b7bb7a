#!/usr/bin/env bash
# A single-node Slurm cluster on localhost, for real: starts munged, slurmctld
# and slurmd with every path in a temporary folder, runs a batch as a job
# array, cancels one array task while it runs, submits the array again, and
# checks that the merged report equals a single-machine run of the same plan.
# Stops the daemons it started by the pids in their pid files.
#
#   slurm_cluster.sh TRYON MANIFEST
#
# Exit 0 pass, 1 fail, 77 skip (slurm-wlm/munge missing or not root; under
# CI=true these are failures instead). Needs root (CI runs as root).
set -euo pipefail

TRYON=$(readlink -f "$1")
MANIFEST=$(readlink -f "$2")
NAME=slurm_cluster
# shellcheck source=slurm_local_cluster.sh
source "$(dirname "$(readlink -f "$0")")/slurm_local_cluster.sh"

# The single-machine reference.
"$TRYON" -q batch plan "$MANIFEST" -o "$T/reference"
"$TRYON" -q batch run "$T/reference" --jobs 2
set +e
"$TRYON" -q batch report "$T/reference"
REF_RC=$?
set -e
[ $REF_RC -eq 0 ] || [ $REF_RC -eq 3 ] || fail "reference report exit code $REF_RC"
say "single-machine reference done (report exit $REF_RC)"

# The cluster run: 4 array tasks, one at a time. Task 0 runs jobs 0, 4, 8,
# 12; we hold job 0's lock, so task 0 is surely running (waiting for the
# lock) when it is cancelled, whatever the machine's speed.
"$TRYON" -q batch plan "$MANIFEST" -o "$T/cluster"
FIRST=$(grep -o '"id": "[0-9a-f]*"' "$T/cluster/plan.json" | head -n 1 | cut -d'"' -f4)
[ -n "$FIRST" ] || fail "no job id in plan.json"
command -v flock >/dev/null 2>&1 || fail "flock (util-linux) not found"
# One process (the subshell, exec'ed into sleep) holds the lock, so killing it releases it.
(exec 9>"$T/cluster/locks/$FIRST.lock" && flock 9 && exec sleep 600) &
HOLDER=$!
SCRIPT=$("$TRYON" -q batch slurm "$T/cluster" --partition tryon --max-parallel 1 --shards 4)
[ -f "$SCRIPT" ] || fail "tryon batch slurm printed no script path"
JOB=$(sbatch --parsable "$SCRIPT") || fail "sbatch failed"
JOB=${JOB%%;*}
task0_running() { squeue -h -j "$JOB" -t RUNNING -o %K 2>/dev/null | grep -qx 0; }
wait_for "array task 0 to run" task0_running
scancel "${JOB}_0"
say "array job $JOB submitted, task 0 cancelled while running"
# The rest need not wait for each other (the script's %1 only served the
# cancel); speed only, so its status (non-zero for the finished task 0) is ignored.
scontrol update JobId="$JOB" ArrayTaskThrottle=0 >/dev/null 2>&1 || true
wait_for "array job $JOB to finish" array_done "$JOB"
kill "$HOLDER"
wait "$HOLDER" 2>/dev/null || true
HOLDER=""

set +e
"$TRYON" -q batch report "$T/cluster"
MID_RC=$?
set -e
MISSING=$(grep -o '"missing": [0-9]*' "$T/cluster/report.json" | grep -o '[0-9]*$')
say "array job $JOB finished; after cancelling task 0: $MISSING jobs without result (report exit $MID_RC)"
[ "$MISSING" -gt 0 ] || fail "cancelling task 0 left no job undone (it finished before scancel)"
[ $MID_RC -eq 4 ] || fail "report of the incomplete run exited $MID_RC, expected 4"

# Submitting again runs only what is missing.
DONE_BEFORE=$(grep -c '^done ' "$T/cluster/journal.log")
JOB2=$(sbatch --parsable "$SCRIPT") || fail "second sbatch failed"
JOB2=${JOB2%%;*}
scontrol update JobId="$JOB2" ArrayTaskThrottle=0 >/dev/null 2>&1 || true
wait_for "array job $JOB2 to finish" array_done "$JOB2"
DONE_AFTER=$(grep -c '^done ' "$T/cluster/journal.log")
say "array job $JOB2 (resubmission) finished"
[ $((DONE_AFTER - DONE_BEFORE)) -eq "$MISSING" ] ||
  fail "resubmission completed $((DONE_AFTER - DONE_BEFORE)) jobs, expected the $MISSING missing ones"

set +e
"$TRYON" -q batch report "$T/cluster"
RC=$?
set -e
[ $RC -eq $REF_RC ] || fail "cluster report exit code $RC, reference $REF_RC"
cmp "$T/reference/report.json" "$T/cluster/report.json" || fail "report.json differs from the single-machine run"
cmp "$T/reference/junit.xml" "$T/cluster/junit.xml" || fail "junit.xml differs from the single-machine run"
no_timings() { sed '/<!-- timings:begin -->/,/<!-- timings:end -->/d' "$1"; }
cmp <(no_timings "$T/reference/report.html") <(no_timings "$T/cluster/report.html") ||
  fail "report.html (timings aside) differs from the single-machine run"
say "PASS: array job $JOB with task 0 cancelled, resubmitted as $JOB2 ($MISSING jobs), reports equal"
