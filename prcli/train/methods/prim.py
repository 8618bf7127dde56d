"""PRIM (Alg. 2): the ego's reward becomes ``r_task − λ·power_t``, with the power from one of the estimators.

The estimator is the config's ``power_estimator``, looked up in :mod:`prcli.train.estimators` (one module
each): ``counterfactual``, the paper's one counterfactual step valued by ``V_i`` against the learned
adversary (exhaustive search with ``ablation.no_adversary``); ``ground_truth``, the branch engine's power
of the current determinised policies; ``distilled``, a power net fitted to ground-truth labels. PRIM asks
the estimator what it uses (an adversary, a value function, a fraction) and for its reward hook.

**Where PRIM adds its reward**: the estimator's reward hook, ``intrinsic`` at every step
(:class:`prcli.train.estimators.counterfactual.PrimPowerReward`) or ``settle`` at each rollout's end
(:class:`prcli.train.estimators.ground_truth.GroundTruthPowerReward` and its distilled subclass). The power
itself is always :func:`prcli.exact.power.one_step_power` of the (estimated or true) values.
"""

from __future__ import annotations

from prcli.train.estimators import REGISTRY as ESTIMATORS
from prcli.train.estimators import get_estimator
from prcli.train.hooks import ActionHook, RewardHook
from prcli.train.methods.base import EgoContext, Method, MethodConfig


class PRIM(Method):
    """Power regularisation via intrinsic motivation (Alg. 2): reward ``r − λ·power`` from a power estimator."""

    name = "prim"
    summary = "intrinsic reward −λ·power from counterfactual steps and a value function"

    def check(self, cfg: MethodConfig) -> list[str]:
        ab = cfg.ablation
        est = get_estimator(cfg.power_estimator)
        if not est.uses_fraction and cfg.exact_power_fraction != 1.0:
            which = " or ".join(e.name for e in ESTIMATORS.values() if e.uses_fraction)
            return [f"exact_power_fraction: applies to power_estimator: {which} only"]
        adversary_options = ab.no_adversary or ab.no_adversary_norm or bool(ab.fixed_adversary_action)
        value_options = ab.no_value_function or cfg.power_value != "critic"
        name = cfg.power_estimator
        if not (est.uses_adversary or est.uses_value) and (adversary_options or value_options):
            return [
                f"power_estimator: {name!r} uses neither an adversary nor a value function, so the "
                "ablations and power_value do not apply to it"
            ]
        if not est.uses_adversary and adversary_options:
            return [f"power_estimator: {name!r} uses no adversary, so the adversary ablations do not apply to it"]
        if not est.uses_value and value_options:
            return [f"power_estimator: {name!r} uses no value function, so no_value_function and power_value do not apply"]
        return []

    def uses_adversary(self, cfg: MethodConfig) -> bool:
        return get_estimator(cfg.power_estimator).uses_adversary and super().uses_adversary(cfg)

    def hooks(self, ctx: EgoContext) -> tuple[ActionHook | None, RewardHook | None]:
        return None, get_estimator(ctx.cfg.power_estimator).hook(ctx)
