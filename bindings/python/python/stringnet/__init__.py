"""stringnet from Python: 3D-StringNet herding runs as numpy arrays, the planning analyses, and
PettingZoo environments (``stringnet.env``) for learning attackers and defenders.

    >>> import stringnet
    >>> r = stringnet.run("default")
    >>> r.summary["outcome"], r.positions.shape   # doctest: +SKIP
    ('herded', (1808, 26, 3))

Every array is float64 in SI units and the world frame; agents are the defenders, then the attackers.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _native

ScenarioError = _native.ScenarioError
"""Bad scenario input (a field out of range, an unknown field, an unreadable file); ``.field`` is
the full dotted field (``attackers.max_accel_mps2``) when one is known. A subclass of ValueError."""

Scenario = Union[str, "os.PathLike[str]", Mapping[str, Any]]

__all__ = [
    "RunResult",
    "Scenario",
    "ScenarioError",
    "bundled_scenarios",
    "dominance",
    "formation",
    "min_defenders",
    "run",
]


def bundled_scenarios() -> List[str]:
    """The names of the bundled scenarios (``default`` first)."""
    return list(_native.bundled_scenarios())


def _source(scenario: Scenario) -> Tuple[str, str]:
    """The native layer's (kind, value) for a bundled name, a path or a dict."""
    if isinstance(scenario, Mapping):
        try:
            return "json", json.dumps(scenario, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise ValueError(f"scenario dict must hold plain TOML data (tables, numbers, strings, lists): {e}") from None
    if isinstance(scenario, (str, os.PathLike)):
        return "name", os.fspath(scenario)
    raise ValueError(f"scenario must be a bundled name, a path or a dict, not {type(scenario).__name__}")


def _seed(seed: Optional[int]) -> Optional[int]:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed = {seed!r}: must be an integer in [0, 2**64)")
    return int(seed)


@dataclass(frozen=True)
class RunResult:
    """A finished run. Arrays are ``[samples, agents, 3]`` float64 (defenders, then attackers),
    sampled as ``trajectory.csv`` is (every ``time.record_every_s``, plus the last step)."""

    summary: Dict[str, Any]
    """``summary.json`` as a dict."""
    t: np.ndarray
    """Sample times [s], ``[samples]``."""
    roles: List[str]
    """``"defender"`` or ``"attacker"`` per agent."""
    ids: List[int]
    """Each agent's id within its role."""
    positions: np.ndarray
    """Positions [m; world]."""
    velocities: np.ndarray
    """Velocities [m/s; world]."""
    inputs: np.ndarray
    """Commanded accelerations [m/s²; world]."""
    nets: List[Dict[str, Any]]
    """``net.json``: the attached nets over time."""
    events: List[Dict[str, Any]]
    """``events.json``: phase changes, nets attached, contacts, warnings, the end."""


def run(scenario: Scenario = "default", seed: Optional[int] = None) -> RunResult:
    """Simulate ``scenario`` (a bundled name, a TOML path, or a dict with the TOML's structure) to
    its end, as ``stringnet run`` does; ``seed`` overrides the scenario's seed."""
    kind, value = _source(scenario)
    raw = _native.run(kind, value, _seed(seed))
    n_agents = len(raw["roles"])
    t = np.frombuffer(raw["t"], dtype="<f8").copy()

    def arr(key: str) -> np.ndarray:
        return np.frombuffer(raw[key], dtype="<f8").reshape(len(t), n_agents, 3).copy()

    return RunResult(
        summary=json.loads(raw["summary_json"]),
        t=t,
        roles=list(raw["roles"]),
        ids=list(raw["ids"]),
        positions=arr("positions"),
        velocities=arr("velocities"),
        inputs=arr("inputs"),
        nets=json.loads(raw["net_json"]),
        events=json.loads(raw["events_json"]),
    )


def formation(shape: str, defenders: int, radius_m: float = 1.0, max_edge_m: Optional[float] = None) -> Dict[str, Any]:
    """``stringnet formation``: the ``shape`` (sphere, hemisphere, plane) of ``defenders`` slots at
    radius ``radius_m`` in the body frame; ``positions`` is a ``[N, 3]`` array, ``edges`` ``[E, 2]``
    and ``faces`` ``[F, 3]`` int arrays. With ``max_edge_m`` the plane uses the Lemma 1 bound and
    ``condition1_holds`` is reported."""
    d = dict(_native.formation(shape, _count("defenders", defenders), float(radius_m), _opt_float(max_edge_m)))
    d["positions"] = np.asarray(d["positions"], dtype=np.float64).reshape(-1, 3)
    d["edges"] = np.asarray(d["edges"], dtype=np.int64).reshape(-1, 2)
    d["faces"] = np.asarray(d["faces"], dtype=np.int64).reshape(-1, 3)
    return d


def min_defenders(
    rho_ac_m: float,
    max_edge_m: float,
    tracking_error_m: float = 10.0,
    start: str = "fit",
    radius_rule: str = "conservative",
) -> Dict[str, Any]:
    """``stringnet min-defenders``: Algorithm 1's minimum number of defenders for a swarm radius
    ``rho_ac_m`` and an edge limit ``max_edge_m`` (``start``: four, fit, table)."""
    return dict(_native.min_defenders(float(rho_ac_m), float(max_edge_m), float(tracking_error_m), start, radius_rule))


def dominance(scenario: Scenario = "default", directions: int = 64, delta: float = 8.0,
              tolerance_m: float = 0.1, paper: bool = False) -> Dict[str, Any]:
    """``stringnet dominance`` (``paper=True``: ``--paper``): per direction of a Fibonacci sphere
    of ``directions`` points, the boundary of the dominance region ``Dom`` (``r_true_m``) and of
    its estimate ``Dom_est`` (``r_est_m``), in metres from the centre of P (paper §V). By default
    the region of the planner ``run`` uses (its keep-out); ``paper=True`` the paper's definition.
    ``directions`` is a ``[K, 3]`` array of unit vectors; the radii are ``[K]`` arrays."""
    kind, value = _source(scenario)
    d = dict(_native.dominance(kind, value, _count("directions", directions), float(delta), float(tolerance_m), bool(paper)))
    d["directions"] = np.asarray(d["directions"], dtype=np.float64).reshape(-1, 3)
    for key in ("theta_rad", "phi_rad", "r_est_m", "r_true_m", "r_true_lower_m"):
        d[key] = np.asarray(d[key], dtype=np.float64)
    d["certified"] = np.asarray(d["certified"], dtype=bool)
    return d


def _count(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < 0:
        raise ValueError(f"{name} = {value!r}: must be a non-negative integer")
    return int(value)


def _opt_float(value: Optional[float]) -> Optional[float]:
    return None if value is None else float(value)
