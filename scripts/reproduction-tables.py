#!/usr/bin/env python3
"""The tables of docs/reproduction/README.md, made from the reports' findings.json.

The README quotes verdicts and numbers in one place each: the sections
between `<!-- generated: NAME -->` and `<!-- end: NAME -->`, which this
script writes from

  docs/reproduction/full/{pendulum,mountain-car}/findings.json   (full grids)
  docs/reproduction/{pendulum,mountain-car}/findings.json        (reduced grids)

so that they cannot drift from the reports. Prose elsewhere links to them.

  scripts/reproduction-tables.py           rewrite the sections in place
  scripts/reproduction-tables.py --check   exit 1 naming every section that
                                           differs from what the reports say

Only the standard library: it runs on any python3 >= 3.8.
"""

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REPRO = ROOT / "docs" / "reproduction"
README = REPRO / "README.md"
TASKS = [("pendulum", "pendulum"), ("mountain-car", "mountain car")]
FINDINGS = {
    1: "1. A critic improves on A",
    2: "2. The best τ is > 1 (exception: INAC-S on mountain car)",
    3: "3. σ² scaling improves performance",
    4: "4. The natural gradient does not improve performance",
}


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        sys.exit(f"reproduction-tables: cannot read {path}: {e.strerror}")
    except json.JSONDecodeError as e:
        sys.exit(f"reproduction-tables: {path}:{e.lineno}: not JSON: {e.msg}")


def num(task, x):
    """A score: 3 decimals on the pendulum, whole returns on mountain car."""
    if x is None:
        return "–"
    return f"{x:.3f}" if task == "pendulum" else f"{x:,.0f}"


def interval(task, i):
    if not i:
        return "–"
    return f"{num(task, i['point'])} [{num(task, i['lo'])}, {num(task, i['hi'])}]"


def level(x):
    s = f"{x * 100:.2f}".rstrip("0").rstrip(".")
    return f"{s} %"


def confirmation(doc, path):
    c = doc.get("confirmation")
    if not c:
        sys.exit(f"reproduction-tables: {path}: no confirmation (run acrl report --confirm 30)")
    return c


def finding(doc, path, n, sample="confirmation"):
    block = confirmation(doc, path) if sample == "confirmation" else doc["in_sample"]
    for f in block["findings"]:
        if f["number"] == n:
            return f
    sys.exit(f"reproduction-tables: {path}: no finding {n} in {sample}")


def deciding(task, f):
    """Each deciding comparison: result and Δ with its interval."""
    parts = []
    for c in f["comparisons"]:
        if not c["decides"]:
            continue
        d = c["iqm_difference"]
        parts.append(
            f"{c['result']} (Δ IQM {interval(task, d)}, {level(c['level'])})"
            if d
            else c["result"]
        )
    return "; ".join(parts)


def context(task, f):
    """The comparisons shown beside the deciding ones (finding 1's other
    critic algorithms against A, finding 2's exception), 95 % intervals."""
    parts = []
    for c in f["comparisons"]:
        if c["decides"]:
            continue
        d = c["iqm_difference"]
        parts.append(f"{c['result']} (Δ IQM {interval(task, d)})" if d else c["result"])
    return f"; context, not deciding: {'; '.join(parts)}" if parts else ""


def best(doc, algorithm):
    for b in doc["best"]:
        if b["algorithm"] == algorithm:
            return b
    return None


def verdict_table(docs):
    """finding × task: the fresh-run verdict with its deciding comparisons,
    the in-sample verdict beside it."""
    head = "| finding | " + " | ".join(
        f"{name} (seed {confirmation(docs[t][0], docs[t][1])['seed']}, "
        f"{confirmation(docs[t][0], docs[t][1])['runs_per_config']} fresh runs) / in-sample"
        for t, name in TASKS
    )
    lines = [head + " |", "|---|" + "---|" * len(TASKS)]
    for n, title in FINDINGS.items():
        cells = []
        for t, _ in TASKS:
            doc, path = docs[t]
            f = finding(doc, path, n)
            g = finding(doc, path, n, "in_sample")
            cells.append(
                f"**{f['verdict']}**: {deciding(t, f)}{context(t, f)} / {g['verdict']}"
            )
        lines.append(f"| {title} | " + " | ".join(cells) + " |")
        if n == 2:
            crit = []
            for t, _ in TASKS:
                doc, path = docs[t]
                p = finding(doc, path, 2)["paper_criterion"]
                crit.append(f"**{p['verdict']}**: {p['text']}")
            lines.append(
                "| 2, by the paper's criterion (the best τ; no test) | " + " | ".join(crit) + " |"
            )
    return "\n".join(lines) + "\n"


