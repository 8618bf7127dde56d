"""``power_estimator: counterfactual``, the paper's estimate (Alg. 2, Sec. 6.3): one counterfactual step valued by ``V_i``.

At every step the rollout's instantiated actions are kept and only co-player j's is swapped for the
learned adversary's; ``V_i`` (``power_value``: the ego's critic or a task-value net; rollouts with
``ablation.no_value_function``) values both successors. With ``ablation.no_adversary`` every action of
j is tried instead: exhaustive search (Table 4, "PRIM ablate adversary"), this estimator's ablation
rather than an estimator of its own.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from prcli.errors import check_lambda
from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor, ValueFn, observe, sample_actions
from prcli.train.ego_context import EgoContext, LambdaRamp
from prcli.train.ego_context import LambdaSourceLike as LambdaSource
from prcli.train.estimators.base import Estimator
from prcli.train.hooks import RewardHook
from prcli.train.schedule import Schedule

if TYPE_CHECKING:
    from prcli.train.ego_vec_env import EgoVecEnv


class PrimPowerReward(RewardHook):
    """``power_t = [r + γ V_i(s')] - [r_adv + γ V_i(s'_adv)]`` from a counterfactual simulator step.

    The rollout's instantiated actions are kept and only co-player j's action is swapped for the
    adversary's (Sec. 6.3, Monte Carlo estimate). With ``adversaries=None`` the adversary is replaced
    by exhaustive search over j's actions (Table 4, "PRIM ablate adversary"). All value lookups of a
    vector step — on-policy and counterfactual — go through ONE batched ``value.values`` call.

    Args:
        lam: λ ≥ 0, the weight of the power penalty.
        value: the continuation estimate ``V_i`` (the ego's critic by default; see docs/methods.md).
        adversaries: per co-player j, the actor playing j adversarially to the ego, or None.
        greedy: use the adversary's argmax action (Def. 1 minimises over deterministic actions).
        schedule: λ's factor over the ego's env steps (``cfg.lambda_schedule``; None: 1 throughout).
    """

    def __init__(
        self,
        lam: float,
        value: ValueFn,
        adversaries: Mapping[int, Actor] | None,
        coplayers: Sequence[int],
        gamma: float,
        rng: np.random.Generator,
        aggregate: Aggregate = "mean",
        *,
        greedy: bool = True,
        schedule: Schedule | None = None,
        source: LambdaSource | None = None,
    ) -> None:
        self.lam = check_lambda(lam)
        self.ramp = LambdaRamp(lam, schedule, source)
        self.value, self.adversaries = value, adversaries
        self.coplayers = list(coplayers)
        self.gamma, self.rng, self.greedy = gamma, rng, greedy
        self.aggregate: Aggregate = aggregate
        self._power: np.ndarray | None = None  # the last step's, for info["power_estimate"]

    def _candidates(self, env: EgoVecEnv, states: Sequence[Hashable], joint: np.ndarray, j: int) -> np.ndarray:
        """Counterfactual joint actions for co-player j: shape ``(n_candidates, n, N)``."""
        if self.adversaries is None:
            cands = np.repeat(joint[None], env.game.num_actions(j), axis=0)
            cands[:, :, j] = np.arange(env.game.num_actions(j))[:, None]
            return cands
        probs = self.adversaries[j].probs(states, observe(env.game, states, j))
        cf = joint.copy()
        cf[:, j] = sample_actions(probs, self.rng, deterministic=self.greedy)
        return cf[None]

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        n, ego = len(states), env.ego
        all_next: list[Hashable] = list(next_states)
        all_rew: list[np.ndarray] = [rewards[:, ego]]
        shapes = []
        for j in self.coplayers:
            cands = self._candidates(env, states, joint, j)
            m = len(cands)
            shapes.append(m)
            # one batched step over every candidate (rows candidate-major: the same order, and draws, as one call each)
            nxt, rew = env.game.step_batch(list(states) * m, cands.reshape(m * n, -1), self.rng)
            all_next.extend(nxt)
            all_rew.append(rew[:, ego])
        q = np.concatenate(all_rew) + self.gamma * self.value.values(all_next)  # one batched value call
        on_policy, rest = q[:n], q[n:]
        powers, offset = [], 0
        for m in shapes:
            adv = rest[offset : offset + m * n].reshape(m, n)
            powers.append(one_step_power(on_policy, adv.T))
            offset += m * n
        power = self._power = aggregate_power(np.stack(powers, axis=1), self.aggregate)
        lam = self.ramp.weight()
        self.ramp.steps += n
        return -lam * power

    def step_power(self) -> np.ndarray | None:
        """The last step's ``power_t``, per env."""
        return self._power

    @property
    def steps(self) -> int:
        """The ego's env steps seen (the λ ramp's clock; the trainer restores it on resume)."""
        return self.ramp.steps

    @steps.setter
    def steps(self, value: int) -> None:
        self.ramp.steps = value


class Counterfactual(Estimator):
    """The paper's estimate: a counterfactual step against the learned adversary, valued by ``V_i``."""

    name = "counterfactual"
    summary = "the paper's: one counterfactual step valued by V_i against the learned adversary (Alg. 2)"
    uses_adversary = True
    uses_value = True

    def hook(self, ctx: EgoContext) -> RewardHook:
        cfg = ctx.cfg
        adversaries = None if cfg.ablation.no_adversary else ctx.adversaries
        greedy = cfg.adversary_sampling == "greedy"
        return PrimPowerReward(
            cfg.lam,
            ctx.value,
            adversaries,
            ctx.coplayers,
            cfg.ppo.gamma,
            ctx.rng,
            cfg.aggregate,
            greedy=greedy,
            schedule=cfg.lambda_schedule,
            source=ctx.lambda_source,
        )
