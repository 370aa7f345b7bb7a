# A single-node Slurm cluster on localhost, for real, sourced by
# tests/batch/slurm_cluster.sh (the test) and bench/batch_slurm_bench.sh
# (the benchmark): checks the tools (skip, exit 77, without them or root,
# except under CI=true), starts munged, slurmctld and slurmd with every path
# in a temporary folder $T, waits for the node, and on exit stops the daemons
# by the pids in their pid files and removes $T.
#
# The caller sets NAME (its name in messages) and may set TIMEOUT (seconds
# for each wait, default 180) and HOLDER (a pid killed on exit); it gets
# say, fail, wait_for, array_done, $T and $SLURM_CONF.
TIMEOUT=${TIMEOUT:-${TRYON_SLURM_TIMEOUT:-180}}  # seconds for each wait

START_MS=$(($(date +%s%N) / 1000000))
NAME=${NAME:-slurm}
say() { echo "${NAME}: [$(($(date +%s%N) / 1000000 - START_MS)) ms] $*" >&2; }
fail() { say "FAIL: $*"; exit 1; }
skip() {
  if [ "${CI:-}" = "true" ]; then fail "$* (CI=true: a missing Slurm is a failure)"; fi
  say "SKIP: $*"
  exit 77
}

for tool in munged munge unmunge slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$tool" >/dev/null 2>&1 || skip "$tool not found (apt-get install slurm-wlm munge)"
done
[ "$(id -u)" = 0 ] || skip "needs root (the daemons run as root and munge)"
id munge >/dev/null 2>&1 || skip "no munge user (apt-get install munge)"

T=$(mktemp -d /tmp/tryon-slurm.XXXXXX)
chmod 755 "$T"

stop_pidfile() {  # stop_pidfile FILE: TERM, then KILL after 10 s
  local f=$1 pid
  [ -s "$f" ] || return 0
  pid=$(cat "$f")
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 100); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  kill -9 "$pid" 2>/dev/null || true
}
HOLDER=${HOLDER:-}
cleanup() {
  local rc=$?
  set +e  # stop everything even if one step fails
  [ -n "$HOLDER" ] && kill "$HOLDER" 2>/dev/null
  # Cancel what is still queued or running (a failure mid-test) and let the
  # step daemons finish before their slurmd goes, or they would linger.
  if [ -s "$T/slurmctld.pid" ] && [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then
    scancel --full $(squeue -h -o %A 2>/dev/null | sort -u) 2>/dev/null
    for _ in $(seq 100); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  stop_pidfile "$T/slurmd.pid"
  stop_pidfile "$T/slurmctld.pid"
  stop_pidfile "$T/munge/munged.pid"
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    for log in "$T"/slurmctld.log "$T"/slurmd.log "$T"/munge/munged.log; do
      [ -f "$log" ] && { echo "--- $log (last lines)" >&2; tail -n 15 "$log" >&2; }
    done
  fi
  rm -rf "$T"
  exit $rc
}
trap cleanup EXIT

# munge: our own key (in a private folder), socket, pid, log and seed files
# (in a folder everyone may traverse, as munged requires for its socket).
mkdir -p "$T/munge-key" "$T/munge"
dd if=/dev/urandom of="$T/munge-key/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$T/munge-key" "$T/munge"
chmod 700 "$T/munge-key"
chmod 400 "$T/munge-key/munge.key"
chmod 755 "$T/munge"
SOCKET="$T/munge/munge.socket"
runuser -u munge -- munged --socket="$SOCKET" --key-file="$T/munge-key/munge.key" \
  --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" --seed-file="$T/munge/munged.seed" \
  || fail "munged did not start"
munge -n --socket="$SOCKET" | unmunge --socket="$SOCKET" | grep -q "STATUS: *Success" || fail "munge -n | unmunge"

# Slurm: one node, one partition, everything under $T.
HOST=$(hostname -s)
PORT=$((20000 + ($$ % 5000) * 2))
mkdir -p "$T/state" "$T/spool"
cat > "$T/slurm.conf" <<EOF
ClusterName=tryontest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=tryon Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$T/slurm.conf"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"

wait_for() {  # wait_for WHAT COMMAND...: until COMMAND succeeds, at most $TIMEOUT s
  local what=$1
  shift
  for _ in $(seq $((TIMEOUT * 5))); do
    if "$@"; then return 0; fi
    sleep 0.2
  done
  fail "timed out after $TIMEOUT s waiting for $what"
}
node_idle() { sinfo -h -N -o %t 2>/dev/null | grep -qx "idle"; }
wait_for "the node to be idle" node_idle
say "cluster up: node $HOST idle"
array_done() { [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; }