def sensitivity_at(doc, algorithm, axis, value):
    for s in doc.get("sensitivity", []):
        if s["algorithm"] == algorithm and s["axis"] == axis:
            for p in s["points"]:
                if abs(p["value"] - value) <= 1e-12 * max(1.0, abs(value)):
                    return p
    return None


def ranked(doc):
    """The algorithms by their best configuration's fresh IQM, best first."""
    rows = [b for b in doc["best"] if b.get("confirmation")]
    return sorted(rows, key=lambda b: -b["confirmation"]["iqm"]["point"])


def comparison(f, x, y):
    for c in f["comparisons"]:
        if c["x"] == x and c["y"] == y:
            return c
    return None


def claims_table(docs):
    """Each of the paper's qualitative statements about Fig. 1 beside acrl's
    evidence on the fresh runs and its verdict."""
    pend, pend_path = docs["pendulum"]
    mc, mc_path = docs["mountain-car"]
    rows = []

    def both(n):
        return {t: finding(docs[t][0], docs[t][1], n) for t, _ in TASKS}

    def cell_f(t, f):
        return f"**{f['verdict']}**: {deciding(t, f)}"

    f1 = both(1)
    rows.append((
        "“a critic drastically improved the performance” (V)",
        cell_f("pendulum", f1["pendulum"]),
        cell_f("mountain-car", f1["mountain-car"]),
        "holds on both" if all(f["verdict"] == "holds" for f in f1.values()) else "see finding 1",
    ))
    f2 = both(2)
    rows.append((
        "“the best performance for every algorithm was almost always with eligibility traces (τ > 1)” (V)",
        f"test: **{f2['pendulum']['verdict']}**; paper's criterion: "
        f"**{f2['pendulum']['paper_criterion']['verdict']}** ({f2['pendulum']['paper_criterion']['text']})",
        f"test: **{f2['mountain-car']['verdict']}**; paper's criterion: "
        f"**{f2['mountain-car']['paper_criterion']['verdict']}** ({f2['mountain-car']['paper_criterion']['text']})",
        "by the paper's criterion: "
        + ", ".join(f"{name} {f2[t]['paper_criterion']['verdict']}" for t, name in TASKS)
        + "; by the strict test: "
        + ", ".join(f"{name} {f2[t]['verdict']}" for t, name in TASKS),
    ))
    b = best(mc, "INAC-S")
    exc = comparison(f2["mountain-car"], "INAC-S (τ > 1)", "INAC-S (τ = 1)")
    exc_agrees = b is not None and b["tau"] == 1.0
    rows.append((
        "“with only the exception of INAC-S on mountain car” (V)",
        "–",
        f"INAC-S's best τ = {b['tau']:g}; {exc['result']} "
        f"(Δ IQM {interval('mountain-car', exc['iqm_difference'])})" if b and exc else "–",
        "agrees" if exc_agrees else "differs: acrl's INAC-S on mountain car does best with traces",
    ))
    f3 = both(3)
    rows.append((
        "“the scaling gradient technique often improved the performance” (V); “gradient scaling often improved performance” (Fig. 1)",
        cell_f("pendulum", f3["pendulum"]),
        cell_f("mountain-car", f3["mountain-car"]),
        ", ".join(f"{name} {f3[t]['verdict']}" for t, name in TASKS),
    ))
    acs = {t: comparison(f3[t], "AC-S", "AC") for t, _ in TASKS}
    rows.append((
        "“particularly on the pendulum problem” (V)",
        f"AC-S − AC: Δ IQM {interval('pendulum', acs['pendulum']['iqm_difference'])}",
        f"AC-S − AC: Δ IQM {interval('mountain-car', acs['mountain-car']['iqm_difference'])}",
        "agrees: scaling helps on the pendulum"
        if f3["pendulum"]["verdict"] == "holds" and f3["mountain-car"]["verdict"] != "holds"
        else f"pendulum {f3['pendulum']['verdict']}, mountain car {f3['mountain-car']['verdict']}",
    ))
    f4 = both(4)
    rows.append((
        "“the natural gradient used in INAC and INAC-S did not improve performance (compared to AC and AC-S)” (V)",
        cell_f("pendulum", f4["pendulum"]),
        cell_f("mountain-car", f4["mountain-car"]),
        ", ".join(f"{name} {f4[t]['verdict']}" for t, name in TASKS),
    ))
    inac = {t: comparison(f4[t], "INAC", "AC") for t, _ in TASKS}
    rows.append((
        "“INAC did not perform better than AC” (Fig. 1)",
        f"{inac['pendulum']['result']}",
        f"{inac['mountain-car']['result']}",
        ", ".join(
            f"{name} {'agrees' if inac[t]['outcome'] == 'agrees with the finding' else inac[t]['outcome']}"
            for t, name in TASKS
        ),
    ))

    def top(doc, t):
        r = ranked(doc)
        return ", ".join(
            f"{b['algorithm']} {num(t, b['confirmation']['iqm']['point'])} (τ = {b['tau']:g})"
            for b in r
        )

    tops = {t: ranked(docs[t][0])[:2] for t, _ in TASKS}

    def top_two(t, name):
        names = sorted(b["algorithm"] for b in tops[t])
        traces = all(b["tau"] > 1 for b in tops[t])
        two = " and ".join(
            f"{b['algorithm']} (τ = {b['tau']:g})" for b in tops[t]
        )
        if names != ["AC", "AC-S"]:
            return f"{name}: the top two are {two} (differs)"
        if not traces:
            return f"{name}: the top two are {two} (agrees, but not both with traces)"
        return f"{name}: the top two are {two} (agrees)"

    rows.append((
        "“the best performing algorithms were AC and AC-S with eligibility traces” (Fig. 1)",
        "fresh IQM of each best: " + top(pend, "pendulum"),
        "fresh IQM of each best: " + top(mc, "mountain-car"),
        "; ".join(top_two(t, name) for t, name in TASKS),
    ))
    # Section VII's advice for AC and AC-S: α_r low (e.g. 0.001).
    parts = []
    agree = True
    for alg in ["AC", "AC-S"]:
        b = best(pend, alg)
        at = sensitivity_at(pend, alg, "α_r", 0.001)
        if b is None or at is None:
            sys.exit(
                f"reproduction-tables: {pend_path}: no {alg} best configuration or no "
                "α_r = 0.001 in its sensitivity curves"
            )
        mean = b["in_sample"]["mean"]
        parts.append(
            f"{alg}: best α_r = {b['alpha_r_factor']:g} ({num('pendulum', mean)}), "
            f"best at α_r = 0.001: {num('pendulum', at['mean'])} ± {num('pendulum', at['se'])}"
        )
        if b["alpha_r_factor"] > 0.001:
            agree = False
    rows.append((
        "“for the average reward, α_r should be low (e.g., 0.001)” (VII, for AC and AC-S)",
        "; ".join(parts) + " (in-sample, mean ± SE)",
        "– (no α_r: a starting-state task)",
        "agrees" if agree else "differs: a larger α_r does better on the pendulum",
    ))
    lines = [
        "| the paper says | pendulum (fresh runs) | mountain car (fresh runs) | acrl's verdict |",
        "|---|---|---|---|",
    ]
    for r in rows:
        lines.append("| " + " | ".join(r) + " |")
    return "\n".join(lines) + "\n"


