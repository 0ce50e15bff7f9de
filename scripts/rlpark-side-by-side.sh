#!/usr/bin/env bash
# RLPark and acrl timed side by side, interleaved, on the same configuration:
# AC-S on the paper's pendulum, RLPark's 1e-8 trace threshold, λ = 0.5 (see
# docs/performance.md, "Side by side with RLPark"). Prints each pair's
# per-step thread CPU times and their ratio, with the date and the load.
#
# Usage: scripts/rlpark-side-by-side.sh [PAIRS (default 3)] [STEPS (default 1000000)]
#
# Needs a JDK (javac; Debian: apt-get install openjdk-17-jdk-headless) and
# RLPark's sources (EPL; never committed here) at $RLPARK_SRC, by default
# target/rlpark/src:
#   git clone https://github.com/rlpark/rlpark target/rlpark/src
#   git -C target/rlpark/src checkout 2baf7389c75a31831e5b1a68539771c1947b7f09
# The Java driver is the one printed in docs/performance.md, extracted from
# there, so the document and the run cannot differ.
set -euo pipefail
cd "$(dirname "$0")/.."

pairs="${1:-3}"
steps="${2:-1000000}"
for n in "$pairs" "$steps"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "rlpark-side-by-side: PAIRS and STEPS must be whole numbers ≥ 1, got \`$n\`" >&2; exit 2; }
done
src="${RLPARK_SRC:-target/rlpark/src}"
rltoys="$src/rlpark.plugin.rltoys"
if [ ! -d "$rltoys/jvsrc" ] || [ ! -f "$rltoys/rltoys-client.jar" ]; then
  echo "rlpark-side-by-side: no RLPark sources at $src (want $rltoys/jvsrc and rltoys-client.jar). Fetch them:" >&2
  echo "  git clone https://github.com/rlpark/rlpark $src" >&2
  echo "  git -C $src checkout 2baf7389c75a31831e5b1a68539771c1947b7f09" >&2
  echo "or point RLPARK_SRC at a checkout." >&2
  exit 1
fi
command -v javac >/dev/null || { echo "rlpark-side-by-side: no javac on PATH (Debian: apt-get install openjdk-17-jdk-headless)" >&2; exit 1; }

work=target/rlpark/build
rm -rf "$work"
mkdir -p "$work/src" "$work/classes" "$work/zephyr"

# The driver, from the ```java block of docs/performance.md that starts with
# its file marker.
python3 - "$work/src/RlparkTiming.java" <<'EOF'
import re, sys
doc = open("docs/performance.md", encoding="utf-8").read()
blocks = re.findall(r"```java\n(// file: RlparkTiming\.java\n.*?)```", doc, re.S)
if len(blocks) != 1:
    sys.exit(f"rlpark-side-by-side: docs/performance.md has {len(blocks)} RlparkTiming.java blocks, want 1")
open(sys.argv[1], "w", encoding="utf-8").write(blocks[0])
EOF

# RLPark's monitoring code refers to Zephyr, the authors' plotting tool: its
# synchronization and signal classes ship compiled inside rltoys-client.jar;
# its monitoring annotations and interfaces, which change nothing at run
# time, are stubbed here.
unzip -q -o "$rltoys/rltoys-client.jar" 'zephyr/*' -d "$work/zephyr"
stub() {
  mkdir -p "$work/stubs/$(dirname "$1")"
  printf '%s\n' "$2" >"$work/stubs/$1"
}
ann='zephyr/plugin/core/api/monitoring/annotations'
abs='zephyr/plugin/core/api/monitoring/abstracts'
wrap='zephyr/plugin/core/api/internal/monitoring/wrappers'
stub "$ann/Monitor.java" "package ${ann//\//.}; import java.lang.annotation.*; @Retention(RetentionPolicy.RUNTIME) public @interface Monitor { int level() default 0; String[] wrappers() default {}; String label() default \"\"; }"
stub "$ann/LabelProvider.java" "package ${ann//\//.}; import java.lang.annotation.*; @Retention(RetentionPolicy.RUNTIME) public @interface LabelProvider { String[] ids() default {}; }"
stub "$ann/IgnoreMonitor.java" "package ${ann//\//.}; import java.lang.annotation.*; @Retention(RetentionPolicy.RUNTIME) public @interface IgnoreMonitor {}"
stub "$abs/DataMonitor.java" "package ${abs//\//.}; public interface DataMonitor { void add(String label, Monitored monitored); }"
stub "$abs/LabeledCollection.java" "package ${abs//\//.}; public interface LabeledCollection { String label(int index); }"
stub "$abs/MonitorContainer.java" "package ${abs//\//.}; public interface MonitorContainer { void addToMonitor(DataMonitor monitor); }"
stub "$abs/Monitored.java" "package ${abs//\//.}; public interface Monitored { double monitoredValue(); }"
stub "$wrap/Abs.java" "package ${wrap//\//.}; public class Abs { public static final String ID = \"abs\"; }"
stub "$wrap/Squared.java" "package ${wrap//\//.}; public class Squared { public static final String ID = \"squared\"; }"

# Only the classes the driver uses, compiled from RLPark's sources (not the
# jar's older class files).
javac -nowarn -Xprefer:source -d "$work/classes" -cp "$work/zephyr" \
  -sourcepath "$rltoys/jvsrc:$work/stubs" "$work/src/RlparkTiming.java" 2>&1 | grep -v '^Note:' >&2 || true
[ -f "$work/classes/RlparkTiming.class" ] || { echo "rlpark-side-by-side: the Java driver did not compile" >&2; exit 1; }

cargo build --release --quiet -p acrl-benches --example side_by_side
acrl=target/release/examples/side_by_side

value() { awk -v k="$1" '$1 == k { print $2 }' <<<"$2"; }
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $steps steps"
echo "# thread CPU ns per step; ratio = RLPark / acrl"
printf '%-5s %-11s %9s %9s %7s %9s %7s\n' pair measure rlpark acrl_f64 ratio acrl_f32 ratio
for p in $(seq 1 "$pairs"); do
  j="$(java -cp "$work/classes:$work/zephyr" RlparkTiming "$steps")"
  r="$("$acrl" "$steps")"
  for m in whole_loop agent_step; do
    java_ns="$(value "${m}_cpu_ns" "$j")"
    f64_ns="$(value "${m}_f64_cpu_ns" "$r")"
    f32_ns="$(value "${m}_f32_cpu_ns" "$r")"
    awk -v p="$p" -v m="$m" -v j="$java_ns" -v d="$f64_ns" -v f="$f32_ns" \
      'BEGIN { printf "%-5s %-11s %9.1f %9.1f %6.1fx %9.1f %6.1fx\n", p, m, j, d, j / d, f, j / f }'
  done
done
