#!/usr/bin/env python3
"""An independent NumPy implementation of Degris, Pilarski & Sutton (2012) that
writes acrl-trace files (docs/trace-format.md, version 1).

Written from the paper's equations (Section III-B listings, eq. (8)-(10), the
sigma^2 scaling of Section IV) and the trace spec, with the tasks and tile
layout of RLPark (the authors' Java library) as docs/departures.md
describes them. It shares no code with the Rust reference: its traces are a
real cross-check (`acrl crosscheck FILE`).

    python3 examples/numpy_ac.py --algorithm AC-S --task pendulum --steps 3000 --out ac-s.jsonl
    python3 examples/numpy_ac.py --algorithm INAC --precision f32 --task mountain-car --out inac32.jsonl
    python3 examples/numpy_ac.py --kind tiles --task mountain-car --out tiles.jsonl
    python3 examples/numpy_ac.py --kind env --task pendulum --steps 500 --out env.jsonl
    cargo run --release -p acrl-gpu-sweep --bin acrl -- crosscheck ac-s.jsonl tiles.jsonl env.jsonl

Settings. Each task runs in its paper's setting unless --setting says
otherwise. Average reward: alpha_r applies, traces are cleared once, before
step 0 (mountain car's goals and time limits restart the car without clearing
them). Starting state: alpha_r = 0, --gamma discounts, and traces are cleared
at every episode start; mountain car's episodes end at the goal or after
--max-steps, and the pendulum, which has no terminal state, runs episodes of
--reset-period steps, each from the start state (the last step of each is a
truncation, bootstrapped from the real s'), in place of the continuing
pendulum's re-initialisation every --reset-period steps.

Summation (--sum) is how every dot product over the active features (mu,
log sigma, v(s), v(s')), psi^T w (INAC) and every reported sum (sum_v,
sum_u_mu, sum_u_sigma, sum_w) is accumulated: `numpy` (the default) is
np.sum over the gathered weights (pairwise) and psi^T w as dense `@`
products; `dot` is np.dot with a dense 0/1 feature vector (BLAS), sums as
dot products with a vector of ones; `sequential` and `reversed` one
accumulator in index order and in reverse (np.cumsum); `fsum` is math.fsum
(exactly rounded); `kahan` Kahan's compensated summation in index order.
Every style is a correct implementation: they differ only by rounding.

Planted bugs (--bug NAME[=PARAM][:STEP]), for measuring what a cross-check
finds; each is active from step STEP (default 0) on:
  alpha-rel[=SIZE]        the actor's step size applied as alpha_u*(1+SIZE)
                          (default SIZE 1e-6); the header states alpha_u
  no-gamma-decay[=TRACE]  trace TRACE (e-v, the default; e-mu; e-sigma)
                          decays by lambda instead of gamma*lambda (needs gamma < 1)
  f32-dot[=DOT]           one dot product accumulated in float32: DOT is mu
                          (the default), log-sigma, v, v-next or psi-w (INAC)
  skip-update:STEP        step STEP's update (r_bar, traces, weights) skipped;
                          its v, mu, sigma and delta are still reported
  late-episode-start      traces cleared one step after each episode start,
                          from the first one at or after STEP
  old-delta-rbar          r_bar updated with the previous step's delta (0
                          before step 0; needs the average-reward setting)
The bug is planted at the first step where it changes a value: where the
buggy agent's report or state (weights, traces, r_bar) differs from what the
correct update computes from the same state and inputs. The script prints
that step on stderr (`bug ... planted at step T`), and exits with status 1
if the bug changed nothing.

Differences from the reference that stay below any tolerance: NumPy sums in
its own order (pairwise), and with --trace-threshold 0 it keeps every trace
entry, where the reference sets entries below 2^-960 (f64) to 0; such an
entry changes a weight only when that weight is below ~1e-276 relative.
"""

import argparse
import copy
import json
import math
import sys

import numpy as np

