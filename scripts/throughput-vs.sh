#!/usr/bin/env bash
# Today's sweep engine against an earlier one, in one run: builds this tree's
# benches/benches/sweep_throughput.rs against the library of commit REV (in a
# temporary git worktree) and against this tree's, then runs the two
# interleaved PAIRS times and prints, per workload, each pair's 2-thread
# instance-steps/s and the ratio (this tree / REV), with the date and the
# load. Everything after `--` goes to the bench (default: --no-gpu).
#
# After the pairs it prints each workload's median ratio and range. With
# INSTRUCTIONS=1 it then counts, under valgrind's callgrind, the
# instructions of both binaries on each workload (--steps 20000 --instances
# 2 --episodes 3): deterministic, the figure to trust on a noisy machine.
# With CPU_TIME=1 it also runs each workload alone (`--only W`, the same
# bench arguments) pinned to one core (taskset), PAIRS interleaved pairs,
# and prints the ratio of the two processes' CPU time (user + system, from
# bash's `time`): a figure free of the threads' balance and of the other
# core's load (it still moves with the machine's speed).
#
# Usage: [INSTRUCTIONS=1] [CPU_TIME=1] scripts/throughput-vs.sh [REV (default
#        d8ca327, the engine before issue 13's work)] [PAIRS (default 3)]
#        [-- BENCH ARGS]
set -euo pipefail
cd "$(dirname "$0")/.."

rev="${1:-d8ca327}"
pairs="${2:-3}"
shift $(( $# >= 2 ? 2 : $# ))
[ "${1:-}" = "--" ] && shift
bench_args=("$@")
[ ${#bench_args[@]} -eq 0 ] && bench_args=(--no-gpu)
[[ "$pairs" =~ ^[1-9][0-9]*$ ]] || { echo "throughput-vs: PAIRS must be a whole number ≥ 1, got \`$pairs\`" >&2; exit 2; }
git rev-parse --verify --quiet "$rev^{commit}" >/dev/null || { echo "throughput-vs: \`$rev\` is not a commit here" >&2; exit 2; }
case "${CPU_TIME:-0}" in
  0) ;;
  1) command -v taskset >/dev/null || { echo "throughput-vs: CPU_TIME=1 needs taskset on PATH (Debian: util-linux)" >&2; exit 2; } ;;
  *) echo "throughput-vs: CPU_TIME must be 0 or 1, got \`$CPU_TIME\`" >&2; exit 2 ;;
esac
case "${INSTRUCTIONS:-0}" in
  0) ;;
  1) command -v valgrind >/dev/null || { echo "throughput-vs: INSTRUCTIONS=1 needs valgrind on PATH (Debian: apt-get install valgrind)" >&2; exit 2; } ;;
  *) echo "throughput-vs: INSTRUCTIONS must be 0 or 1, got \`$INSTRUCTIONS\`" >&2; exit 2 ;;
esac

root="$(pwd)"
work="$(mktemp -d)"
cleanup() { git worktree remove --force "$work/old" >/dev/null 2>&1 || true; rm -rf "$work"; }
trap cleanup EXIT

