#!/usr/bin/env python3
"""What llvmpipe made of the learner kernel's step loop: its size in bytes and
instructions, and the most frequent instructions in it.

Mesa 22.3's release build prints nothing of the code it compiles
(GALLIVM_DEBUG is read by debug builds only), and valgrind cannot run the
AVX-512 code LLVM emits for this machine. So this script runs the
sweep_throughput bench's lavapipe batch, samples the program counters of its
threads with gdb, takes the executable anonymous mapping they fall in (the
JIT code), disassembles it with objdump, and reports the innermost backward
jump that spans the sampled counters: the step loop.

Usage: scripts/lavapipe-step-loop.py [BENCH]
  BENCH: the sweep_throughput binary (default: built here with
  `cargo bench -p acrl-benches --bench sweep_throughput --no-run`).
Needs gdb and objdump (Debian: gdb, binutils) and ptrace rights over the
bench (root, or kernel.yama.ptrace_scope = 0). docs/lavapipe.md shows what
it printed.
"""

import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WARM_LINE = "compile and warm-up"
SAMPLES = 6


def die(message):
    print(f"lavapipe-step-loop: {message}", file=sys.stderr)
    sys.exit(2)


def bench_binary():
    if len(sys.argv) > 2:
        die("at most one argument, the bench binary")
    if len(sys.argv) == 2:
        if not os.access(sys.argv[1], os.X_OK):
            die(f"`{sys.argv[1]}` is not an executable file")
        return sys.argv[1]
    build = subprocess.run(
        ["cargo", "bench", "-p", "acrl-benches", "--bench", "sweep_throughput", "--no-run"],
        cwd=ROOT, capture_output=True, text=True)
    found = re.findall(r"Executable .*\((.*)\)", build.stderr)
    if build.returncode != 0 or not found:
        sys.stderr.write(build.stderr)
        die("building the bench failed")
    return os.path.join(ROOT, found[-1])


def gdb(pid, command):
    return subprocess.run(["gdb", "-p", str(pid), "-batch", "-ex", command],
                          capture_output=True, text=True, timeout=60).stdout


def anonymous_executable(pid):
    """The executable mappings backed by no file: [(lo, hi)]."""
    out = []
    with open(f"/proc/{pid}/maps") as maps:
        for line in maps:
            fields = line.split()
            if "x" in fields[1] and len(fields) < 6:
                lo, hi = (int(x, 16) for x in fields[0].split("-"))
                out.append((lo, hi))
    return out


def main():
    for tool in ("gdb", "objdump"):
        if shutil.which(tool) is None:
            die(f"needs {tool} on PATH (Debian: apt-get install {'binutils' if tool == 'objdump' else tool})")
    bench = bench_binary()
    # Removed on every way out, die() included.
    with tempfile.TemporaryDirectory(prefix="lavapipe-step-loop-") as work:
        report(bench, work)


def report(bench, work):
    """Runs `bench`, reads its step loop (files in `work`) and prints it."""
    log_path = os.path.join(work, "bench.txt")
    with open(log_path, "w") as log:
        proc = subprocess.Popen(
            [bench, "--only", "pendulum-acs", "--instances", "64", "--steps", "300000"],
            stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.time() + 300
        while WARM_LINE not in open(log_path).read():
            if proc.poll() is not None or time.time() > deadline:
                sys.stderr.write(open(log_path).read())
                die("the bench ended (or took 5 min) before its lavapipe batch began")
            time.sleep(0.5)
        time.sleep(2)
        regions = anonymous_executable(proc.pid)
        pcs = collections.Counter()
        for _ in range(SAMPLES):
            text = gdb(proc.pid, "thread apply all p/x $pc")
            for m in re.finditer(r"^\$\d+ = (0x[0-9a-f]+)", text, re.M):
                pc = int(m.group(1), 16)
                if any(lo <= pc < hi for lo, hi in regions):
                    pcs[pc] += 1
        if not pcs:
            die("no thread was in JIT code while sampled (is the lavapipe batch running?)")
        lo, hi = next((lo, hi) for lo, hi in regions if lo <= next(iter(pcs)) < hi)
        code = os.path.join(work, "jit.bin")
        gdb(proc.pid, f"dump binary memory {code} {lo:#x} {hi:#x}")
    finally:
        proc.kill()
        proc.wait()
    if not os.path.exists(code):
        die("gdb could not read the JIT code (ptrace rights?)")
    asm = subprocess.run(
        ["objdump", "-D", "-b", "binary", "-m", "i386:x86-64", "-M", "intel",
         f"--adjust-vma={lo:#x}", code], capture_output=True, text=True).stdout
    instructions = []
    for line in asm.splitlines():
        m = re.match(r"^\s*([0-9a-f]+):\t[0-9a-f ]+\t(.*)$", line)
        if m:
            instructions.append((int(m.group(1), 16), m.group(2)))
    sampled = [pc for pc in pcs if lo <= pc < hi]
    # The backward jump that spans the most samples, the shortest of those:
    # the innermost loop the threads were in (the kernel's step loop lies in
    # the loop that clears the traces between episodes, whose code runs only
    # at a restart).
    loop, best = None, (0, 0)
    for at, text in instructions:
        m = re.match(r"j\w+\s+0x([0-9a-f]+)", text)
        if m:
            target = int(m.group(1), 16)
            key = (sum(target <= pc <= at for pc in sampled), target - at)
            if target < at and key > best:
                loop, best = (target, at), key
    if loop is None:
        die(f"no backward jump spans any of the {len(sampled)} sampled counters")
    body = [text for at, text in instructions if loop[0] <= at <= loop[1]]
    mix = collections.Counter(text.split()[0] for text in body)
    moves = sum(n for op, n in mix.items() if op.startswith("vmov"))
    print(f"step loop: {loop[1] - loop[0]} bytes, {len(body)} instructions, "
          f"{moves} of them vector moves ({100 * moves / len(body):.0f} %); "
          f"{best[0]} of {len(sampled)} sampled counters in it")
    print("most frequent: " + ", ".join(f"{op} {n}" for op, n in mix.most_common(12)))


if __name__ == "__main__":
    main()