# ---------------------------------------------------------------- tasks ----
# RLPark's SwingPendulum: theta = 0 upright, reward cos(theta) of the new state.
PEND_DT = 0.01
PEND_MAX_V = (math.pi / 4.0) / PEND_DT  # the paper's velocity bound, 78.54
PEND_START = (math.pi / 2.0, 0.0)


def pendulum_step(s, a):
    theta, omega = s
    torque = min(max(a, -2.0), 2.0)
    acc = -0.01 * omega + (1.0 * 9.8 * 1.0) * math.sin(theta) + torque
    omega = min(max(omega + acc, -PEND_MAX_V), PEND_MAX_V)
    theta = theta + omega * PEND_DT
    if theta >= math.pi:
        theta -= 2.0 * math.pi
    if theta < -math.pi:
        theta += 2.0 * math.pi
    return (theta, omega), math.cos(theta), False


# RLPark's MountainCar: reward -1 every step, the goal p >= 0.6 is absorbing.
MC_START = (-0.5, 0.0)


def mountain_car_step(s, a):
    p, v = s
    throttle = min(max(a, -1.0), 1.0)
    v = min(max((v + 0.001 * throttle) - 0.0025 * math.cos(3.0 * p), -0.07), 0.07)
    p = p + v
    if p < -1.2:
        v = 0.0
    p = min(max(p, -1.2), 0.6)
    return (p, v), -1.0, p >= 0.6


TASKS = {
    "pendulum": dict(step=pendulum_step, start=PEND_START, setting="average-reward",
                     ranges=[(-math.pi, math.pi), (-PEND_MAX_V, PEND_MAX_V)]),
    "mountain-car": dict(step=mountain_car_step, start=MC_START, setting="starting-state",
                         ranges=[(-1.2, 0.6), (-0.07, 0.07)]),
}

# ---------------------------------------------------------- tile coding ----
# Ten 10x10 tilings over both inputs plus one bias feature, RLPark's
# TileCodersNoHashing layout: tiling k is shifted down by k offsets.
TILINGS, RES = 10, 10
N_FEATURES = TILINGS * RES * RES + 1


def tiles(obs, ranges):
    x = []
    for k in range(TILINGS):
        index, stride = k * RES ** len(ranges), 1
        for o, (lo, hi) in zip(obs, ranges):
            offset = (hi - lo) / (RES * TILINGS - TILINGS + 1)
            lo_k = lo - k * offset
            hi_k = lo_k + (offset * TILINGS) * RES
            width = (hi_k - lo_k) / RES
            o = min(max(o, lo_k + 1e-4 * width), hi_k - 1e-4 * width)
            index += int((o - lo_k) / width) * stride
            stride *= RES
        x.append(index)
    x.append(N_FEATURES - 1)  # the bias, last
    return x


# ------------------------------------------------------------ summation ----
SUMMATIONS = ("numpy", "dot", "sequential", "reversed", "fsum", "kahan")


def kahan_sum(values):
    """Kahan's compensated sum of a 1-D array, in index order, in its dtype."""
    dtype = values.dtype.type
    if values.dtype == np.float64:
        terms, total, carry = values.tolist(), 0.0, 0.0  # Python floats are IEEE doubles, and faster
    else:
        terms, total, carry = values, dtype(0.0), dtype(0.0)
    for term in terms:
        y = term - carry
        t = total + y
        carry = (t - total) - y
        total = t
    return dtype(total)


class Summation:
    """One way of accumulating sums (module docstring, "Summation")."""

    def __init__(self, style):
        self.style = style

    def terms(self, values):
        """The sum of the 1-D array `values`, accumulated in its own dtype."""
        style = self.style
        if style == "numpy":
            return values.sum()
        if style == "dot":
            return values @ np.ones(len(values), values.dtype)
        if style == "sequential":
            return np.cumsum(values)[-1]
        if style == "reversed":
            return np.cumsum(values[::-1])[-1]
        if style == "fsum":
            return values.dtype.type(math.fsum(values.tolist()))
        return kahan_sum(values)

    def dot(self, w, x):
        """w . x(s) for the binary features x: w summed over the active indices."""
        if self.style == "dot":
            phi = np.zeros(len(w), w.dtype)
            phi[x] = 1.0
            return w @ phi
        return self.terms(w[x])


