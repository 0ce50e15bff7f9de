#!/usr/bin/env bash
# The prepared device check of issue 17: on a machine with a GPU, in at most
# 8 minutes (DEADLINE_S), every step under `timeout`, a failed step recorded
# and the next one run:
#   1. build (release): the `acrl` binary, the bit-exact wgpu test targets
#      and the sweep_throughput bench;
#   2. `acrl devices` (every Vulkan adapter, its self-check and guarantee);
#   3. the bit-exact tests on the adapter under test (wgpu_kernels,
#      wgpu_runs: instances bit-identical / total, sweep_wgpu: result files
#      byte for byte against the CPU backend);
#   4. `cargo bench -p acrl-benches --bench sweep_throughput --only
#      pendulum-acs` on that adapter beside the CPU backend;
#   5. `acrl sweep specs/fig1-pendulum.toml --plan` (a timed pilot), then
#      one shard of it sized from the measured rate to take SHARD_S seconds
#      (and cut by `timeout` if it takes longer: the journal says how far it
#      got);
# and writes $OUT/summary.md (and one log per step) — $OUT defaults to
# ./device-check-out.
#
# The adapter: ACRL_TEST_ADAPTER, as `acrl sweep --adapter` spells it
# (`default`, `fallback` or `name:TEXT`); `default` (wgpu's high-performance
# choice) unless DRY_RUN=1, where it is `fallback` (lavapipe). The tests and
# the bench read the same variable.
#
# DRY_RUN=1: the same steps on lavapipe with small sizes (a 2-core machine),
# to prove the script before a GPU is lent:
#   DRY_RUN=1 scripts/device-check.sh
# Sizes can be set one by one: BENCH_INSTANCES, BENCH_STEPS, SHARD_S,
# PILOT_S, WGPU_TEST_STEPS, WGPU_TEST_LONG_STEPS (wgpu_runs'
# ACRL_WGPU_TEST_STEPS / ACRL_WGPU_TEST_LONG_STEPS), DEADLINE_S.
#
# Exit status: 0 when every step passed, 1 when one failed or timed out,
# 2 on a bad setting (named).
set -uo pipefail
cd "$(dirname "$0")/.."

die() {
  echo "device-check: $*" >&2
  exit 2
}

positive_int() {
  # $1 name, $2 value
  [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "$1=\"$2\": expected a positive whole number"
}

DRY_RUN="${DRY_RUN:-0}"
case "$DRY_RUN" in
  0 | 1) ;;
  *) die "DRY_RUN=\"$DRY_RUN\": expected 0 or 1" ;;
esac

if [ "$DRY_RUN" = 1 ]; then
  ADAPTER="${ACRL_TEST_ADAPTER:-fallback}"
  : "${BENCH_INSTANCES:=16}" "${BENCH_STEPS:=20000}" "${SHARD_S:=20}" "${PILOT_S:=5}"
  : "${WGPU_TEST_STEPS:=1000}" "${WGPU_TEST_LONG_STEPS:=660000}"
else
  ADAPTER="${ACRL_TEST_ADAPTER:-default}"
  # The bench times the same batch on 1 and 2 CPU threads too: 8192 × 5000
  # is ~20 s of CPU at 2.4 M instance-steps/s per thread.
  : "${BENCH_INSTANCES:=8192}" "${BENCH_STEPS:=5000}" "${SHARD_S:=60}" "${PILOT_S:=10}"
  : "${WGPU_TEST_STEPS:=4000}" "${WGPU_TEST_LONG_STEPS:=700000}"
fi
: "${DEADLINE_S:=480}"
for v in BENCH_INSTANCES BENCH_STEPS SHARD_S PILOT_S WGPU_TEST_STEPS WGPU_TEST_LONG_STEPS DEADLINE_S; do
  positive_int "$v" "${!v}"
done
case "$ADAPTER" in
  default | fallback) ;;
  name:?*) ;;
  *) die "ACRL_TEST_ADAPTER=\"$ADAPTER\": expected \`default\`, \`fallback\` or \`name:TEXT\`" ;;
esac
export ACRL_TEST_ADAPTER="$ADAPTER"
export ACRL_WGPU_TEST_STEPS="$WGPU_TEST_STEPS" ACRL_WGPU_TEST_LONG_STEPS="$WGPU_TEST_LONG_STEPS"

OUT="${OUT:-./device-check-out}"
mkdir -p "$OUT" || die "OUT=\"$OUT\": cannot create it"
OUT="$(cd "$OUT" && pwd)"
SUMMARY="$OUT/summary.md"
START=$(date +%s)
FAILED=0
SPEC=specs/fig1-pendulum.toml
SPEC_INSTANCES=539460 # the spec's own count (its header); checked by --plan below