# Builds the bench in directory $1 into target directory $2 and copies the
# binary to $3. REV builds into a target directory of its own: sharing this
# tree's would leave REV's workspace crates there under the same names,
# newer than this tree's sources, and cargo would then take them as fresh
# for this tree's next build.
build() {
  local exe
  exe="$(cd "$1" && CARGO_TARGET_DIR="$2" cargo bench -p acrl-benches --bench sweep_throughput --no-run 2>&1 \
    | tee "$work/build.log" | sed -n 's/.*Executable .*(\(.*\)).*/\1/p' | tail -1)"
  if [ -z "$exe" ]; then cat "$work/build.log" >&2; echo "throughput-vs: build in $1 failed" >&2; exit 1; fi
  case "$exe" in /*) ;; *) exe="$1/$exe" ;; esac
  cp "$exe" "$3"
}

git worktree add --detach --quiet "$work/old" "$rev"
cp benches/benches/sweep_throughput.rs "$work/old/benches/benches/sweep_throughput.rs"
echo "building the bench against $rev ($(git log -1 --format=%s "$rev" | cut -c1-60)…)" >&2
old_target="$root/target/throughput-vs"
if [ ! -d "$old_target/release" ] && [ -d "$root/target/release" ]; then
  # The dependencies are the same builds: start from this tree's (REV's own
  # crates are rebuilt, their sources being newer).
  mkdir -p "$old_target" && cp -a "$root/target/release" "$old_target/release"
fi
build "$work/old" "$old_target" "$work/bench-old"
echo "building the bench against this tree ($(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo ', with uncommitted changes'))" >&2
build "$root" "$root/target" "$work/bench-new"

echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), bench args: ${bench_args[*]}"
# "name: …" starts a workload; "cpu, 2 threads: RATE" is its figure.
rates() { awk '/^[a-z-]+: [0-9]+ instances/ {w=$1; sub(":","",w)} /cpu, 2 threads:/ {print w, $4}' "$1"; }
for p in $(seq 1 "$pairs"); do
  "$work/bench-old" "${bench_args[@]}" > "$work/old.txt"
  "$work/bench-new" "${bench_args[@]}" > "$work/new.txt"
  join <(rates "$work/old.txt" | sort) <(rates "$work/new.txt" | sort) | while read -r w old new; do
    awk -v p="$p" -v w="$w" -v o="$old" -v n="$new" \
      'BEGIN { printf "pair %d  %-18s %s %10.0f  this tree %10.0f instance-steps/s  ratio %.2f×\n", p, w, "'"$rev"'", o, n, n / o }'
  done
done | tee "$work/pairs.txt"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
# Prints the median ratio of each workload's pairs in file $1 (the workload
# in field $2, the ratio last), with the smallest and largest, each line
# starting with $3.
medians() {
  awk -v f="$2" '{ r = $NF; sub("×", "", r); print $f, r }' "$1" | sort -k1,1 -k2,2g | awk -v label="$3" '
    { w[NR] = $1; r[NR] = $2 }
    END {
      for (i = 1; i <= NR; i = j) {
        for (j = i; j <= NR && w[j] == w[i]; j++) {}
        n = j - i; m = (n % 2) ? r[i + (n - 1) / 2] : (r[i + n / 2 - 1] + r[i + n / 2]) / 2
        printf "%s %-18s ratio %.2f× (%.2f–%.2f, %d pairs)\n", label, w[i], m, r[i], r[j - 1], n
      }
    }'
}
medians "$work/pairs.txt" 3 median

# Prints the CPU seconds (user + system) of one pinned run of binary $1 on
# workload $2.
cpu_seconds() {
  local TIMEFORMAT='%U %S' t
  t="$( { time taskset -c 0 "$1" --only "$2" "${bench_args[@]}" >/dev/null 2>"$work/cpu.log"; } 2>&1 )" \
    || { cat "$work/cpu.log" >&2; echo "throughput-vs: $1 failed on $2" >&2; exit 1; }
  awk -v t="$t" 'BEGIN { split(t, a, " "); printf "%.3f", a[1] + a[2] }'
}

if [ "${CPU_TIME:-0}" = 1 ]; then
  echo "CPU time, each workload alone on one core (taskset -c 0), $(date -u '+%H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg):"
  for w in $(awk '{ print $3 }' "$work/pairs.txt" | sort -u); do
    for p in $(seq 1 "$pairs"); do
      o="$(cpu_seconds "$work/bench-old" "$w")"
      n="$(cpu_seconds "$work/bench-new" "$w")"
      awk -v p="$p" -v w="$w" -v o="$o" -v n="$n" \
        'BEGIN { printf "cpu pair %d  %-18s %s %8.3f s  this tree %8.3f s  ratio %.2f×\n", p, w, "'"$rev"'", o, n, o / n }'
    done
  done | tee "$work/cpu.txt"
  medians "$work/cpu.txt" 4 "cpu median"
fi

if [ "${INSTRUCTIONS:-0}" = 1 ]; then
  echo "instructions (callgrind; --steps 20000 --instances 2 --episodes 3):"
  # The workloads the pairs ran (all, or those of --only).
  for w in $(awk '{ print $3 }' "$work/pairs.txt" | sort -u); do
    for side in old new; do
      valgrind --tool=callgrind --callgrind-out-file=/dev/null "$work/bench-$side" --only "$w" --no-gpu \
        --steps 20000 --instances 2 --episodes 3 >/dev/null 2>"$work/cg-$side.log" \
        || { cat "$work/cg-$side.log" >&2; echo "throughput-vs: callgrind failed on $w" >&2; exit 1; }
      sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$work/cg-$side.log" > "$work/cg-$side.n"
    done
    awk -v w="$w" -v o="$(cat "$work/cg-old.n")" -v n="$(cat "$work/cg-new.n")" \
      'BEGIN { printf "instructions %-18s %s %13.0f  this tree %13.0f  ratio %.2f× fewer\n", w, "'"$rev"'", o, n, o / n }'
  done
fi
