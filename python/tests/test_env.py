"""ReachEnv against a real reach-server: the env checkers, reproducibility, targets, frames,
action spaces, rewards, the curriculum and multi-step episodes."""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from conftest import reaching_target
from gymnasium.utils.env_checker import check_env

import reach_env
from reach_env import ReachEnv, ThresholdSchedule, goal_reward

ACTION = np.array([0.3, 0.2, -0.2, 0.0, 0.0, 0.0], dtype=np.float32)


@pytest.mark.parametrize("kwargs", [{}, {"pixels": True, "pixel_size": (48, 32)}, {"max_tries": 3}])
def test_gymnasium_check_env_passes(address: str, kwargs: dict) -> None:
    env = gym.make("ReachHollie-v0", server=address, render_mode="rgb_array", **kwargs)
    try:
        check_env(env.unwrapped)  # warnings are errors (pyproject's filterwarnings)
    finally:
        env.close()


def test_gym_make_builds_the_registered_env(address: str) -> None:
    env = gym.make("ReachHollie-v0", server=address, action_space="A2")
    try:
        assert isinstance(env.unwrapped, ReachEnv)
        assert env.action_space.shape == (4,)
    finally:
        env.close()


def _episodes(env: ReachEnv, seed: int, episodes: int, steps_per_episode: int) -> list:
    """(obs, reward, terminated, truncated, info) of every step of ``episodes`` episodes with
    fixed actions: reset(seed) once, then plain resets."""
    rng = np.random.default_rng(1234)
    actions = rng.uniform(-1, 1, (episodes * steps_per_episode, env.action_space.shape[0])).astype(np.float32)
    record, k = [], 0
    obs, info = env.reset(seed=seed)
    record.append((obs, info))
    for _ in range(episodes):
        while True:
            step = env.step(actions[k])
            k += 1
            record.append(step)
            if step[2] or step[3]:
                break
        obs, info = env.reset()
        record.append((obs, info))
    return record


def _assert_same(a: object, b: object) -> None:
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys()
        for key in a:
            _assert_same(a[key], b[key])
    elif isinstance(a, (tuple, list)):
        assert isinstance(b, (tuple, list)) and len(a) == len(b)
        for x, y in zip(a, b):
            _assert_same(x, y)
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape
        assert a.tobytes() == b.tobytes()  # bit for bit
    else:
        assert a == b and type(a) is type(b)


@pytest.mark.parametrize("max_tries", [1, 3])
def test_same_seed_same_trajectories_other_seed_differs(address: str, max_tries: int) -> None:
    runs = []
    for seed in (11, 11, 12):
        env = ReachEnv(address, action_space="A3", max_tries=max_tries, threshold=0.05)
        try:
            runs.append(_episodes(env, seed, episodes=4, steps_per_episode=max_tries))
        finally:
            env.close()
    _assert_same(runs[0], runs[1])
    goals = [[r[0]["desired_goal"] for r in run if len(r) == 2] for run in runs]
    assert all(not np.array_equal(a, b) for a, b in zip(goals[0], goals[2]))
    # A seeded env's later (unseeded) resets do not repeat the first target.
    assert len({g.tobytes() for g in goals[0]}) == len(goals[0])


def test_reset_target_option_places_the_target(address: str, server: reach_env.LocalServer) -> None:
    env = ReachEnv(address)
    try:
        z = env.spec_proto.table.target_z
        for x, y in [(0.3, 0.1), (-0.4, -0.5), (0.6, 0.55)]:
            obs, _ = env.reset(options={"target": (x, y)})
            np.testing.assert_allclose(obs["desired_goal"], [x, y, z], atol=1e-9)
        with pytest.raises(reach_env.ReachInvalidArgument, match="off the table"):
            env.reset(options={"target": (5.0, 5.0)})
        with pytest.raises(ValueError, match="unknown reset options"):
            env.reset(options={"goal": (0.1, 0.1)})
        with pytest.raises(ValueError, match="finite"):
            env.reset(options={"target": (np.nan, 0.1)})
        obs, _ = env.reset(options={"target": (0.2, -0.2)})  # the session survived the refusals
        np.testing.assert_allclose(obs["desired_goal"][:2], [0.2, -0.2], atol=1e-9)
    finally:
        env.close()


