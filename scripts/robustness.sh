#!/usr/bin/env bash
# Which of the full grids' verdicts survive (docs/reproduction/README.md,
# "Which verdicts survive"): reruns, from the committed compact results, the
# full-grid report of each task under each variation, into
# docs/reproduction/robustness/TASK-VARIATION/:
#   base      the full grid alone (docs/reproduction/results/fig1-TASK);
#   edges     + the sub-grids beyond its best values on a grid edge
#             (acrl report … --extend docs/reproduction/results/robustness/NAME);
#   alpha-w   + INAC's α_w swept apart from α_v;
#   all       + every sub-grid of the task;
#   length-2x the full grid, its confirmation runs twice the spec's length
#             (--confirm-length: 200,000 steps, 200 episodes).
# Each report confirms on 30 fresh runs (--confirm 30). Then prints the
# section "Which verdicts survive" (each finding's verdict on the fresh runs,
# confirmation.findings[].verdict of each findings.json, under each
# variation beside the base; what each variation moved; the sub-grids'
# sizes and times) and, with --update-readme, puts it in
# docs/reproduction/README.md in place of the section there (or at its end).
#
# The sub-grids' compact results come from scripts/robustness-sweeps.sh.
#
# Usage: scripts/robustness.sh [--update-readme]
#   THREADS (default 2) and NICE (default 10) are passed on; ACRL_BIN=PATH
#   runs that binary instead of building one; ONLY="mountain-car-edges …"
#   reruns only those reports (the section is still made from all of them;
#   ONLY=- reruns none and only remakes the section).
set -euo pipefail
cd "$(dirname "$0")/.."

# ---------------------------------------------------------------------------
# CONFIRMATION SEED. Empty: each report's default (`acrl report --confirm`
# derives it from the full grid's spec fingerprint, never the sweeps' seed
# 1; the same for every variation of a task, since a pooled report keeps
# the full grid's fingerprint, and the seed docs/reproduction/full/ uses), so
# a compared configuration found in two variations has the same fresh runs
# in both. Set a number (never 1) to confirm every report on that seed.
CONFIRM_SEED="${CONFIRM_SEED:-}"
# ---------------------------------------------------------------------------

update_readme=false
case "${1:-}" in
  --update-readme) update_readme=true ;;
  "") ;;
  *) echo "usage: scripts/robustness.sh [--update-readme]" >&2; exit 2 ;;
esac
threads="${THREADS:-2}"
results=docs/reproduction/results
sub="$results/robustness"
outs=docs/reproduction/robustness

# TASK VARIATION sub-grids… (the base and length-2x use none).
variations=(
  "mountain-car base"
  "mountain-car edges mountain-car-natural-edges mountain-car-ac-alpha-v"
  "mountain-car alpha-w mountain-car-natural-alpha-w"
  "mountain-car all mountain-car-natural-edges mountain-car-ac-alpha-v mountain-car-natural-alpha-w"
  "mountain-car length-2x"
  "pendulum base"
  "pendulum edges pendulum-natural-alpha-r pendulum-ac-alpha-v pendulum-a-tau"
  "pendulum alpha-w pendulum-natural-alpha-w"
  "pendulum all pendulum-natural-alpha-r pendulum-ac-alpha-v pendulum-a-tau pendulum-natural-alpha-w"
  "pendulum length-2x"
)

if [ -n "${ACRL_BIN:-}" ]; then
  acrl="$ACRL_BIN"
else
  cargo build --release -p acrl-gpu-sweep --bin acrl
  acrl=target/release/acrl
fi
seed_flag=()
if [ -n "$CONFIRM_SEED" ]; then
  "$acrl" report --help | grep -q -- '--confirm-seed' || {
    echo "robustness: CONFIRM_SEED=$CONFIRM_SEED, but this acrl report has no --confirm-seed" >&2
    exit 2
  }
  seed_flag=(--confirm-seed "$CONFIRM_SEED")
