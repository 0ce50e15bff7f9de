"""The paper's tasks as Gymnasium vector environments, stepped in Rust.

``gymnasium.make_vec("acrl/Pendulum-v0", num_envs=N)`` (every id of
:data:`acrl.envs.IDS`; ``vectorization_mode="vector_entry_point"`` is the
default for them) makes an :class:`AcrlVectorEnv`: N instances of the task
stepped in one call into NumPy arrays, with Python's GIL released while they
step. Instance i is bit for bit the :class:`acrl.envs.AcrlEnv` of the same
arguments inside Gymnasium's ``SyncVectorEnv``, stepped with the same actions:

- autoreset ``NEXT_STEP`` (Gymnasium 1.x's default): the step after an
  instance's episode ends resets that instance instead (its action ignored,
  reward 0, neither flag), returning the start state;
- ``reset(seed=s)`` keys instance i with seed ``s + i``, ``reset(seed=[…])``
  with one seed (or ``None``: keep its key) each; seeds must be in
  ``0..2**32``. ``options={"reset_mask": mask}`` resets only the instances
  ``mask`` (a bool array of shape ``(N,)``) selects, as ``SyncVectorEnv``
  does;
- infos as ``SyncVectorEnv`` batches ``AcrlEnv``'s: ``info["t"]`` (the
  generator's step counters, int64, shape ``(N,)``) and, with
  ``features=True``, ``info["features"]`` (the active tile-coder indices,
  int64, shape ``(N, k)``), each with its ``_t``/``_features`` mask;
- observations float64 (``…-v0``) or float32 (``…-f32-v0``), shape
  ``(N, obs_dim)``; rewards float64, the flags bool, shape ``(N,)``;
- actions: shape ``(N, 1)`` (the batched action space's) or ``(N,)``,
  numbers, finite, unclipped (each environment clips its own).

The arguments are :class:`acrl.envs.AcrlEnv`'s, the same for every instance
(``run`` included: the instances differ by their seeds).
"""

from __future__ import annotations

import numbers
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Tuple, Union, cast

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from . import _acrl
from .envs import AcrlEnv
from .types import Contact, Precision, Task, TimeLimit

if TYPE_CHECKING:
    from typing_extensions import TypeGuard

#: Observations: float32 or float64, the precision's.
_Array = NDArray[np.floating[Any]]

#: The seeds the generator's first key word can hold: ``0..2**32``.
SEED_LIMIT = 2**32


def _is_int(x: object) -> TypeGuard[numbers.Integral]:
    return isinstance(x, numbers.Integral) and not isinstance(x, (bool, np.bool_))


def _seed(s: object, what: str) -> Optional[int]:
    """`s` as a key seed (None stays None), or a ValueError naming `what`."""
    if s is None:
        return None
    if not _is_int(s):
        raise ValueError(f"{what}: expected an integer or None, got {s!r} ({type(s).__name__})")
    value = int(s)
    if not 0 <= value < SEED_LIMIT:
        raise ValueError(f"{what}: must be in 0..2**32 (0 to {SEED_LIMIT - 1}), got {value}")
    return value


