"""The paper's tasks as Gymnasium environments, registered on ``import acrl``.

The dynamics are the Rust reference's (``acrl-envs``, documented in
``envs/src/*.rs`` and ``docs/robot.md``), in f64 (std math, RLPark's
arithmetic; ids ``…-v0``) or f32 (the deterministic detmath the GPU backend
matches; ids ``…-f32-v0``, float32 observations). ``features=True`` adds
``info["features"]``: the active tile-coder indices of the returned
observation (int64, tiling order, the constant feature last), for
:class:`acrl.Agent`. Every environment takes the action unclipped and clips it
as the reference does.

``acrl/Pendulum-v0``: the pendulum swing-up (Section V; RLPark's ``SwingPendulum``)
    Description: a pendulum on a motorised pivot, θ = 0 upright, θ = ±π hanging.
    Action space: ``Box(-2, 2, (1,))``, the torque.
    Observation space: ``Box([-π, -78.54], [π, 78.54])``, (θ, ω); ω is bounded
    by (π/4)/0.01.
    Rewards: cos θ of the new state, in [−1, 1].
    Starting state: θ = π/2, ω = 0.
    Episode truncation: after ``episode_steps`` steps (default 1,000, the paper's
    re-initialisation period; RLPark's pendulum test uses 5,000); never
    terminated. (The paper's own pendulum is one continuing task re-initialised
    every 1,000 steps: ``acrl.Env("pendulum")`` or ``acrl run``.)
    Arguments: ``precision``, ``features``, ``episode_steps``.
    Features: ten 10×10 tilings plus the constant, 1,001 features, 11 active.

``acrl/MountainCar-v0``: continuous mountain car (Section V; RLPark's ``MountainCar``)
    Description: an under-powered car must reach the top of the right hill.
    Action space: ``Box(-1, 1, (1,))``, the throttle.
    Observation space: ``Box([-1.2, -0.07], [0.6, 0.07])``, (position, velocity).
    Rewards: −1 on every step, the goal step included.
    Starting state: (−0.5, 0).
    Episode end: ``terminated`` at the goal (p ≥ 0.6); ``truncated`` by the
    paper's 5,000-step cut (``max_steps``), as RLPark's runner treats it;
    ``time_limit="terminate"`` makes the cut a termination instead.
    Arguments: ``precision``, ``features``, ``max_steps``, ``time_limit``.
    Features: as the pendulum's.

``acrl/Robot-v0``: the simulated omni-wheel robot (Section VI)
    Description: three DC motors spinning the robot in place (``contact="ground"``)
    or its wheels in the air (``"suspended"``), to a target wheel speed.
    Action space: ``Box(-100, 100, (1,))``, the motor command.
    Observation space: 15 numbers, the last five cycles' (measured speed,
    measured current, command); unbounded here, as the measurements may pass
    the ranges the tile coder clamps to.
    Rewards: −(1 + ½·i²) per cycle below the target speed, −½·i² at it.
    Starting state: at rest.
    Episode end: ``terminated`` when the measured speed reaches the target;
    ``truncated`` at 20 s of simulated time.
    Arguments: ``precision``, ``features``, ``cycle_ms`` (1..1000, default 10),
    ``contact``, ``run`` (the sensor noise is keyed by the ``seed`` given to
    ``reset``, this run number and the step); :meth:`AcrlEnv.set_contact`
    switches the contact (the transition experiment).
    Features: five groups of ten 10×10×10 tilings plus the constant, 50,001
    features, 51 active.

Rendering: ``render_mode="rgb_array"`` (the pendulum and mountain car):
:meth:`AcrlEnv.render` returns an RGB frame, a ``(H, W, 3)`` uint8 array
(Gymnasium's sizes, 500×500 and 600×400), drawn with NumPy (no pygame);
``metadata["render_fps"]`` is Gymnasium's (30 for both).

``env.spec.max_episode_steps`` is each episode's cut (the pendulum's
``episode_steps``, mountain car's ``max_steps``, the robot's 20 s in
cycles); the environments cut their own episodes, so Gymnasium adds no
``TimeLimit``.

Copies: ``copy.deepcopy`` and ``pickle`` of an environment (wrapped or not)
continue bit for bit as the original would, its random stream included.

Version history: v0, the first (acrl 0.1).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Dict, Optional, Sequence, Tuple

SEED_LIMIT = 2**32
"""Seeds are the generator's first 32-bit key word: 0 ≤ seed < 2**32."""


def check_seed(seed: Any, what: str = "seed") -> int:
    """``seed`` as an int in ``0..2**32``; anything else raises ``ValueError``
    (``TypeError`` for a non-integer) naming ``what`` and the range."""
    if isinstance(seed, bool) or not hasattr(type(seed), "__index__"):
        raise TypeError(f"{what}: expected an integer, got {seed!r} ({type(seed).__name__})")
    value = int(seed.__index__())
    if not 0 <= value < SEED_LIMIT:
        raise ValueError(f"{what}: must be in 0..2**32 (0 to {SEED_LIMIT - 1}), got {value}")
    return value

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from . import _acrl
from .types import Contact, Precision, Scalar, Task, TimeLimit

