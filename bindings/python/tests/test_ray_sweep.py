"""examples/ray_sweep.py: episodes as Ray tasks equal the same episodes in one process."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "ray_sweep.py"


def load_example():
    spec = importlib.util.spec_from_file_location("ray_sweep", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_ray_results_equal_in_process_results():
    pytest.importorskip("ray", reason="ray could not be installed on this Python (pip install ray failed)")
    sweep = load_example()
    seeds = [0, 1, 2]
    on_ray = sweep.sweep_on_ray("default", seeds, 200)
    local = sweep.sweep_in_process("default", seeds, 200)
    assert on_ray == local
    assert [r["seed"] for r in on_ray] == seeds
    assert all(r["outcome"] is not None for r in on_ray)


def test_example_episode_is_deterministic():
    sweep = load_example()
    assert sweep.episode("default", 3, 200) == sweep.episode("default", 3, 200)
