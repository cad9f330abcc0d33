"""ReachVectorEnv: lane i equals a ReachEnv reset with seed + i, step for step, through the
automatic resets (folded into the step's call for one-step episodes), with frames too; and
the infos Gymnasium 0.29's vector API expects."""
from __future__ import annotations

import numpy as np
import pytest

from reach_env import ReachEnv, ReachVectorEnv, ThresholdSchedule

N = 3


def _lockstep(address: str, steps: int, seed: int, **kwargs) -> None:
    """Steps ReachVectorEnv(N) and N ReachEnv with the same actions; everything must match."""
    vec = ReachVectorEnv(N, address, **kwargs)
    singles = [ReachEnv(address, **kwargs) for _ in range(N)]
    try:
        obs, infos = vec.reset(seed=seed)
        assert infos == {}
        assert vec.observation_space.contains(obs)
        single_obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
        for i in range(N):
            for key in obs:
                np.testing.assert_array_equal(obs[key][i], single_obs[i][key])
        rng = np.random.default_rng(seed)
        episodes_done = 0
        for _ in range(steps):
            actions = rng.uniform(-1, 1, (N,) + vec.single_action_space.shape).astype(np.float32)
            obs, rewards, terminated, truncated, infos = vec.step(actions)
            assert rewards.shape == terminated.shape == truncated.shape == (N,)
            done = terminated | truncated
            if done.any():
                assert infos["_final_observation"].dtype == bool
                np.testing.assert_array_equal(infos["_final_observation"], done)
                np.testing.assert_array_equal(infos["_final_info"], done)
            else:
                assert "final_observation" not in infos
            for i, env in enumerate(singles):
                s_obs, s_reward, s_term, s_trunc, s_info = env.step(actions[i])
                assert rewards[i] == s_reward
                assert (terminated[i], truncated[i]) == (s_term, s_trunc)
                assert infos["is_success"][i] == s_info["is_success"]
                assert infos["distance"][i] == s_info["distance"]
                if s_term or s_trunc:
                    episodes_done += 1
                    final = infos["final_observation"][i]
                    assert final.keys() == s_obs.keys()
                    for key in s_obs:
                        np.testing.assert_array_equal(final[key], s_obs[key])
                    assert infos["final_info"][i]["is_success"] == s_info["is_success"]
                    s_obs, _ = env.reset()
                else:
                    assert not done.any() or infos["final_observation"][i] is None
                for key in s_obs:
                    np.testing.assert_array_equal(obs[key][i], s_obs[key])
        assert episodes_done >= 2 * N
    finally:
        vec.close()
        for e in singles:
            e.close()


def test_one_step_episodes_fold_resets_and_match_single_envs(address: str) -> None:
    _lockstep(address, steps=6, seed=20, action_space="A3", max_tries=1, threshold=0.2)


def test_multi_step_episodes_match_single_envs(address: str) -> None:
    # Threshold 0.3 m: some episodes end early on success, others run to max_tries.
    _lockstep(address, steps=12, seed=40, action_space="A2", max_tries=3, threshold=0.3, reward_type="dense")


def test_pixels_match_single_envs(address: str) -> None:
    _lockstep(address, steps=4, seed=60, action_space="A1", max_tries=2, pixels=True, pixel_size=(32, 24))


def test_final_observation_infos_follow_gymnasium_029(address: str) -> None:
    vec = ReachVectorEnv(4, address, action_space="A1", max_tries=2, threshold=1e-3)
    try:
        vec.reset(seed=0)
        _, _, terminated, truncated, infos = vec.step(np.zeros((4, 3), dtype=np.float32))
        assert not (terminated | truncated).any() and "final_observation" not in infos
        for key in ("distance", "is_success", "threshold", "arm_table_contact"):
            assert infos[key].shape == (4,) and infos["_" + key].all()
        obs, _, terminated, truncated, infos = vec.step(np.zeros((4, 3), dtype=np.float32))
        assert truncated.all() and not terminated.any()
        assert infos["final_observation"].dtype == object and infos["final_observation"].shape == (4,)
        for i in range(4):
            final = infos["final_observation"][i]
            assert vec.single_observation_space.contains(final)
            # The returned observation is the next episode's first: a new target.
            assert not np.array_equal(final["desired_goal"], obs["desired_goal"][i])
            assert infos["final_info"][i]["is_success"] is False
    finally:
        vec.close()


def test_seeds_per_lane_and_reproducible(address: str) -> None:
    vec = ReachVectorEnv(N, address)
    try:
        a, _ = vec.reset(seed=[5, 6, 7])
        b, _ = vec.reset(seed=5)
        np.testing.assert_array_equal(a["desired_goal"], b["desired_goal"])
        assert len({g.tobytes() for g in a["desired_goal"]}) == N
        with pytest.raises(ValueError, match="one seed per env"):
            vec.reset(seed=[1, 2])
        with pytest.raises(ValueError, match="seed must be >= 0"):
            vec.reset(seed=-1)
    finally:
        vec.close()


def test_vector_compute_reward_and_curriculum(address: str) -> None:
    curriculum = ThresholdSchedule(start=1.0, floor=0.5, streak=4, large_step=0.5)
    vec = ReachVectorEnv(4, address, action_space="A1", curriculum=curriculum)
    try:
        vec.reset(seed=0)
        _, rewards, terminated, _, infos = vec.step(np.zeros((4, 3), dtype=np.float32))
        # All four succeed at 1 m: a streak of 4 lowers the shared threshold for the next step.
        assert rewards.tolist() == [1.0] * 4 and terminated.all()
        assert infos["threshold"].tolist() == [1.0] * 4
        assert vec.threshold == 0.5
        achieved = np.zeros((5, 3))
        desired = np.array([[0.1 * k, 0, 0] for k in range(5)])
        np.testing.assert_array_equal(vec.compute_reward(achieved, desired, None), [1, 1, 1, 1, 1])
    finally:
        vec.close()


def test_vector_env_refuses_bad_actions_and_early_steps(address: str) -> None:
    vec = ReachVectorEnv(2, address, action_space="A1")
    try:
        with pytest.raises(RuntimeError, match="reset"):
            vec.step(np.zeros((2, 3)))
        vec.reset(seed=0)
        with pytest.raises(ValueError, match=r"shape \(2, 3\)"):
            vec.step(np.zeros(3))
        with pytest.raises(ValueError, match="non-finite"):
            vec.step(np.array([[0, 0, 0], [0, np.inf, 0]]))
        with pytest.raises(ValueError, match="no options"):
            vec.reset(options={"target": (0.1, 0.1)})
        vec.step(np.zeros((2, 3)))
    finally:
        vec.close()
    with pytest.raises(RuntimeError, match="closed"):
        vec.step(np.zeros((2, 3)))
