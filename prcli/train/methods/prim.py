"""PRIM (Alg. 2): the ego's reward becomes ``r_task - λ·power_t`` with a Monte Carlo power estimate.

**Where PRIM adds its reward**: :meth:`PrimPowerReward.intrinsic`, the reward hook of the ego's env;
the power itself is :func:`prcli.exact.power.one_step_power` of the estimated values.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from prcli.errors import check_lambda
from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor, ValueFn, observe, sample_actions
from prcli.train.hooks import ActionHook, RewardHook
from prcli.train.methods.base import EgoContext, Method

if TYPE_CHECKING:
    from prcli.train.ego_vec_env import EgoVecEnv


class PrimPowerReward:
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
    ) -> None:
        self.lam = check_lambda(lam)
        self.value, self.adversaries = value, adversaries
        self.coplayers = list(coplayers)
        self.gamma, self.rng, self.greedy = gamma, rng, greedy
        self.aggregate: Aggregate = aggregate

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
        power = aggregate_power(np.stack(powers, axis=1), self.aggregate)
        env.last_power = power
        return -self.lam * power

    def take_metrics(self) -> dict[str, float]:
        return {}


class PRIM(Method):
    """Power regularisation via intrinsic motivation (Alg. 2): reward ``r − λ·power`` from counterfactual steps."""

    name = "prim"
    summary = "intrinsic reward −λ·power from counterfactual steps and a value function"

    def hooks(self, ctx: EgoContext) -> tuple[ActionHook | None, RewardHook | None]:
        cfg = ctx.cfg
        adversaries = None if cfg.ablation.no_adversary else ctx.adversaries
        greedy = cfg.adversary_sampling == "greedy"
        return None, PrimPowerReward(
            cfg.lam, ctx.value, adversaries, ctx.coplayers, cfg.ppo.gamma, ctx.rng, cfg.aggregate, greedy=greedy
        )
