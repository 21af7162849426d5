"""Type stubs of the native module (PyO3). Use the ``stringnet`` package's wrappers instead."""

from typing import Any, Dict, List, Optional, Tuple

class ScenarioError(ValueError):
    field: Optional[str]

def bundled_scenarios() -> List[str]: ...
def run(kind: str, value: str, seed: Optional[int] = None) -> Dict[str, Any]: ...
def formation(shape: str, defenders: int, radius_m: float = 1.0, max_edge_m: Optional[float] = None) -> Dict[str, Any]: ...
def min_defenders(
    rho_ac_m: float,
    max_edge_m: float,
    tracking_error_m: float = 10.0,
    start: str = "fit",
    radius_rule: str = "conservative",
) -> Dict[str, Any]: ...

def dominance(
    kind: str,
    value: str,
    directions: int = 64,
    delta: float = 8.0,
    tolerance_m: float = 0.1,
    paper: bool = False,
) -> Dict[str, Any]: ...

class Batch:
    num_worlds: int
    n_learners: int
    n_others: int
    obs_dim: int
    max_accel_mps2: float
    def __init__(
        self,
        kind: str,
        value: str,
        seed: Optional[int],
        num_worlds: int,
        learner: str,
        steps_per_action: int,
        sensing_radius_m: float,
        max_neighbours: int,
        max_faces: int,
        auto_reset: bool,
    ) -> None: ...
    def reset(self, seed: int) -> None: ...
    def step(self, actions: bytes) -> Tuple[bytes, List[bool], List[bool], List[Optional[str]]]: ...
    def observe(self) -> bytes: ...
    def times_s(self) -> List[float]: ...
