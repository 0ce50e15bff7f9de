#!/usr/bin/env bash
# Tests scripts/fig1-full.sh in a few seconds, with a fake `acrl`
# (ACRL_BIN) that writes a shard's files at once instead of sweeping, into
# a temporary directory (FIG1_SWEEPS, FIG1_RESULTS, FIG1_BIN_DIR):
# - a kill (SIGTERM) between `acrl compact` and the timings line loses the
#   line only until the next run, which writes it from the shard's
#   timing.json and summary.json; a third run writes no line twice;
# - SIGTERM, SIGHUP or SIGINT during a shard's sweep stops the sweep, leaves
#   no copy of the binary, and the script dies of that signal.
# Not part of `cargo test`. Usage: scripts/fig1-full-test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
script="$PWD/scripts/fig1-full.sh"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
export FIG1_SWEEPS="$tmp/sweeps" FIG1_RESULTS="$tmp/results" FIG1_BIN_DIR="$tmp/bin"
export ACRL_BIN="$tmp/fake-acrl" FAKE_LOG="$tmp/log"
fail() { echo "fig1-full-test: FAILED: $*" >&2; exit 1; }

cat > "$ACRL_BIN" <<'EOF'
#!/usr/bin/env bash
# fake acrl: `sweep … --shard K/N --out DIR …` and `compact DIR --into R`.
set -euo pipefail
cmd="$1"; shift
case "$cmd" in
  sweep)
    while [ $# -gt 0 ]; do
      case "$1" in
        --shard) shard="$2"; shift ;;
        --out) out="$2"; shift ;;
      esac
      shift
    done
    k="${shard%/*}"; n="${shard#*/}"
    echo "sweep $shard $$" >> "$FAKE_LOG"
    if [ -n "${FAKE_SLEEP:-}" ]; then
      exec sleep "$FAKE_SLEEP"
    fi
    d="$out/shard-$k-of-$n"
    mkdir -p "$d"
    echo '{"wall_seconds": 12.34, "instances_resumed": 0}' > "$d/timing.json"
    echo "{\"instances\": 7, \"instance_steps\": $((1000 + k))}" > "$d/summary.json"
    ;;
  compact)
    d="$1"; into="$3"
    name="$(basename "$d")"
    echo "compact $name" >> "$FAKE_LOG"
    mkdir -p "$into"
    : > "$into/$name.csv.gz"
    if [ "${FAKE_KILL_AFTER_COMPACT:-}" = "$name" ]; then
      kill -TERM "$PPID"
    fi
    ;;
  *) echo "fake acrl: unexpected $cmd" >&2; exit 2 ;;
esac
EOF
chmod +x "$ACRL_BIN"

# Runs "$@" with SIGINT at its default: a job started with & has it
# ignored, which bash cannot undo.
default_int() {
  exec python3 -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' "$@"
}

timings="$FIG1_RESULTS/fig1-mountain-car/timings.tsv"
lines_of() { awk -F'\t' -v s="$1" '$2 == s' "$timings" | wc -l; }

# 1. Killed right after compacting shard 1: its line is missing…
rc=0
FAKE_KILL_AFTER_COMPACT=shard-1-of-10 "$script" mountain-car 0 2 2>>"$tmp/stderr" || rc=$?
[ "$rc" = 143 ] || fail "a SIGTERM after compact: exit $rc, not 143"
[ -f "$FIG1_RESULTS/fig1-mountain-car/shard-1-of-10.csv.gz" ] || fail "shard 1 not compacted"
[ "$(lines_of 0/10)" = 1 ] || fail "shard 0's line missing"
[ "$(lines_of 1/10)" = 0 ] || fail "shard 1's line written before the kill?"
[ -z "$(ls -A "$FIG1_BIN_DIR")" ] || fail "the binary's copy is left: $(ls "$FIG1_BIN_DIR")"
# …and the next run writes it, from the shard's files, and runs shard 2.
"$script" mountain-car 0 2 2>>"$tmp/stderr" || fail "the resumed run failed"
for s in 0/10 1/10 2/10; do
  [ "$(lines_of "$s")" = 1 ] || fail "shard $s has $(lines_of "$s") lines"
done
grep -q "^sweep 1/10 " "$FAKE_LOG" && [ "$(grep -c "^sweep 1/10 " "$FAKE_LOG")" = 1 ] \
  || fail "shard 1 swept again"
awk -F'\t' '$2 == "1/10" && $5 == 1001 && $3 == "12.3" { ok = 1 } END { exit !ok }' "$timings" \
  || fail "shard 1's line is not its timing: $(cat "$timings")"
# A third run adds nothing.
before="$(cat "$timings")"
"$script" mountain-car 0 2 2>>"$tmp/stderr" || fail "the third run failed"
[ "$(cat "$timings")" = "$before" ] || fail "a line was written twice"
[ -z "$(ls -A "$FIG1_BIN_DIR")" ] || fail "the binary's copy is left after a normal exit"

# 2. A signal during a shard's sweep stops the sweep and removes the copy.
k=3
for sig in TERM HUP INT; do
  : > "$FAKE_LOG"
  FAKE_SLEEP=60 default_int "$script" mountain-car "$k" "$k" >/dev/null 2>>"$tmp/stderr" &
  pid=$!
  for _ in $(seq 100); do
    grep -q "^sweep $k/10 " "$FAKE_LOG" && break
    sleep 0.1
  done
  sweep_pid="$(awk -v s="$k/10" '$1 == "sweep" && $2 == s { print $3 }' "$FAKE_LOG")"
  [ -n "$sweep_pid" ] || fail "SIG$sig: the sweep never started"
  [ -e "$FIG1_BIN_DIR/acrl-mountain-car" ] || fail "SIG$sig: no copy of the binary while running"
  kill -s "$sig" "$pid"
  rc=0
  wait "$pid" || rc=$?
  want=$((128 + $(kill -l "$sig")))
  [ "$rc" = "$want" ] || fail "SIG$sig: exit $rc, not $want"
  [ -z "$(ls -A "$FIG1_BIN_DIR")" ] || fail "SIG$sig: the binary's copy is left"
  ! kill -0 "$sweep_pid" 2>/dev/null || { kill "$sweep_pid"; fail "SIG$sig: the sweep runs on"; }
  k=$((k + 1))
done
echo "fig1-full-test: ok" >&2