# ---------------------------------------------------------- planted bugs ----
# name: (parameter's choices, or float for a size, or None; the default)
BUGS = {
    "alpha-rel": (float, 1e-6),
    "no-gamma-decay": (("e-v", "e-mu", "e-sigma"), "e-v"),
    "f32-dot": (("mu", "log-sigma", "v", "v-next", "psi-w"), "mu"),
    "skip-update": (None, None),
    "late-episode-start": (None, None),
    "old-delta-rbar": (None, None),
}


class Bug:
    """A bug planted in the agent (module docstring, "Planted bugs")."""

    def __init__(self, name, param, start):
        self.name, self.param, self.start = name, param, start
        self.planted = None  # the first step where it changed a value

    @classmethod
    def parse(cls, text):
        """`NAME[=PARAM][:STEP]`; raises ValueError with a readable reason."""
        spec, _, step = text.partition(":")
        name, has_param, param = spec.partition("=")
        if name not in BUGS:
            raise ValueError("unknown bug %r (one of %s)" % (name, ", ".join(BUGS)))
        kind, default = BUGS[name]
        if not has_param:
            param = default
        elif kind is None:
            raise ValueError("bug %s takes no parameter" % name)
        elif kind is float:
            param = float(param)
            if not (math.isfinite(param) and param != 0.0):
                raise ValueError("bug %s: the size must be finite and nonzero" % name)
        elif param not in kind:
            raise ValueError("bug %s: %r is not one of %s" % (name, param, ", ".join(kind)))
        start = int(step) if step else 0
        if start < 0:
            raise ValueError("bug %s: the step must be >= 0" % name)
        return cls(name, param, start)

    def active(self, t):
        """Whether the bug acts at step t: skip-update at its step only, the others from it on."""
        return t == self.start if self.name == "skip-update" else t >= self.start

    def hits(self, name, param=None):
        """Whether this is bug `name` (with parameter `param`, when given)."""
        return self.name == name and (param is None or self.param == param)

    def label(self):
        """The bug as --bug spells it."""
        text = self.name if self.param is None else "%s=%s" % (self.name, self.param)
        return "%s:%d" % (text, self.start)

    def header(self):
        """The header's `_bug` field (the producer's namespace: readers ignore it)."""
        return dict(name=self.name, param=self.param, from_step=self.start)


# ---------------------------------------------------------------- agent ----
STATE = ("v", "u_mu", "u_sigma", "w_mu", "w_sigma", "e_v", "e_mu", "e_sigma")


