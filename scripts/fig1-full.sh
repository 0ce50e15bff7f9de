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
# shards already compacted are skipped. Once every shard is there,
#   acrl report docs/reproduction/results/fig1-TASK --confirm 30 --out …
# reports from them (docs/reproduction/README.md).
#
# Usage: scripts/fig1-full.sh pendulum|mountain-car [FIRST [LAST]]
#   FIRST..LAST: the shards to run (default all: pendulum 0..49, mountain
#   car 0..9). UNTIL=HH:MM (UTC) starts no shard after that time;
#   THREADS (default 2) and NICE (default 10) are passed on.
set -euo pipefail
cd "$(dirname "$0")/.."
task="${1:-}"
case "$task" in
  pendulum) n=50 ;;
  mountain-car) n=10 ;;
  *) echo "usage: scripts/fig1-full.sh pendulum|mountain-car [FIRST [LAST]]" >&2; exit 2 ;;
esac
first="${2:-0}"
last="${3:-$((n - 1))}"
for v in "$first" "$last"; do
  [[ "$v" =~ ^[0-9]+$ ]] && [ "$v" -lt "$n" ] || { echo "fig1-full: shards are 0..$((n - 1)), got \`$v\`" >&2; exit 2; }
done
threads="${THREADS:-2}"
spec="specs/fig1-$task.toml"
sweep="sweeps/fig1-$task"
results="docs/reproduction/results/fig1-$task"
until_s=""
if [ -n "${UNTIL:-}" ]; then
  until_s="$(date -u -d "$UNTIL" +%s)" || { echo "fig1-full: UNTIL=\`$UNTIL\` is not a time" >&2; exit 2; }
fi
cargo build --release -p acrl-gpu-sweep --bin acrl
# A copy, so that a rebuild while shards run never swaps the binary.
bin_dir="$(mktemp -d)"
trap 'rm -rf "$bin_dir"' EXIT
cp target/release/acrl "$bin_dir/acrl"
acrl="$bin_dir/acrl"
commit="$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- reference envs gpu-sweep || echo +changes)"
mkdir -p "$results"
timings="$results/timings.tsv"
[ -f "$timings" ] || printf 'date\tshard\twall_s\tinstances\tinstance_steps\tload_before\tload_after\tthreads\tcommit\tmachine\n' > "$timings"
machine="$(nproc) cores, $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
for k in $(seq "$first" "$last"); do
  name="shard-$k-of-$n"
  [ -f "$results/$name.csv.gz" ] && continue
  if [ -n "$until_s" ] && [ "$(date -u +%s)" -ge "$until_s" ]; then
    echo "fig1-full: it is past $UNTIL; stopping before $name" >&2
    exit 0
  fi
  if [ -f "$sweep/$name/summary.json" ]; then
    # Finished earlier and not compacted yet: its timing.json is that run's.
    load0=-; load1=-
  else
    load0="$(cut -d' ' -f1 /proc/loadavg)"
    nice -n "${NICE:-10}" "$acrl" sweep "$spec" --backend cpu --threads "$threads" \
      --shard "$k/$n" --out "$sweep" --no-progress
    load1="$(cut -d' ' -f1 /proc/loadavg)"
  fi
  "$acrl" compact "$sweep/$name" --into "$results"
  python3 - "$sweep/$name" "$timings" "$k/$n" "$load0" "$load1" "$threads" "$commit" "$machine" <<'EOF'
import json, sys, datetime
d, out, shard, l0, l1, threads, commit, machine = sys.argv[1:]
t = json.load(open(f"{d}/timing.json"))
s = json.load(open(f"{d}/summary.json"))
when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
resumed = f" (resumed {t['instances_resumed']})" if t["instances_resumed"] else ""
with open(out, "a") as f:
    f.write(f"{when}\t{shard}\t{t['wall_seconds']:.1f}{resumed}\t{s['instances']}\t{s['instance_steps']}\t{l0}\t{l1}\t{threads}\t{commit}\t{machine}\n")
EOF
done
echo "fig1-full: shards $first..$last of $task are in $results" >&2
