#!/usr/bin/env python3
"""Mutation testing of the reference's equation files, in one build.

scripts/mutants.sh runs this. It copies the committed tree (HEAD) to
target/mutants/tree, writes every mutant of the equation files into that copy
behind a run-time switch (scripts/mutants: ACRL_MUTANT=ID turns mutant ID on;
each function with mutants keeps its original body, which runs unless the
active mutant is one of its own), builds the release test binaries of
acrl-reference and acrl-proofs-tests once (a mutant that does not compile is
marked unviable and the copy rebuilt without it), runs every test alone and
unmutated (all must pass), recording its time and the functions it calls,
then runs each mutant against the tests that call its function, fastest
first, stopping at the first failure: caught (a test failed), timeout (a test
ran 4x the time it takes with the same switched code and no mutant on, its
function's probe: counted as caught, as cargo-mutants does), or missed (every
such test passed, or none calls the function).

Prints caught / missed / unviable with the list of survivors and writes
target/mutants/{outcomes,progress,baseline}.tsv. Python's standard library
only.
"""

import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FILES = ["agent.rs", "policy.rs", "forward.rs", "tiles.rs", "fast/mod.rs", "fast/compact.rs"]
PACKAGES = ["acrl-reference", "acrl-proofs-tests"]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def copy_tree(tree, pristine):
    """The committed tree (HEAD, not the working tree) into `tree`, and its
    reference/src again into `pristine`."""
    for d in (tree, pristine):
        if d.exists():
            shutil.rmtree(d)
    tree.mkdir(parents=True)
    archive = subprocess.run(["git", "archive", "HEAD"], cwd=ROOT, check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    shutil.copytree(tree / "reference" / "src", pristine)


def write_schemata(tool, tree, pristine, skip):
    src = tree / "reference" / "src"
    shutil.rmtree(src)
    shutil.copytree(pristine, src)
    cmd = [str(tool), str(src)]
    if skip:
        cmd += ["--skip", ",".join(str(i) for i in sorted(skip))]
    out = subprocess.run(cmd + FILES, check=True, capture_output=True, text=True).stdout
    mutants = []
    for line in out.splitlines():
        mid, where, function, what, start, end, site_start, site_end, probe = line.split("\t")
        mutants.append(
            dict(id=int(mid), where=where, function=function, what=what,
                 file=where.rsplit(":", 1)[0], code=(int(start), int(end)),
                 site=(int(site_start), int(site_end)), probe=int(probe))
        )
    return mutants


def build(tree, target):
    """Builds the test binaries; returns (binaries, errors as (file, byte))."""
    cmd = ["cargo", "test", "--release", "--no-run", "--message-format=json"]
    for p in PACKAGES:
        cmd += ["-p", p]
    env = dict(os.environ, CARGO_TARGET_DIR=str(target), CARGO_TERM_COLOR="never")
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    binaries, errors = [], []
    for line in proc.stdout.splitlines():
        try:
            msg = json.loads(line)
        except json.JSONDecodeError:
            continue
        if msg.get("reason") == "compiler-artifact" and msg.get("profile", {}).get("test"):
            if msg.get("executable"):
                binaries.append(msg["executable"])
        if msg.get("reason") == "compiler-message" and msg["message"]["level"] == "error":
            for span in msg["message"]["spans"]:
                if span.get("is_primary"):
                    errors.append((span["file_name"], span["byte_start"], msg["message"]["message"]))
    if proc.returncode != 0 and not errors:
        log(proc.stderr[-4000:])
        sys.exit("scripts/mutants.py: the build failed without a compile error to blame")
    return (binaries if proc.returncode == 0 else None), errors


def blame(mutants, errors):
    """The innermost mutant whose code holds each error; for an error in the
    code a site's mutants share (its operands' binding), all of them."""
    guilty = set()
    for file, byte, message in errors:
        rel = file.split("reference/src/", 1)[-1]
        mine = [m for m in mutants if m["file"] == rel]
        holders = [m for m in mine if m["code"][0] <= byte < m["code"][1]]
        if holders:
            guilty.add(min(holders, key=lambda m: m["code"][1] - m["code"][0])["id"])
            continue
        sites = [m["site"] for m in mine if m["site"][0] <= byte < m["site"][1]]
        if not sites:
            sys.exit(f"scripts/mutants.py: a compile error outside every mutant: {file} byte {byte}: {message}")
        inner = min(sites, key=lambda s: s[1] - s[0])
        guilty |= {m["id"] for m in mine if m["site"] == inner}
    return guilty


def list_tests(binary, tree):
    """The tests a binary runs by default (not the #[ignore]d ones)."""
    def names(*flags):
        out = subprocess.run([binary, "--list", "--format", "terse", *flags], cwd=tree,
                             check=True, capture_output=True, text=True).stdout
        return [l[: -len(": test")] for l in out.splitlines() if l.endswith(": test")]
    ignored = set(names("--ignored"))
    return [(binary, t) for t in names() if t not in ignored]


def run_test(test, mutant, timeout, tree, coverage=None):
    """Runs one test (binary, name) with ACRL_MUTANT=mutant: passed, failed
    or timeout, and the seconds it took. Proptest neither shrinks a failure
    (the first one decides) nor saves it in the copy."""
    binary, name = test
    env = dict(os.environ, ACRL_MUTANT=str(mutant), RUST_BACKTRACE="0",
               PROPTEST_MAX_SHRINK_ITERS="0", PROPTEST_DISABLE_FAILURE_PERSISTENCE="1")
    if coverage is not None:
        env["ACRL_MUTANT_COVERAGE"] = str(coverage)
    start = time.monotonic()
    try:
        proc = subprocess.run(
            [binary, "--exact", name, "--test-threads", "1", "-q"],
            cwd=tree, env=env, capture_output=True, timeout=timeout,
        )
        return ("passed" if proc.returncode == 0 else "failed"), time.monotonic() - start
    except subprocess.TimeoutExpired:
        return "timeout", time.monotonic() - start


def test_label(test):
    binary, name = test
    return f"{Path(binary).name.rsplit('-', 1)[0]}::{name}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2, help="mutants run at once (default 2)")
    ap.add_argument("--only", help="comma-separated mutant ids to run (default: all)")
    ap.add_argument("--list", action="store_true", help="list the mutants and stop")
    args = ap.parse_args()

    work = Path(os.environ.get("ACRL_MUTANTS_DIR", ROOT / "target" / "mutants"))
    tree, target = work / "tree", work / "target"
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "--manifest-path",
         str(ROOT / "scripts" / "mutants" / "Cargo.toml"), "--target-dir", str(work / "tool")],
        check=True,
    )
    tool = work / "tool" / "release" / "acrl-mutants"
    started = time.monotonic()
    pristine = work / "pristine-src"
    copy_tree(tree, pristine)
    skip = set()
    unviable = []
    for attempt in range(8):
        mutants = write_schemata(tool, tree, pristine, skip)
        if args.list:
            for m in mutants:
                print(f"{m['id']}\t{m['where']}\t{m['function']}\t{m['what']}")
            return
        log(f"build {attempt + 1}: {len(mutants)} mutants")
        binaries, errors = build(tree, target)
        if binaries is not None:
            break
        guilty = blame(mutants, errors)
        unviable += [m for m in mutants if m["id"] in guilty]
        skip |= guilty
        log(f"  {len(guilty)} mutants do not compile: rebuilding without them")
    else:
        sys.exit("scripts/mutants.py: still not compiling after 8 builds")
    build_s = time.monotonic() - started

    # Unmutated, one test at a time, recording which functions each test
    # reaches: every test passes; its time sets its timeout, its reach which
    # mutants it runs for.
    tests = [t for b in sorted(set(binaries)) for t in list_tests(b, tree)]
    baseline, reaches = {}, {}
    cov_dir = work / "coverage"
    shutil.rmtree(cov_dir, ignore_errors=True)
    cov_dir.mkdir(parents=True)

    def unmutated(k_test):
        k, test = k_test
        cov = cov_dir / f"{k}.txt"
        return test, cov, run_test(test, "coverage", 3600, tree, coverage=cov)

    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for test, cov, (outcome, secs) in pool.map(unmutated, enumerate(tests)):
            if outcome != "passed":
                sys.exit(f"scripts/mutants.py: {test_label(test)} fails unmutated")
            baseline[test] = secs
            reaches[test] = {int(x) for x in cov.read_text().split()} if cov.exists() else set()
    order = sorted(baseline, key=baseline.get)
    with open(work / "baseline.tsv", "w") as f:
        f.write("test\tseconds\tfunctions_reached\n")
        for t in order:
            f.write(f"{test_label(t)}\t{baseline[t]:.2f}\t{len(reaches[t])}\n")
    log(f"unmutated: {len(order)} tests in {len(set(binaries))} binaries pass in "
        f"{sum(baseline.values()):.0f} s")

    todo = mutants
    if args.only:
        wanted = {int(i) for i in args.only.split(",")}
        todo = [m for m in mutants if m["id"] in wanted]

    # A mutant runs its function's switched copy, slower than the original;
    # a timeout counts as caught only against that copy's own time (its
    # probe's), never against the optimised original's.
    probe_secs = {}
    probe_lock = threading.Lock()

    def probe_time(test, probe):
        with probe_lock:
            if (test, probe) in probe_secs:
                return probe_secs[(test, probe)]
        outcome, secs = run_test(test, probe, 1800, tree)
        if outcome != "passed":
            sys.exit(f"scripts/mutants.py: {test_label(test)} {outcome} with probe {probe} "
                     "(the switched copy, no mutant on): the rewriter changed the code")
        with probe_lock:
            probe_secs[(test, probe)] = secs
        return secs

    def judge(m):
        runs = [t for t in order if m["id"] in reaches[t]]
        if not runs:
            return m, "missed", "(no test reaches it)"
        for t in runs:
            limit = max(10.0, 5 * baseline[t])
            outcome, _ = run_test(t, m["id"], limit, tree)
            if outcome == "timeout":
                fair = max(10.0, 4 * probe_time(t, m["probe"]))
                if fair > limit:
                    outcome, _ = run_test(t, m["id"], fair, tree)
            if outcome != "passed":
                return m, outcome, test_label(t)
        return m, "missed", ""

    results = []
    progress = open(work / "progress.tsv", "w")
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for k, (m, outcome, by) in enumerate(pool.map(judge, todo), 1):
            results.append((m, outcome, by))
            progress.write(f"{m['id']}\t{m['where']}\t{m['function']}\t{m['what']}\t{outcome}\t{by}\n")
            progress.flush()
            if outcome == "missed":
                log(f"[{k}/{len(todo)}] MISSED {m['id']} {m['where']} {m['function']}: {m['what']} {by}")
            elif k % 25 == 0:
                log(f"[{k}/{len(todo)}] {time.monotonic() - started:.0f} s")

    with open(work / "outcomes.tsv", "w") as f:
        f.write("id\twhere\tfunction\tmutation\toutcome\tcaught_by\n")
        for m, outcome, by in results:
            f.write(f"{m['id']}\t{m['where']}\t{m['function']}\t{m['what']}\t{outcome}\t{by}\n")
        for m in unviable:
            f.write(f"{m['id']}\t{m['where']}\t{m['function']}\t{m['what']}\tunviable\t\n")
    caught = sum(o in ("failed", "timeout") for _, o, _ in results)
    timeouts = sum(o == "timeout" for _, o, _ in results)
    missed = [m for m, o, _ in results if o == "missed"]
    viable = caught + len(missed)
    print(f"mutants: {viable + len(unviable)} ({len(unviable)} unviable); "
          f"caught {caught} (of which {timeouts} by timeout), missed {len(missed)}: "
          f"{100 * caught / max(viable, 1):.1f} % of viable mutants caught")
    print(f"time: {time.monotonic() - started:.0f} s (build {build_s:.0f} s)")
    for m, o, by in results:
        if o == "missed":
            print(f"missed\t{m['id']}\t{m['where']}\t{m['function']}\t{m['what']}\t{by}")


if __name__ == "__main__":
    main()