class Agent:
    """AC / AC-S / INAC / INAC-S with traces (and A: AC with alpha_v = 0).

    `scaling` is the sigma^2 scaling of the compatible features ("none",
    "both" or "mean"), `summation` a Summation, `bug` a Bug or None."""

    def __init__(self, algorithm, scaling, gamma, lam, alpha_v, alpha_u, alpha_r, alpha_w, threshold,
                 dtype=np.float64, summation=Summation("numpy"), bug=None, n_features=N_FEATURES):
        self.natural = algorithm.startswith("INAC")
        self.scaling = scaling
        self.critic = algorithm != "A"
        # Every constant in the arithmetic's own type (f32: rounded once, as
        # the checker rounds the header's values).
        d = self.dtype = dtype
        self.gamma, self.lam, self.threshold = d(gamma), d(lam), d(threshold)
        self.alpha_v, self.alpha_u, self.alpha_r, self.alpha_w = d(alpha_v), d(alpha_u), d(alpha_r), d(alpha_w)
        self.n_features = n_features
        z = lambda: np.zeros(n_features, dtype)
        self.v, self.u_mu, self.u_sigma, self.w_mu, self.w_sigma = z(), z(), z(), z(), z()
        self.e_v, self.e_mu, self.e_sigma = z(), z(), z()
        self.r_bar = d(0.0)
        self.sums = summation
        self.bug = bug
        self.previous_delta = d(0.0)  # for old-delta-rbar
        self.reset_due = False  # late-episode-start: a reset put off to the next step
        if bug is not None and bug.hits("alpha-rel"):
            self.alpha_u_bug = d(alpha_u * (1.0 + bug.param))

    def active_bug(self, t):
        """The planted bug if it acts at step t, else None."""
        return self.bug if self.bug is not None and self.bug.active(t) else None

    def _dot(self, name, w, x, bug):
        """The dot product `name` (Bug's f32-dot names) of w with x(s)."""
        acc = np.float32 if bug is not None and bug.hits("f32-dot", name) else self.dtype
        return self.dtype(self.sums.dot(w.astype(acc, copy=False), x))

    def policy(self, x, t):
        """mu(s) and sigma(s) at step t."""
        bug = self.active_bug(t)
        mu = self._dot("mu", self.u_mu, x, bug)
        sigma = np.exp(self._dot("log-sigma", self.u_sigma, x, bug))
        return mu, sigma

    def reset_traces(self):
        self.e_v[:] = 0.0
        self.e_mu[:] = 0.0
        self.e_sigma[:] = 0.0

    def learn(self, t, episode_start, x, a, r, x_next):
        """Step t: clears the traces at an episode start, updates, returns the report.

        While a planted bug acts and has not yet changed anything, a correct
        copy of the agent takes the same step, and the first step where the
        two differ is recorded as the bug's `planted` step."""
        bug = self.active_bug(t)
        if bug is None or bug.planted is not None:
            return self._learn(t, episode_start, x, a, r, x_next)
        correct = copy.deepcopy(self)
        correct.bug = None
        expected = correct._learn(t, episode_start, x, a, r, x_next)
        report = self._learn(t, episode_start, x, a, r, x_next)
        same = report == expected and self.r_bar == correct.r_bar and all(
            np.array_equal(getattr(self, k), getattr(correct, k)) for k in STATE)
        if not same:
            bug.planted = t
        return report

    def _learn(self, t, episode_start, x, a, r, x_next):
        bug = self.active_bug(t)
        if self.reset_due and bug is not None:
            self.reset_traces()
            self.reset_due = False
        if episode_start:
            if bug is not None and bug.hits("late-episode-start"):
                self.reset_due = True
            else:
                self.reset_traces()
        return self.update(x, a, r, x_next, bug)

    def _trace(self, e, name, x, value, bug):
        if bug is not None and bug.hits("no-gamma-decay", name):
            e *= self.lam
        else:
            e *= self.gamma * self.lam
        e[x] += value
        e[np.abs(e) <= self.threshold] = 0.0

    def _psi_w(self, x, psi_mu, psi_sigma, c_mu, c_sigma, bug):
        """psi^T w, psi = (c_mu x(s), c_sigma x(s)), in the summation's style."""
        acc = np.float32 if bug is not None and bug.hits("f32-dot", "psi-w") else self.dtype
        w_mu, w_sigma = self.w_mu.astype(acc, copy=False), self.w_sigma.astype(acc, copy=False)
        if self.sums.style in ("numpy", "dot"):  # the dense psi vectors, BLAS
            return self.dtype(psi_mu.astype(acc, copy=False) @ w_mu + psi_sigma.astype(acc, copy=False) @ w_sigma)
        terms = self.sums.terms
        return self.dtype(terms(acc(c_mu) * w_mu[x]) + terms(acc(c_sigma) * w_sigma[x]))

    def update(self, x, a, r, x_next, bug):
        mu = self._dot("mu", self.u_mu, x, bug)
        sigma = np.exp(self._dot("log-sigma", self.u_sigma, x, bug))
        v_s = self._dot("v", self.v, x, bug)
        v_next = self.dtype(0.0) if x_next is None else self._dot("v-next", self.v, x_next, bug)
        delta = r - self.r_bar + self.gamma * v_next - v_s  # TD error, Section III-A
        report = dict(v=v_s, mu=mu, sigma=sigma, delta=delta)
        if bug is not None and bug.hits("skip-update"):
            return report
        old = bug is not None and bug.hits("old-delta-rbar")
        self.r_bar += self.alpha_r * (self.previous_delta if old else delta)
        self.previous_delta = delta
        if self.critic:  # TD(lambda)
            self._trace(self.e_v, "e-v", x, 1.0, bug)
            self.v += self.alpha_v * delta * self.e_v
        # Compatible features, eq. (9) and (10); x sigma^2 for AC-S / INAC-S
        # (both), for the mean's only with "mean".
        c_mu = (a - mu) / sigma ** 2
        c_sigma = (a - mu) ** 2 / sigma ** 2 - 1.0
        if self.scaling == "both":
            c_mu, c_sigma = c_mu * sigma ** 2, c_sigma * sigma ** 2
        elif self.scaling == "mean":
            c_mu = c_mu * sigma ** 2
        psi_mu, psi_sigma = np.zeros(self.n_features, self.dtype), np.zeros(self.n_features, self.dtype)
        psi_mu[x], psi_sigma[x] = c_mu, c_sigma
        self._trace(self.e_mu, "e-mu", x, c_mu, bug)
        self._trace(self.e_sigma, "e-sigma", x, c_sigma, bug)
        alpha_u = self.alpha_u_bug if bug is not None and bug.hits("alpha-rel") else self.alpha_u
        if not self.natural:  # eq. (8)
            self.u_mu += alpha_u * delta * self.e_mu
            self.u_sigma += alpha_u * delta * self.e_sigma
        else:  # INAC: w <- w - alpha psi psi^T w + alpha delta e_u; u <- u + alpha_u w
            psi_w = self._psi_w(x, psi_mu, psi_sigma, c_mu, c_sigma, bug)
            self.w_mu += -self.alpha_w * psi_w * psi_mu + self.alpha_w * delta * self.e_mu
            self.w_sigma += -self.alpha_w * psi_w * psi_sigma + self.alpha_w * delta * self.e_sigma
            self.u_mu += alpha_u * self.w_mu
            self.u_sigma += alpha_u * self.w_sigma
        return report

    def reported_sums(self):
        """sum_v, sum_u_mu, sum_u_sigma and (INAC) sum_w, in the summation's style."""
        total = self.sums.terms
        sums = dict(sum_v=total(self.v), sum_u_mu=total(self.u_mu), sum_u_sigma=total(self.u_sigma))
        if self.natural:
            sums["sum_w"] = total(self.w_mu) + total(self.w_sigma)
        return sums