{
  echo "# acrl device check"
  echo
  echo "- date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "- commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (with uncommitted changes)')"
  echo "- host: $(uname -srm), $(nproc) cores"
  echo "- adapter under test: ACRL_TEST_ADAPTER=$ADAPTER; DRY_RUN=$DRY_RUN"
  echo "- sizes: bench $BENCH_INSTANCES × $BENCH_STEPS steps; wgpu_runs $WGPU_TEST_STEPS (long $WGPU_TEST_LONG_STEPS) steps; pilot $PILOT_S s; shard target $SHARD_S s; deadline $DEADLINE_S s"
  echo
  echo "| step | status | seconds | log |"
  echo "|---|---|---|---|"
} >"$SUMMARY"

NOTES=()

# step NAME CAP_S CMD...: runs CMD under `timeout` (CAP_S, cut to what the
# deadline leaves), its output in $OUT/NAME.log, and records the outcome.
step() {
  local name="$1" cap="$2"
  shift 2
  local left=$((DEADLINE_S - ($(date +%s) - START)))
  local log="$OUT/$name.log"
  if [ "$left" -le 5 ]; then
    echo "| $name | skipped (deadline reached) | 0 | |" >>"$SUMMARY"
    FAILED=1
    return 1
  fi
  [ "$cap" -gt "$left" ] && cap=$left
  echo "== $name (timeout ${cap}s): $*" >&2
  local t0 rc
  t0=$(date +%s)
  timeout --kill-after=10 "$cap" "$@" >"$log" 2>&1
  rc=$?
  local dt=$(($(date +%s) - t0)) status
  case $rc in
    0) status=ok ;;
    124 | 137) status="timed out after ${cap}s" ;;
    *) status="failed (exit $rc)" ;;
  esac
  if [ "$rc" -ne 0 ]; then
    FAILED=1
    # The log's last error line, or its last line, beside the status.
    local why
    why=$(grep -E '^(error|Error|thread .* panicked|ACRL_TEST_ADAPTER=)' "$log" | grep -v 'to rerun pass' | tail -1)
    [ -z "$why" ] && why=$(grep -v '^\s*$' "$log" | tail -1)
    status="$status: ${why//|/\\|}"
  fi
  echo "| $name | $status | $dt | $name.log |" >>"$SUMMARY"
  echo "   $status in ${dt}s" >&2
  return $rc
}

export CARGO_TERM_COLOR=never
ACRL=target/release/acrl

# 1. Build. One cargo invocation per profile use, so that the test and
# bench builds reuse the release artifacts.
step build 300 bash -c '
  cargo build --release -p acrl-gpu-sweep --bin acrl &&
  cargo test --release -p acrl-gpu-sweep --no-run --test wgpu_kernels --test wgpu_runs --test sweep_wgpu &&
  cargo bench -p acrl-benches --bench sweep_throughput --no-run'

# 2. The adapters and their self-checks.
step devices 90 "$ACRL" devices

# 3. The bit-exact tests on the adapter under test (--nocapture: the counts
# are printed by passing tests too).
step test-wgpu_kernels 120 cargo test --release -p acrl-gpu-sweep --test wgpu_kernels -- --nocapture
step test-wgpu_runs 150 cargo test --release -p acrl-gpu-sweep --test wgpu_runs -- --nocapture
step test-sweep_wgpu 150 cargo test --release -p acrl-gpu-sweep --test sweep_wgpu -- --nocapture
for t in wgpu_kernels wgpu_runs sweep_wgpu; do
  res=$(grep -m1 '^test result:' "$OUT/test-$t.log" 2>/dev/null || echo 'no result line (see the log)')
  NOTES+=("$t: $res")
  # Each failing test's panic message (the line after "panicked at").
  while IFS= read -r l; do NOTES+=("$t: $l"); done < <(grep -A1 'panicked at' "$OUT/test-$t.log" 2>/dev/null | grep -v -e 'panicked at' -e '^--$' | sort | uniq -c | sed 's/^ *//' | head -5)
done
if line=$(grep -m1 ' bit-identical; ' "$OUT/test-wgpu_runs.log"); then
  NOTES+=("wgpu_runs: $line")
else
  NOTES+=("wgpu_runs: no count printed (see test-wgpu_runs.log)")
fi

# 4. Throughput beside the CPU backend.
step bench 120 cargo bench -p acrl-benches --bench sweep_throughput -- \
  --only pendulum-acs --instances "$BENCH_INSTANCES" --steps "$BENCH_STEPS"
while IFS= read -r line; do NOTES+=("bench:$line"); done < <(grep 'instance-steps/s' "$OUT/bench.log" 2>/dev/null)

# 5. The pilot, then a shard sized from the faster of its rate and the
# bench's (the pilot's few instances leave a GPU mostly idle).
step plan 90 "$ACRL" sweep "$SPEC" --backend wgpu --adapter "$ADAPTER" --plan \
  --pilot-seconds "$PILOT_S" --out "$OUT/fig1-shard" --no-progress
