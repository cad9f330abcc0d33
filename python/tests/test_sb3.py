"""Stable-Baselines3: its env checker on ReachEnv, ReachSb3VecEnv's VecEnv contract, and SAC
with HerReplayBuffer running on it."""
from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.env_checker import check_env

from reach_env import ReachEnv, ReachVectorEnv
from reach_env.sb3 import ReachSb3VecEnv, sac_her


@pytest.mark.parametrize("kwargs", [{}, {"pixels": True, "pixel_size": (48, 48)}, {"max_tries": 3}, {"action_space": "A1"}])
def test_sb3_check_env_passes(address: str, kwargs: dict) -> None:
    env = ReachEnv(address, **kwargs)
    try:
        check_env(env, warn=True)  # warnings are errors (pyproject's filterwarnings)
    finally:
        env.close()


def _rollout(venv: ReachSb3VecEnv, seed: int, steps: int) -> list:
    venv.seed(seed)
    record = [venv.reset()]
    rng = np.random.default_rng(0)
    for _ in range(steps):
        actions = rng.uniform(-1, 1, (venv.num_envs,) + venv.action_space.shape).astype(np.float32)
        record.append(venv.step(actions))
    return record


def test_seed_then_reset_is_reproducible(address: str) -> None:
    venv = ReachSb3VecEnv(num_envs=3, server=address, action_space="A3", max_tries=2, threshold=0.3)
    try:
        a, b, c = _rollout(venv, 9, 6), _rollout(venv, 9, 6), _rollout(venv, 10, 6)
        for x, y in zip(a[1:], b[1:]):
            for key in x[0]:
                np.testing.assert_array_equal(x[0][key], y[0][key])
            np.testing.assert_array_equal(x[1], y[1])
            np.testing.assert_array_equal(x[2], y[2])
            assert [i.get("is_success") for i in x[3]] == [i.get("is_success") for i in y[3]]
        for key in a[0]:
            np.testing.assert_array_equal(a[0][key], b[0][key])
        assert not np.array_equal(a[0]["desired_goal"], c[0]["desired_goal"])
        # Session i got seed s + i, as a ReachEnv reset with it.
        single = ReachEnv(address, action_space="A3")
        try:
            np.testing.assert_array_equal(single.reset(seed=10)[0]["desired_goal"], c[0]["desired_goal"][0])
        finally:
            single.close()
    finally:
        venv.close()


def test_step_infos_have_terminal_observations(address: str) -> None:
    venv = ReachSb3VecEnv(ReachVectorEnv(4, address, action_space="A1", max_tries=2, threshold=1e-3))
    try:
        assert venv.num_envs == 4 and venv.action_space.shape == (3,)
        venv.seed(0)
        venv.reset()
        obs, rewards, dones, infos = venv.step(np.zeros((4, 3), dtype=np.float32))
        assert rewards.dtype == np.float32 and not dones.any()
        assert all("terminal_observation" not in i for i in infos)
        obs, rewards, dones, infos = venv.step(np.zeros((4, 3), dtype=np.float32))
        assert dones.all()
        for i, info in enumerate(infos):
            terminal = info["terminal_observation"]
            assert venv.observation_space.contains(terminal)
            assert not np.array_equal(terminal["desired_goal"], obs["desired_goal"][i])  # obs: the next episode
            assert info["TimeLimit.truncated"] is True and info["is_success"] is False
        assert venv.get_attr("threshold") == [1e-3] * 4
        assert venv.get_attr("threshold", indices=[1]) == [1e-3]
        rewards = venv.env_method("compute_reward", np.zeros((2, 3)), np.zeros((2, 3)), None, indices=[0])
        np.testing.assert_array_equal(rewards[0], [1.0, 1.0])
        assert venv.env_is_wrapped(object) == [False] * 4
        with pytest.raises(ValueError, match="not both"):
            ReachSb3VecEnv(venv.env, num_envs=2)
    finally:
        venv.close()


def test_sac_with_her_learns_200_steps(address: str) -> None:
    venv = ReachSb3VecEnv(num_envs=4, server=address, action_space="A3", threshold=0.1)
    try:
        model = sac_her(venv, 0, learning_starts=100, batch_size=64, policy_kwargs={"net_arch": [32, 32]})
        assert isinstance(model.replay_buffer, HerReplayBuffer)
        model.learn(200)
        assert model.num_timesteps >= 200
        assert model.replay_buffer.size() * venv.num_envs >= 200
        action, _ = model.predict(venv.reset(), deterministic=True)
        assert action.shape == (4, 6) and np.all(np.abs(action) <= 1)
    finally:
        venv.close()