#: A float array of the environment's precision (float32 or float64).
_Array = NDArray[np.floating[Any]]

#: The registered ids and the task and precision each makes.
IDS: Dict[str, Tuple[Task, Precision]] = {
    "acrl/Pendulum-v0": ("pendulum", "f64"),
    "acrl/Pendulum-f32-v0": ("pendulum", "f32"),
    "acrl/MountainCar-v0": ("mountain-car", "f64"),
    "acrl/MountainCar-f32-v0": ("mountain-car", "f32"),
    "acrl/Robot-v0": ("robot", "f64"),
    "acrl/Robot-f32-v0": ("robot", "f32"),
}


class AcrlEnv(gym.Env[_Array, _Array]):
    """One of acrl's tasks with Gymnasium's API.

    ``task``: ``"pendulum"``, ``"mountain-car"`` or ``"robot"``; ``precision``:
    ``"f64"`` or ``"f32"`` (observations are float64 or float32 arrays);
    ``features``: add ``info["features"]``. Pendulum: ``episode_steps`` (default
    1000). Mountain car: ``max_steps`` (default 5000, the paper's), ``time_limit``
    (``"truncate"``, RLPark's, or ``"terminate"``). Robot: ``cycle_ms`` (1..1000,
    default 10), ``contact`` (``"ground"`` or ``"suspended"``). ``run`` is the
    random-number generator's second key word (the robot's sensor noise; the
    first is the ``seed`` given to :meth:`reset`).

    The observation space is the tile coder's ranges (the robot's: unbounded,
    as its measured speed and current may pass the ranges the coder clamps to).
    """

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, task: Task = "pendulum", precision: Precision = "f64", *,
                 features: bool = False, episode_steps: Optional[int] = None,
                 max_steps: int = 5000, time_limit: TimeLimit = "truncate", cycle_ms: int = 10,
                 contact: Contact = "ground", run: int = 0,
                 render_mode: Optional[str] = None) -> None:
        if task == "pendulum" and episode_steps is None:
            episode_steps = 1000
        kwargs: dict[str, Any] = dict(max_steps=max_steps, time_limit=time_limit,
                                      cycle_ms=cycle_ms, contact=contact)
        if episode_steps is not None:
            kwargs["episode_steps"] = episode_steps
        if render_mode is not None and (render_mode not in self.metadata["render_modes"]
                                        or task == "robot"):
            offered = "none for the robot" if task == "robot" else "'rgb_array'"
            raise ValueError(f"render_mode: {render_mode!r} is not offered ({offered})")
        self._env = _acrl.Env(task, precision, **kwargs)
        self.task = task
        self.precision = precision
        self.features = bool(features)
        self.render_mode = render_mode
        self._run = int(run)
        self._dtype = np.float32 if precision == "f32" else np.float64
        lo: Sequence[float]
        hi: Sequence[float]
        lo, hi = zip(*self._env.observation_ranges())
        if task == "robot":
            lo = [-np.inf] * len(lo)
            hi = [np.inf] * len(hi)
        self.observation_space = spaces.Box(np.array(lo, self._dtype), np.array(hi, self._dtype),
                                            dtype=self._dtype)
        alo, ahi = self._env.action_range()
        self.action_space = spaces.Box(np.array([alo], self._dtype), np.array([ahi], self._dtype),
                                       dtype=self._dtype)

    @property
    def spec(self) -> Optional[gym.envs.registration.EnvSpec]:
        """Gymnasium's spec (set by ``gym.make``), its ``max_episode_steps``
        the environment's own cut."""
        return self._spec

    @spec.setter
    def spec(self, value: Optional[gym.envs.registration.EnvSpec]) -> None:
        if value is not None and value.max_episode_steps is None:
            value = dataclasses.replace(value, max_episode_steps=self.max_episode_steps)
        self._spec = value

    _spec: Optional[gym.envs.registration.EnvSpec] = None

    @property
    def max_episode_steps(self) -> Optional[int]:
        """The step at which each episode is cut."""
        return self._env.max_episode_steps

    @property
    def n_features(self) -> int:
        """Length of the feature vector x(s)."""
        return self._env.n_features

    @property
    def n_active(self) -> int:
        """Active features per state (the paper's step-size divisor)."""
        return self._env.n_active

    @property
    def core(self) -> "_acrl.Env":
        """The wrapped :class:`acrl.Env`."""
        return self._env

    def _obs(self, obs: Any) -> _Array:
        return np.array(obs, dtype=self._dtype)

    def _info(self) -> Dict[str, Any]:
        info: dict[str, Any] = {"t": self._env.t}
        if self.features:
            info["features"] = self._env.features()
        return info

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[_Array, Dict[str, Any]]:
        """Starts an episode from the task's start state. With ``seed`` (in
        ``0..2**32``), the generator's key is reset to (seed, run, step 0).
        The tasks take no ``options``: any given are refused."""
        if options:
            raise ValueError(f"options: {self.task} takes no reset options, got "
                             f"{sorted(options)!r} (the start state is the paper's)")
        if seed is not None:
            seed = check_seed(seed)
        super().reset(seed=seed)
        if seed is not None:
            self._env.set_key(seed, self._run, 0)
        obs = self._env.reset()
        return self._obs(obs), self._info()

    def render(self) -> Optional[NDArray[np.uint8]]:
        """The current state as an RGB frame (``render_mode="rgb_array"``),
        or ``None`` without a render mode."""
        if self.render_mode is None:
            return None
        obs = self._env.observation()
        if self.task == "pendulum":
            return _pendulum_frame(obs[0])
        return _mountain_car_frame(obs[0])

    def step(self, action: Scalar) -> Tuple[_Array, float, bool, bool, Dict[str, Any]]:
        """Applies ``action`` (unclipped); returns (obs, reward, terminated,
        truncated, info)."""
        obs, reward, terminated, truncated = self._env.step(action)
        return self._obs(obs), float(reward), bool(terminated), bool(truncated), self._info()

    def set_contact(self, contact: Contact) -> None:
        """The robot only: ``"ground"`` or ``"suspended"`` from the next step on."""
        self._env.set_contact(contact)