fi
mkdir -p "$outs"
timings="$outs/timings.tsv"
[ -f "$timings" ] || printf 'date\treport\twall_s\tload_before\tload_after\tthreads\n' > "$timings"
commands="$outs/commands.txt"
: > "$commands.partial"
for v in "${variations[@]}"; do
  read -r task name grids <<< "$v"
  out="$outs/$task-$name"
  args=(report "$results/fig1-$task" --confirm 30 "${seed_flag[@]}"
        --source-label "$results/fig1-$task")
  for g in $grids; do
    [ -f "$sub/$g/spec.toml" ] || { echo "robustness: no compact results in $sub/$g (scripts/robustness-sweeps.sh $g)" >&2; exit 2; }
    args+=(--extend "$sub/$g")
  done
  if [ "$name" = length-2x ]; then
    case "$task" in
      pendulum) args+=(--confirm-length 200000) ;;
      mountain-car) args+=(--confirm-length 200) ;;
    esac
  fi
  echo "target/release/acrl ${args[*]} --out $out" >> "$commands.partial"
  if [ -n "${ONLY:-}" ] && ! printf '%s\n' $ONLY | grep -qx "$task-$name"; then
    continue
  fi
  # Fresh each time: a journal of other confirmation runs (another seed,
  # another length) is refused, not mixed.
  rm -rf "$out"
  load0="$(cut -d' ' -f1 /proc/loadavg)"
  t0="$(date +%s%N)"
  nice -n "${NICE:-10}" "$acrl" "${args[@]}" --out "$out" --threads "$threads" \
    --no-progress --dpi 100 > /dev/null
  t1="$(date +%s%N)"
  load1="$(cut -d' ' -f1 /proc/loadavg)"
  printf '%s\t%s\t%.1f\t%s\t%s\t%s\n' "$(date -u +%Y-%m-%dT%H:%MZ)" "$task-$name" \
    "$(awk "BEGIN { print ($t1 - $t0) / 1e9 }")" "$load0" "$load1" "$threads" >> "$timings"
  echo "robustness: $task-$name done" >&2
done
mv -f "$commands.partial" "$commands"

section="$(mktemp)"
trap 'rm -f "$section"' EXIT
python3 - "$outs" "$sub" "$commands" "$timings" "${CONFIRM_SEED:-}" > "$section" <<'PY'
import csv, datetime, json, os, subprocess, sys
outs, sub, commands, timings, seed = sys.argv[1:]
TASKS = ["mountain-car", "pendulum"]
TITLE = {"mountain-car": "Mountain car", "pendulum": "Pendulum"}
VARS = ["base", "edges", "alpha-w", "all", "length-2x"]
HEAD = {
    "base": "full grid",
    "edges": "+ sub-grids beyond its edges",
    "alpha-w": "+ α_w apart from α_v",
    "all": "+ all sub-grids",
    "length-2x": "runs twice as long",
}
SUBS = {
    "mountain-car": {
        "edges": ["mountain-car-natural-edges", "mountain-car-ac-alpha-v"],
        "alpha-w": ["mountain-car-natural-alpha-w"],
    },
    "pendulum": {
        "edges": ["pendulum-natural-alpha-r", "pendulum-ac-alpha-v", "pendulum-a-tau"],
        "alpha-w": ["pendulum-natural-alpha-w"],
    },
}

def load(task, v):
    d = f"{outs}/{task}-{v}"
    f = json.load(open(f"{d}/findings.json"))
    params = {}
    with open(f"{d}/confirm/scores.csv") as fh:
        for row in csv.DictReader(fh):
            params[int(row["config"])] = row
    return f, params

def fmt(task, m, se):
    if task == "pendulum":
        return f"{m:.4f} ± {se:.4f}"
    return f"{m:.1f} ± {se:.1f}"

AXES = [("tau", "τ"), ("alpha_v_factor", "α_v"), ("alpha_u_factor", "α_u"),
        ("alpha_r_factor", "α_r"), ("alpha_w_factor", "α_w")]

def describe(row):
    return ", ".join(f"{n} {row[k]}" for k, n in AXES if row.get(k) not in (None, ""))

def describe_best(b):
    out = []
    for k, n in AXES:
        x = b.get(k)
        if x is not None:
            out.append(f"{n} {x:g}")
    return ", ".join(out)

data = {t: {v: load(t, v) for v in VARS} for t in TASKS}

def same(o, b):
    return all(o.get(k) == b.get(k) for k, _ in AXES)

def best_text(t, v, b):
    """A best configuration's parameters, as its confirm/scores.csv row has them."""
    row = data[t][v][1].get(b["config"])
    return describe(row) if row else describe_best(b)

def verdicts(f):
    return {g["number"]: g["verdict"] for g in f["confirmation"]["findings"]}

def claims(f):
    return {g["number"]: g["claim"] for g in f["confirmation"]["findings"]}

def sides(f):
    """label -> config of each compared side, on the confirmation runs."""
    out = {}
    for g in f["confirmation"]["findings"]:
        for c in g["comparisons"]:
            for s in ("x", "y"):
                if c[f"{s}_config"] is not None:
                    out[c[s]] = c[f"{s}_config"]
    return out

def source_of(f, config):
    src = f.get("sources")
    if not src:
        return None
    for e in src["compared_configs"]:
        if e["config"] == config:
            return e["source"]
    return None

lines = []
p = lines.append
now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
p("## Which verdicts survive")
p("")
seeds = {t: {data[t][v][0]["confirmation"]["seed"] for v in VARS} for t in TASKS}
for t in TASKS:
    assert len(seeds[t]) == 1, f"{t}: the variations were confirmed on different seeds: {seeds[t]}"
