#!/usr/bin/env bash
# The paper's full Fig. 1 grids (specs/fig1-pendulum.toml,
# specs/fig1-mountain-car.toml: 30 runs each) in shards that each finish in
# a few minutes here, every finished shard kept as compact results to
# commit: for each shard K of N not yet in docs/reproduction/results/fig1-TASK/,
#   acrl sweep specs/fig1-TASK.toml --backend cpu --shard K/N --out sweeps/fig1-TASK
#   acrl compact sweeps/fig1-TASK/shard-K-of-N --into docs/reproduction/results/fig1-TASK
# and a line in that directory's timings.tsv (date, shard, wall seconds,
# instances, instance-steps, load before and after, threads, machine).
# A killed run resumes: the sweep resumes its shard from its journal, and
# shards already compacted are skipped; a compacted shard whose timings.tsv
# line is missing (a kill between compacting it and writing the line) gets
# its line then, from its sweep directory's timing.json and summary.json
# (each shard has one line: a line is never written twice). On SIGINT,
# SIGTERM or SIGHUP the running acrl is stopped too (the sweep resumes
# from its journal next time), the copy of the binary removed, and the
# script dies of the same signal. Once every shard is there,
#   acrl report docs/reproduction/results/fig1-TASK --confirm 30 --out …
# reports from them (docs/reproduction/README.md). With --out DIR the same
# runs go to DIR instead, and are compared with the committed results.
#
# Usage: scripts/fig1-full.sh [--out DIR] pendulum|mountain-car [FIRST [LAST]]
#   FIRST..LAST: the shards to run (default all: pendulum 0..49, mountain
#   car 0..9). UNTIL=HH:MM (UTC) starts no shard after that time;
#   THREADS (default 2) and NICE (default 10) are passed on.
#   --out DIR (or OUT=DIR): a rerun of the committed results, from a fresh
#   clone say: the sweeps go to DIR/sweeps/fig1-TASK and the compact
#   results to DIR/results/fig1-TASK instead, and once shards FIRST..LAST are
#   all there, each is compared with the committed one
#   (docs/reproduction/results/fig1-TASK/shard-K-of-N.csv.gz) row for row:
#   the rows are text with every float in its shortest round-trip form, so
#   equal rows are equal bit for bit. It says REPRODUCED (exit 0) or NOT
#   REPRODUCED with the first row that differs (exit 1).
# For tests (scripts/fig1-full-test.sh): ACRL_BIN=PATH runs that binary
# instead of building one, FIG1_SWEEPS and FIG1_RESULTS replace sweeps/ and
# docs/reproduction/results/ (or DIR/...), FIG1_BIN_DIR the binary copy's
# directory, FIG1_COMMITTED the committed results compared with.
set -euo pipefail
usage="usage: scripts/fig1-full.sh [--out DIR] pendulum|mountain-car [FIRST [LAST]]"
out="${OUT:-}"
if [ "${1:-}" = "--out" ]; then
  [ $# -ge 2 ] && [ -n "$2" ] || { echo "fig1-full: --out needs a directory; $usage" >&2; exit 2; }
  out="$2"
  shift 2
fi
if [ -n "$out" ]; then
  # Made absolute before the cd below, so that it names what the caller meant.
  mkdir -p -- "$out" || { echo "fig1-full: cannot create the output directory \`$out\`" >&2; exit 2; }
  out="$(cd -- "$out" && pwd)"
fi
cd "$(dirname "$0")/.."
task="${1:-}"
case "$task" in
  pendulum) n=50 ;;
  mountain-car) n=10 ;;
  *) echo "$usage" >&2; exit 2 ;;
esac
first="${2:-0}"
last="${3:-$((n - 1))}"
for v in "$first" "$last"; do
  [[ "$v" =~ ^[0-9]+$ ]] && [ "$v" -lt "$n" ] || { echo "fig1-full: shards are 0..$((n - 1)), got \`$v\`" >&2; exit 2; }
