from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3 import PPO

from prcli.errors import PrcliError
from prcli.train.networks import GridCNN, policy_kwargs


class GridEnv(gym.Env[np.ndarray, int]):
    """A zero-cost env with a channels-first grid observation."""

    observation_space = spaces.Box(0, 1, shape=(4, 5, 4), dtype=np.float32)
    action_space = spaces.Discrete(6)

    def reset(self, *, seed=None, options=None):  # type: ignore[no-untyped-def]
        super().reset(seed=seed)
        return np.zeros((4, 5, 4), dtype=np.float32), {}

    def step(self, action):  # type: ignore[no-untyped-def]
        return np.zeros((4, 5, 4), dtype=np.float32), float(action == 2), True, False, {}


def test_cnn_policy_trains_on_a_grid() -> None:
    env = GridEnv()
    model = PPO(
        "MlpPolicy",
        env,
        policy_kwargs=policy_kwargs("cnn", [32], env.observation_space),
        n_steps=64,
        batch_size=64,
        n_epochs=4,
        learning_rate=3e-3,
        seed=0,
        device="cpu",
    )
    assert isinstance(model.policy.features_extractor, GridCNN)
    model.learn(1024)
    action, _ = model.predict(np.zeros((4, 5, 4), dtype=np.float32), deterministic=True)
    assert int(action) == 2


def test_cnn_rejects_flat_observations() -> None:
    with pytest.raises(PrcliError, match="needs channels-first grid observations"):
        policy_kwargs("cnn", [64], spaces.Box(0, 1, shape=(3,)))
