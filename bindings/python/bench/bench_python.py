"""Benchmarks of the Python bindings (figures for the issue's closing note):

1. ``stringnet.run("default")`` against the CLI's ``stringnet run default`` (best of N each);
2. the vector environment's agent-steps per second with 64 worlds (every simulated agent of both
   sides per simulation step; observations of the learning side built every control step).

    python bindings/python/bench/bench_python.py [--cli target/release/stringnet] [--repeats 3]
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time

import numpy as np

import stringnet
from stringnet.env import HerdingVectorEnv


def best_of(repeats: int, f) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--cli", default="target/release/stringnet")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--worlds", type=int, default=64)
    p.add_argument("--control-steps", type=int, default=100)
    p.add_argument("--steps-per-action", type=int, default=10)
    args = p.parse_args()

    py_s = best_of(args.repeats, lambda: stringnet.run("default"))
    with tempfile.TemporaryDirectory() as out:
        cli_s = best_of(args.repeats, lambda: subprocess.run([args.cli, "run", "default", "--out", out], check=True,
                                                              capture_output=True))
    print(f"run(default): python {py_s:.3f} s, CLI {cli_s:.3f} s, ratio {py_s / cli_s:.2f}")

    for learner in ("attackers", "defenders"):
        venv = HerdingVectorEnv("default", num_envs=args.worlds, learner=learner,
                                steps_per_action=args.steps_per_action)
        venv.reset(seed=0)
        rng = np.random.default_rng(0)
        actions = rng.uniform(-5.0, 5.0, (args.control_steps, venv.num_envs, venv.num_agents, 3))
        t0 = time.perf_counter()
        for a in actions:
            obs, *_ = venv.step(a)
        dt = time.perf_counter() - t0
        agents = venv.num_agents + venv.num_other_agents
        agent_steps = args.control_steps * args.steps_per_action * venv.num_envs * agents
        print(f"vector env ({learner} learn, {venv.num_envs} worlds, {agents} agents, obs {obs.shape}): "
              f"{agent_steps / dt:.3g} agent-steps/s ({args.control_steps * venv.num_envs / dt:.3g} control steps/s)")


if __name__ == "__main__":
    main()