# --------------------------------------------------------------- output ----
def line(obj):
    # json.dumps writes floats with repr(): the shortest round-trip form.
    return json.dumps(obj, separators=(",", ":"), allow_nan=False) + "\n"


def header(kind, precision="f64", **fields):
    return dict(format="acrl-trace", version=1, kind=kind,
                producer="examples/numpy_ac.py (NumPy %s)" % np.__version__, precision=precision, **fields)


def agent_trace(args, out):
    """Writes the agent trace `args` describe to `out`; returns the planted Bug, or None."""
    task = TASKS[args.task]
    setting = args.setting or task["setting"]
    m = 11.0  # step sizes are factors divided by the active features
    alpha_r = args.alpha_r / m if setting == "average-reward" else 0.0
    alpha_v = 0.0 if args.algorithm == "A" else args.alpha_v / m
    alpha_w = alpha_v if args.alpha_w is None else args.alpha_w / m
    scaling = args.sigma_scaling or ("both" if args.algorithm.endswith("-S") else "none")
    dt = dict(f64=np.float64, f32=np.float32)[args.precision]
    agent = Agent(args.algorithm, scaling, args.gamma, args.lam, alpha_v, args.alpha_u / m, alpha_r, alpha_w,
                  args.trace_threshold, dt, Summation(args.sum), args.bug)
    # The pendulum has no terminal state: in the starting-state setting its
    # episodes are --reset-period steps long (the module docstring, Settings).
    episodic_pendulum = args.task == "pendulum" and setting == "starting-state"
    episode_limit = args.max_steps if args.task == "mountain-car" else (
        args.reset_period if episodic_pendulum else None)
    # Header fields beyond the spec, only where a flag asks for them; their
    # names begin with "_", the producer's own namespace (docs/trace-format.md).
    extensions = {}
    if args.sum != "numpy":
        extensions["_summation"] = args.sum
    if episodic_pendulum:
        extensions["_pendulum_episode_steps"] = args.reset_period
    if args.bug is not None:
        extensions["_bug"] = args.bug.header()
    out.write(line(header(
        "agent", args.precision, algorithm=args.algorithm, sigma_scaling=scaling,
        setting=setting, gamma=args.gamma, **{"lambda": args.lam}, alpha_v=alpha_v,
        alpha_u=args.alpha_u / m, alpha_r=alpha_r, alpha_w=alpha_w, n_features=N_FEATURES,
        policy=dict(mean_offset=0.0, sigma_scale=1.0, sigma_epsilon=0.0, sigma_min=0.0),
        trace_threshold=args.trace_threshold, initial=dict(r_bar=0.0), task=args.task, **extensions)))
    rng = np.random.default_rng(args.seed)
    s, steps_in_episode, episode_start = task["start"], 0, True
    for t in range(args.steps):
        x = tiles(s, task["ranges"])
        mu, sigma = agent.policy(x, t)
        a = dt(mu + sigma * dt(rng.standard_normal()))
        if args.task == "pendulum" and not episodic_pendulum and t % args.reset_period == 0:
            s_next, r, terminal = PEND_START, math.cos(PEND_START[0]), False  # re-initialised
        else:
            s_next, r, terminal = task["step"](s, a)
        steps_in_episode += 1
        cut = episode_limit is not None and not terminal and steps_in_episode >= episode_limit
        if cut and args.time_limit == "terminate":
            terminal, cut = True, False
        x_next = None if terminal else tiles(s_next, task["ranges"])
        r = dt(r)
        rep = agent.learn(t, episode_start, x, a, r, x_next)
        step = dict(t=t, episode_start=episode_start, x=x, a=a, r=r, x_next=x_next)
        if cut:
            step["truncated"] = True
        step.update(rep, r_bar=agent.r_bar, **agent.reported_sums())
        if not all(math.isfinite(v) for v in step.values() if isinstance(v, (float, np.floating))):
            raise SystemExit("numpy_ac.py: the run diverged at step %d: use smaller step sizes" % t)
        out.write(line({k: float(v) if isinstance(v, np.floating) else v for k, v in step.items()}))
        episode_start = False
        if terminal or cut:
            s, steps_in_episode = task["start"], 0
            episode_start = setting == "starting-state"
        else:
            s = s_next
    return args.bug