def _canvas(width: int, height: int) -> Tuple[NDArray[np.uint8], NDArray[np.float64],
                                              NDArray[np.float64]]:
    """A white frame and its pixel centres' coordinates."""
    frame = np.full((height, width, 3), 255, dtype=np.uint8)
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64) + 0.5
    return frame, xs, ys


def _segment(xs: NDArray[np.float64], ys: NDArray[np.float64], x0: float, y0: float, x1: float,
             y1: float, width: float) -> NDArray[np.bool_]:
    """The pixels within ``width / 2`` of the segment (x0, y0)–(x1, y1)."""
    dx, dy = x1 - x0, y1 - y0
    length2 = dx * dx + dy * dy
    t = np.clip(((xs - x0) * dx + (ys - y0) * dy) / length2, 0.0, 1.0) if length2 else 0.0
    return (xs - (x0 + t * dx)) ** 2 + (ys - (y0 + t * dy)) ** 2 <= (width / 2) ** 2


def _pendulum_frame(theta: float) -> NDArray[np.uint8]:
    """Gymnasium's 500×500 pendulum picture: θ = 0 upright, the rod's tip
    at (sin θ, cos θ) from the pivot (x right, y up), as the task's angle."""
    frame, xs, ys = _canvas(500, 500)
    cx = cy = 250.0
    tip_x, tip_y = cx + 200.0 * math.sin(theta), cy - 200.0 * math.cos(theta)
    frame[_segment(xs, ys, cx, cy, tip_x, tip_y, 40.0)] = (204, 77, 77)
    frame[(xs - cx) ** 2 + (ys - cy) ** 2 <= 6.0**2] = (0, 0, 0)
    return frame


def _mountain_car_frame(position: float) -> NDArray[np.uint8]:
    """Gymnasium's 600×400 mountain car picture: the hill y = sin(3p), the
    goal flag at p = 0.6 (this task's goal), the car at ``position``, tilted
    with the slope."""
    lo, hi = -1.2, 0.6
    width, height = 600, 400
    scale = width / (hi - lo)
    frame, xs, ys = _canvas(width, height)

    def screen_y(p: Any) -> Any:
        return height - (np.sin(3 * p) * 0.45 + 0.55) * scale

    p = lo + xs[0] / scale
    hill = ys >= screen_y(p)[None, :]
    frame[hill] = (220, 220, 220)
    fx = (0.6 - lo) * scale - 1
    frame[_segment(xs, ys, fx, screen_y(0.6), fx, screen_y(0.6) - 50, 3)] = (0, 0, 0)
    car_x, car_y = (position - lo) * scale, screen_y(position)
    slope = math.atan(3 * 0.45 * math.cos(3 * position))
    ux, uy = math.cos(slope), -math.sin(slope)
    body = _segment(xs, ys, car_x - 20 * ux, car_y - 20 * uy - 12, car_x + 20 * ux,
                    car_y + 20 * uy - 12, 20.0)
    frame[body] = (0, 0, 0)
    return frame


def make_env(env_id: str, **kwargs: Any) -> AcrlEnv:
    """The environment registered as ``env_id`` (without Gymnasium's wrappers)."""
    if env_id not in IDS:
        raise ValueError(f"unknown id {env_id!r} (known: {', '.join(IDS)})")
    task, precision = IDS[env_id]
    kwargs.setdefault("precision", precision)
    return AcrlEnv(task, **kwargs)


def register_all() -> None:
    """Registers every id of :data:`IDS` with Gymnasium (done on import)."""
    for env_id, (task, precision) in IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="acrl.envs:AcrlEnv",
            # gym.make_vec: N instances stepped in Rust (acrl.vector).
            vector_entry_point="acrl.vector:AcrlVectorEnv",
            kwargs={"task": task, "precision": precision},
            # The environments cut their own episodes (truncated=True).
            max_episode_steps=None,
        )
