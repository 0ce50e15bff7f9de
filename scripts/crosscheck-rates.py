#!/usr/bin/env python3
"""The cross-check's two error rates, measured: false alarms on correct
implementations and misses of planted bugs.

examples/numpy_ac.py writes the traces: correct ones in every summation
style (np.sum, np.dot, sequential, reversed, math.fsum, Kahan), algorithm
(A, AC, AC-S, INAC, INAC-S), setting, task, discount and trace decay, plus
runs where the learned sigma shrinks, float32 runs and the issue's
reproduction case; and the same implementation with one planted bug each
(a step size off by 1e-6 to 1e-2 relative, gamma missing in one trace's
decay, a dot product in float32, one update skipped, an episode start one
step late, r_bar updated with the old delta). Each trace goes through
`acrl crosscheck --json` in every mode the binary has: `--fixed` (the fixed
tolerance) and the default; a binary without `--fixed` is the fixed
tolerance, and its default is reported as the fixed mode.

For a bug the planted step is the first step at which the buggy trace
differs from the correct one of the same seed (its "twin"); the bug counts
as found in a mode when the checker's first failure is at or after that
step (a failure before it is a false alarm on the shared prefix, and
credits nothing).

    /usr/bin/python3 scripts/crosscheck-rates.py --scale ci
    /usr/bin/python3 scripts/crosscheck-rates.py --scale full --acrl target/release/acrl \\
        --markdown target-rates/full.md --json target-rates/full.json
    /usr/bin/python3 scripts/crosscheck-rates.py --scale full --only misses   # the bugs and their twins
    /usr/bin/python3 scripts/crosscheck-rates.py --scale full --list     # the cases, as numpy_ac.py commands

The binary is --acrl PATH, else $ACRL_BIN, else target/release/acrl under
the repository root; it is copied to the temporary directory first, so that
a rebuild during the run cannot mix two binaries. Traces are seeded (the
seed is a CRC-32 of the case's name), so every run writes the same traces;
--keep-traces DIR keeps them. Progress goes to stderr; the Markdown tables
to stdout or --markdown FILE, every case in detail to --json FILE.

Exit status: 0 when, in the judged mode (--judge: the binary's default, or
fixed), every correct trace holds and every bug is found; 1 otherwise (also
when a case could not be generated, e.g. a run diverged, or a bug changed
nothing); 2 on a usage error or an unusable binary. Needs Python 3.8+ and
NumPy (for numpy_ac.py); run it with an interpreter that has NumPy.
"""

import argparse
import concurrent.futures
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NUMPY_AC = ROOT / "examples" / "numpy_ac.py"

STYLES = ("numpy", "dot", "sequential", "reversed", "fsum", "kahan")
ALGORITHMS = ("A", "AC", "AC-S", "INAC", "INAC-S")
TASKS = ("pendulum", "mountain-car")
SETTINGS = ("average-reward", "starting-state")
# (gamma, lambda) pairs per setting: gamma < 1 only where it discounts.
DISCOUNTS = {
    "average-reward": ((1.0, 0.75), (1.0, 0.9), (1.0, 0.99)),
    "starting-state": ((0.99, 0.75), (0.99, 0.9), (1.0, 0.9), (0.99, 0.99), (1.0, 0.99)),
}
FULL_STEPS, CI_STEPS = 10_000, 3_000
LONG_STEPS = 100_000  # the reproduction case, once, in the full scale


def log(msg):
    print(msg, file=sys.stderr, flush=True)


# ------------------------------------------------------------------ cases ----
def step_sizes(algorithm, task, setting, gamma, lam):
    """Step-size factors (numpy_ac.py divides them by 11) that learn without
    diverging in 10,000 steps, measured on this grid (and on 8 other seeds
    where a first choice diverged): alpha_v 0.1, alpha_u 0.001, alpha_r 0.01,
    INAC's alpha_w 0.01 (0.1 diverges in most INAC runs), cut where
    gamma*lambda is near 1, whose traces sum ~100 steps: alpha_v 0.02,
    alpha_w 0.002, and AC-S's alpha_u 0.0001 (its sigma^2-scaled sigma
    feature grows with sigma: 0.001 and 0.0003 diverge), INAC-S's 0.0003 on
    the episodic pendulum."""
    long_traces = gamma * lam > 0.985
    sizes = {"alpha-v": 0.02 if long_traces else 0.1, "alpha-u": 0.001}
    if setting == "average-reward":
        sizes["alpha-r"] = 0.01
    if algorithm.startswith("INAC"):
        sizes["alpha-w"] = 0.002 if long_traces else 0.01
    if long_traces and algorithm == "AC-S":
        sizes["alpha-u"] = 0.0001
    if long_traces and algorithm == "INAC-S" and task == "pendulum" and setting == "starting-state":
        sizes["alpha-u"] = 0.0003
    return sizes