def env_trace(args, out):
    task = TASKS[args.task]
    out.write(line(header("env", env=args.task, params={})))
    rng = np.random.default_rng(args.seed)
    s = task["start"]
    for _ in range(args.steps):
        a = float(1.5 * rng.standard_normal())
        s_next, r, terminal = task["step"](s, a)
        out.write(line(dict(obs=list(s), a=a, r=r, obs_next=list(s_next), terminal=terminal)))
        s = task["start"] if terminal else s_next


def tiles_trace(args, out):
    ranges = TASKS[args.task]["ranges"]
    out.write(line(header("tiles", tilings=TILINGS, resolution=[RES, RES], ranges=ranges, bias=True,
                          layout="rlpark", n_features=N_FEATURES)))
    rng = np.random.default_rng(args.seed)
    for _ in range(args.steps):
        obs = [float(lo + (hi - lo) * (1.4 * rng.random() - 0.2)) for lo, hi in ranges]  # some outside
        out.write(line(dict(obs=obs, x=tiles(obs, ranges))))


def bug_argument(text):
    """argparse type for --bug."""
    try:
        return Bug.parse(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e))


def refuse_meaningless_bug(p, args):
    """A bug that could change nothing in this configuration is a usage error."""
    bug = args.bug
    if bug is None:
        return
    setting = args.setting or TASKS[args.task]["setting"]
    reasons = [
        (args.kind != "agent", "bugs are planted in agent traces"),
        (bug.hits("f32-dot") and args.precision == "f32", "f32-dot needs --precision f64"),
        (bug.hits("no-gamma-decay") and args.gamma == 1.0, "no-gamma-decay needs --gamma < 1 (with gamma = 1, "
                                                            "lambda and gamma*lambda are the same)"),
        (bug.hits("old-delta-rbar") and (setting != "average-reward" or args.alpha_r == 0.0),
         "old-delta-rbar needs the average-reward setting and --alpha-r != 0"),
        (args.algorithm == "A" and (bug.hits("no-gamma-decay", "e-v") or bug.hits("f32-dot", "v")
                                    or bug.hits("f32-dot", "v-next")),
         "algorithm A has no critic (alpha_v = 0): its v is 0 throughout"),
        (bug.hits("f32-dot", "psi-w") and not args.algorithm.startswith("INAC"), "psi-w is INAC's"),
        (bug.start >= args.steps,
         "the bug's step %d is not before the end (--steps %d)" % (bug.start, args.steps)),
    ]
    for refused, why in reasons:
        if refused:
            p.error("--bug %s: %s" % (bug.label(), why))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--kind", choices=["agent", "env", "tiles"], default="agent")
    p.add_argument("--algorithm", choices=["A", "AC", "AC-S", "INAC", "INAC-S"], default="AC")
    p.add_argument("--task", choices=sorted(TASKS), default="pendulum")
    p.add_argument("--setting", choices=["average-reward", "starting-state"],
                   help="default: the task's (pendulum average-reward, mountain car starting-state)")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--gamma", type=float, default=1.0,
                   help="discount (the checker warns about gamma != 1 in the average-reward setting)")
    p.add_argument("--lambda", dest="lam", type=float, default=0.75)
    p.add_argument("--alpha-v", type=float, default=0.1, help="factor, divided by 11")
    p.add_argument("--alpha-u", type=float, default=0.001, help="factor, divided by 11")
    p.add_argument("--alpha-r", type=float, default=0.01, help="factor, divided by 11 (average-reward only)")
    p.add_argument("--alpha-w", type=float, help="INAC's natural-gradient step size, factor divided by 11 "
                                                 "(default: --alpha-v)")
    p.add_argument("--sigma-scaling", choices=["none", "both", "mean"],
                   help="the compatible features x sigma^2: both (mean and sigma), mean only, or none "
                        "(default: both for AC-S and INAC-S, none otherwise)")
    p.add_argument("--trace-threshold", type=float, default=0.0)
    p.add_argument("--reset-period", type=int, default=1000,
                   help="pendulum re-initialisation; in the starting-state setting, the episode length")
    p.add_argument("--max-steps", type=int, default=5000, help="mountain car time limit")
    p.add_argument("--time-limit", choices=["truncate", "terminate"], default="truncate")
    p.add_argument("--precision", choices=["f64", "f32"], default="f64",
                   help="the agent's arithmetic (agent traces; the tasks run in f64)")
    p.add_argument("--sum", choices=SUMMATIONS, default="numpy",
                   help="how dot products and reported sums are accumulated (Summation, above)")
    p.add_argument("--bug", type=bug_argument, metavar="NAME[=PARAM][:STEP]",
                   help="plant a bug: " + ", ".join(BUGS) + " (Planted bugs, above)")
    p.add_argument("--out", required=True)
    args = p.parse_args()
    refuse_meaningless_bug(p, args)
    with open(args.out, "w", encoding="utf-8") as out, np.errstate(all="ignore"):  # divergence: checked
        bug = dict(agent=agent_trace, env=env_trace, tiles=tiles_trace)[args.kind](args, out)
    if bug is not None:
        if bug.planted is None:
            raise SystemExit("numpy_ac.py: bug %s changed no value in %d steps" % (bug.label(), args.steps))
        print("numpy_ac.py: bug %s planted at step %d" % (bug.label(), bug.planted), file=sys.stderr)


if __name__ == "__main__":
    main()