seed_text = ", ".join(f"{TITLE[t].lower()} {next(iter(seeds[t]))}" for t in TASKS)
p("<!-- Written by scripts/robustness.sh (--update-readme): edit the script, not this section. -->")
p("")
p(f"Generated by `scripts/robustness.sh` on {now} (commit `{commit}`). Each "
  "verdict is decided by [the protocol](protocol.md) on 30 fresh runs of the "
  "configurations chosen on the sweep's 30 (`--confirm 30`; confirmation seeds: "
  + seed_text + ", the same for every variation of a task, so that a configuration "
  "compared in two variations has the same fresh runs in both); a verdict in bold "
  "differs from the full grid's. The reports: "
  + ", ".join(f"[{t} {v}](robustness/{t}-{v}/report.md)" for t in TASKS for v in VARS) + ".")
p("")
p("- **full grid**: the full grid's report, as above.")
p("- **+ sub-grids beyond its edges**: the full grid pooled (`acrl report --extend`) with "
  "sub-grids swept beyond the best values that sat on its edges (specs/robustness/: "
  "mountain car's INAC and INAC-S α_u below 10⁻⁴ and τ above 32, AC and AC-S α_v above 1; "
  "the pendulum's INAC and INAC-S α_r below 10⁻⁴ down to 0, AC α_v above 1, A τ above 32).")
p("- **+ α_w apart from α_v**: the full grid pooled with a sub-grid that sweeps INAC's and "
  "INAC-S's α_w over five decades apart from α_v (the paper names α_w as a step size of its "
  "own; the full grid ties it to α_v, as the paper's sweep does) around their best configurations.")
p("- **+ all sub-grids**: both together.")
p("- **runs twice as long**: the full grid's choice, confirmed on runs twice the spec's length "
  "(`--confirm-length`: 200,000 steps on the pendulum, 200 episodes on mountain car; a run's "
  "score is then its mean over the whole longer run).")
p("")
p("| task | finding | " + " | ".join(HEAD[v] for v in VARS) + " |")
p("|---|---|" + "---|" * len(VARS))
for t in TASKS:
    base = verdicts(data[t]["base"][0])
    names = claims(data[t]["base"][0])
    for n in sorted(base):
        cells = []
        for v in VARS:
            x = verdicts(data[t][v][0]).get(n, "–")
            cells.append(x if v == "base" or x == base[n] else f"**{x}**")
        p(f"| {TITLE[t].lower()} | {n}. {names[n].split(' (')[0]} | " + " | ".join(cells) + " |")
p("")
changed = []
for t in TASKS:
    bfind = {g["number"]: g for g in data[t]["base"][0]["confirmation"]["findings"]}
    for v in VARS[1:]:
        for g in data[t][v][0]["confirmation"]["findings"]:
            o = bfind[g["number"]]
            if g["verdict"] != o["verdict"]:
                changed.append(f"- {TITLE[t]}, finding {g['number']}, {HEAD[v]}: "
                               f"{o['verdict']} → **{g['verdict']}**: {g['summary']} "
                               f"(full grid: {o['summary']}).")
p("**Verdicts that changed**: " + ("none." if not changed else ""))
if changed:
    p("")
    lines.extend(changed)
p("")
p("### What each variation changed")
for t in TASKS:
    bf, bparams = data[t]["base"]
    bbest = {b["algorithm"]: b for b in bf["best"]}
    bsides = sides(bf)
    for v in VARS[1:]:
        f, params = data[t][v]
        p("")
        p(f"**{TITLE[t]}, {HEAD[v]}.**")
        moved = []
        for b in f["best"]:
            a = b["algorithm"]
            o = bbest.get(a)
            conf = b["confirmation"]
            oconf = o["confirmation"] if o else None
            if o and same(o, b):
                if v == "length-2x" and conf and oconf:
                    moved.append(f"{a}: the same best ({best_text(t, v, b)}); fresh runs "
                                 f"{fmt(t, oconf['mean'], oconf['se'])} at the spec's length, "
                                 f"{fmt(t, conf['mean'], conf['se'])} at twice it "
                                 f"({conf['diverged_runs']} of {conf['runs']} diverged)")
                continue
            src = source_of(f, b["config"])
            moved.append(
                f"{a}'s best moved from ({best_text(t, 'base', o) if o else '–'}) to ({best_text(t, v, b)})"
                + (f", from `{src}`" if src else "")
                + f": in-sample {fmt(t, o['in_sample']['mean'], o['in_sample']['se'])} → "
                f"{fmt(t, b['in_sample']['mean'], b['in_sample']['se'])}"
                + (f"; fresh runs {fmt(t, oconf['mean'], oconf['se'])} → "
                   f"{fmt(t, conf['mean'], conf['se'])}" if conf and oconf else ""))
        sd = sides(f)
        for label, c in sd.items():
            if label in bbest or label not in bsides or bsides[label] == c:
                continue
            if bsides[label] in bparams and c in params:
                src = source_of(f, c)
                moved.append(f"{label} (a side of finding 2) moved from ({describe(bparams[bsides[label]])}) "
                             f"to ({describe(params[c])})" + (f", from `{src}`" if src else ""))
        if not moved:
            moved.append("no best configuration moved")
        for m in moved:
            p(f"- {m}.")
        edges = [e["text"] + (" (nothing lower exists: r̄ is then never learned)"
                              if e["axis"] == "α_r" and e["value"] == 0 else "")
                 for e in f["grid_edges"]]
        p(f"- Best values still on the edge of what was tried: "
          + ("; ".join(edges) if edges else "none") + ".")