def config(style, algorithm, task, setting, gamma, lam, steps, variant="grid", precision="f64",
           sizes=None, max_steps=1000, reset_period=1000, sigma_scaling=None, seed=None):
    """One correct trace's configuration (a dict numpy_ac_args turns into flags)."""
    cfg = dict(variant=variant, style=style, algorithm=algorithm, task=task, setting=setting,
               gamma=gamma, lam=lam, steps=steps, precision=precision,
               sizes=sizes or step_sizes(algorithm, task, setting, gamma, lam),
               max_steps=max_steps, reset_period=reset_period, sigma_scaling=sigma_scaling)
    cfg["name"] = "%s/%s/%s/%s/%s/g%s/l%s/%s/%d" % (variant, style, algorithm, task, setting, gamma, lam,
                                                    precision, steps)
    cfg["seed"] = zlib.crc32(cfg["name"].encode()) & 0x7FFFFFFF if seed is None else seed
    return cfg


def reproduction(steps):
    """The issue's false alarm: AC, starting state, gamma 0.99, lambda 0.9,
    mountain car cut at 400 steps, sigma^2 not scaled, alpha_v 0.1/11,
    alpha_u 0.01/11, np.sum; numpy_ac.py's default seed (0)."""
    return config("numpy", "AC", "mountain-car", "starting-state", 0.99, 0.9, steps, variant="issue",
                  sizes={"alpha-v": 0.1, "alpha-u": 0.01}, max_steps=400, seed=0)


def sigma_small(style, steps):
    """INAC-S on the pendulum with a large actor step (alpha_u 0.05/11): the
    learned sigma shrinks, in the states the pendulum spends its time in,
    from 1 to below 1e-3 within 20,000 steps (the tables' min sigma says how
    far each trace went)."""
    return config(style, "INAC-S", "pendulum", "average-reward", 1.0, 0.75, steps, variant="sigma-small",
                  sizes={"alpha-v": 0.1, "alpha-u": 0.05, "alpha-r": 0.01, "alpha-w": 0.01})


def full_correct_cases():
    """>= 200 traces of >= 10,000 steps: every style x algorithm x setting x
    task twice, the two (gamma, lambda) pairs cycling through the setting's
    list (so each pair meets every algorithm and task at least twice),
    plus the special variants."""
    cases = []
    for algorithm in ALGORITHMS:
        for setting in SETTINGS:
            pairs = DISCOUNTS[setting]
            for task in TASKS:
                for i, style in enumerate(STYLES):
                    for j in range(2):
                        gamma, lam = pairs[(2 * i + j) % len(pairs)]
                        cases.append(config(style, algorithm, task, setting, gamma, lam, FULL_STEPS))
    cases.append(reproduction(CI_STEPS))
    cases.append(reproduction(LONG_STEPS))
    cases += [sigma_small(style, 2 * FULL_STEPS) for style in STYLES]
    for algorithm in ("AC-S", "INAC"):
        for task in TASKS:
            setting = "average-reward" if task == "pendulum" else "starting-state"
            cases.append(config("numpy", algorithm, task, setting, 1.0, 0.75, FULL_STEPS, variant="f32",
                                precision="f32"))
    for task in TASKS:
        setting = "average-reward" if task == "pendulum" else "starting-state"
        cases.append(config("numpy", "AC", task, setting, 1.0, 0.9, FULL_STEPS, variant="mean-scaling",
                            sigma_scaling="mean"))
    return cases


