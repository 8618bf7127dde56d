"""PRIM (Alg. 2): the ego's reward becomes ``r_task - λ·power_t``, with one of two power estimators.

* ``power_estimator: counterfactual`` (the paper): :class:`PrimPowerReward`, a Monte Carlo estimate from
  one counterfactual simulator step and a value function, added at every step;
* ``power_estimator: exact``: :class:`ExactPowerReward`, the ground-truth 1-step power of the current
  (determinised) policies at every visited state, from the branch engine that ``prcli eval`` uses,
  computed for a whole rollout at once when it ends and added to the rollout's rewards before PPO's
  advantages are computed.

The power itself is always :func:`prcli.exact.power.one_step_power` of the (estimated or exact) values.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from prcli.errors import check_lambda
from prcli.evaluate.engine import continuation_values
from prcli.exact.power import Aggregate, aggregate_power, one_step_power
from prcli.games.actors import Actor, ValueFn, observe, sample_actions
from prcli.games.base import Game
from prcli.train.hooks import ActionHook, RewardHook
from prcli.train.methods.base import EgoContext, Method, MethodConfig
from prcli.train.methods.base import LambdaSourceLike as LambdaSource
from prcli.train.power_net import PowerNet

if TYPE_CHECKING:
    from prcli.train.ego_vec_env import EgoVecEnv


class LambdaRamp:
    """The penalty weight ``λ·clip((steps − start_steps) / ramp_steps, 0, 1)``; ``steps`` are the ego's env steps.

    ``start_steps`` 0 and ``ramp_steps`` 0: λ throughout; ``ramp_steps`` 0 alone: 0 before ``start_steps``, λ after.
    With a ``source`` (a task floor), λ is its current ``value`` instead of the fixed ``lam``.
    """

    def __init__(self, lam: float, ramp_steps: int = 0, start_steps: int = 0, source: LambdaSource | None = None) -> None:
        self.lam, self.ramp_steps, self.start_steps = check_lambda(lam), ramp_steps, start_steps
        self.source = source
        self.steps = 0  # restored from the ego's step count on resume (trainer.load_checkpoint)

    def started(self) -> bool:
        """Whether the penalty is on (``steps ≥ start_steps``); before, the exact and distilled estimators compute nothing."""
        return self.steps >= self.start_steps

    def weight(self) -> float:
        if not self.started():
            return 0.0
        lam = self.lam if self.source is None else self.source.value
        if self.ramp_steps <= 0:
            return lam
        return lam * min(1.0, (self.steps - self.start_steps) / self.ramp_steps)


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
        ramp_steps: int = 0,
        ramp_start: int = 0,
        source: LambdaSource | None = None,
    ) -> None:
        self.lam = check_lambda(lam)
        self.ramp = LambdaRamp(lam, ramp_steps, ramp_start, source)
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
        lam = self.ramp.weight()
        self.ramp.steps += n
        return -lam * power

    def take_metrics(self) -> dict[str, float]:
        return {}

    @property
    def steps(self) -> int:
        """The ego's env steps seen (the λ ramp's clock; the trainer restores it on resume)."""
        return self.ramp.steps

    @steps.setter
    def steps(self, value: int) -> None:
        self.ramp.steps = value


class ExactPowerReward:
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

    Args:
        actors: every agent's current policy (looked up at call time).
        fraction: value a random fraction of the steps, each carrying ``power / fraction`` (the others 0).
        ramp_steps: the penalty weight rises linearly from 0 to λ over this many of the ego's env steps.
        ramp_start: the ego's env steps before the ramp begins: the penalty is 0 and nothing is computed
            (the logged power estimate is 0 there); the draws of ``fraction`` are over the other steps.
    """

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
        ramp_steps: int = 0,
        ramp_start: int = 0,
        source: LambdaSource | None = None,
    ) -> None:
        if not 0 < fraction <= 1:
            raise ValueError(f"fraction must be in (0, 1], got {fraction}")
        self.lam = check_lambda(lam)
        self.ramp = LambdaRamp(lam, ramp_steps, ramp_start, source)
        self.game, self.ego, self.actors, self.rng = game, ego, actors, rng
        self.aggregate: Aggregate = aggregate
        self.fraction = fraction
        # (t, states, joint, weight, penalty on) per vector step
        self._steps: list[tuple[np.ndarray, list[Hashable], np.ndarray, float, bool]] = []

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
        env.last_power = np.zeros(len(states))  # known at rollout end (settle)
        return np.zeros(len(states))

    def _take_steps(self) -> tuple[int, int, np.ndarray, list[Hashable], np.ndarray, np.ndarray, np.ndarray]:
        """The recorded steps, flattened step-major, and cleared.

        Returns ``(steps, n_envs, t, s, a, weight (steps, 1), on)``; ``on`` (flat) marks the steps at which
        the penalty had started (all of them without ``ramp_start``): only those are valued.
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

    def take_metrics(self) -> dict[str, float]:
        return {}

    @property
    def steps(self) -> int:
        """The ego's env steps seen (the λ ramp's clock; the trainer restores it on resume)."""
        return self.ramp.steps

    @steps.setter
    def steps(self, value: int) -> None:
        self.ramp.steps = value


class DistilledPowerReward(ExactPowerReward):
    """``−λ·P̂_i(s_t, a_t)`` from a power network distilled from exact labels on a fraction of the steps.

    At each rollout's end a random ``fraction`` of its steps is valued exactly (:meth:`ExactPowerReward.power`,
    the labels); the network (:class:`prcli.train.power_net.PowerNet`) adds them to its replay and regresses,
    then predicts the power of every other step. A labelled step keeps its exact label. The cost is the
    exact estimator's times ``fraction``, plus one small regression per rollout.
    """

    def __init__(self, *args: Any, net: PowerNet, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.net = net

    def settle(self) -> tuple[np.ndarray, np.ndarray]:
        if not self._steps:
            return np.zeros((0, 0)), np.zeros((0, 0))
        steps, n, times, states, joint, weights, on = self._take_steps()
        if not on.any():  # before ramp_start: no labels, no fit, no predictions
            return np.zeros((steps, n)), np.zeros((steps, n))
        chosen = self._draw(on)
        labels = self.power(times[chosen], [states[k] for k in chosen], joint[chosen])
        self.net.add_and_fit([states[k] for k in chosen], joint[chosen], labels)
        power = self.net.predict(states, joint)
        power[chosen] = labels
        power[~on] = 0.0
        power = power.reshape(steps, n)
        return -weights * power, power

    def take_metrics(self) -> dict[str, float]:
        return {"power_net/loss": self.net.last_loss}

    def state_dict(self) -> dict[str, Any]:
        return self.net.state_dict()

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state)

    def replay_dict(self) -> dict[str, Any]:
        return self.net.replay_dict()

    def load_replay_dict(self, replay: dict[str, Any]) -> None:
        self.net.load_replay_dict(replay)


class PRIM(Method):
    """Power regularisation via intrinsic motivation (Alg. 2): reward ``r − λ·power`` from counterfactual steps."""

    name = "prim"
    summary = "intrinsic reward −λ·power from counterfactual steps and a value function"

    def check(self, cfg: MethodConfig) -> list[str]:
        ab = cfg.ablation
        if cfg.power_estimator == "counterfactual" and cfg.exact_power_fraction != 1.0:
            return ["exact_power_fraction: applies to power_estimator: exact or distilled only"]
        if cfg.power_estimator != "counterfactual" and (
            ab.no_adversary
            or ab.no_adversary_norm
            or ab.no_value_function
            or ab.fixed_adversary_action
            or cfg.power_value != "critic"
        ):
            return [
                f"power_estimator: {cfg.power_estimator!r} uses neither an adversary nor a value function, so the "
                "ablations and power_value do not apply to it"
            ]
        return []

    def uses_adversary(self, cfg: MethodConfig) -> bool:
        return cfg.power_estimator == "counterfactual" and super().uses_adversary(cfg)

    def hooks(self, ctx: EgoContext) -> tuple[ActionHook | None, RewardHook | None]:
        cfg = ctx.cfg
        if cfg.power_estimator != "counterfactual":
            kw: dict[str, Any] = {
                "fraction": cfg.exact_power_fraction,
                "ramp_steps": cfg.lambda_ramp_steps,
                "ramp_start": cfg.lambda_ramp_start,
                "source": ctx.lambda_source,
            }
            if cfg.power_estimator == "exact":
                return None, ExactPowerReward(cfg.lam, ctx.game, ctx.ego, ctx.actors, ctx.rng, cfg.aggregate, **kw)
            net = PowerNet(ctx.game, ctx.ego, cfg.network.hidden, seed=cfg.seed + 7 * ctx.ego)
            return None, DistilledPowerReward(cfg.lam, ctx.game, ctx.ego, ctx.actors, ctx.rng, cfg.aggregate, net=net, **kw)
        adversaries = None if cfg.ablation.no_adversary else ctx.adversaries
        greedy = cfg.adversary_sampling == "greedy"
        return None, PrimPowerReward(
            cfg.lam,
            ctx.value,
            adversaries,
            ctx.coplayers,
            cfg.ppo.gamma,
            ctx.rng,
            cfg.aggregate,
            greedy=greedy,
            ramp_steps=cfg.lambda_ramp_steps,
            ramp_start=cfg.lambda_ramp_start,
            source=ctx.lambda_source,
        )