p("")
p("A best value inside the pooled values is not known to be an optimum either: the "
  "sub-grids cover only the neighbourhood of the full grid's best configurations, so "
  "the pool is no longer a full grid (the edge check looks at the values tried per "
  "algorithm and axis, whatever the other parameters were), and in a pooled report's "
  "sensitivity tables a value only a sub-grid tried is the best of that neighbourhood alone.")
p("")
p("### The sub-grids")
p("")
p("| sub-grid | instances | shared with the full grid | wall time (2 threads) | load | when |")
p("|---|---:|---:|---:|---|---|")
seen = set()
for t in TASKS:
    f = data[t]["all"][0]
    for s in f["sources"]["results"][1:]:
        name = os.path.basename(s["label"])
        seen.add(name)
        rows = list(csv.DictReader(open(f"{sub}/{name}/timings.tsv"), delimiter="\t"))
        wall = sum(float(r["wall_s"].split()[0]) for r in rows)
        loads = [float(x) for r in rows for x in (r["load_before"], r["load_after"]) if x != "-"]
        shared = s["configs"] - s["new_configs"]
        p(f"| [{name}](../../specs/robustness/{name}.toml) | {s['instances']:,} | "
          f"{shared} configs | {wall / 60:.1f} min ({len(rows)} shard{'s' if len(rows) > 1 else ''}) | "
          f"{min(loads):.1f}–{max(loads):.1f} | {rows[0]['date'][:10]} |")
p("")
p("Each sub-grid has the full spec's seed, runs, length and recording, so its configurations "
  "that are also in the full grid have the same runs there: `acrl report --extend` checked "
  "every one of them bit for bit in every pooled report above. The sub-grids are run by "
  "`scripts/robustness-sweeps.sh` (`acrl sweep specs/robustness/NAME.toml --shard K/N`, "
  "then `acrl compact` into `docs/reproduction/results/robustness/NAME/`, with its "
  "`timings.tsv`).")
p("")
p("### The commands")
p("")
p("`scripts/robustness.sh` (add `--update-readme` to put this section here) runs:")
p("")
p("```sh")
for line in open(commands):
    p(line.rstrip("\n"))
p("```")
p("")
rows = list(csv.DictReader(open(timings), delimiter="\t"))
last = {}
for r in rows:
    last[r["report"]] = r
wall = sum(float(r["wall_s"]) for r in last.values())
loads = [float(x) for r in last.values() for x in (r["load_before"], r["load_after"])]
p(f"each with `--threads 2 --no-progress --dpi 100`, into `docs/reproduction/robustness/TASK-VARIATION/`: "
  f"the {len(last)} reports took {wall / 60:.1f} min together here (latest runs, "
  f"{min(r['date'] for r in last.values())[:10]}, load {min(loads):.1f}–{max(loads):.1f}; "
  f"`docs/reproduction/robustness/timings.tsv`).")
print("\n".join(lines))
PY
cat "$section"
if $update_readme; then
  python3 - docs/reproduction/README.md "$section" <<'PY'
import sys
readme, section = sys.argv[1:]
text = open(readme).read()
new = open(section).read().rstrip("\n") + "\n"
start = text.find("## Which verdicts survive")
if start < 0:
    at = text.find("## Reduced grids")
    text = (text[:at] + new + "\n" + text[at:]) if at >= 0 else (text.rstrip("\n") + "\n\n" + new)
else:
    end = text.find("\n## ", start + 1)
    text = text[:start] + new + ("\n" + text[end + 1:] if end >= 0 else "")
open(readme + ".partial", "w").write(text)
PY
  mv -f docs/reproduction/README.md.partial docs/reproduction/README.md
  echo "robustness: the section is in docs/reproduction/README.md" >&2
fi
