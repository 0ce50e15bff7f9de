#!/usr/bin/env bash
# Tests scripts/fig1-full.sh in a few seconds, with a fake `acrl`
# (ACRL_BIN) that writes a shard's files at once instead of sweeping, into
# a temporary directory (FIG1_SWEEPS, FIG1_RESULTS, FIG1_BIN_DIR):
# - a kill (SIGTERM) between `acrl compact` and the timings line loses the
#   line only until the next run, which writes it from the shard's
#   timing.json and summary.json; a third run writes no line twice;
# - SIGTERM, SIGHUP or SIGINT during a shard's sweep stops the sweep, leaves
#   no copy of the binary, and the script dies of that signal;
# - with --out DIR (or OUT=DIR) the sweeps and compact results go under DIR,
#   and are compared with the committed results (FIG1_COMMITTED) row for
#   row: REPRODUCED (exit 0), or NOT REPRODUCED naming the shard and the
#   first row that differs, or the shard the committed results lack (exit
#   1); --out naming the committed directory itself is refused (exit 2);
# - a shard's timings line takes the commit its timing.json names.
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
    if [ -n "${FAKE_COMMIT:-}" ]; then
      echo "{\"wall_seconds\": 12.34, \"instances_resumed\": 0, \"acrl_commit\": \"$FAKE_COMMIT\"}" > "$d/timing.json"
    else
      echo '{"wall_seconds": 12.34, "instances_resumed": 0}' > "$d/timing.json"
    fi
    echo "{\"instances\": 7, \"instance_steps\": $((1000 + k))}" > "$d/summary.json"
    ;;
  compact)
    d="$1"; into="$3"
    name="$(basename "$d")"
    echo "compact $name" >> "$FAKE_LOG"
    mkdir -p "$into"
    # Two rows per shard (FAKE_ODD_SHARD's second row altered).
    k="${name#shard-}"; k="${k%%-of-*}"
    last="1"; [ "${FAKE_ODD_SHARD:-}" = "$k" ] && last="1x"
    printf 'spec,instance\nf,%s-0\nf,%s-%s\n' "$k" "$k" "$last" | gzip -n > "$into/$name.csv.gz"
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

# 3. --out DIR: a rerun compared with the committed results, row for row.
committed="$tmp/committed/fig1-mountain-car"
mkdir -p "$committed"
for k in 0 1 2; do
  # gzipped otherwise than the fake does (a name and time in the header):
  # the rows are compared, not the bytes.
  printf 'spec,instance\nf,%s-0\nf,%s-1\n' "$k" "$k" > "$tmp/rows-$k"
  gzip -c "$tmp/rows-$k" > "$committed/shard-$k-of-10.csv.gz"
done
rerun() { env -u FIG1_SWEEPS -u FIG1_RESULTS FIG1_COMMITTED="$tmp/committed" "$script" "$@"; }
: > "$FAKE_LOG"
rc=0
rerun --out "$tmp/out" mountain-car 0 2 2> "$tmp/err3" || rc=$?
[ "$rc" = 0 ] || fail "--out: exit $rc: $(cat "$tmp/err3")"
grep -q "REPRODUCED: fig1-mountain-car shards 0..2 of 10 (6 rows) equal $tmp/committed/fig1-mountain-car row for row" "$tmp/err3" \
  || fail "--out: no REPRODUCED line: $(cat "$tmp/err3")"
for k in 0 1 2; do
  [ -f "$tmp/out/results/fig1-mountain-car/shard-$k-of-10.csv.gz" ] || fail "--out: shard $k not under DIR/results"
  [ -f "$tmp/out/sweeps/fig1-mountain-car/shard-$k-of-10/summary.json" ] || fail "--out: shard $k not swept under DIR/sweeps"
done
# OUT=DIR, all shards there: nothing swept again, compared again.
: > "$FAKE_LOG"
rc=0
OUT="$tmp/out" rerun mountain-car 0 2 2> "$tmp/err3b" || rc=$?
[ "$rc" = 0 ] && grep -q "REPRODUCED: fig1-mountain-car shards 0..2" "$tmp/err3b" || fail "OUT=DIR: exit $rc: $(cat "$tmp/err3b")"
! grep -q "^sweep" "$FAKE_LOG" || fail "OUT=DIR swept finished shards again"
# A row that differs: named, with both rows, exit 1.
rm -rf "$tmp/out2"
rc=0
FAKE_ODD_SHARD=1 rerun --out "$tmp/out2" mountain-car 0 2 2> "$tmp/err4" || rc=$?
[ "$rc" = 1 ] || fail "a differing row: exit $rc, not 1: $(cat "$tmp/err4")"
grep -q "NOT REPRODUCED: fig1-mountain-car shards 0..2 of 10, against" "$tmp/err4" || fail "no NOT REPRODUCED: $(cat "$tmp/err4")"
grep -q "shard-1-of-10.csv.gz: row 3 differs" "$tmp/err4" || fail "the row not named: $(cat "$tmp/err4")"
grep -q "committed: f,1-1$" "$tmp/err4" && grep -q "this run:  f,1-1x$" "$tmp/err4" \
  || fail "the rows not shown: $(cat "$tmp/err4")"
! grep -q "shard-0-of-10\|shard-2-of-10" "$tmp/err4" || fail "equal shards reported: $(cat "$tmp/err4")"
# A shard the committed results lack: not reproduced either.
rc=0
rerun --out "$tmp/out2" mountain-car 3 3 2> "$tmp/err5" || rc=$?
[ "$rc" = 1 ] && grep -q "shard-3-of-10.csv.gz: the committed results have no such shard" "$tmp/err5" \
  || fail "a shard not committed: exit $rc: $(cat "$tmp/err5")"
# None of it went into the results without --out.
[ ! -e "$FIG1_RESULTS/fig1-mountain-car/shard-3-of-10.csv.gz" ] || fail "--out wrote into FIG1_RESULTS"
# --out naming the committed directory itself, and --out without a directory.
rc=0
env -u FIG1_SWEEPS -u FIG1_RESULTS FIG1_COMMITTED="$tmp/out/results" "$script" --out "$tmp/out" mountain-car 0 0 2> "$tmp/err6" || rc=$?
[ "$rc" = 2 ] && grep -q "nothing to compare them with" "$tmp/err6" || fail "--out at the committed results: exit $rc: $(cat "$tmp/err6")"
rc=0
"$script" --out 2> "$tmp/err7" || rc=$?
[ "$rc" = 2 ] && grep -q "needs a directory" "$tmp/err7" || fail "--out alone: exit $rc: $(cat "$tmp/err7")"
# Without --out nothing is compared (the results are the committed ones).
! grep -q "REPRODUCED" "$tmp/stderr" || fail "a run without --out compared"

# 4. The timings line's commit is the one the shard's binary recorded.
FAKE_COMMIT=0123456789ab+changes "$script" mountain-car 6 6 2>>"$tmp/stderr" || fail "shard 6 failed"
awk -F'\t' '$2 == "6/10" && $9 == "0123456789ab+changes" { ok = 1 } END { exit !ok }' "$timings" \
  || fail "shard 6's line does not name its binary's commit: $(cat "$timings")"
echo "fig1-full-test: ok" >&2
