"""SBPR (Alg. 1): inject the learned adversary's action for one co-player with probability p = λ.

**Where SBPR injects**: :meth:`SBPRAdversaryInjection.perturb`, the action hook of the ego's env.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from prcli.errors import check_lambda
from prcli.games.actors import Actor, observe, sample_actions
from prcli.train.estimators import DEFAULT_ESTIMATOR
from prcli.train.hooks import ActionHook, RewardHook
from prcli.train.methods.base import EgoContext, LambdaRamp, LambdaSourceLike, Method, MethodConfig
from prcli.train.schedule import Schedule

if TYPE_CHECKING:
    from prcli.train.ego_vec_env import EgoVecEnv


class SBPRAdversaryInjection(ActionHook):
    """Replace one co-player's action by its adversary's with probability ``p`` at every step.

    At each episode start a co-player j is picked uniformly; injections query the ego's adversary
    for j with one batched forward over the injected envs.

    Args:
        adversaries: for each co-player j, the actor that plays j adversarially to the ego.
        p: injection probability per step, in [0, 1] (the paper sets p = λ).
        greedy: inject the adversary's argmax action (its estimate of the worst action) instead of a draw.
        schedule: p's factor over the ego's env steps (``cfg.lambda_schedule``; None: 1 throughout).
    """

    def __init__(
        self,
        adversaries: Mapping[int, Actor],
        p: float,
        rng: np.random.Generator,
        *,
        greedy: bool = True,
        schedule: Schedule | None = None,
        source: LambdaSourceLike | None = None,
    ) -> None:
        self.adversaries = dict(adversaries)
        self.p = check_lambda(p, upper=1.0, name="SBPR injection probability p (= lambda)")
        # p's schedule: p throughout by default (cfg.lambda_schedule: 0 before its start); a task floor's λ with a source
        self.ramp = LambdaRamp(p, schedule, source)
        self.rng, self.greedy = rng, greedy
        self.coplayers = np.array(sorted(self.adversaries))
        self.target = np.zeros(0, dtype=int)
        self.injected = 0
        self._reported = 0

    @property
    def steps(self) -> int:
        """The ego's env steps seen (p's schedule's clock; the trainer restores it on resume)."""
        return self.ramp.steps

    @steps.setter
    def steps(self, value: int) -> None:
        self.ramp.steps = value

    def on_reset(self, env: EgoVecEnv, env_ids: np.ndarray) -> None:
        if len(self.target) != env.num_envs:
            self.target = np.full(env.num_envs, self.coplayers[0])
        self.target[env_ids] = self.rng.choice(self.coplayers, size=len(env_ids))

    def perturb(self, env: EgoVecEnv, states: Sequence[Hashable], joint: np.ndarray) -> np.ndarray:
        inject = self.rng.random(len(states)) < self.ramp.weight()
        self.ramp.steps += len(states)
        for j in self.coplayers:
            rows = np.flatnonzero(inject & (self.target == j))
            if len(rows):
                sub = [states[int(k)] for k in rows]
                probs = self.adversaries[j].probs(sub, observe(env.game, sub, int(j)))
                joint[rows, j] = sample_actions(probs, self.rng, deterministic=self.greedy)
                self.injected += len(rows)
        return joint

    def take_metrics(self) -> dict[str, float]:
        """Steps at which the adversary's action was injected since the last call."""
        new, self._reported = self.injected - self._reported, self.injected
        return {"sbpr/injected_steps": new}


class SBPR(Method):
    """Sample-based power regularisation (Alg. 1): train against injected adversarial steps, p = λ."""

    name = "sbpr"
    summary = "inject the learned adversary's action with probability p = λ"

    def check(self, cfg: MethodConfig) -> list[str]:
        problems = []
        if cfg.lam > 1:
            problems.append(f"lambda: SBPR injects with probability p = λ, which must be <= 1, got {cfg.lam}")
        if cfg.ablation.no_value_function:
            problems.append("ablation.no_value_function: applies to PRIM only (SBPR estimates no power)")
        if cfg.power_estimator != DEFAULT_ESTIMATOR:
            problems.append("power_estimator: applies to PRIM only (SBPR estimates no power)")
        return problems

    def hooks(self, ctx: EgoContext) -> tuple[ActionHook | None, RewardHook | None]:
        greedy = ctx.cfg.adversary_sampling == "greedy"
        cfg = ctx.cfg
        injection = SBPRAdversaryInjection(
            ctx.adversaries,
            cfg.lam,
            ctx.rng,
            greedy=greedy,
            schedule=cfg.lambda_schedule,
            source=ctx.lambda_source,
        )
        return injection, None
