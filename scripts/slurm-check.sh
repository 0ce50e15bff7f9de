#!/usr/bin/env bash
# docs/slurm.md's recipe on a real Slurm: a single-node cluster started in a
# private directory (munged, slurmctld, slurmd from Debian's slurm-wlm and
# munge, installed where missing; no systemd; proctrack/linuxproc; a
# partition oversubscribed four times so whole arrays run at once), the
# recipe's scripts/slurm/sweep.sbatch and report.sbatch run as a 6-task
# array on a small spec, then the faults a busy cluster brings: scancel and
# resubmission (with the report job's acrl status gate), scontrol requeue,
# kill -9 of a task's acrl, the same array submitted twice at once, and a
# time limit. After each, the report must equal, byte for byte, the report
# of the same spec swept by one process (but for the provenance each
# records of how it was made), and `acrl status` must say what the
# directories hold. Every daemon started is stopped, by PID, on every way
# out. Prints a table of the rounds; exits non-zero if any fails.
#
# Usage: scripts/slurm-check.sh   (as root, or with sudo for the install)
#   ACRL=path/to/acrl: the binary to check [default: target/release/acrl,
#   built if missing]. KEEP=1 keeps the private directory; ROUNDS="plain
#   requeue" runs only those rounds (the functions below).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
export PATH="$PATH:/usr/sbin:/sbin"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "slurm-check: installing slurm-wlm munge" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq slurm-wlm munge >/dev/null
fi
if [ -z "${ACRL:-}" ]; then
  ACRL=$repo/target/release/acrl
  [ -x "$ACRL" ] || cargo build --release -p acrl-gpu-sweep --bin acrl
fi
ACRL=$(readlink -f "$ACRL")
export ACRL

