"""Learning environments on stringnet's engine.

``HerdingParallelEnv`` is a PettingZoo ``ParallelEnv``: one side learns (``learner="attackers"``
or ``"defenders"``), the other runs stringnet's own strategy (the four-phase defence, or the
scenario's attacker model). ``HerdingVectorEnv`` steps K independent worlds inside Rust (rayon) and
returns stacked arrays.

Actions: one acceleration command [m/s²; world] per learning agent, ``Box(-ū, ū, (3,))``; its norm
is clipped to the side's bound ū (``Ω_ū``). One control step = ``steps_per_action`` simulation
steps (``time.dt_s`` each).

Observations (float32, per agent, SI units, world frame): own position, own velocity, centre of P
minus own position, centre of S minus own position (12); the ``max_neighbours`` nearest agents of
the own side, then of the other side, within ``sensing_radius_m``: relative position, relative
velocity, 1 (7 each, zero-padded); the ``max_faces`` nearest attached net faces: closest point
minus own position, 1 (4 each, zero-padded).

Rewards: attackers (each its own): progress toward P over the step divided by 100 m, +1 when the
episode ends ``breached``, -1 when it ends ``herded``. Defenders (one team reward): minus the
attackers' mean progress / 100 m, +1 at ``herded``, -1 at ``breached``.

Episodes terminate at the mission's outcome and are truncated at ``time.t_max_s`` (``timeout``).
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import Scenario, _native, _seed, _source

__all__ = ["HerdingParallelEnv", "HerdingVectorEnv"]


class _Batch:
    """The native batch with numpy views of its byte buffers."""

    def __init__(
        self,
        scenario: Scenario,
        num_worlds: int,
        learner: str,
        steps_per_action: int,
        sensing_radius_m: float,
        max_neighbours: int,
        max_faces: int,
        auto_reset: bool,
        seed: Optional[int],
    ) -> None:
        if learner not in ("attackers", "defenders"):
            raise ValueError(f'learner = {learner!r}: must be "attackers" or "defenders"')
        for name, v in (("num_worlds", num_worlds), ("steps_per_action", steps_per_action),
                        ("max_neighbours", max_neighbours), ("max_faces", max_faces)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"{name} = {v!r}: must be a non-negative integer")
        kind, value = _source(scenario)
        self.native = _native.Batch(
            kind, value, _seed(seed), int(num_worlds), learner, int(steps_per_action),
            float(sensing_radius_m), int(max_neighbours), int(max_faces), bool(auto_reset),
        )
        self.k = self.native.num_worlds
        self.n = self.native.n_learners
        self.dim = self.native.obs_dim
        self.max_accel_mps2 = self.native.max_accel_mps2

    def observe(self) -> np.ndarray:
        return np.frombuffer(self.native.observe(), dtype="<f4").reshape(self.k, self.n, self.dim).copy()

    def step(self, actions: np.ndarray) -> Tuple[np.ndarray, List[bool], List[bool], List[Optional[str]]]:
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.k, self.n, 3):
            raise ValueError(f"actions: shape {a.shape}, expected {(self.k, self.n, 3)}")
        if not np.all(np.isfinite(a)):
            raise ValueError("actions: every command must be finite")
        rewards, terminated, truncated, outcomes = self.native.step(np.ascontiguousarray(a, dtype="<f8").tobytes())
        return np.frombuffer(rewards, dtype="<f8").reshape(self.k, self.n).copy(), terminated, truncated, outcomes


class HerdingParallelEnv(ParallelEnv):
    """A PettingZoo ``ParallelEnv`` of one herding mission; see the module docs for observations,
    actions and rewards. Agents are named ``attacker_<id>`` or ``defender_<id>``."""

    metadata = {"name": "stringnet_herding_v0", "render_modes": []}

    def __init__(
        self,
        scenario: Scenario = "default",
        learner: str = "attackers",
        steps_per_action: int = 10,
        sensing_radius_m: float = 400.0,
        max_neighbours: int = 8,
        max_faces: int = 4,
        seed: Optional[int] = None,
    ) -> None:
        self._batch = _Batch(scenario, 1, learner, steps_per_action, sensing_radius_m, max_neighbours,
                             max_faces, False, seed)
        role = "attacker" if learner == "attackers" else "defender"
        self.learner = learner
        self.possible_agents: List[str] = [f"{role}_{i}" for i in range(self._batch.n)]
        self.agents: List[str] = []
        u = np.float32(self._batch.max_accel_mps2)
        self._observation_spaces = {
            a: spaces.Box(-np.inf, np.inf, shape=(self._batch.dim,), dtype=np.float32) for a in self.possible_agents
        }
        self._action_spaces = {a: spaces.Box(-u, u, shape=(3,), dtype=np.float32) for a in self.possible_agents}
        self._seed = 0 if seed is None else _seed(seed)

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self._action_spaces[agent]

    def _observations(self) -> Dict[str, np.ndarray]:
        obs = self._batch.observe()[0]
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def reset(self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        if seed is not None:
            self._seed = _seed(seed)
        for space in (*self._observation_spaces.values(), *self._action_spaces.values()):
            space.seed(self._seed)
        self._batch.native.reset(self._seed)
        self.agents = list(self.possible_agents)
        return self._observations(), {a: {} for a in self.agents}

    def step(self, actions: Dict[str, Any]):
        if not self.agents:
            raise ValueError("step() after the episode ended: call reset()")
        a = np.zeros((1, self._batch.n, 3))
        for i, name in enumerate(self.possible_agents):
            if name in actions and actions[name] is not None:
                a[0, i] = np.asarray(actions[name], dtype=np.float64).reshape(3)
        rewards, terminated, truncated, outcomes = self._batch.step(a)
        obs = self._observations()
        info = {} if outcomes[0] is None else {"outcome": outcomes[0]}
        agents = self.agents
        result = (
            {n: obs[n] for n in agents},
            {n: float(rewards[0, i]) for i, n in enumerate(self.possible_agents) if n in agents},
            {n: bool(terminated[0]) for n in agents},
            {n: bool(truncated[0]) for n in agents},
            {n: dict(info) for n in agents},
        )
        if terminated[0] or truncated[0]:
            self.agents = []
        return result

    def render(self) -> None:
        """No rendering: use ``stringnet replay`` on a run's files."""
        return None

    def close(self) -> None:
        return None

    def state(self) -> np.ndarray:
        """Every learning agent's observation, stacked ``[agents, obs_dim]``."""
        return self._batch.observe()[0]


