"""reach_env.evaluation: the episode seeds of reach-agent eval, reproduced, and evaluate()."""
from __future__ import annotations

import numpy as np
import pytest

from reach_env import ReachEnv
from reach_env.evaluation import DEFAULT_EVAL_SEED, THRESHOLDS_M, evaluate, evaluation_episode_seed

# The first two targets of `reach-agent eval` with evaluation seed 987654321, as its eval.json
# records them (float32): the C++ side of evaluation_episode_seed.
CPP_EVAL_TARGETS = [(-0.30946457386016846, 0.30828598141670227), (0.29887259006500244, 0.3476767838001251)]


def _target_of_seed(address: str, server_seed: int) -> np.ndarray:
    env = ReachEnv(address)
    try:
        lanes = env._core.lanes
        assert lanes is not None
        lanes.reset([0], [server_seed])
        return lanes.flat[0, 3:5].copy()
    finally:
        env.close()


def test_episode_seeds_are_those_of_reach_agent_eval(address: str) -> None:
    for k, expected in enumerate(CPP_EVAL_TARGETS):
        target = _target_of_seed(address, evaluation_episode_seed(DEFAULT_EVAL_SEED, k))
        np.testing.assert_allclose(target, expected, atol=1e-6)


def test_episode_seeds_differ_per_episode_and_eval_seed() -> None:
    seeds = {evaluation_episode_seed(DEFAULT_EVAL_SEED, k) for k in range(1000)}
    assert len(seeds) == 1000
    assert evaluation_episode_seed(1, 0) != evaluation_episode_seed(2, 0)
    assert all(0 <= s < 2**64 for s in seeds)


def test_evaluate_is_deterministic_and_covers_a_partial_wave(address: str) -> None:
    def still(obs: dict[str, np.ndarray]) -> np.ndarray:
        return np.zeros((len(obs["observation"]), 6))

    a = evaluate(still, address, episodes=7, num_envs=3)
    b = evaluate(still, address, episodes=7, num_envs=5)
    assert a == b  # the targets depend on the evaluation seed only, not on the lanes
    assert a["episodes"] == 7 and set(a["success"]) == {f"{t:g}" for t in THRESHOLDS_M}
    rates = [a["success"][f"{t:g}"] for t in THRESHOLDS_M]
    assert rates == sorted(rates, reverse=True)
    assert 0.2 < a["avg_distance_m"] < 1.5


def test_evaluate_refuses_a_bad_episode_count(address: str) -> None:
    with pytest.raises(ValueError, match="episodes"):
        evaluate(lambda obs: obs, address, episodes=0)