class AcrlVectorEnv(VectorEnv[_Array, NDArray[Any], NDArray[Any]]):
    """``num_envs`` instances of one of acrl's tasks as one Gymnasium
    ``VectorEnv`` (see the module's documentation); the other arguments are
    :class:`acrl.envs.AcrlEnv`'s."""

    metadata: Dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, task: Task = "pendulum", precision: Precision = "f64",
                 *, features: bool = False, episode_steps: Optional[int] = None,
                 max_steps: int = 5000, time_limit: TimeLimit = "truncate", cycle_ms: int = 10,
                 contact: Contact = "ground", run: int = 0,
                 render_mode: Optional[str] = None) -> None:
        if not _is_int(num_envs) or num_envs < 1:
            raise ValueError(f"num_envs: must be an integer of at least 1, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode: the vector environment renders nothing, got {render_mode!r}")
        if not _is_int(run):
            raise ValueError(f"run: expected an integer, got {run!r} ({type(run).__name__})")
        # One single environment of the same arguments: its spaces are the
        # instances' (and its constructor checks the arguments first).
        single = AcrlEnv(task, precision, features=features, episode_steps=episode_steps,
                         max_steps=max_steps, time_limit=time_limit, cycle_ms=cycle_ms,
                         contact=contact, run=int(run))
        # AcrlEnv's default pendulum episode.
        if task == "pendulum" and episode_steps is None:
            episode_steps = 1000
        self._core = _acrl.VecEnv(int(num_envs), task, precision, features=bool(features),
                                  episode_steps=episode_steps, max_steps=max_steps,
                                  time_limit=time_limit, cycle_ms=cycle_ms, contact=contact,
                                  run=int(run))
        self.num_envs = int(num_envs)
        self.task = task
        self.precision = precision
        self.features = bool(features)
        self.render_mode = None
        self.metadata = dict(self.metadata)
        self._dtype = single.observation_space.dtype
        self._obs_dim = self._core.obs_dim
        self._n_active = single.n_active
        self._n_features = single.n_features
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    @property
    def n_features(self) -> int:
        """Length of the feature vector x(s)."""
        return self._n_features

    @property
    def n_active(self) -> int:
        """Active features per state (the columns of ``info["features"]``)."""
        return self._n_active

    @property
    def core(self) -> "_acrl.VecEnv":
        """The wrapped :class:`acrl._acrl.VecEnv`."""
        return self._core

    def _obs(self, buf: bytearray) -> _Array:
        return np.frombuffer(buf, dtype=self._dtype).reshape(self.num_envs, self._obs_dim)

    def _info(self, t: bytearray, features: Optional[bytearray],
              mask: Optional[NDArray[np.bool_]] = None) -> Dict[str, Any]:
        """The infos from the core's buffers; with a reset's ``mask``, the
        other instances' entries are zero and unmasked, as Gymnasium's."""
        steps = np.frombuffer(t, dtype=np.int64)
        x = None
        if features is not None:
            x = np.frombuffer(features, dtype=np.int64).reshape(self.num_envs, self._n_active)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=np.bool_)
        else:
            steps = np.where(mask, steps, 0)
            x = None if x is None else np.where(mask[:, None], x, 0)
        info: Dict[str, Any] = {"t": steps, "_t": mask}
        if x is not None:
            info["features"] = x
            info["_features"] = mask.copy()
        return info

    def reset(self, *, seed: Union[int, Sequence[Optional[int]], None] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[_Array, Dict[str, Any]]:
        """Resets every instance (or those ``options["reset_mask"]`` selects);
        returns (observations, infos). ``seed``: ``None`` (keep each key), an
        integer s (instance i keyed with s + i) or a list of N integers or
        ``None``."""
        n = self.num_envs
        seeds: List[Optional[int]]
        if seed is None:
            seeds = [None] * n
        elif _is_int(seed):
            seeds = [_seed(int(seed) + i, f"seed: instance {i}'s seed (seed + {i})") for i in range(n)]
            super().reset(seed=int(seed))
        else:
            try:
                if isinstance(seed, (str, bytes)):
                    raise TypeError
                # Not an integer: a sequence, or refused here.
                seeds = list(cast(Sequence[Optional[int]], seed))
            except TypeError:
                raise ValueError(f"seed: expected None, an integer or a list of {n}, "
                                 f"got {seed!r} ({type(seed).__name__})") from None
            if len(seeds) != n:
                raise ValueError(f"If seeds are passed as a list the length must match "
                                 f"num_envs={n} but got length={len(seeds)}.")
            seeds = [_seed(s, f"seed[{i}]") for i, s in enumerate(seeds)]
        mask = None
        if options is not None and "reset_mask" in options:
            mask = options["reset_mask"]
            # Gymnasium's checks and messages (SyncVectorEnv's).
            if not isinstance(mask, np.ndarray):
                raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
            if mask.shape != (n,):
                raise ValueError(f"`options['reset_mask']` must have shape `({n},)`, got {mask.shape}")
            if mask.dtype != np.bool_:
                raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got {mask.dtype}")
            if not np.any(mask):
                raise ValueError("`options['reset_mask']` must contain a boolean array with at least "
                                 f"one True value, got reset_mask={mask}")
            mask = mask.copy()
        obs, t, features = self._core.reset(seeds, None if mask is None else mask.tolist())
        return self._obs(obs), self._info(t, features, mask)

    def step(self, actions: Any) -> Tuple[_Array, NDArray[np.float64], NDArray[np.bool_],
                                           NDArray[np.bool_], Dict[str, Any]]:
        """Steps every instance (an instance whose episode ended last step is
        reset instead); returns (observations, rewards, terminations,
        truncations, infos)."""
        n = self.num_envs
        a = np.asarray(actions)
        if a.shape not in ((n, 1), (n,)):
            raise ValueError(f"actions: expected shape ({n}, 1), one action for each of the {n} "
                             f"environments (or ({n},)), got shape {a.shape}")
        if a.dtype.kind not in "fiu":
            raise ValueError(f"actions: expected numbers, got an array of dtype {a.dtype}")
        obs, reward, term, trunc, t, features = self._core.step(
            np.ascontiguousarray(a, dtype=np.float64).tobytes())
        return (self._obs(obs), np.frombuffer(reward, dtype=np.float64),
                np.frombuffer(term, dtype=np.bool_), np.frombuffer(trunc, dtype=np.bool_),
                self._info(t, features))

    def set_contact(self, contact: Contact) -> None:
        """The robot only: every instance ``"ground"`` or ``"suspended"`` from
        its next step on."""
        self._core.set_contact(contact)
