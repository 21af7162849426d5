"""The PettingZoo environment and the vector environment."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from stringnet.env import HerdingParallelEnv, HerdingVectorEnv


@pytest.mark.parametrize("learner", ["attackers", "defenders"])
def test_parallel_api(learner):
    env = HerdingParallelEnv("default", learner=learner, steps_per_action=50)
    parallel_api_test(env, num_cycles=40)


def test_observation_layout_and_action_clipping():
    env = HerdingParallelEnv("default", learner="attackers", max_neighbours=8, max_faces=4)
    obs, infos = env.reset(seed=3)
    assert env.agents == [f"attacker_{i}" for i in range(6)]
    o = obs["attacker_0"]
    assert o.shape == (12 + 2 * 7 * 8 + 4 * 4,) and o.dtype == np.float32
    assert np.allclose(o[0:3], [-450.0, 100.0, 150.0])  # own position
    assert np.allclose(o[6:9], [450.0, -100.0, -150.0])  # P centre - own
    assert o[12 + 6] == 1.0 and o[12 + 5 * 7 + 6] == 0.0  # 5 other attackers sensed, slot 6 padded
    assert o[12 + 56 + 6] == 0.0  # defenders are beyond 400 m at t = 0
    # A huge command is clipped to the attackers' bound: speed after one step stays below v̄_a.
    actions = {a: np.array([1e6, 0.0, 0.0]) for a in env.agents}
    obs, rewards, term, trunc, _ = env.step(actions)
    v = obs["attacker_0"][3:6]
    assert 0.0 < v[0] <= 7.2 * 0.1 + 1e-3
    assert rewards["attacker_0"] > 0.0  # moved toward P (P is at +x)


def test_attackers_straight_at_p_are_stopped_and_episode_terminates():
    env = HerdingParallelEnv("default", learner="attackers", steps_per_action=100)
    obs, _ = env.reset(seed=0)
    steps, total = 0, 0.0
    while env.agents:
        actions = {a: obs[a][6:9] / (np.linalg.norm(obs[a][6:9]) + 1e-9) * 7.2 for a in env.agents}
        obs, rewards, term, trunc, infos = env.step(actions)
        total += sum(rewards.values())
        steps += 1
        assert steps < 1000
    assert term["attacker_0"] or trunc["attacker_0"]
    assert infos["attacker_0"]["outcome"] in {"herded", "breached", "timeout", "non_finite"}


def test_defenders_that_do_nothing_let_the_swarm_breach():
    env = HerdingParallelEnv("default", learner="defenders", steps_per_action=200)
    env.reset(seed=0)
    while env.agents:
        _, rewards, term, trunc, infos = env.step({a: np.zeros(3) for a in env.agents})
    assert infos["defender_0"]["outcome"] == "breached"
    assert rewards["defender_0"] < -0.9


def test_seeded_episodes_are_identical():
    def episode(seed):
        env = HerdingParallelEnv("default", learner="attackers", steps_per_action=25)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        trace = []
        for _ in range(30):
            obs, rewards, *_ = env.step({a: rng.uniform(-7, 7, 3) for a in env.agents})
            trace.append(np.concatenate([obs[a] for a in sorted(obs)]))
        return np.stack(trace)

    assert np.array_equal(episode(5), episode(5))


def test_vector_env_stacks_worlds_and_each_world_equals_a_single_env():
    venv = HerdingVectorEnv("default", num_envs=4, learner="attackers", steps_per_action=20)
    obs, _ = venv.reset(seed=7)
    assert obs.shape == (4, 6, venv.obs_dim) and obs.dtype == np.float32
    rng = np.random.default_rng(0)
    actions = [rng.uniform(-7.2, 7.2, (4, 6, 3)) for _ in range(10)]
    for a in actions:
        obs, rewards, terminated, truncated, infos = venv.step(a)
    assert rewards.shape == (4, 6) and terminated.shape == (4,) and truncated.shape == (4,)
    single = HerdingParallelEnv("default", learner="attackers", steps_per_action=20)
    o, _ = single.reset(seed=7 + 2)
    for a in actions:
        o, *_ = single.step({f"attacker_{i}": a[2, i] for i in range(6)})
    assert np.array_equal(np.stack([o[f"attacker_{i}"] for i in range(6)]), obs[2])


def test_vector_env_auto_resets_an_ended_world():
    cfg_env = HerdingVectorEnv("default", num_envs=2, learner="defenders", steps_per_action=500)
    cfg_env.reset(seed=0)
    ended = None
    for _ in range(200):
        _, _, terminated, truncated, infos = cfg_env.step(np.zeros((2, 20, 3)))
        if terminated.any():
            ended = infos["outcome"]
            break
    assert ended is not None and "breached" in ended
    assert np.all(cfg_env.times_s() < 50.0)  # the ended worlds started over


def test_bad_env_arguments_raise_value_error():
    with pytest.raises(ValueError, match="learner"):
        HerdingParallelEnv("default", learner="referee")
    with pytest.raises(ValueError, match="steps_per_action"):
        HerdingParallelEnv("default", steps_per_action=0)
    venv = HerdingVectorEnv("default", num_envs=2)
    venv.reset()
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 6, 3)))
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.full((2, 6, 3), np.nan))


def test_attacker_reward_is_progress_toward_p_per_100_m():
    env = HerdingParallelEnv("default", learner="attackers", steps_per_action=50)
    obs, _ = env.reset(seed=0)
    _, rewards, *_ = env.step({a: np.zeros(3) for a in env.agents})
    assert all(r == 0.0 for r in rewards.values())  # at rest, no command: no progress
    before = {a: np.linalg.norm(obs[a][6:9]) for a in env.agents}
    obs, rewards, *_ = env.step({a: obs[a][6:9] for a in env.agents})
    for a in env.agents:
        progress_m = before[a] - np.linalg.norm(obs[a][6:9])
        assert progress_m > 0.5
        assert abs(rewards[a] - progress_m / 100.0) < 1e-4


def test_defenders_share_one_team_reward():
    env = HerdingParallelEnv("default", learner="defenders", steps_per_action=100)
    env.reset(seed=0)
    for _ in range(5):
        _, rewards, *_ = env.step({a: np.zeros(3) for a in env.agents})
    values = set(rewards.values())
    assert len(values) == 1 and values.pop() < 0.0  # the attackers progress toward P


def test_net_faces_appear_in_the_observation_once_a_net_is_attached():
    env = HerdingParallelEnv("default", learner="attackers", steps_per_action=100, max_faces=4)
    obs, _ = env.reset(seed=0)
    face0 = 12 + 2 * 7 * 8
    seen = False
    for _ in range(120):
        if not env.agents:
            break
        obs, *_ = env.step({a: obs[a][6:9] for a in env.agents})
        o = obs["attacker_0"]
        if o[face0 + 3] == 1.0:
            seen = True
            # The closest point of a face is no farther than the nearest sensed defender (a corner).
            nearest_defender = np.linalg.norm(o[12 + 56 : 12 + 59])
            if o[12 + 56 + 6] == 1.0:
                assert np.linalg.norm(o[face0 : face0 + 3]) <= nearest_defender + 1e-3
            break
    assert seen