def test_render_returns_rgb_frames_of_the_asked_size(address: str) -> None:
    env = ReachEnv(address, render_mode="rgb_array")
    try:
        env.reset(seed=0)
        frame = env.render()
        cam = env.spec_proto.camera
        assert frame.shape == (cam.height, cam.width, 3) and frame.dtype == np.uint8
        assert frame.std() > 0  # a picture, not a blank
    finally:
        env.close()
    env = ReachEnv(address, render_mode="rgb_array", render_size=(64, 40))
    try:
        env.reset(seed=0)
        frame = env.render()
        assert frame.shape == (40, 64, 3) and frame.dtype == np.uint8
    finally:
        env.close()


def test_render_without_render_mode_warns(address: str) -> None:
    env = ReachEnv(address)
    try:
        env.reset(seed=0)
        with pytest.warns(UserWarning, match="render_mode"):
            assert env.render() is None
    finally:
        env.close()


def test_pixels_observation_is_the_rendered_state(address: str) -> None:
    env = ReachEnv(address, pixels=True, pixel_size=(64, 48), render_mode="rgb_array", render_size=(64, 48), max_tries=2)
    try:
        assert env.observation_space["pixels"].shape == (48, 64, 3)
        obs, _ = env.reset(seed=3)
        assert env.observation_space.contains(obs)
        np.testing.assert_array_equal(obs["pixels"], env.render())
        moved, *_ = env.step(ACTION)
        np.testing.assert_array_equal(moved["pixels"], env.render())
        assert not np.array_equal(moved["pixels"], obs["pixels"])  # the arm moved in the picture
    finally:
        env.close()


@pytest.mark.parametrize(("name", "dim"), [("A1", 3), ("A2", 4), ("A3", 6)])
def test_action_spaces_have_their_dimensions(address: str, name: str, dim: int) -> None:
    env = ReachEnv(address, action_space=name)
    try:
        assert env.action_space.shape == (dim,)
        assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
        env.reset(seed=0)
        obs, *_ = env.step(np.full(dim, 0.5, dtype=np.float32))
        # Action 0.5 is three quarters of each active joint's range. The arm comes to rest
        # on the table, which pushes the pitch joints off their targets; the base yaw
        # (joint 1, active in every space) gets there.
        spec = next(a for a in env.spec_proto.action_spaces if a.name == name)
        assert sum(lo < hi for lo, hi in zip(spec.low, spec.high)) == dim
        assert obs["observation"][3] == pytest.approx(spec.low[0] + 0.75 * (spec.high[0] - spec.low[0]), abs=0.02)
    finally:
        env.close()


def test_goal_reward_has_the_documented_values() -> None:
    d = np.array([0.01, 0.03, 0.3])
    np.testing.assert_array_equal(goal_reward(d, 0.05, "sparse"), [1.0, 1.0, 0.0])
    np.testing.assert_array_equal(goal_reward(d, 0.05, "dense"), [1.0, 1.0, -0.3])
    np.testing.assert_array_equal(goal_reward(d, 0.05, "extra_dense"), [3.0, 1.0, -0.3])
    with pytest.raises(ValueError, match="reward_type must be one of"):
        goal_reward(d, 0.05, "shaped")


