#!/usr/bin/env python3
"""Mutation testing of the equation files and the verdict code, in one build.

scripts/mutants.sh runs this. It copies the committed tree (HEAD) to
target/mutants/tree and writes every mutant of each file set (SETS below:
the reference's equation files, the environments, the report's statistics
and the journal's admission, the cross-checker's comparison) into that copy
behind a run-time switch (scripts/mutants: ACRL_MUTANT=ID turns mutant ID
on; each function with mutants keeps its original body, which runs unless the
active mutant is one of its own; each mutated crate gets its own copy of the
switch). It builds the release test binaries the sets name once (a mutant
that does not compile is marked unviable and the copy rebuilt without it),
runs every test alone and unmutated (all must pass), recording its time and
the functions it calls (child processes, such as the `acrl` binary the
gpu-sweep tests spawn, inherit the switch and append to the same record),
then runs each mutant against the tests of its own set that call its
function, fastest first, stopping at the first failure: caught (a test
failed), timeout (a test ran 4x the time it takes with the same switched code
and no mutant on, its function's probe: counted as caught, as cargo-mutants
does), or missed (every such test passed, or none calls the function).

A mutant listed in docs/mutation-equivalents.tsv (argued equivalent there:
no test can tell it from the original) is not run: it counts as missed, as
if it had run and survived, so the score never gains from the list, and the
run is shorter by the whole of its reaching tests. An entry names its mutant
by file, function, mutation and the text of its source line (and which of
several alike on that line), never by id or line number, so an edit of the
line makes the entry stale: the mutant runs again and the entry is reported.

Prints caught / missed / unviable, overall and by set, with the list of
survivors and writes target/mutants/{outcomes,progress,baseline}.tsv
(outcomes and progress with each mutant's seconds of test time).
Python's standard library only.
"""

import argparse
import concurrent.futures
import fnmatch
import json
import os
import re
import signal
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Each set: a crate's source directory, the files of it mutated, and the
# test targets that guard them ("CRATE_DIR:TARGET" with shell wildcards;
# "lib" is the crate's unit tests), optionally narrowed to tests whose names
# start with one of `names`. Only these targets are built and run; a mutant
# runs only its own set's tests. The reference set is the original one (every
# test of acrl-reference and acrl-proofs-tests). The wgpu test targets are
# left out: on lavapipe they take most of CI's time, and what they check of
# the CPU code (bit-exact agreement with it) the CPU tests check too; see
# docs/verification.md for how they stand in for the WGSL code.
SETS = [
    dict(name="reference", src="reference/src",
         files=["agent.rs", "policy.rs", "forward.rs", "tiles.rs", "fast/mod.rs", "fast/compact.rs"],
         targets=["reference:*", "proofs-tests:*"]),
    dict(name="envs", src="envs/src",
         files=["lib.rs", "mountain_car.rs", "pendulum.rs", "robot/mod.rs", "robot/motor.rs",
                "robot/features.rs"],
         targets=["envs:*", "proofs-tests:environments", "proofs-tests:rlpark_compat",
                  "proofs-tests:robot", "proofs-tests:learning_loop", "crosscheck:robot_env"]),
    dict(name="report", src="gpu-sweep/src",
         files=["report/stats.rs", "report/bootstrap.rs", "report/select.rs", "report/findings.rs",
                "report/score.rs", "report/compact.rs", "sweep/admit.rs"],
         targets=["gpu-sweep:lib", "gpu-sweep:report_*", "gpu-sweep:sweep_integrity",
                  "gpu-sweep:sweep_resume", "gpu-sweep:sweep_mutations", "gpu-sweep:sweep_shards",
                  "gpu-sweep:sweep_migrate", "gpu-sweep:committed_results"],
         names={"gpu-sweep:lib": ["report::", "sweep::"]}),
    dict(name="crosscheck", src="crosscheck/src",
         files=["compare.rs", "envelope.rs"],
         targets=["crosscheck:*", "gpu-sweep:crosscheck_cli", "gpu-sweep:crosscheck_vectors"]),
]