W=$(mktemp -d /tmp/acrl-slurm-check.XXXXXX)
stop_daemons() {
  local rc=$?
  set +e
  [ -f "$W/slurmctld.conf.ok" ] && SLURM_CONF=$W/slurm.conf scancel --quiet --user="$(id -un)" 2>/dev/null
  for d in slurmd slurmctld munged; do
    if [ -f "$W/$d.pid" ]; then
      pid=$(cat "$W/$d.pid")
      kill "$pid" 2>/dev/null
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null
    fi
  done
  # A task's acrl outlives a killed slurmd only as an orphan of this check.
  pkill -9 -f "$W/" 2>/dev/null
  pkill -9 -f "acrl sweep specs/check.toml" 2>/dev/null
  if [ "$rc" -ne 0 ]; then
    echo "slurm-check: failed; the daemons' logs:" >&2
    tail -n 20 "$W"/log/*.log 2>/dev/null >&2
  fi
  if [ "${KEEP:-0}" = 1 ]; then echo "slurm-check: kept $W" >&2; else rm -rf "$W"; fi
  exit "$rc"
}
trap stop_daemons EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP

# --- the cluster ---------------------------------------------------------
mkdir -p "$W"/{munge,state,spool,log}
chmod 700 "$W/munge"
head -c 1024 /dev/urandom >"$W/munge/munge.key"
chmod 600 "$W/munge/munge.key"
munged -F -f --socket="$W/munge/socket" --key-file="$W/munge/munge.key" \
  --pid-file="$W/munge/munged.pidfile" --seed-file="$W/munge/seed" \
  --log-file="$W/log/munged.log" >"$W/log/munged.out" 2>&1 &
echo $! >"$W/munged.pid"
host=$(hostname -s)
cpus=$(nproc)
mem=$(($(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) / 2))
# Ports away from Slurm's defaults, so a cluster already on this machine is
# left alone.
port=$((20000 + RANDOM % 20000))
cat >"$W/slurm.conf" <<EOF
ClusterName=acrlcheck
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
AuthType=auth/munge
AuthInfo=socket=$W/munge/socket
CredType=cred/munge
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pidfile
SlurmdPidFile=$W/slurmd.pidfile
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
EOF
export SLURM_CONF=$W/slurm.conf
for _ in $(seq 50); do [ -S "$W/munge/socket" ] && break; sleep 0.1; done
slurmctld -D -i >"$W/log/slurmctld.out" 2>&1 &
echo $! >"$W/slurmctld.pid"
touch "$W/slurmctld.conf.ok"
sleep 1
slurmd -D >"$W/log/slurmd.out" 2>&1 &
echo $! >"$W/slurmd.pid"
for _ in $(seq 100); do
  sinfo -h -o %T 2>/dev/null | grep -qx idle && break
  sleep 0.2
done
sinfo -h -o %T | grep -qx idle || { echo "slurm-check: the node never became idle" >&2; exit 1; }
echo "slurm-check: $(sinfo --version) up, node $host with $cpus CPUs (x4 oversubscribed), acrl: $("$ACRL" --version)" >&2

# --- the project, and what the results must be ------------------------------
P=$W/project
mkdir -p "$P/specs" "$P/scripts/slurm"
cp "$repo"/scripts/slurm/*.sbatch "$P/scripts/slurm/"
spec() {
  cat <<EOF
task = "pendulum"
algorithms = ["A", "AC", "AC-S", "INAC", "INAC-S"]
runs = 4
seed = 7
precision = "f32"

[length]
steps = $1

[grid]
alpha_v = [0.1, 0.5]
alpha_u = [0.005, 5.0]
alpha_r = [0.001]
tau = [1, 4]

[record]
bin_steps = $2
EOF
}
spec 1000000 50000 >"$P/specs/check.toml"
N=6
(
  cd "$P"
  "$ACRL" sweep specs/check.toml --backend cpu --threads "$cpus" --out single --no-progress >/dev/null
  "$ACRL" report single --confirm 4 --threads "$cpus" --out single-report \
    --source-label results/check --no-progress >/dev/null 2>&1
)

# --- helpers ----------------------------------------------------------------
rounds=()
submit_array() { # ARRAY_SPEC [sbatch options…]: prints the job id
  local array=$1
  shift
  (cd "$P" && sbatch --parsable --cpus-per-task=1 --mem=512M "$@" --array="$array" \
    --export=ALL,N=$N,SPEC=specs/check.toml,ACRL="$ACRL",ACRL_LOG_SECONDS=2 \
    scripts/slurm/sweep.sbatch)
}
submit_report() { # [sbatch options…]
  (cd "$P" && sbatch --parsable --cpus-per-task=1 --mem=1G "$@" \
    --export=ALL,N=$N,SPEC=specs/check.toml,ACRL="$ACRL",CONFIRM=4 scripts/slurm/report.sbatch)
}
wait_idle() { # until no job is queued or running (at most 240 s)
  for _ in $(seq 1200); do
    [ -z "$(squeue -h -o %i)" ] && return 0
    sleep 0.2
  done
  echo "slurm-check: jobs still queued after 240 s:" >&2
  squeue >&2
  return 1
}
wait_running() { # JOB: until one of its tasks runs an acrl sweep
  for _ in $(seq 300); do
    pgrep -f "acrl sweep specs/check.toml" >/dev/null && return 0
    sleep 0.1
  done
  return 1
}
status() { (cd "$P" && "$ACRL" status sweeps/check --into results/check --shards $N --spec specs/check.toml "$@"); }
# The shards not compacted, read off the directory itself.
not_compacted() {
  local k out=""
  for k in $(seq 0 $((N - 1))); do
    [ -f "$P/results/check/shard-$k-of-$N.csv.gz" ] || out="$out $k"
  done
  echo "${out# }"
}
# acrl status's list, as numbers.
status_list() {
  local a
  a=$(status --array || true)
  a=${a#--array=}
  local out=""
  for part in ${a//,/ }; do
    if [[ $part == *-* ]]; then out="$out $(seq -s ' ' "${part%-*}" "${part#*-}")"; else out="$out $part"; fi
  done
  echo "${out# }"
}
check_status_truthful() { # WHAT
  local said actual
  said=$(status_list)
  actual=$(not_compacted)
  if [ "$said" != "$actual" ]; then
    echo "slurm-check: $1: acrl status lists [$said] but [$actual] are not compacted" >&2
    return 1
  fi
}
# FILE A B: the two reports' FILE are the same but for their provenance
# (report.md's last section, findings.json's "provenance"), which says how
# each was made: from Slurm's compacted shards, or one process's sweep.
same_report_file() {
  case "$1" in
    report.md) cmp -s <(sed '/^## Provenance$/,$d' "$2") <(sed '/^## Provenance$/,$d' "$3") ;;
    findings.json)
      python3 - "$2" "$3" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for d in (a, b):
    d.pop("provenance", None)
sys.exit(0 if a == b else 1)
PY
      ;;
    *) cmp -s "$2" "$3" ;;
  esac
}
final_report_matches() { # WHAT: run report.sbatch, compare with the single process's
  local job
  job=$(submit_report)
  wait_idle
  if ! status >/dev/null; then
    echo "slurm-check: $1: shards still not done: $(status_list)" >&2
    return 1
  fi
  for f in report.md scores.csv findings.json; do
    if ! same_report_file "$f" "$P/reports/check/$f" "$P/single-report/$f"; then
      echo "slurm-check: $1: reports/check/$f differs from the single process's (report job $job):" >&2
      tail -n 5 "$P/logs/acrl-report-$job.out" >&2 || true
      return 1
    fi
  done
}
fresh() { rm -rf "$P/sweeps" "$P/results" "$P/reports" "$P/logs"; mkdir -p "$P/logs"; }
round() { # NAME FUNCTION (ROUNDS="f g": only those functions)
  if [ -n "${ROUNDS:-}" ] && [[ " $ROUNDS " != *" $2 "* ]]; then return 0; fi
  local start=$SECONDS
  fresh
  if "$2"; then
    rounds+=("$1|pass|$((SECONDS - start)) s")
  else
    rounds+=("$1|FAIL|$((SECONDS - start)) s")
  fi
  scancel --quiet --user="$(id -un)" 2>/dev/null || true
  wait_idle || true
}

# --- the rounds --------------------------------------------------------------
plain() {
  submit_array 0-$((N - 1)) >/dev/null
  wait_idle
  check_status_truthful "plain" && final_report_matches "plain"
}
cancel_and_resubmit() {
  local job gate
  job=$(submit_array 0-$((N - 1)))
  gate=$(submit_report --dependency=afterany:"$job")
  wait_running "$job"
  scancel "$job"
  wait_idle
  # The report job ran after the cancelled array and refused, naming the
  # shards to resubmit.
  grep -q "not every shard is compacted; resubmit them" "$P/logs/acrl-report-$gate.out" || {
    echo "slurm-check: cancel: the report job did not stop at the status gate" >&2
    return 1
  }
  check_status_truthful "after scancel" || return 1
  [ -n "$(not_compacted)" ] || { echo "slurm-check: cancel: nothing was left to do" >&2; return 1; }
  # shellcheck disable=SC2046
  submit_array "$(status --array | sed 's/^--array=//')" >/dev/null
  wait_idle
  final_report_matches "cancel + resubmit"
}
# Slurm's requeue can miss its task: one that finishes, or is still being
# launched, when `scontrol requeue` arrives runs once only (seen once in CI
# on 2026-12-25: the round took 10 s, no second attempt). That is the
# harness's race, not acrl's behaviour, which is what the round checks: so
# up to three tries, from a fresh project each, until a second attempt runs.
requeue() {
  local try
  for try in 1 2 3; do
    [ "$try" -gt 1 ] && fresh
    requeue_once && return 0
    [ $? -ne 2 ] && return 1
    echo "slurm-check: requeue: try $try: the requeue did not reach task 2 (no second attempt); again" >&2
  done
  echo "slurm-check: requeue: task 2's log has no second attempt after 3 tries" >&2
  return 1
}
requeue_once() { # 0: pass; 1: a failed check; 2: the requeue did not happen
  local job
  job=$(submit_array 0-$((N - 1)))
  for _ in $(seq 300); do
    pgrep -f "acrl sweep specs/check.toml .*--shard 2/$N" >/dev/null && break
    sleep 0.1
  done
  scontrol requeue "${job}_2"
  # A requeued job is held back about two minutes before it may start
  # again; a cluster's own delay is not what is checked here.
  for _ in $(seq 300); do
    [ "$(squeue -h -j "${job}_2" -o %T 2>/dev/null)" = PENDING ] && break
    sleep 0.1
  done
  scontrol update JobId="${job}_2" StartTime=now
  wait_idle
  # The log of a requeued task keeps both attempts (--open-mode=append).
  grep -q "attempt 1" "$P/logs/acrl-sweep-${job}_2.out" || return 2
  check_status_truthful "requeue" && final_report_matches "requeue"
}
kill_acrl() {
  local job
  job=$(submit_array 0-$((N - 1)))
  for _ in $(seq 300); do
    pgrep -f "acrl sweep specs/check.toml .*--shard 1/$N" >/dev/null && break
    sleep 0.1
  done
  pkill -9 -f "acrl sweep specs/check.toml .*--shard 1/$N" || {
    echo "slurm-check: kill -9: shard 1's acrl was not running to be killed" >&2
    return 1
  }
  wait_idle
  check_status_truthful "kill -9" || return 1
  [ "$(not_compacted)" = 1 ] || { echo "slurm-check: kill -9: expected shard 1 unfinished, got [$(not_compacted)]" >&2; return 1; }
  submit_array "$(status --array | sed 's/^--array=//')" >/dev/null
  wait_idle
  final_report_matches "kill -9"
}
compact_at_once() {
  # Every shard swept, then the compact results removed: resubmitted, each
  # task's sweep resumes with nothing to do and all six compact at once.
  submit_array 0-$((N - 1)) >/dev/null
  wait_idle
  rm -rf "$P/results"
  submit_array 0-$((N - 1)) >/dev/null
  wait_idle
  if grep -l "waiting up to" "$P"/logs/acrl-sweep-*.out >/dev/null; then
    echo "slurm-check: compacts at once: $(grep -l "waiting up to" "$P"/logs/acrl-sweep-*.out | wc -l) waited their turn" >&2
  fi
  check_status_truthful "compacts at once" && final_report_matches "compacts at once"
}
twice() {
  submit_array 0-$((N - 1)) >/dev/null
  submit_array 0-$((N - 1)) >/dev/null
  wait_idle
  # Some tasks of one submission were refused at once, the other ran them.
  status >/dev/null || {
    local todo
    todo=$(status --array | sed 's/^--array=//')
    submit_array "$todo" >/dev/null
    wait_idle
  }
  check_status_truthful "submitted twice" && final_report_matches "submitted twice"
}
time_limit() {
  # Shards of about a minute and a half each, cut at one minute.
  spec 24000000 1000000 >"$P/specs/check.toml.slow"
  mv "$P/specs/check.toml" "$P/specs/check.toml.fast"
  mv "$P/specs/check.toml.slow" "$P/specs/check.toml"
  local ok=0
  (
    set -e
    N=2
    submit_array 0-1 --time=1 >/dev/null
    wait_idle
    [ -n "$(not_compacted)" ] || { echo "slurm-check: time limit: every shard finished within a minute" >&2; exit 1; }
    check_status_truthful "time limit"
    grep -q "CANCELLED.*DUE TO TIME LIMIT" "$P"/logs/acrl-sweep-*.out || { echo "slurm-check: time limit: no task was cut by its limit" >&2; exit 1; }
    submit_array "$(status --array | sed 's/^--array=//')" >/dev/null
    wait_idle
    status >/dev/null
  ) || ok=1
  mv "$P/specs/check.toml" "$P/specs/check.toml.slow"
  mv "$P/specs/check.toml.fast" "$P/specs/check.toml"
  return $ok
}

round "6-task array, then the report" plain
round "scancel, report gate, resubmit" cancel_and_resubmit
round "scontrol requeue of a task" requeue
round "kill -9 of a task's acrl, resubmit" kill_acrl
round "all tasks compacting at once" compact_at_once
round "the same array submitted twice" twice
round "a one-minute time limit, resubmit" time_limit

failed=0
printf '\n%-40s %-6s %s\n' "round" "result" "time" >&2
for r in "${rounds[@]}"; do
  IFS='|' read -r name result t <<<"$r"
  printf '%-40s %-6s %s\n' "$name" "$result" "$t" >&2
  [ "$result" = pass ] || failed=1
done
exit $failed