done
threads="${THREADS:-2}"
spec="specs/fig1-$task.toml"
committed="${FIG1_COMMITTED:-docs/reproduction/results}/fig1-$task"
if [ -n "$out" ]; then
  sweep="${FIG1_SWEEPS:-$out/sweeps}/fig1-$task"
  results="${FIG1_RESULTS:-$out/results}/fig1-$task"
  mkdir -p "$results"
  if [ -d "$committed" ] && [ "$(cd "$committed" && pwd -P)" = "$(cd "$results" && pwd -P)" ]; then
    echo "fig1-full: --out $out puts the results in the committed directory \`$committed\` itself: nothing to compare them with" >&2
    exit 2
  fi
else
  sweep="${FIG1_SWEEPS:-sweeps}/fig1-$task"
  results="${FIG1_RESULTS:-docs/reproduction/results}/fig1-$task"
fi
until_s=""
if [ -n "${UNTIL:-}" ]; then
  until_s="$(date -u -d "$UNTIL" +%s)" || { echo "fig1-full: UNTIL=\`$UNTIL\` is not a time" >&2; exit 2; }
fi
# The command now running (cargo, or nice's pid, which becomes acrl's).
child=""
# A copy of the binary, so that a rebuild while shards run never swaps it:
# one fixed path per task under target/ (not a fresh temporary directory),
# removed on every way out that can run code, and replaced by the next run
# after one that cannot (SIGKILL), so that kills never pile up copies.
bin_dir="${FIG1_BIN_DIR:-target/fig1-full}"
acrl="$bin_dir/acrl-$task"
cleanup() {
  if [ -n "$child" ]; then
    kill -TERM -- "-$child" 2>/dev/null || true
    wait "$child" 2>/dev/null || true
    child=""
  fi
  rm -f "$acrl" "$acrl.partial.$$"
}
# While a foreground child runs, bash handles a signal only once the child
# has ended (SIGINT: and then carries on), and the child, not told, runs on.
# So commands run in the background under `wait`, which a trapped signal
# interrupts, each in a process group of its own (setsid: cargo's rustc
# outlived a SIGTERM to cargo alone), and each signal stops that group,
# cleans up and kills the script with that same signal.
on_signal() {
  trap - EXIT INT TERM HUP
  cleanup
  kill -s "$1" "$$"
}
trap cleanup EXIT
trap 'on_signal INT' INT
trap 'on_signal TERM' TERM
trap 'on_signal HUP' HUP
# Runs "$@" in the background, in a new session and process group whose
# id is its pid, and waits for it; its exit status is the command's.
run() {
  setsid "$@" &
  child=$!
  local rc=0
  wait "$child" || rc=$?
  child=""
  return "$rc"
}
if [ -n "${ACRL_BIN:-}" ]; then
  built="$ACRL_BIN"
else
  run cargo build --release -p acrl-gpu-sweep --bin acrl
  built=target/release/acrl