while IFS= read -r line; do NOTES+=("$line"); done < <(grep -E '^(plan: .* instances$|(pilot|estimate): )' "$OUT/plan.log" 2>/dev/null)
pilot_rate=$(sed -nE 's/^pilot: .* ([0-9.]+) M instance-steps\/s$/\1/p' "$OUT/plan.log" | head -1)
bench_rate=$(grep -v 'cpu,' "$OUT/bench.log" 2>/dev/null | sed -nE 's/.*: +([0-9]+) instance-steps\/s.*/\1/p' | head -1)
mean_steps=$(sed -nE 's/^pilot: .* mean ([0-9]+) steps per instance.*/\1/p' "$OUT/plan.log" | head -1)
planned=$(sed -nE 's/^plan: .* = ([0-9]+) instances$/\1/p' "$OUT/plan.log" | head -1)
[ -n "$planned" ] && SPEC_INSTANCES=$planned
rate=$(python3 - "$pilot_rate" "$bench_rate" <<'EOF'
import sys
r = [float(sys.argv[1]) * 1e6] if sys.argv[1] else []
r += [float(sys.argv[2])] if sys.argv[2] else []
print(f"{max(r):.0f}" if r else "")
EOF
)
if [ -n "$rate" ] && [ -n "$mean_steps" ]; then
  # N shards of the spec's instances, each taking 0.8 SHARD_S at `rate`
  # (the margin: a shard cut by its timeout journals nothing of a batch
  # still running, and the wgpu backend runs up to 65,535 instances a batch).
  N=$(python3 -c "import math; print(max(1, math.ceil($SPEC_INSTANCES * $mean_steps / ($rate * 0.8 * $SHARD_S))))")
  NOTES+=("shard count: $N from $rate instance-steps/s (pilot ${pilot_rate:-?} M, bench ${bench_rate:-?}) × mean $mean_steps steps per instance over $SPEC_INSTANCES instances")
else
  N=1000
  NOTES+=("shard count: $N (no rate measured: pilot '${pilot_rate}', bench '${bench_rate}')")
fi
rm -rf "$OUT/fig1-shard"
step shard $((SHARD_S + SHARD_S / 2 + 20)) "$ACRL" sweep "$SPEC" --backend wgpu --adapter "$ADAPTER" \
  --shard "0/$N" --out "$OUT/fig1-shard" --no-progress
shard_dir="$OUT/fig1-shard/shard-0-of-$N"
shard_secs=$(grep '^| shard |' "$SUMMARY" | awk -F'|' '{gsub(/ /,"",$4); print $4}')
if [ -f "$shard_dir/journal.jsonl" ]; then
  NOTES+=("shard 0/$N: $(python3 - "$shard_dir/journal.jsonl" "$SPEC_INSTANCES" "$N" "${shard_secs:-0}" <<'EOF'
import json, math, sys
path, total, n, secs = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
# journal.jsonl: "CHECKSUM JSON" per finished instance (sweep/journal.rs);
# a torn last line (the timeout's cut) is skipped.
lines = []
for l in open(path):
    try:
        lines.append(json.loads(l.split(" ", 1)[1]))
    except (IndexError, ValueError):
        pass
done = len(lines)
s = sum(int(r["steps"]) for r in lines)
size = len(range(0, total, n))
rate = s / secs if secs > 0 else float("nan")
print(f"{done} of {size} instances finished, {s:.3e} instance-steps in {secs:.0f} s "
      f"(wall time of the step, compile included): {rate / 1e6:.3f} M instance-steps/s")
EOF
)")
else
  NOTES+=("shard 0/$N: no journal in $shard_dir")
fi
for f in summary.json timing.json; do
  [ -f "$shard_dir/$f" ] && cp "$shard_dir/$f" "$OUT/shard-$f"
done
if [ -f "$OUT/shard-summary.json" ]; then
  NOTES+=("shard 0/$N summary.json: $(grep -o '"bit_exact": [a-z]*' "$OUT/shard-summary.json" | head -1); timing.json: $(grep -o '"measured_gap_vs_cpu": [^,]*' "$OUT/shard-timing.json" 2>/dev/null | head -1)")
else
  NOTES+=("shard 0/$N: not complete (no summary.json): cut by the timeout, or failed (shard.log)")
fi

{
  echo
  echo "## Figures"
  echo
  for n in "${NOTES[@]}"; do echo "- $n"; done
  echo
  echo "## acrl devices"
  echo
  echo '```'
  cat "$OUT/devices.log" 2>/dev/null
  echo '```'
  echo
  echo "total: $(($(date +%s) - START)) s; $([ $FAILED = 0 ] && echo 'every step passed' || echo 'a step failed or timed out (see the table)')"
} >>"$SUMMARY"
cat "$SUMMARY"
exit $FAILED
