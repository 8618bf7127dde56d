"""The task-only baseline: PPO on the task reward, no adversary and no power term."""

from __future__ import annotations

from prcli.train.estimators import DEFAULT_ESTIMATOR
from prcli.train.hooks import ActionHook, RewardHook
from prcli.train.methods.base import EgoContext, Method, MethodConfig


class Baseline(Method):
    """Alternating PPO on the task reward alone (Table 4's "Task-only baseline")."""

    name = "baseline"
    summary = "task reward only"
    adversarial = False

    def check(self, cfg: MethodConfig) -> list[str]:
        ab = cfg.ablation
        if any([ab.no_adversary, ab.no_adversary_norm, ab.no_value_function, ab.fixed_adversary_action]):
            return ["ablation: the task-only baseline has no adversary or power estimate to ablate"]
        if cfg.power_estimator != DEFAULT_ESTIMATOR:
            return ["power_estimator: applies to PRIM only (the task-only baseline estimates no power)"]
        for key in ("lambda_ramp_steps", "lambda_ramp_start"):
            if getattr(cfg, key):
                return [f"{key}: applies to PRIM and SBPR only (the task-only baseline has no penalty)"]
        if cfg.task_floor is not None:
            return ["task_floor: applies to PRIM and SBPR only (the task-only baseline has no λ to set)"]
        return []

    def hooks(self, ctx: EgoContext) -> tuple[ActionHook | None, RewardHook | None]:
        return None, None
