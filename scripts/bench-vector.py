#!/usr/bin/env python3
"""Benchmarks acrl's vector environments (acrl.vector.AcrlVectorEnv, stepped
in Rust) against Gymnasium's SyncVectorEnv of the same acrl environments and
of Gymnasium's own Pendulum-v1 and MountainCarContinuous-v0, at several
numbers of environments, in one run.

Each measurement steps one vector environment with pre-drawn random actions
(uniform over the action space, so episodes end and autoresets happen) for
about --seconds and reports nanoseconds per env-step (wall time / (steps ×
N)). The measurements are interleaved: every repetition measures every
(environment, N) once, in the same order, so that a change of the machine's
load touches all of them alike; the table gives each one's median over the
--reps repetitions, with its range. It prints a markdown table, the
speed-ups of acrl's vector environment over the SyncVectorEnvs, the date and
the machine's load (/proc/loadavg) before and after.

Usage (from the repository's top, with the acrl package installed in the
interpreter, e.g. scripts/test.sh's target/pyenv):

    target/pyenv/bin/python scripts/bench-vector.py [--reps 3] [--seconds 0.25]
        [--sizes 1,16,256,4096] [--check]

--check: exit with status 1 unless, at N = 256, the vector pendulum is at
least 20× acrl's SyncVectorEnv pendulum and 100× Gymnasium's Pendulum-v1
SyncVectorEnv per env-step.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import acrl  # registers the acrl ids

#: (label, gymnasium id, make_vec's vectorization_mode, extra kwargs).
CASES = [
    ("acrl Pendulum-v0, AcrlVectorEnv", "acrl/Pendulum-v0", "vector_entry_point", {}),
    ("acrl Pendulum-v0, AcrlVectorEnv, features=True", "acrl/Pendulum-v0", "vector_entry_point",
     {"features": True}),
    ("acrl Pendulum-v0, SyncVectorEnv", "acrl/Pendulum-v0", "sync", {}),
    ("gymnasium Pendulum-v1, SyncVectorEnv", "Pendulum-v1", "sync", {}),
    ("acrl MountainCar-v0, AcrlVectorEnv", "acrl/MountainCar-v0", "vector_entry_point", {}),
    ("acrl MountainCar-v0, SyncVectorEnv", "acrl/MountainCar-v0", "sync", {}),
    ("gymnasium MountainCarContinuous-v0, SyncVectorEnv", "MountainCarContinuous-v0", "sync", {}),
]
VECTOR = "acrl Pendulum-v0, AcrlVectorEnv"
#: The targets at N = 256: (baseline, speed-up of VECTOR over it).
TARGETS = [("acrl Pendulum-v0, SyncVectorEnv", 20.0), ("gymnasium Pendulum-v1, SyncVectorEnv", 100.0)]
TARGET_N = 256


def loadavg() -> str:
    """The 1, 5 and 15 minute load averages, as /proc/loadavg gives them."""
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


class Bench:
    """One vector environment with its pre-drawn actions."""

    def __init__(self, env_id: str, mode: str, n: int, kwargs: dict, seed: int):
        self.env = gym.make_vec(env_id, num_envs=n, vectorization_mode=mode, **kwargs)
        self.env.reset(seed=seed)
        space = self.env.action_space
        rng = np.random.default_rng(seed)
        self.actions = [rng.uniform(space.low, space.high).astype(space.dtype) for _ in range(64)]
        self.n = n
        self.steps = 1  # per measurement, calibrated by the first one

    def run(self, steps: int) -> float:
        env, actions = self.env, self.actions
        started = time.perf_counter()
        for k in range(steps):
            env.step(actions[k % 64])
        return time.perf_counter() - started

    def calibrate(self, seconds: float) -> None:
        steps = 1
        while True:
            took = self.run(steps)
            if took >= seconds / 4 or steps >= 1 << 20:
                break
            steps *= 2
        self.steps = max(3, int(steps * seconds / max(took, 1e-9)))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--reps", type=int, default=3, help="repetitions (at least 3)")
    p.add_argument("--seconds", type=float, default=0.25, help="seconds per measurement")
    p.add_argument("--sizes", default="1,16,256,4096", help="numbers of environments, comma-separated")
    p.add_argument("--check", action="store_true", help="exit 1 unless the targets at N = 256 are met")
    args = p.parse_args()
    if args.reps < 3:
        p.error(f"--reps: at least 3, got {args.reps}")
    if not args.seconds > 0:
        p.error(f"--seconds: must be positive, got {args.seconds}")
    try:
        sizes = [int(s) for s in args.sizes.split(",")]
    except ValueError:
        p.error(f"--sizes: expected comma-separated integers, got {args.sizes!r}")
    if not sizes or min(sizes) < 1:
        p.error(f"--sizes: every size must be at least 1, got {args.sizes!r}")
    if args.check and TARGET_N not in sizes:
        p.error(f"--check: needs N = {TARGET_N} in --sizes")

    started = datetime.datetime.now(datetime.timezone.utc)
    load_before = loadavg()
    print(f"bench-vector: building {len(CASES) * len(sizes)} vector environments", file=sys.stderr)
    benches = {(label, n): Bench(env_id, mode, n, kw, seed=0)
               for label, env_id, mode, kw in CASES for n in sizes}
    for (label, n), b in benches.items():
        b.run(3)  # warm
        b.calibrate(args.seconds)
    times: dict[tuple[str, int], list[float]] = {key: [] for key in benches}
    for rep in range(args.reps):
        print(f"bench-vector: repetition {rep + 1} of {args.reps}", file=sys.stderr)
        for key, b in benches.items():
            times[key].append(b.run(b.steps) / (b.steps * b.n) * 1e9)
    load_after = loadavg()

    def med(label, n):
        return statistics.median(times[(label, n)])

    print(f"ns per env-step (median of {args.reps} interleaved repetitions of about {args.seconds} s; "
          f"min–max in brackets)\n")
    print("| vector environment | " + " | ".join(f"N = {n}" for n in sizes) + " |")
    print("|---|" + "---:|" * len(sizes))
    for label, *_ in CASES:
        cells = []
        for n in sizes:
            t = times[(label, n)]
            cells.append(f"{med(label, n):,.0f} ({min(t):,.0f}–{max(t):,.0f})")
        print(f"| {label} | " + " | ".join(cells) + " |")
    print("\nspeed-up per env-step (median over median)\n")
    print("| AcrlVectorEnv over | " + " | ".join(f"N = {n}" for n in sizes) + " |")
    print("|---|" + "---:|" * len(sizes))
    pairs = [(VECTOR, "acrl Pendulum-v0, SyncVectorEnv"),
             (VECTOR, "gymnasium Pendulum-v1, SyncVectorEnv"),
             ("acrl MountainCar-v0, AcrlVectorEnv", "acrl MountainCar-v0, SyncVectorEnv"),
             ("acrl MountainCar-v0, AcrlVectorEnv", "gymnasium MountainCarContinuous-v0, SyncVectorEnv")]
    for fast, slow in pairs:
        task = fast.split(",")[0]
        cells = [f"{med(slow, n) / med(fast, n):,.1f}×" for n in sizes]
        print(f"| {slow} ({task}) | " + " | ".join(cells) + " |")

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=Path(__file__).resolve().parent).stdout.strip() or "unknown"
    cpu = "unknown"
    if os.path.exists("/proc/cpuinfo"):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    print(f"\n{started:%Y-%m-%d %H:%M} UTC; load average (1, 5, 15 min) {load_before} before, "
          f"{load_after} after; {os.cpu_count()} CPUs ({cpu}); Python {platform.python_version()}, "
          f"NumPy {np.__version__}, Gymnasium {gym.__version__}, acrl {acrl.__version__} "
          f"(commit {commit})")

    ok = True
    if TARGET_N in sizes:
        for slow, target in TARGETS:
            got = med(slow, TARGET_N) / med(VECTOR, TARGET_N)
            met = got >= target
            ok &= met
            print(f"target at N = {TARGET_N}: {VECTOR} ≥ {target:.0f}× {slow}: {got:.1f}× "
                  f"({'met' if met else 'NOT met'})")
    return 0 if ok or not args.check else 1


if __name__ == "__main__":
    sys.exit(main())