@pytest.mark.parametrize("reward_type", ["sparse", "dense", "extra_dense"])
def test_step_rewards_follow_the_reward_type(address: str, reward_type: str) -> None:
    target = reaching_target(address, ACTION, "A3")
    env = ReachEnv(address, action_space="A3", reward_type=reward_type, threshold=0.05)
    try:
        # A reached target: the hand's distance to it is the table's target height above it.
        env.reset(options={"target": target[:2]})
        obs, reward, terminated, truncated, info = env.step(ACTION)
        d = float(np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]))
        assert d < 0.05 and info["is_success"] and terminated and not truncated
        assert reward == float(goal_reward(d, 0.05, reward_type))
        assert reward == {"sparse": 1.0, "dense": 1.0, "extra_dense": 3.0 if d < 0.025 else 1.0}[reward_type]
        # A missed one, far away.
        env.reset(options={"target": (-0.5, 0.5)})
        obs, reward, terminated, _, info = env.step(ACTION)
        d = float(np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]))
        assert d > 0.5 and not info["is_success"] and terminated
        assert reward == (0.0 if reward_type == "sparse" else -d)
        assert abs(info["distance"] - d) < 0.05  # the server's distance is to the same target
    finally:
        env.close()


@pytest.mark.parametrize("reward_type", ["sparse", "dense", "extra_dense"])
def test_compute_reward_vectorised_equals_per_sample(address: str, reward_type: str) -> None:
    env = ReachEnv(address, reward_type=reward_type, threshold=0.1)
    try:
        rng = np.random.default_rng(0)
        desired = rng.uniform(-0.5, 0.5, (64, 3))
        achieved = desired + rng.normal(0, 0.08, (64, 3))
        batch = env.compute_reward(achieved, desired, [{}] * 64)
        assert batch.shape == (64,)
        single = [env.compute_reward(a, d, {}) for a, d in zip(achieved, desired)]
        assert all(isinstance(r, float) for r in single)
        np.testing.assert_array_equal(batch, single)
        assert len(set(batch.tolist())) > 2 if reward_type != "sparse" else set(batch.tolist()) == {0.0, 1.0}
        with pytest.raises(ValueError, match="same shape"):
            env.compute_reward(achieved[:, :2], desired[:, :2], None)
    finally:
        env.close()


def test_threshold_schedule_lowers_as_documented() -> None:
    s = ThresholdSchedule()
    assert s.threshold == 0.20
    for _ in range(14):
        assert not s.record(True)
    assert not s.record(False)  # a failure resets the streak
    for _ in range(14):
        assert not s.record(True)
    assert s.threshold == 0.20
    assert s.record(True)
    assert s.threshold == pytest.approx(0.18)
    seen = []
    for _ in range(12):
        for _ in range(15):
            s.record(True)
        seen.append(s.threshold)
    expected = [0.16, 0.14, 0.12, 0.10, 0.09, 0.08, 0.07, 0.06, 0.05, 0.04, 0.03, 0.02]
    np.testing.assert_allclose(seen, expected, atol=1e-9)
    for _ in range(30):
        assert not s.record(True)  # at the floor
    assert s.threshold == pytest.approx(0.02)


def test_threshold_schedule_steps_small_below_the_switch() -> None:
    # 0.11 is at the switch (large steps while >= 0.11, as curriculum.h); below it, small ones.
    at_switch = ThresholdSchedule(start=0.11, streak=1)
    at_switch.record(True)
    assert at_switch.threshold == pytest.approx(0.09)
    below = ThresholdSchedule(start=0.105, streak=1)
    below.record(True)
    assert below.threshold == pytest.approx(0.095)
    near_floor = ThresholdSchedule(start=0.025, floor=0.02, streak=1)
    near_floor.record(True)
    assert near_floor.threshold == pytest.approx(0.02)
    for bad in [dict(start=0.0), dict(floor=0.3), dict(streak=0), dict(large_step=0.0), dict(start=1.5)]:
        with pytest.raises(ValueError):
            ThresholdSchedule(**bad)