def numpy_python():
    """The interpreter the NumPy cross-check tests are to use (as
    scripts/test.sh chooses it): $ACRL_PYTHON, python3 on PATH, then the
    system's own, the first that imports numpy and jsonschema."""
    for py in (os.environ.get("ACRL_PYTHON"), "python3", "/usr/bin/python3"):
        if py and subprocess.run([py, "-c", "import numpy; from jsonschema import Draft202012Validator"],
                                 capture_output=True).returncode == 0:
            return py
    return None


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def copy_tree(tree, pristine):
    """The committed tree (HEAD, not the working tree) into `tree`, and each
    set's source directory again under `pristine`."""
    for d in (tree, pristine):
        if d.exists():
            shutil.rmtree(d)
    tree.mkdir(parents=True)
    archive = subprocess.run(["git", "archive", "HEAD"], cwd=ROOT, check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    for st in SETS:
        shutil.copytree(tree / st["src"], pristine / st["src"])


def write_schemata(tool, tree, pristine, skip, sets):
    """Every set's mutants written into the copy, numbered across the sets in
    their order (so the reference's ids are the ones they always were)."""
    mutants, first = [], 0
    for st in SETS:
        src = tree / st["src"]
        shutil.rmtree(src)
        shutil.copytree(pristine / st["src"], src)
        if st["name"] not in sets:
            continue
        cmd = [str(tool), str(src), "--first", str(first)]
        if skip:
            cmd += ["--skip", ",".join(str(i) for i in sorted(skip))]
        out = subprocess.run(cmd + st["files"], check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("#next\t"):
                first = int(line.split("\t")[1])
                continue
            (mid, where, function, what, start, end, site_start, site_end, probe,
             copy_start, copy_end) = line.split("\t")
            file = st["src"] + "/" + where.rsplit(":", 1)[0]
            mutants.append(
                dict(id=int(mid), set=st["name"], where=st["src"] + "/" + where, function=function,
                     what=what, file=file, code=(int(start), int(end)),
                     site=(int(site_start), int(site_end)), probe=int(probe),
                     copy=(int(copy_start), int(copy_end)))
            )
    return mutants


EQUIVALENTS = ROOT / "docs" / "mutation-equivalents.tsv"


def equivalence_keys(mutants, pristine):
    """Each mutant's key in docs/mutation-equivalents.tsv: (file, function,
    mutation, its source line's text, stripped, and which of the mutants
    alike in the first four it is, from 1, in id order)."""
    lines, seen, keys = {}, {}, {}
    for m in mutants:
        if m["file"] not in lines:
            lines[m["file"]] = (pristine / m["file"]).read_text().splitlines()
        text = lines[m["file"]][int(m["where"].rsplit(":", 1)[1]) - 1].strip()
        alike = (m["file"], m["function"], m["what"], text)
        seen[alike] = seen.get(alike, 0) + 1
        keys[m["id"]] = alike + (str(seen[alike]),)
    return keys


def read_equivalents():
    """docs/mutation-equivalents.tsv: {key: argument}. Columns: file,
    function, mutation, nth, line text, argument; '#' lines are comments."""
    if not EQUIVALENTS.exists():
        return {}
    table = {}
    for n, line in enumerate(EQUIVALENTS.read_text().splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        cols = line.split("\t")
        if len(cols) != 6 or not cols[3].isdigit() or not cols[5].strip():
            sys.exit(f"scripts/mutants.py: {EQUIVALENTS.relative_to(ROOT)} line {n}: want six "
                     "tab-separated columns (file, function, mutation, nth, line text, argument)")
        file, function, what, nth, text, argument = cols
        table[(file, function, what, text, nth)] = argument
    return table


def metadata(tree):
    """Each workspace crate's directory (relative to the tree) -> (package,
    its test targets' names)."""
    out = subprocess.run(["cargo", "metadata", "--no-deps", "--format-version", "1"], cwd=tree,
                         check=True, capture_output=True, text=True).stdout
    crates = {}
    for p in json.loads(out)["packages"]:
        d = str(Path(p["manifest_path"]).parent.relative_to(tree))
        tests = [t["name"] for t in p["targets"] if "test" in t["kind"]]
        has_lib = any(k in ("lib", "rlib") for t in p["targets"] for k in t["kind"])
        crates[d] = (p["name"], tests, has_lib)
    return crates


def selected(pattern, crates):
    """The (crate dir, target) pairs a set's pattern names ("lib": unit tests)."""
    d, target = pattern.split(":", 1)
    name, tests, has_lib = crates[d]
    all_targets = (["lib"] if has_lib else []) + tests
    return [(d, t) for t in all_targets if fnmatch.fnmatchcase(t, target)]


def cargo_json(cmd, tree, target):
    """Runs a cargo command with --message-format=json: (exit status, its
    test executables as [(manifest dir, target name or "lib", path)], its
    compile errors as [(file, byte, message)], stderr)."""
    env = dict(os.environ, CARGO_TARGET_DIR=str(target), CARGO_TERM_COLOR="never")
    proc = subprocess.run(cmd + ["--message-format=json"], cwd=tree, env=env,
                          capture_output=True, text=True)
    executables, errors = [], []
    for line in proc.stdout.splitlines():
        try:
            msg = json.loads(line)
        except json.JSONDecodeError:
            continue
        if msg.get("reason") == "compiler-artifact" and msg.get("profile", {}).get("test"):
            if msg.get("executable"):
                kind = msg["target"]["kind"]
                name = "lib" if any(k in ("lib", "rlib") for k in kind) else msg["target"]["name"]
                executables.append((Path(msg["manifest_path"]).parent, name, msg["executable"]))
        if msg.get("reason") == "compiler-message" and msg["message"]["level"] == "error":
            for span in msg["message"]["spans"]:
                if span.get("is_primary"):
                    errors.append((span["file_name"], span["byte_start"], msg["message"]["message"]))
    return proc.returncode, executables, errors, proc.stderr


def check(tree, target, crates, dirs):
    """Type-checks the mutated crates' libraries (release profile, so with
    the build's cfg), all of them as far as they go: the compile errors, far
    sooner than a build finds them."""
    cmd = ["cargo", "check", "--release", "--keep-going", "--lib"]
    for d in dirs:
        cmd += ["-p", crates[d][0]]
    code, _, errors, stderr = cargo_json(cmd, tree, target)
    if code != 0 and not errors:
        log(stderr[-4000:])
        sys.exit("scripts/mutants.py: the check failed without a compile error to blame")
    return errors


def build(tree, target, crates, wanted):
    """Builds the wanted test targets, one cargo call per crate; returns
    ({(crate dir, target): binary}, or None on a failure, and the errors as
    (file, byte, message))."""
    binaries = {}
    by_crate = {}
    for d, t in sorted(wanted):
        by_crate.setdefault(d, []).append(t)
    for d, targets in by_crate.items():
        cmd = ["cargo", "test", "--release", "--no-run", "-p", crates[d][0]]
        for t in targets:
            cmd += ["--lib"] if t == "lib" else ["--test", t]
        code, executables, errors, stderr = cargo_json(cmd, tree, target)
        for where, name, exe in executables:
            if where == tree / d:
                binaries[(d, name)] = exe
        if code != 0:
            if not errors:
                log(stderr[-4000:])
                sys.exit(f"scripts/mutants.py: the build of {d} failed without a compile error to blame")
            return None, errors  # the rest are built once the culprits are out
    return binaries, []


def blame(mutants, errors):
    """The innermost mutant whose code holds each error; for an error in the
    code a site's mutants share (its operands' binding), all of them; for an
    error elsewhere in a function's switched copy (a type the rewritten
    operands no longer let rustc infer), all of the function's."""
    guilty = set()
    for file, byte, message in errors:
        mine = [m for m in mutants if file.endswith(m["file"])]
        holders = [m for m in mine if m["code"][0] <= byte < m["code"][1]]
        if holders:
            guilty.add(min(holders, key=lambda m: m["code"][1] - m["code"][0])["id"])
            continue
        sites = [m["site"] for m in mine if m["site"][0] <= byte < m["site"][1]]
        if not sites:
            copies = {m["probe"] for m in mine if m["copy"][0] <= byte < m["copy"][1]}
            if copies:
                guilty |= {m["id"] for m in mine if m["probe"] in copies}
                continue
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
    (the first one decides) nor saves it in the copy. The test runs in a
    process group of its own, killed whole on a timeout (with the `acrl`
    processes it spawned, which would otherwise hold its pipes open)."""
    binary, name = test
    env = dict(os.environ, ACRL_MUTANT=str(mutant), RUST_BACKTRACE="0",
               PROPTEST_MAX_SHRINK_ITERS="0", PROPTEST_DISABLE_FAILURE_PERSISTENCE="1")
    if coverage is not None:
        env["ACRL_MUTANT_COVERAGE"] = str(coverage)
    start = time.monotonic()
    proc = subprocess.Popen(
        [binary, "--exact", name, "--test-threads", "1", "-q"],
        cwd=tree, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        code = proc.wait(timeout=timeout)
        return ("passed" if code == 0 else "failed"), time.monotonic() - start
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
        return "timeout", time.monotonic() - start
    finally:
        # A test that passed may leave children of its own behind; none may
        # outlive it into the next mutant's run.
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def test_label(test):
    binary, name = test
    return f"{Path(binary).name.rsplit('-', 1)[0]}::{name}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2, help="mutants run at once (default 2)")
    ap.add_argument("--only", help="comma-separated mutant ids to run (default: all)")
    ap.add_argument("--list", action="store_true", help="list the mutants and stop")
    ap.add_argument("--run-equivalents", action="store_true",
                    help="run the mutants docs/mutation-equivalents.tsv lists too, and report any "
                    "a test catches (its argument is wrong)")
    ap.add_argument("--sets", help="comma-separated set names to mutate (default: all: "
                    + ", ".join(st["name"] for st in SETS) + ")")
    args = ap.parse_args()
    names = [st["name"] for st in SETS]
    sets = names if not args.sets else args.sets.split(",")
    for n in sets:
        if n not in names:
            sys.exit(f"scripts/mutants.py: --sets: no set named {n!r} (the sets: {', '.join(names)})")

    work = Path(os.environ.get("ACRL_MUTANTS_DIR", ROOT / "target" / "mutants"))
    tree, target = work / "tree", work / "target"
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "--manifest-path",
         str(ROOT / "scripts" / "mutants" / "Cargo.toml"), "--target-dir", str(work / "tool")],
        check=True,
    )
    tool = work / "tool" / "release" / "acrl-mutants"
    started = time.monotonic()
    py = numpy_python()
    if py:
        os.environ["ACRL_PYTHON"] = py
    pristine = work / "pristine-src"
    copy_tree(tree, pristine)
    crates = metadata(tree)
    # Each set's test targets, and every target any chosen set needs.
    set_targets = {st["name"]: {x for p in st["targets"] for x in selected(p, crates)} for st in SETS}
    for st in SETS:
        for p in st["targets"]:
            if not selected(p, crates):
                sys.exit(f"scripts/mutants.py: set {st['name']}: no test target matches {p!r}")
    wanted = set().union(*(set_targets[n] for n in sets))
    skip = set()
    unviable = []
    mutated = [st["src"].rsplit("/src", 1)[0] for st in SETS if st["name"] in sets]
    for attempt in range(32):
        mutants = write_schemata(tool, tree, pristine, skip, sets)
        if args.list:
            for m in mutants:
                print(f"{m['id']}\t{m['where']}\t{m['function']}\t{m['what']}")
            return
        errors = check(tree, target, crates, mutated)
        what = "check"
        if not errors:
            log(f"build: {len(mutants)} mutants")
            binaries, errors = build(tree, target, crates, wanted)
            what = "build"
            if binaries is not None:
                break
        guilty = blame(mutants, errors)
        unviable += [m for m in mutants if m["id"] in guilty]
        skip |= guilty
        log(f"{what} {attempt + 1}: {len(guilty)} of {len(mutants)} mutants do not compile: "
            "again without them")
    else:
        sys.exit("scripts/mutants.py: still not compiling after 32 tries")
    build_s = time.monotonic() - started

    # Unmutated, one test at a time, recording which functions each test
    # reaches: every test passes; its time sets its timeout, its reach which
    # mutants it runs for.
    missing = sorted(wanted - set(binaries))
    if missing:
        sys.exit(f"scripts/mutants.py: the build made no binary for {missing}")

    def name_ok(st, key, name):
        prefixes = st.get("names", {}).get(f"{key[0]}:{key[1]}")
        return prefixes is None or any(name.startswith(p) for p in prefixes)

    # Which sets each test guards.
    guards = {}
    for key in sorted(wanted):
        for t in list_tests(binaries[key], tree):
            for st in SETS:
                if st["name"] in sets and key in set_targets[st["name"]] and name_ok(st, key, t[1]):
                    guards.setdefault(t, set()).add(st["name"])
    tests = list(guards)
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
    log(f"unmutated: {len(order)} tests in {len(wanted)} binaries pass in "
        f"{sum(baseline.values()):.0f} s")

    keys = equivalence_keys(mutants, pristine)
    argued = read_equivalents()
    # An entry of a set not chosen (--sets) has no mutant here and is not stale.
    chosen = tuple(st["src"] + "/" for st in SETS if st["name"] in sets)
    stale = {k for k in argued if k[0].startswith(chosen)} - set(keys.values())
    for k in sorted(stale):
        log(f"{EQUIVALENTS.relative_to(ROOT)}: no mutant is {k[0]} {k[1]} {k[2]!r} (#{k[4]}) "
            f"on the line {k[3]!r} any more: the code changed; the entry is stale")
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
        if keys[m["id"]] in argued and not args.run_equivalents:
            return m, "equivalent", "(argued in docs/mutation-equivalents.tsv: not run)", 0.0
        runs = [t for t in order if m["id"] in reaches[t] and m["set"] in guards[t]]
        if not runs:
            return m, "missed", "(no test reaches it)", 0.0
        spent = 0.0
        for t in runs:
            limit = max(10.0, 5 * baseline[t])
            outcome, secs = run_test(t, m["id"], limit, tree)
            spent += secs
            if outcome == "timeout":
                fair = max(10.0, 4 * probe_time(t, m["probe"]))
                if fair > limit:
                    outcome, secs = run_test(t, m["id"], fair, tree)
                    spent += secs
            if outcome != "passed":
                return m, outcome, test_label(t), spent
        return m, "missed", "", spent

    def record(m, outcome, by, spent):
        return (f"{m['id']}\t{m['set']}\t{m['where']}\t{m['function']}\t{m['what']}\t"
                f"{outcome}\t{by}\t{spent}\n")

    results = []
    progress = open(work / "progress.tsv", "w")
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for k, (m, outcome, by, spent) in enumerate(pool.map(judge, todo), 1):
            results.append((m, outcome, by, spent))
            progress.write(record(m, outcome, by, f"{spent:.1f}"))
            progress.flush()
            if outcome == "missed":
                log(f"[{k}/{len(todo)}] MISSED {m['id']} {m['where']} {m['function']}: {m['what']} {by}")
            elif k % 25 == 0:
                log(f"[{k}/{len(todo)}] {time.monotonic() - started:.0f} s")

    with open(work / "outcomes.tsv", "w") as f:
        f.write("id\tset\twhere\tfunction\tmutation\toutcome\tcaught_by\tseconds\n")
        for m, outcome, by, spent in results:
            f.write(record(m, outcome, by, f"{spent:.1f}"))
        for m in unviable:
            f.write(record(m, "unviable", "", ""))
    caught = sum(o in ("failed", "timeout") for _, o, _, _ in results)
    timeouts = sum(o == "timeout" for _, o, _, _ in results)
    # An argued equivalent counts as missed: the list never raises the score.
    missed = [m for m, o, _, _ in results if o in ("missed", "equivalent")]
    equivalent = sum(o == "equivalent" for _, o, _, _ in results)
    viable = caught + len(missed)
    print(f"mutants: {viable + len(unviable)} ({len(unviable)} unviable); "
          f"caught {caught} (of which {timeouts} by timeout), missed {len(missed)} "
          f"(of which {equivalent} argued equivalent, not run): "
          f"{100 * caught / max(viable, 1):.1f} % of viable mutants caught; "
          f"{100 * caught / max(viable - equivalent, 1):.1f} % of those not argued equivalent")
    for n in sets:
        mine = [(m, o) for m, o, _, _ in results if m["set"] == n]
        c = sum(o in ("failed", "timeout") for _, o in mine)
        e = sum(o == "equivalent" for _, o in mine)
        u = sum(m["set"] == n for m in unviable)
        print(f"  {n}: {len(mine) + u} mutants ({u} unviable); caught {c} of {len(mine)} viable: "
              f"{100 * c / max(len(mine), 1):.1f} % ({e} argued equivalent)")
    print(f"time: {time.monotonic() - started:.0f} s (build {build_s:.0f} s)")
    for m, o, by, _ in results:
        if keys[m["id"]] in argued and o in ("failed", "timeout"):
            print(f"NOT EQUIVALENT\t{m['id']}\t{m['where']}\t{m['function']}\t{m['what']}\t"
                  f"caught by {by}: its entry in {EQUIVALENTS.relative_to(ROOT)} is wrong")
    if stale:
        print(f"stale entries in {EQUIVALENTS.relative_to(ROOT)}: {len(stale)} (above): their mutants ran")
    for m, o, by, _ in results:
        if o in ("missed", "equivalent"):
            print(f"{o}\t{m['id']}\t{m['set']}\t{m['where']}\t{m['function']}\t{m['what']}\t{by}")


if __name__ == "__main__":
    main()