fi
mkdir -p "$bin_dir"
cp "$built" "$acrl.partial.$$"
mv -f "$acrl.partial.$$" "$acrl"
commit="$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- reference envs gpu-sweep || echo +changes)"
mkdir -p "$results"
timings="$results/timings.tsv"
[ -f "$timings" ] || printf 'date\tshard\twall_s\tinstances\tinstance_steps\tload_before\tload_after\tthreads\tcommit\tmachine\n' > "$timings"
machine="$(nproc) cores, $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
# Appends shard K's line to timings.tsv from its sweep directory (its
# timing.json, summary.json and, when the sweep ran here, the loads written
# beside it), dated when timing.json was written (the shard's end), unless
# the file has that line already (the same shard, wall time, instances and
# instance-steps: that run of the shard).
timing_line() {
  local k="$1" name="shard-$1-of-$n"
  local load0=- load1=-
  if [ -f "$sweep/.loads-$name" ]; then
    read -r load0 load1 < "$sweep/.loads-$name" || true
  fi
  python3 - "$sweep/$name" "$timings" "$k/$n" "$load0" "$load1" "$threads" "$commit" "$machine" <<'EOF'
import json, os, sys, datetime
d, out, shard, l0, l1, threads, commit, machine = sys.argv[1:]
t = json.load(open(f"{d}/timing.json"))
s = json.load(open(f"{d}/summary.json"))
end = os.stat(f"{d}/timing.json").st_mtime
when = datetime.datetime.fromtimestamp(end, datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
resumed = f" (resumed {t['instances_resumed']})" if t["instances_resumed"] else ""
# The commit the binary that ran the shard names itself (acrl writes it
# into timing.json), else the checkout's.
commit = t.get("acrl_commit", commit)
fields = [when, shard, f"{t['wall_seconds']:.1f}{resumed}", str(s["instances"]), str(s["instance_steps"]), l0, l1, threads, commit, machine]
with open(out) as f:
    if any(l.rstrip("\n").split("\t")[1:5] == fields[1:5] for l in f):
        sys.exit(0)
line = "\t".join(fields) + "\n"
# One write of the whole line, so that a kill leaves it whole or absent.
fd = os.open(out, os.O_WRONLY | os.O_APPEND)
os.write(fd, line.encode())
os.close(fd)
EOF
}
for k in $(seq "$first" "$last"); do
  name="shard-$k-of-$n"
  if [ -f "$results/$name.csv.gz" ]; then
    # Compacted; its line may have been lost to a kill right after.
    if [ -f "$sweep/$name/timing.json" ] && [ -f "$sweep/$name/summary.json" ]; then
      timing_line "$k"
    fi
    continue
  fi
  if [ -n "$until_s" ] && [ "$(date -u +%s)" -ge "$until_s" ]; then
    echo "fig1-full: it is past $UNTIL; stopping before $name${out:+ (nothing compared with the committed results yet: run again to finish the shards)}" >&2
    exit 0
  fi
  # Finished earlier and not compacted yet: its timing.json (and loads, if
  # written) are that run's.
  if [ ! -f "$sweep/$name/summary.json" ]; then
    rm -f "$sweep/.loads-$name"
    load0="$(cut -d' ' -f1 /proc/loadavg)"
    run nice -n "${NICE:-10}" "$acrl" sweep "$spec" --backend cpu --threads "$threads" \
      --shard "$k/$n" --out "$sweep" --no-progress
    load1="$(cut -d' ' -f1 /proc/loadavg)"
    printf '%s %s\n' "$load0" "$load1" > "$sweep/.loads-$name"
  fi
  run "$acrl" compact "$sweep/$name" --into "$results"
  timing_line "$k"
done
echo "fig1-full: shards $first..$last of $task are in $results" >&2
[ -n "$out" ] || exit 0
# Row for row against the committed results.
python3 - "$committed" "$results" "$first" "$last" "$n" <<'EOF'
import gzip, os, sys
committed, results = sys.argv[1], sys.argv[2]
first, last, n = map(int, sys.argv[3:])
def rows(path):
    with gzip.open(path, "rt", encoding="utf-8", newline="") as f:
        return f.read().split("\n")
problems, total = [], 0
for k in range(first, last + 1):
    name = f"shard-{k}-of-{n}.csv.gz"
    want_path, got_path = os.path.join(committed, name), os.path.join(results, name)
    if not os.path.isfile(want_path):
        problems.append(f"{name}: the committed results have no such shard to compare with")
        continue
    try:
        want, got = rows(want_path), rows(got_path)
    except (OSError, EOFError, UnicodeDecodeError) as e:
        problems.append(f"{name}: cannot be read: {e}")
        continue
    total += len(got) - 2  # less the header and the empty string after the last newline
    for i, (w, g) in enumerate(zip(want, got)):
        if w != g:
            problems.append(f"{name}: row {i + 1} differs:\n    committed: {w}\n    this run:  {g}")
            break
    else:
        if len(want) != len(got):
            problems.append(f"{name}: {len(got) - 2} rows here, {len(want) - 2} committed")
task = os.path.basename(results)
shards = f"{task} shards {first}..{last} of {n}" if first != last else f"{task} shard {first} of {n}"
if problems:
    print(f"fig1-full: NOT REPRODUCED: {shards}, against {committed}:", file=sys.stderr)
    for p in problems:
        print(f"  {p}", file=sys.stderr)
    sys.exit(1)
print(f"fig1-full: REPRODUCED: {shards} ({total:,} rows) equal {committed} "
      f"row for row, bit for bit", file=sys.stderr)
EOF
