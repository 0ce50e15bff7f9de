#!/usr/bin/env bash
# The robustness sub-grids (specs/robustness/NAME.toml: targeted extensions
# of the full Fig. 1 grids, each spec's comment says what it tests and its
# size), each in shards that finish in a few minutes here, every finished
# shard kept as compact results to commit, as scripts/fig1-full.sh does for
# the full grids: for each shard K of N not yet in
# docs/reproduction/results/robustness/NAME/,
#   acrl sweep specs/robustness/NAME.toml --backend cpu --shard K/N --out sweeps/robustness/NAME
#   acrl compact sweeps/robustness/NAME/shard-K-of-N --into docs/reproduction/results/robustness/NAME
# and a line in that directory's timings.tsv (date, shard, wall seconds,
# instances, instance-steps, load before and after, threads, the commit the
# binary was built from, machine). A killed run resumes (the sweep from its
# journal; compacted shards are skipped). scripts/robustness.sh then
# reports from them.
#
# Usage: scripts/robustness-sweeps.sh [NAME...]   (default: every sub-grid)
#   THREADS (default 2) and NICE (default 10) are passed on; ACRL_BIN=PATH
#   runs that binary instead of building one.
set -euo pipefail
cd "$(dirname "$0")/.."
# NAME:N, N the shards (each a few minutes on 2 cores; `acrl sweep SPEC --plan`).
grids=(
  mountain-car-natural-edges:2
  mountain-car-ac-alpha-v:1
  mountain-car-natural-alpha-w:2
  pendulum-natural-alpha-r:2
  pendulum-ac-alpha-v:1
  pendulum-a-tau:1
  pendulum-natural-alpha-w:2
)
want=("$@")
threads="${THREADS:-2}"
if [ -n "${ACRL_BIN:-}" ]; then
  built="$ACRL_BIN"
else
  cargo build --release -p acrl-gpu-sweep --bin acrl
  built=target/release/acrl
fi
# A copy of the binary, so that a rebuild while shards run never swaps it.
bin_dir="target/robustness-sweeps"
mkdir -p "$bin_dir"
acrl="$bin_dir/acrl.$$"
cp "$built" "$acrl"
trap 'rm -f "$acrl"' EXIT
commit="$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- reference envs gpu-sweep || echo +changes)"
machine="$(nproc) cores, $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
for g in "${grids[@]}"; do
  name="${g%%:*}" n="${g##*:}"
  if [ "${#want[@]}" -gt 0 ] && ! printf '%s\n' "${want[@]}" | grep -qx "$name"; then
    continue
  fi
  spec="specs/robustness/$name.toml"
  sweep="sweeps/robustness/$name"
  results="docs/reproduction/results/robustness/$name"
  mkdir -p "$results"
  timings="$results/timings.tsv"
  [ -f "$timings" ] || printf 'date\tshard\twall_s\tinstances\tinstance_steps\tload_before\tload_after\tthreads\tcommit\tmachine\n' > "$timings"
  for k in $(seq 0 $((n - 1))); do
    shard="shard-$k-of-$n"
    [ -f "$results/$shard.csv.gz" ] && continue
    load0="$(cut -d' ' -f1 /proc/loadavg)"
    nice -n "${NICE:-10}" "$acrl" sweep "$spec" --backend cpu --threads "$threads" \
      --shard "$k/$n" --out "$sweep" --no-progress
    load1="$(cut -d' ' -f1 /proc/loadavg)"
    "$acrl" compact "$sweep/$shard" --into "$results"
    python3 - "$sweep/$shard" "$timings" "$k/$n" "$load0" "$load1" "$threads" "$commit" "$machine" <<'PY'
import json, os, sys, datetime
d, out, shard, l0, l1, threads, commit, machine = sys.argv[1:]
t = json.load(open(f"{d}/timing.json"))
s = json.load(open(f"{d}/summary.json"))
end = os.stat(f"{d}/timing.json").st_mtime
when = datetime.datetime.fromtimestamp(end, datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
resumed = f" (resumed {t['instances_resumed']})" if t["instances_resumed"] else ""
fields = [when, shard, f"{t['wall_seconds']:.1f}{resumed}", str(s["instances"]), str(s["instance_steps"]), l0, l1, threads, commit, machine]
with open(out, "a") as f:
    f.write("\t".join(fields) + "\n")
PY
  done
  echo "robustness-sweeps: $name ($n shards) is in $results" >&2
done
