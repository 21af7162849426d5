"""Episodes of the herding environment as Ray tasks on a local cluster, checked against the same
episodes run in one process.

    pip install ./bindings/python ray
    python examples/ray_sweep.py --episodes 4

Each episode is a pure function of (scenario, seed): the attackers fly a fixed seeded random
policy in ``HerdingParallelEnv``; the episode's outcome, return and final time are its result.
``ray.init(num_cpus=2)`` starts a local cluster only (no network beyond this machine).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Dict, List

import numpy as np


def episode(scenario: str, seed: int, steps_per_action: int = 100, max_control_steps: int = 600) -> Dict:
    """One seeded episode; the attackers command random accelerations toward P."""
    from stringnet.env import HerdingParallelEnv

    env = HerdingParallelEnv(scenario, learner="attackers", steps_per_action=steps_per_action)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    total = 0.0
    outcome = None
    for _ in range(max_control_steps):
        if not env.agents:
            break
        actions = {}
        for a in env.agents:
            to_p = obs[a][6:9].astype(np.float64)
            actions[a] = 7.2 * to_p / (np.linalg.norm(to_p) + 1e-9) + rng.normal(0.0, 2.0, 3)
        obs, rewards, _, _, infos = env.step(actions)
        total += float(sum(rewards.values()))
        outcome = next(iter(infos.values())).get("outcome", outcome) if infos else outcome
    return {"seed": seed, "outcome": outcome, "return": total}


def sweep_in_process(scenario: str, seeds: List[int], steps_per_action: int) -> List[Dict]:
    """The episodes one after another in this process."""
    return [episode(scenario, s, steps_per_action) for s in seeds]


def sweep_on_ray(scenario: str, seeds: List[int], steps_per_action: int) -> List[Dict]:
    """The episodes as Ray tasks on a local two-CPU cluster, results in seed order."""
    import ray

    ray.init(num_cpus=2, include_dashboard=False, ignore_reinit_error=True, log_to_driver=False)
    try:
        task = ray.remote(episode)
        return ray.get([task.remote(scenario, s, steps_per_action) for s in seeds])
    finally:
        ray.shutdown()


def main(argv: List[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="default")
    p.add_argument("--episodes", type=int, default=4)
    p.add_argument("--steps-per-action", type=int, default=100)
    args = p.parse_args(argv)
    seeds = list(range(args.episodes))
    on_ray = sweep_on_ray(args.scenario, seeds, args.steps_per_action)
    local = sweep_in_process(args.scenario, seeds, args.steps_per_action)
    print(json.dumps(on_ray, indent=1))
    if on_ray != local:
        print("error: Ray results differ from the in-process results", file=sys.stderr)
        return 1
    print(f"{len(seeds)} episodes on Ray equal the same episodes in one process")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