def ci_correct_cases():
    """12 traces of 3,000 steps: each style, algorithm, setting and task at
    least twice, the issue's reproduction, float32 and mean-only scaling."""
    picks = [
        ("numpy", "AC", "pendulum", "average-reward", 1.0, 0.75),
        ("dot", "AC-S", "mountain-car", "starting-state", 0.99, 0.9),
        ("sequential", "INAC", "pendulum", "starting-state", 0.99, 0.99),
        ("reversed", "INAC-S", "mountain-car", "average-reward", 1.0, 0.9),
        ("fsum", "A", "pendulum", "starting-state", 1.0, 0.9),
        ("kahan", "AC", "mountain-car", "average-reward", 1.0, 0.99),
        ("numpy", "INAC", "mountain-car", "starting-state", 1.0, 0.99),
        ("kahan", "INAC-S", "pendulum", "average-reward", 1.0, 0.75),
        ("fsum", "AC-S", "pendulum", "starting-state", 0.99, 0.75),
    ]
    cases = [config(*pick, CI_STEPS) for pick in picks]
    cases.append(reproduction(CI_STEPS))
    cases.append(config("numpy", "AC-S", "pendulum", "average-reward", 1.0, 0.75, CI_STEPS, variant="f32",
                        precision="f32"))
    cases.append(config("numpy", "AC", "mountain-car", "starting-state", 1.0, 0.9, CI_STEPS,
                        variant="mean-scaling", sigma_scaling="mean"))
    return cases


def bug_beds(steps, repro_steps):
    """The correct configurations bugs are planted in (each is also the twin
    the buggy trace is compared with): P the default AC on the pendulum
    (average reward), M INAC on mountain car (starting state, gamma 0.99),
    R the issue's reproduction case, Q AC-S on mountain car in the
    average-reward setting (a second home for old-delta-rbar)."""
    return {
        "P": config("numpy", "AC", "pendulum", "average-reward", 1.0, 0.75, steps, variant="bed-P"),
        "M": config("numpy", "INAC", "mountain-car", "starting-state", 0.99, 0.9, steps, variant="bed-M"),
        "R": reproduction(repro_steps),
        "Q": config("numpy", "AC-S", "mountain-car", "average-reward", 1.0, 0.9, steps, variant="bed-Q"),
    }