def sections():
    full = {t: (load(p := REPRO / "full" / t / "findings.json"), p) for t, _ in TASKS}
    reduced = {t: (load(p := REPRO / t / "findings.json"), p) for t, _ in TASKS}
    return {
        "verdicts-full": verdict_table(full),
        "claims": claims_table(full),
        "verdicts-reduced": verdict_table(reduced),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="compare instead of rewriting")
    ap.add_argument("--readme", type=Path, default=README)
    args = ap.parse_args()
    text = args.readme.read_text(encoding="utf-8")
    out = text
    stale = []
    for name, body in sections().items():
        pat = re.compile(
            rf"(<!-- generated: {re.escape(name)} -->\n)(.*?)(<!-- end: {re.escape(name)} -->)",
            re.S,
        )
        m = pat.search(out)
        if not m:
            sys.exit(f"reproduction-tables: {args.readme}: no section `<!-- generated: {name} -->`")
        if m.group(2) != body:
            stale.append(name)
        out = out[: m.start(2)] + body + out[m.end(2):]
    if args.check:
        if stale:
            print(
                f"{args.readme}: sections {', '.join(stale)} differ from the reports' findings.json; "
                "run scripts/reproduction-tables.py",
                file=sys.stderr,
            )
            return 1
        return 0
    if out != text:
        args.readme.write_text(out, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
