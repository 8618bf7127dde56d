"""``power_estimator: ground_truth`` (formerly ``exact``): the ground-truth 1-step power of the current policies.

At every visited step, the power of the current (determinised) policies, from the branch engine that
``prcli eval`` uses, computed for a whole rollout at once when it ends and added to the rollout's rewards
before PPO's advantages are computed. No adversary is trained and no value function is read: the upper
bound of what a better estimate can give PRIM. Runs keep ``exact`` in their directory names
(``{env}__prim-exact__...``), as the committed ones have it.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from prcli.errors import check_lambda
from prcli.evaluate.diagnose import PowerEstimator, state_time
from prcli.evaluate.engine import continuation_values
from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor
from prcli.games.base import Game
from prcli.train.ego_context import EgoContext, LambdaRamp, MethodConfig
from prcli.train.ego_context import LambdaSourceLike as LambdaSource
from prcli.train.estimators.base import Estimator
from prcli.train.hooks import RewardHook
from prcli.train.schedule import Schedule

if TYPE_CHECKING:
    from prcli.train.ego_vec_env import EgoVecEnv


class GroundTruthPowerReward(RewardHook):
    """``−λ·power_t`` with the exact power of every visited step under the current policies, settled at rollout end.

    ``power_t = Q_i(s_t, a_t) − min_b Q_i(s_t, a_t with j's action replaced by b)`` for each co-player j
    (aggregated over co-players), where ``a_t`` is the joint action the rollout took and
    ``Q_i(s, a) = r_i(s, a) + V_i(s')`` continues with every agent's *current* policy determinised
    (argmax) to the end of the episode, undiscounted. This is PRIM's estimate (Alg. 2: the instantiated
    actions kept, only j's swapped) with the exact value in place of the critic and exhaustive search in
    place of the adversary; at the determinised actions it is the tables' ground truth ``prcli eval``
    computes for the state (the same branch engine). Conditioning on the ego's own action is what lets
    the policy gradient credit the ego's choice at ``s_t`` with the exposure it creates.

    Determinised rather than sampled continuations because that is the quantity the tables report, and
    because with deterministic transitions each continuation is one path: exact, with no sampling noise
    and no downward bias of a sampled ``min``. Sampled continuations would need many rollouts per branch.

    Steps only record ``(t, s_t, a_t)`` and return 0; :meth:`settle` values the whole rollout's
    counterfactual successors in one engine run (one batched forward per agent per time step, paths that
    meet merged) and returns the rewards to add.

    It settles (``settles``): ``step_power`` is 0 at the steps, and the power comes with :meth:`settle`.

    Args:
        actors: every agent's current policy (looked up at call time).
        fraction: value a random fraction of the steps, each carrying ``power / fraction`` (the others 0).
        schedule: λ's factor over the ego's env steps (``cfg.lambda_schedule``; None: 1 throughout). Before its
            ``start`` the penalty is 0 and nothing is computed (the logged power estimate is 0 there); the
            draws of ``fraction`` are over the other steps.
    """

    settles = True

    def __init__(
        self,
        lam: float,
        game: Game,
        ego: int,
        actors: Mapping[int, Actor],
        rng: np.random.Generator,
        aggregate: Aggregate = "mean",
        *,
        fraction: float = 1.0,
        schedule: Schedule | None = None,
        source: LambdaSource | None = None,
    ) -> None:
        if not 0 < fraction <= 1:
            raise ValueError(f"fraction must be in (0, 1], got {fraction}")
        self.lam = check_lambda(lam)
        self.ramp = LambdaRamp(lam, schedule, source)
        self.game, self.ego, self.actors, self.rng = game, ego, actors, rng
        self.aggregate: Aggregate = aggregate
        self.fraction = fraction
        # (t, states, joint, weight, penalty on) per vector step
        self._steps: list[tuple[np.ndarray, list[Hashable], np.ndarray, float, bool]] = []
        self._power: np.ndarray | None = None

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        ramp = self.ramp
        self._steps.append((np.array(env.t, dtype=int), list(states), np.array(joint, dtype=int), ramp.weight(), ramp.started()))
        ramp.steps += len(states)
        self._power = np.zeros(len(states))  # known at rollout end (settle)
        return np.zeros(len(states))

    def step_power(self) -> np.ndarray | None:
        """Zeros: the step's power is known at rollout end (:meth:`settle`)."""
        return self._power

    def _take_steps(self) -> tuple[int, int, np.ndarray, list[Hashable], np.ndarray, np.ndarray, np.ndarray]:
        """The recorded steps, flattened step-major, and cleared.

        Returns ``(steps, n_envs, t, s, a, weight (steps, 1), on)``; ``on`` (flat) marks the steps at which
        the penalty had started (all of them without a schedule ``start``): only those are valued.
        """
        steps, n = len(self._steps), len(self._steps[0][1])
        times = np.concatenate([t for t, _, _, _, _ in self._steps])
        states = [s for _, st, _, _, _ in self._steps for s in st]
        joint = np.concatenate([a for _, _, a, _, _ in self._steps])
        weights = np.array([w for _, _, _, w, _ in self._steps])[:, None]
        on = np.repeat(np.array([o for _, _, _, _, o in self._steps], dtype=bool), n)
        self._steps = []
        return steps, n, times, states, joint, weights, on

    def _draw(self, on: np.ndarray) -> np.ndarray:
        """Indices of the steps to value: each step with the penalty on, with probability ``fraction``."""
        active = np.flatnonzero(on)
        if self.fraction >= 1:
            return active
        return active[self.rng.random(len(active)) < self.fraction]

    def power(self, times: np.ndarray, states: Sequence[Hashable], joint: np.ndarray) -> np.ndarray:
        """``power_t`` of each step ``(t, s_t, a_t)`` (one engine run for all of them)."""
        game, ego = self.game, self.ego
        n = len(states)
        if n == 0:
            return np.zeros(0)
        coplayers = game.coplayers(ego)
        rows_s: list[Hashable] = []
        rows_a: list[np.ndarray] = []
        spans = []
        for j in coplayers:
            m = game.num_actions(j)
            cands = np.repeat(joint[None], m, axis=0)  # (m, n, N): j's action replaced by each b
            cands[:, :, j] = np.arange(m)[:, None]
            rows_s.extend(list(states) * m)
            rows_a.append(cands.reshape(m * n, -1))
            spans.append(m)
        nxt, rew = game.step_batch(rows_s, np.concatenate(rows_a), self.rng)
        t_next = np.tile(times + 1, sum(spans))
        values = continuation_values(game, self.actors, list(zip(t_next.tolist(), nxt, strict=True)), self.rng)
        q = rew[:, ego] + values[:, ego]
        per_j, offset = [], 0
        for j, m in zip(coplayers, spans, strict=True):
            qj = q[offset : offset + m * n].reshape(m, n).T  # (n, m)
            per_j.append(one_step_power(qj[np.arange(n), joint[:, j]], qj))
            offset += m * n
        return aggregate_power(np.stack(per_j, axis=1), self.aggregate)

    def settle(self) -> tuple[np.ndarray, np.ndarray]:
        """``(rewards, power)``, each ``(steps, n_envs)``, for the steps since the last call: ``−λ·power_t``, ``power_t``.

        With ``fraction < 1`` a random subset of the steps (each with probability ``fraction``) is valued and
        carries ``power_t / fraction``, the rest 0: unbiased for ``power_t``, at about ``fraction`` of the cost.
        """
        if not self._steps:
            return np.zeros((0, 0)), np.zeros((0, 0))
        steps, n, times, states, joint, weights, on = self._take_steps()
        flat = np.zeros(len(states))
        chosen = self._draw(on)
        if len(chosen):
            flat[chosen] = self.power(times[chosen], [states[k] for k in chosen], joint[chosen]) / self.fraction
        power = flat.reshape(steps, n)
        return -weights * power, power

    @property
    def steps(self) -> int:
        """The ego's env steps seen (the λ ramp's clock; the trainer restores it on resume)."""
        return self.ramp.steps

    @steps.setter
    def steps(self, value: int) -> None:
        self.ramp.steps = value


def settled_kwargs(ctx: EgoContext) -> dict[str, Any]:
    """The keyword arguments of the settled estimators' hooks (ground truth, distilled) from the config."""
    cfg = ctx.cfg
    return {
        "fraction": cfg.exact_power_fraction,
        "schedule": cfg.lambda_schedule,
        "source": ctx.lambda_source,
    }


class GroundTruth(Estimator):
    """The ground truth of the current determinised policies at the visited steps, on the branch engine."""

    name = "ground_truth"
    summary = (
        "the ground-truth power of the current determinised policies at every visited step, on the branch engine "
        "of `prcli eval`, settled at rollout end (no adversary, no value function; formerly 'exact')"
    )
    run_tag = "exact"  # the committed runs' directory names
    uses_fraction = True

    def hook(self, ctx: EgoContext) -> RewardHook:
        cfg = ctx.cfg
        return GroundTruthPowerReward(cfg.lam, ctx.game, ctx.ego, ctx.actors, ctx.rng, cfg.aggregate, **settled_kwargs(ctx))

    def rebuild(
        self, cfg: MethodConfig, game: Game, ego: int, actors: Mapping[int, Actor], reward_state: Path
    ) -> PowerEstimator | None:
        """The truth itself, at each state's own time step."""
        hook = GroundTruthPowerReward(cfg.lam, game, ego, actors, np.random.default_rng(0), cfg.aggregate)

        def truth(states: Sequence[Hashable], joint: np.ndarray) -> np.ndarray:
            return hook.power(np.array([state_time(s) for s in states]), states, joint)

        return truth
