"""The single-env gymnasium view of :class:`EgoVecEnv` (for SB3's ``check_env`` and one-off use)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from prcli.train.ego_vec_env import EgoVecEnv


class EgoEnv(gym.Env[np.ndarray, int]):
    """One copy of the game from the ego's point of view, with the same hooks as training."""

    metadata = {"render_modes": []}

    def __init__(self, vec: EgoVecEnv) -> None:
        if vec.num_envs != 1:
            raise ValueError(f"EgoEnv wraps a single env, got an EgoVecEnv with num_envs={vec.num_envs}")
        self.vec = vec
        self.observation_space = vec.observation_space
        self.action_space = vec.action_space  # type: ignore[assignment]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.vec.seed(seed)
        self.vec._start(np.array([0]))
        return self.vec.obs()[0], {}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, infos = self.vec.advance(np.array([int(action)]))
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), infos[0]