class HerdingVectorEnv:
    """K independent herding worlds stepped inside Rust with rayon. ``reset(seed)`` seeds world k
    with ``seed + k``; a world whose episode ends is reset within the same ``step`` (its next seed
    is ``seed + k + K·episode``) and ``infos["outcome"][k]`` names how it ended."""

    def __init__(
        self,
        scenario: Scenario = "default",
        num_envs: int = 64,
        learner: str = "attackers",
        steps_per_action: int = 10,
        sensing_radius_m: float = 400.0,
        max_neighbours: int = 8,
        max_faces: int = 4,
    ) -> None:
        self._batch = _Batch(scenario, num_envs, learner, steps_per_action, sensing_radius_m, max_neighbours,
                             max_faces, True, None)
        self.num_envs = self._batch.k
        self.num_agents = self._batch.n
        """Learning agents per world."""
        self.num_other_agents = self._batch.native.n_others
        """Agents of the other side per world."""
        self.steps_per_action = int(steps_per_action)
        self.obs_dim = self._batch.dim
        self.max_accel_mps2 = self._batch.max_accel_mps2

    def reset(self, seed: int = 0) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Observations ``[K, agents, obs_dim]`` float32 and an info dict."""
        self._batch.native.reset(_seed(seed))
        return self._batch.observe(), {}

    def step(self, actions: np.ndarray):
        """``actions`` ``[K, agents, 3]``; returns observations, rewards ``[K, agents]``,
        terminated ``[K]``, truncated ``[K]`` and ``{"outcome": [K]}``."""
        rewards, terminated, truncated, outcomes = self._batch.step(actions)
        return (
            self._batch.observe(),
            rewards,
            np.asarray(terminated, dtype=bool),
            np.asarray(truncated, dtype=bool),
            {"outcome": outcomes},
        )

    def times_s(self) -> np.ndarray:
        """Simulated time [s] of every world's current episode."""
        return np.asarray(self._batch.native.times_s())
