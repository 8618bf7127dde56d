"""SB3 callbacks of the alternating trainer: run-long schedules, and the ego's task reward and power estimate per step."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

if TYPE_CHECKING:
    from prcli.train.ego_vec_env import RewardHook
    from prcli.train.schedule import Schedule


class EntropySchedule(BaseCallback):
    """The entropy coefficient's and the learning rate's schedules over the whole run (None: left constant).

    SB3's own schedules restart with every ``learn`` call, i.e. every phase of the alternation, so the
    trainer drives both from the model's total step count instead (``cfg.ent_coef_schedule``,
    ``cfg.learning_rate_schedule``; the paper lengthened the entropy schedule for SBPR).
    """

    def __init__(self, ent_coef: Schedule | None, learning_rate: Schedule | None = None) -> None:
        super().__init__()
        self.ent_coef, self.learning_rate = ent_coef, learning_rate

    def _on_rollout_start(self) -> None:
        steps = self.model.num_timesteps
        if self.ent_coef is not None:
            self.model.ent_coef = self.ent_coef.value(steps)  # type: ignore[attr-defined]
        if self.learning_rate is not None:
            lr = self.learning_rate.value(steps)
            self.model.lr_schedule = lambda _progress: lr  # read by SB3's _update_learning_rate in train()

    def _on_step(self) -> bool:
        return True


class EgoStats(BaseCallback):
    """Collect the ego's task reward and power estimate per step; log them under ``power/``."""

    def __init__(self) -> None:
        super().__init__()
        self.task: list[float] = []
        self.power: list[float] = []
        self.returns: list[float] = []

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            self.task.append(info["task_reward"])
            self.power.append(info["power_estimate"])
            if "episode" in info:
                self.returns.append(info["episode"]["r"])
        return True

    def _on_rollout_end(self) -> None:
        if self.power:
            self.logger.record("power/estimate_mean", float(np.mean(self.power[-2048:])))

    def take(self) -> dict[str, float]:
        """Means since the last call, then reset."""
        out = {
            "task_return": float(np.mean(self.returns)) if self.returns else float("nan"),
            "power_estimate": float(np.mean(self.power)) if self.power else float("nan"),
        }
        self.task, self.power, self.returns = [], [], []
        return out


class SettleRewards(BaseCallback):
    """At each rollout's end, add a settling reward hook's terms to the buffer and recompute the advantages.

    SB3 has computed the returns and GAE advantages from the per-step rewards by then; the hook's
    ``(n_steps, n_envs)`` rewards are added to ``rollout_buffer.rewards`` and the advantages recomputed
    with the same bootstrap values and dones (SB3 passes them to ``on_rollout_end`` as locals). The
    per-step power it reports replaces the zeros that the steps logged in ``stats``.
    """

    def __init__(self, hook: RewardHook, stats: EgoStats) -> None:
        super().__init__()
        self.hook, self.stats = hook, stats

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        buffer = self.model.rollout_buffer  # type: ignore[attr-defined]
        rewards, power = self.hook.settle()
        if rewards.shape != buffer.rewards.shape:
            raise RuntimeError(f"settled rewards {rewards.shape} do not match the rollout buffer {buffer.rewards.shape}")
        buffer.rewards += rewards.astype(buffer.rewards.dtype)
        buffer.compute_returns_and_advantage(last_values=self.locals["values"], dones=self.locals["dones"])
        if power is not None and power.size:
            self.stats.power[-power.size :] = power.reshape(-1).tolist()