def full_bug_cases():
    """Every bug at several sizes or places, in two or three beds, planted
    from step 0 and from three quarters into the run."""
    beds = bug_beds(FULL_STEPS, CI_STEPS)
    kinds = []
    for size in ("1e-6", "1e-4", "1e-2"):
        kinds += [("alpha-rel=" + size, bed) for bed in "PMR"]
    kinds += [("no-gamma-decay=" + trace, bed) for trace in ("e-v", "e-mu") for bed in "MR"]
    kinds += [("f32-dot=" + dot, bed) for dot in ("mu", "v-next") for bed in "PMR"] + [("f32-dot=psi-w", "M")]
    kinds += [("skip-update", bed) for bed in "PMR"]
    kinds += [("late-episode-start", bed) for bed in "MR"]
    kinds += [("old-delta-rbar", bed) for bed in "PQ"]
    cases = []
    for bug, bed in kinds:
        twin = beds[bed]
        for start in (0, twin["steps"] * 3 // 4):
            cases.append(dict(bug="%s:%d" % (bug, start), bed=bed, twin=twin))
    return beds, cases


def ci_bug_cases():
    """Every bug once, planted from the middle of a 3,000-step run, and the
    smallest step-size error in the reproduction case too."""
    beds = bug_beds(CI_STEPS, CI_STEPS)
    kinds = [("alpha-rel=1e-6", "P"), ("alpha-rel=1e-6", "R"), ("no-gamma-decay=e-v", "M"),
             ("f32-dot=v-next", "M"), ("skip-update", "P"), ("late-episode-start", "M"), ("old-delta-rbar", "P")]
    cases = [dict(bug="%s:%d" % (bug, CI_STEPS // 2), bed=bed, twin=beds[bed]) for bug, bed in kinds]
    return {k: v for k, v in beds.items() if any(c["bed"] == k for c in cases)}, cases


def numpy_ac_args(cfg, bug=None):
    """numpy_ac.py's flags for a configuration (and a planted bug)."""
    args = ["--algorithm", cfg["algorithm"], "--task", cfg["task"], "--setting", cfg["setting"],
            "--gamma", repr(cfg["gamma"]), "--lambda", repr(cfg["lam"]), "--steps", str(cfg["steps"]),
            "--seed", str(cfg["seed"]), "--sum", cfg["style"], "--precision", cfg["precision"],
            "--max-steps", str(cfg["max_steps"]), "--reset-period", str(cfg["reset_period"])]
    for name, value in sorted(cfg["sizes"].items()):
        args += ["--" + name, repr(value)]
    if cfg["sigma_scaling"]:
        args += ["--sigma-scaling", cfg["sigma_scaling"]]
    if bug:
        args += ["--bug", bug]
    return args


# ------------------------------------------------------------------ tools ----
class Checker:
    """The acrl binary (a private copy) and the modes its crosscheck has."""

    def __init__(self, path, workdir):
        self.source = str(path)
        if not Path(path).is_file() or not os.access(path, os.X_OK):
            raise Unusable("no acrl binary at %s (--acrl PATH, or ACRL_BIN)" % path)
        self.path = str(Path(workdir) / "acrl")
        shutil.copy2(path, self.path)
        with open(self.path, "rb") as f:
            self.sha256 = hashlib.sha256(f.read()).hexdigest()
        version = subprocess.run([self.path, "--version"], capture_output=True, text=True)
        self.version = version.stdout.strip()
        help_text = subprocess.run([self.path, "crosscheck", "--help"], capture_output=True, text=True)
        if help_text.returncode != 0:
            raise Unusable("%s crosscheck --help failed: %s" % (path, help_text.stderr.strip()))
        self.has_fixed = "--fixed" in help_text.stdout
        # mode name -> extra flags; without --fixed the default IS the fixed rule.
        self.modes = {"fixed": ["--fixed"], "default": []} if self.has_fixed else {"fixed": []}

    def judged(self, judge):
        """The mode --judge names, on this binary."""
        return judge if judge in self.modes else "fixed"

    def check(self, trace):
        """`acrl crosscheck --json` of one trace in every mode: per mode rc,
        holds, first failing step and field, worst error/allowance."""
        return {mode: self._check(trace, flags) for mode, flags in self.modes.items()}

    def _check(self, trace, flags):
        start = time.monotonic()
        p = subprocess.run([self.path, "crosscheck", "--json", *flags, str(trace)], capture_output=True, text=True)
        out = dict(rc=p.returncode, seconds=round(time.monotonic() - start, 3))
        try:
            report = json.loads(p.stdout)["files"][0]
        except (ValueError, KeyError, IndexError):
            out["error"] = (p.stderr.strip() or p.stdout.strip() or "no output").splitlines()[-1]
            return out
        fields = report.get("fields", [])
        failing = [f for f in fields if f.get("failures")]
        firsts = [(f["first_failure"]["t"], f["name"]) for f in failing
                  if isinstance(f.get("first_failure"), dict) and f["first_failure"].get("t") is not None]
        ratios = [f["max_err_over_tol"] for f in fields if isinstance(f.get("max_err_over_tol"), (int, float))]
        out.update(holds=bool(report.get("holds")) and p.returncode == 0,
                   first_t=min(firsts)[0] if firsts else None,
                   first_field=min(firsts)[1] if firsts else None,
                   failing_fields=[f["name"] for f in failing],
                   worst_ratio=max(ratios) if ratios else None,
                   warnings=report.get("warnings", []), stopped=report.get("stopped"))
        if p.returncode not in (0, 1):
            out["error"] = (p.stderr.strip() or "exit status %d" % p.returncode).splitlines()[-1]
        return out


class Unusable(Exception):
    """An unusable binary: exit status 2."""


PLANTED = re.compile(r"bug \S+ planted at step (\d+)")
SIGMA = re.compile(r'"sigma":([^,}]+)')


def produce(cfg, path, bug=None):
    """Runs numpy_ac.py; returns (seconds, error or None, the step numpy_ac.py
    says the bug was planted at, or None)."""
    start = time.monotonic()
    p = subprocess.run([sys.executable, str(NUMPY_AC), *numpy_ac_args(cfg, bug), "--out", str(path)],
                       capture_output=True, text=True)
    seconds = round(time.monotonic() - start, 3)
    if p.returncode != 0:
        return seconds, (p.stderr.strip() or "exit status %d" % p.returncode).splitlines()[-1], None
    planted = PLANTED.search(p.stderr)
    return seconds, None, int(planted.group(1)) if planted else None


def min_sigma(path):
    """The smallest sigma a trace reports."""
    with open(path, encoding="utf-8") as f:
        next(f)
        return min(float(SIGMA.search(line).group(1)) for line in f)


def first_difference(twin, buggy):
    """The step of the first step line where two traces differ (headers
    skipped), or None when they are the same."""
    with open(twin, encoding="utf-8") as a, open(buggy, encoding="utf-8") as b:
        next(a), next(b)
        for line_a, line_b in zip(a, b):
            if line_a != line_b:
                return json.loads(line_a)["t"]
    return None


# ------------------------------------------------------------------- runs ----
class Run:
    """Generates and checks every case, on at most `jobs` worker threads
    (each runs one child process at a time: numpy_ac.py or acrl)."""

    def __init__(self, checker, workdir, keep):
        self.checker, self.workdir, self.keep = checker, Path(workdir), keep
        self.lock = threading.Lock()
        self.done = 0
        self.total = 0
        self.started = time.monotonic()

    def trace_path(self, name):
        return self.workdir / (re.sub(r"[^A-Za-z0-9.=-]+", "_", name) + ".jsonl")

    def finish(self, path):
        """Deletes a trace (copied to --keep-traces first)."""
        if self.keep and path.exists():
            shutil.copy2(path, Path(self.keep) / path.name)
        path.unlink(missing_ok=True)

    def progress(self, what):
        with self.lock:
            self.done += 1
            log("[%3d/%d %6.0fs] %s" % (self.done, self.total, time.monotonic() - self.started, what))

    def correct(self, cfg, keep_file=False):
        """A correct trace: generated, its smallest sigma, checked in every mode."""
        path = self.trace_path(cfg["name"])
        result = dict(case=cfg["name"], config=strip(cfg), numpy_ac=numpy_ac_args(cfg))
        result["generate_seconds"], result["error"], _ = produce(cfg, path)
        if result["error"] is None:
            result["min_sigma"] = min_sigma(path)
            result["checks"] = self.checker.check(path)
        self.progress("%s: %s" % (cfg["name"], verdicts(result)))
        if keep_file and result["error"] is None:
            result["path"] = path
        else:
            self.finish(path)
        return result

    def bug(self, case, twin):
        """A planted bug: generated, compared with its twin, checked in every mode."""
        cfg = case["twin"]
        path = self.trace_path(cfg["name"] + "+" + case["bug"])
        result = dict(bug=case["bug"], bed=case["bed"], twin=cfg["name"], numpy_ac=numpy_ac_args(cfg, case["bug"]))
        if twin["error"] is not None:
            result["error"] = "its twin was not generated"
        else:
            result["generate_seconds"], result["error"], result["acts_at"] = produce(cfg, path, case["bug"])
        if result["error"] is None:
            result["planted"] = first_difference(twin["path"], path)
            result["checks"] = self.checker.check(path)
            result["found"] = {mode: found(check, result["planted"]) for mode, check in result["checks"].items()}
        self.progress("%s in %s: planted at %s, %s" % (case["bug"], case["bed"], result.get("planted"),
                                                         ", ".join("%s %s" % kv for kv in
                                                                   result.get("found", {}).items())
                                                         or result["error"]))
        self.finish(path)
        return result


def strip(cfg):
    """A configuration for the JSON output (its name is the case's)."""
    return {k: v for k, v in cfg.items() if k != "name"}


def verdicts(result):
    if result["error"] is not None:
        return "not generated: " + result["error"]
    return ", ".join("%s %s" % (mode, "holds" if c.get("holds") else "MISMATCH at %s (%s)" %
                                (c.get("first_t"), c.get("first_field") or c.get("error")))
                     for mode, c in result["checks"].items())


def found(check, planted):
    """A bug's verdict in one mode: found (at a step >= planted), missed,
    alarm-before-bug (the first failure precedes the bug: a false alarm),
    no-effect (the traces never differ) or error (the checker failed)."""
    if planted is None:
        return "no-effect"
    if check.get("error"):
        return "error"
    if check.get("holds"):
        return "missed"
    if check.get("first_t") is not None and check["first_t"] < planted:
        return "alarm-before-bug"
    return "found"


def cases_of(scale, only=None):
    """(bug beds, correct cases, bug cases) of a scale, or of its
    false-alarm or misses part only (the beds, correct traces themselves,
    are in both); a correct case that is also a bed (the issue's
    reproduction) is run once, as the bed."""
    correct, (beds, bugs) = ((full_correct_cases(), full_bug_cases()) if scale == "full"
                             else (ci_correct_cases(), ci_bug_cases()))
    bed_names = {cfg["name"] for cfg in beds.values()}
    correct = [cfg for cfg in correct if cfg["name"] not in bed_names and only != "misses"]
    return beds, correct, [] if only == "false-alarms" else bugs


def run_all(checker, scale, only, jobs, workdir, keep):
    """Every case of the scale (or part): the bug beds (twins) first, then
    the correct traces, longest first, and the bugs."""
    beds, correct_cases, bug_cases = cases_of(scale, only)
    run = Run(checker, workdir, keep)
    run.total = len(beds) + len(correct_cases) + len(bug_cases)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        twins = dict(zip(beds, pool.map(lambda cfg: run.correct(cfg, keep_file=True), beds.values())))
        ordered = sorted(correct_cases, key=lambda c: -c["steps"])
        correct_futures = [pool.submit(run.correct, cfg) for cfg in ordered]
        bug_futures = [pool.submit(run.bug, case, twins[case["bed"]]) for case in bug_cases]
        correct = [f.result() for f in correct_futures]
        bugs = [f.result() for f in bug_futures]
    for twin in twins.values():
        if "path" in twin:
            run.finish(twin.pop("path"))
    return correct, twins, bugs


# ---------------------------------------------------------------- reports ----
def tally(results, modes):
    """Counts over correct traces: generated, per mode mismatched, the first
    mismatching step, the worst error/allowance; the sigma range."""
    ok = [r for r in results if r["error"] is None]
    row = dict(traces=len(results), not_generated=len(results) - len(ok),
               min_sigma=min((r["min_sigma"] for r in ok), default=None))
    for mode in modes:
        checks = [r["checks"][mode] for r in ok]
        bad = [c for c in checks if not c.get("holds")]
        firsts = [c["first_t"] for c in bad if c.get("first_t") is not None]
        ratios = [c["worst_ratio"] for c in checks if c.get("worst_ratio") is not None]
        row[mode] = dict(mismatched=len(bad), first_t=min(firsts) if firsts else None,
                         worst_ratio=max(ratios) if ratios else None)
    return row


CELL_KEYS = ("variant", "style", "algorithm", "setting", "task", "gamma", "lam", "precision", "steps")
GROUPINGS = [
    ("Summation style", ("style",)),
    ("Algorithm", ("algorithm",)),
    ("Setting and task", ("setting", "task")),
    ("Discount and trace decay", ("gamma", "lam")),
    ("Variant", ("variant",)),
]


def grouped(results, keys, modes):
    groups = {}
    for r in results:
        groups.setdefault(tuple(r["config"][k] for k in keys), []).append(r)
    return [dict(zip(keys, k), **tally(v, modes)) for k, v in sorted(groups.items(), key=lambda kv: str(kv[0]))]


def fmt_ratio(x):
    return "—" if x is None else "%.3g" % x


def fmt_mode(cell):
    first = "" if cell["first_t"] is None else " (first at %d)" % cell["first_t"]
    return "%d%s" % (cell["mismatched"], first), fmt_ratio(cell["worst_ratio"])


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def tally_table(rows, keys, modes):
    names = {"lam": "λ", "gamma": "γ"}
    header = [names.get(k, k) for k in keys] + ["traces", "not generated", "min σ"]
    for mode in modes:
        header += ["%s: mismatched" % mode, "%s: worst err/allowance" % mode]
    body = []
    for row in rows:
        cells = [row[k] for k in keys] + [row["traces"], row["not_generated"], fmt_ratio(row["min_sigma"])]
        for mode in modes:
            cells += list(fmt_mode(row[mode]))
        body.append(cells)
    return table(header, body)


def bug_cell(check, verdict, planted):
    if verdict == "found":
        return "found at %d (%s, +%d)" % (check["first_t"], check["first_field"], check["first_t"] - planted)
    if verdict == "alarm-before-bug":
        return "**not found**: alarm at %d before the bug" % check["first_t"]
    if verdict == "error":
        return "**error**: %s" % check.get("error")
    return "**%s**" % verdict


def markdown(doc):
    modes, judged = doc["modes"], doc["judged_mode"]
    part = " --only %s" % doc["only"] if doc["only"] else ""
    out = ["# Cross-check error rates (`--scale %s%s`)" % (doc["scale"], part), ""]
    b = doc["binary"]
    out.append("Binary `%s` (%s, sha256 %s…); run in %d s on %d worker(s)."
               % (b["path"], b["version"], b["sha256"][:12], round(doc["seconds"]), doc["jobs"]))
    if b["has_fixed"]:
        out.append("Modes: **fixed** (`--fixed`, the fixed tolerance) and **default** (the binary's default).")
    else:
        out.append("This binary has no `--fixed`: its default is the fixed tolerance, reported as **fixed**; "
                   "there is no other mode to report.")
    out.append("Judged mode: **%s** (exit status %d)." % (judged, doc["exit_status"]))
    out += ["", "## Summary", ""]
    s = doc["summary"]
    rows = []
    for mode in modes:
        m = s["modes"][mode]
        rows.append([mode, "%d of %d" % (m["false_alarms"], s["correct_checked"]), fmt_ratio(m["worst_ratio"]),
                     "%d of %d" % (m["bugs_found"], s["bugs_planted"]),
                     ", ".join("%s %d" % kv for kv in sorted(m["bugs_not_found"].items())) or "none"])
    out.append(table(["mode", "false alarms (correct traces mismatched)", "worst err/allowance",
                      "bugs found", "bugs not found"], rows))
    out += ["", "Correct traces: %d (%s steps in all; the %d twins of the bugs included), %d not generated%s"
            % (s["correct_traces"], "{:,}".format(s["correct_steps"]), s["twins"], s["not_generated"],
               ":" if s["not_generated"] else ".")]
    out += ["- `%s`: %s" % (r["case"], r["error"])
            for r in doc["correct"] + list(doc["twins"].values()) if r["error"]]
    out += ["", "## False alarms", "",
            "Correct NumPy traces (examples/numpy_ac.py). *mismatched*: traces the mode rejects, with the "
            "earliest first failing step among them; *worst err/allowance*: the largest error over "
            "allowance in any field of any trace (above 1 is a mismatch); *min σ*: the smallest σ any "
            "of the traces reports."]
    for title, keys in GROUPINGS:
        out += ["", "### " + title, "", tally_table(doc["false_alarms"]["by"][title], keys, modes)]
    out += ["", "### Every cell", "", tally_table(doc["false_alarms"]["cells"], CELL_KEYS, modes)]
    out += ["", "## Misses", "",
            "Beds: " + "; ".join("**%s** `%s`" % (k, v["case"]) for k, v in sorted(doc["twins"].items())) + ".",
            "*planted*: the first step where the buggy trace differs from its correct twin (same seed); "
            "*from*: the step the bug is active from. A failure before the planted step is a false alarm "
            "on the prefix both traces share, and does not count as finding the bug.", ""]
    header = ["bug", "bed", "from", "planted"] + ["twin (%s)" % m for m in modes] + ["%s" % m for m in modes]
    rows = []
    for r in doc["misses"]:
        twin = doc["twins"][r["bed"]]
        row = [r["bug"].rpartition(":")[0], r["bed"], r["bug"].rpartition(":")[2]]
        if r["error"]:
            rows.append(row + ["**not generated**: " + r["error"]] + [""] * (2 * len(modes)))
            continue
        row.append("—" if r["planted"] is None else r["planted"])
        row += ["holds" if twin.get("checks", {}).get(m, {}).get("holds") else
                "mismatch at %s" % twin.get("checks", {}).get(m, {}).get("first_t") for m in modes]
        row += [bug_cell(r["checks"][m], r["found"][m], r["planted"]) for m in modes]
        rows.append(row)
    out.append(table(header, rows))
    generated = [r for r in doc["misses"] if not r["error"]]
    disagree = [r for r in generated if r["acts_at"] != r["planted"]]
    if disagree:
        out += ["", "numpy_ac.py's own planted step (a correct copy of the agent run alongside) differs from "
                "the trace comparison for: " + ", ".join("%s in %s (%s vs %s)" % (r["bug"], r["bed"], r["acts_at"],
                                                                                r["planted"]) for r in disagree)]
    elif generated:
        out += ["", "numpy_ac.py's own account of the planted step (a correct copy of the agent run alongside "
                "until the two differ) agrees with the trace comparison for every bug."]
    return "\n".join(out) + "\n"


def summarise(correct, twins, bugs, modes):
    all_correct = correct + list(twins.values())
    ok = [r for r in all_correct if r["error"] is None]
    summary = dict(correct_traces=len(all_correct), twins=len(twins),
                   correct_steps=sum(r["config"]["steps"] for r in ok),
                   not_generated=len(all_correct) - len(ok), correct_checked=len(ok),
                   bugs_planted=len(bugs), bugs_not_generated=sum(1 for b in bugs if b["error"]), modes={})
    for mode in modes:
        ratios = [r["checks"][mode]["worst_ratio"] for r in ok if r["checks"][mode].get("worst_ratio") is not None]
        not_found = {}
        for b in bugs:
            verdict = "not generated" if b["error"] else b["found"][mode]
            if verdict != "found":
                not_found[verdict] = not_found.get(verdict, 0) + 1
        summary["modes"][mode] = dict(
            false_alarms=sum(1 for r in ok if not r["checks"][mode].get("holds")),
            worst_ratio=max(ratios) if ratios else None,
            bugs_found=sum(1 for b in bugs if not b["error"] and b["found"][mode] == "found"),
            bugs_not_found=not_found)
    return summary


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scale", choices=["ci", "full"], default="ci",
                   help="ci: 12 traces of 3,000 steps and every bug once (a minute or two); full: >= 200 "
                        "traces of >= 10,000 steps, one of 100,000, every bug at several sizes")
    p.add_argument("--acrl", metavar="PATH", help="the acrl binary (default: $ACRL_BIN, else "
                                                  "target/release/acrl under the repository root)")
    p.add_argument("--only", choices=["false-alarms", "misses"],
                   help="run one part: the correct traces, or the bugs (with their beds, which are correct "
                        "traces too)")
    p.add_argument("--judge", choices=["default", "fixed"], default="default",
                   help="the mode whose results set the exit status")
    p.add_argument("--jobs", type=int, choices=[1, 2], default=2, help="worker processes at a time")
    p.add_argument("--markdown", metavar="FILE", help="write the tables here instead of stdout")
    p.add_argument("--json", metavar="FILE", help="write every case's results here")
    p.add_argument("--keep-traces", metavar="DIR", help="keep the generated traces in DIR")
    p.add_argument("--list", action="store_true", help="print the cases as numpy_ac.py commands, run nothing")
    args = p.parse_args()

    if args.list:
        beds, correct, bugs = cases_of(args.scale, args.only)
        for cfg in list(beds.values()) + correct:
            print(" ".join([cfg["name"] + ":", "numpy_ac.py", *numpy_ac_args(cfg)]))
        for case in bugs:
            print(" ".join([case["bed"] + "+" + case["bug"] + ":", "numpy_ac.py",
                            *numpy_ac_args(case["twin"], case["bug"])]))
        return 0
    binary = args.acrl or os.environ.get("ACRL_BIN") or str(ROOT / "target" / "release" / "acrl")
    if args.keep_traces:
        Path(args.keep_traces).mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="crosscheck-rates-") as workdir:
        try:
            checker = Checker(binary, workdir)
        except Unusable as e:
            log("crosscheck-rates.py: %s" % e)
            return 2
        judged = checker.judged(args.judge)
        log("crosscheck-rates.py: %s (%s), modes %s, judging %s; scale %s"
            % (binary, checker.version, ", ".join(checker.modes), judged, args.scale))
        correct, twins, bugs = run_all(checker, args.scale, args.only, args.jobs, workdir, args.keep_traces)
    modes = list(checker.modes)
    summary = summarise(correct, twins, bugs, modes)
    judged_summary = summary["modes"][judged]
    failed = (judged_summary["false_alarms"] or summary["not_generated"] or summary["bugs_not_generated"]
              or judged_summary["bugs_found"] != summary["bugs_planted"])
    all_correct = correct + list(twins.values())
    doc = dict(scale=args.scale, only=args.only, jobs=args.jobs, seconds=round(time.monotonic() - started, 1),
               binary=dict(path=checker.source, version=checker.version, sha256=checker.sha256,
                           has_fixed=checker.has_fixed),
               modes=modes, judged_mode=judged, exit_status=1 if failed else 0, summary=summary,
               false_alarms=dict(by={title: grouped(all_correct, keys, modes) for title, keys in GROUPINGS},
                                 cells=grouped(all_correct, CELL_KEYS, modes)),
               correct=correct, twins=twins,
               misses=bugs)
    text = markdown(doc)
    if args.markdown:
        Path(args.markdown).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=1, default=str) + "\n", encoding="utf-8")
    log("crosscheck-rates.py: %d s; %s: %d false alarms of %d correct traces, %d of %d bugs found"
        % (doc["seconds"], judged, judged_summary["false_alarms"], summary["correct_checked"],
           judged_summary["bugs_found"], summary["bugs_planted"]))
    return doc["exit_status"]


if __name__ == "__main__":
    sys.exit(main())