def test_curriculum_lowers_the_env_threshold_as_episodes_succeed(address: str) -> None:
    target = reaching_target(address, ACTION, "A3")
    curriculum = ThresholdSchedule(start=0.5, floor=0.1, streak=3, large_step=0.2, small_step=0.1, switch_at=0.4)
    env = ReachEnv(address, action_space="A3", curriculum=curriculum, threshold=0.05)
    try:
        seen = []
        for _ in range(9):
            _, info = env.reset(options={"target": target[:2]})
            assert info["threshold"] == env.threshold
            _, _, _, _, info = env.step(ACTION)
            assert info["is_success"]
            seen.append(env.threshold)
        np.testing.assert_allclose(seen, [0.5, 0.5, 0.3, 0.3, 0.3, 0.2, 0.2, 0.2, 0.1], atol=1e-9)
        # A failure resets the streak: the threshold stays.
        env.reset(options={"target": (-0.5, 0.5)})
        assert not env.step(ACTION)[4]["is_success"]
        assert env.threshold == pytest.approx(0.1)
    finally:
        env.close()


def test_multi_step_episode_is_truncated_after_max_tries(address: str) -> None:
    env = ReachEnv(address, action_space="A3", max_tries=3, threshold=0.01)
    try:
        env.reset(options={"target": (-0.5, 0.5)})
        for k in range(1, 4):
            obs, reward, terminated, truncated, info = env.step(ACTION * (k / 3))
            assert not terminated and not info["is_success"] and reward == 0.0
            assert truncated == (k == 3)
        with pytest.raises(RuntimeError, match="call reset"):
            env.step(ACTION)
    finally:
        env.close()


def test_multi_step_episode_terminates_on_success(address: str) -> None:
    miss = -np.ones(6, dtype=np.float32)
    target = reaching_target(address, ACTION, "A3", misses=1)  # reached on the second try
    env = ReachEnv(address, action_space="A3", max_tries=3, threshold=0.05)
    try:
        env.reset(options={"target": target[:2]})
        _, reward, terminated, truncated, info = env.step(miss)
        assert (reward, terminated, truncated, info["is_success"]) == (0.0, False, False, False)
        _, reward, terminated, truncated, info = env.step(ACTION)
        assert (reward, terminated, truncated, info["is_success"]) == (1.0, True, False, True)
    finally:
        env.close()
    # A threshold of 1 m: the first try succeeds wherever the target is.
    env = ReachEnv(address, max_tries=5, threshold=1.0)
    try:
        env.reset(seed=4)
        _, reward, terminated, truncated, _ = env.step(np.zeros(6, dtype=np.float32))
        assert (reward, terminated, truncated) == (1.0, True, False)
    finally:
        env.close()


def test_env_without_server_starts_and_stops_its_own() -> None:
    env = ReachEnv(None, action_space="A1")
    local = env._core.local_server
    assert local is not None and local.running
    env.reset(seed=0)
    env.step(np.zeros(3, dtype=np.float32))
    env.close()
    assert not local.running and env._core.local_server is None


def test_appearance_changes_the_pixels_not_the_targets(address: str) -> None:
    frames, goals = {}, {}
    for appearance in ("none", "strong"):
        envs = [ReachEnv(address, pixels=True, appearance=appearance) for _ in range(2)]
        try:
            obs = [env.reset(seed=11)[0] for env in envs]
            frames[appearance] = obs[0]["pixels"]
            goals[appearance] = obs[0]["desired_goal"]
            # The same seed draws the same look, sensor noise included.
            np.testing.assert_array_equal(obs[0]["pixels"], obs[1]["pixels"])
        finally:
            for env in envs:
                env.close()
    np.testing.assert_array_equal(goals["none"], goals["strong"])
    assert np.mean(frames["none"] != frames["strong"]) > 0.3


def test_an_unknown_appearance_is_refused_before_connecting() -> None:
    with pytest.raises(ValueError, match="appearance must be one of"):
        ReachEnv("127.0.0.1:1", appearance="loud")
