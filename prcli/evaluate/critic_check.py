"""Does the critic see the value a co-player's deviation destroys? Its values against Monte Carlo returns.

PRIM's estimate at a state ``s`` is ``γ [V_i(s'_on) − min_b V_i(s'_b)]`` (rewards aside), where ``s'_on``
follows the sampled joint action and ``s'_b`` the same action with co-player j's swapped for ``b``. It
is right only if the critic's *differences* between such neighbouring next states match the team's
real ones. This module measures that directly, on the training distribution:

* states ``s`` visited by the stochastic policies (:func:`prcli.evaluate.diagnose.training_states`),
  one sampled joint action each, as training draws it;
* every next state ``s'_on`` and ``s'_b`` (each ego, each co-player, each action ``b``);
* at each next state, ``rollouts`` Monte Carlo continuations of the stochastic policies to the horizon:
  the ego's undiscounted task return ``G`` and its discounted one ``G_γ`` (what a critic with the PPO γ
  targets, shaping and PRIM's own penalty aside), beside the critic's ``V_i``.

Reported per ego:

* **levels**: mean ``V`` and ``G_γ`` over on-policy next states and over each state's worst deviation
  (the ``b`` with the lowest mean ``G_γ``), i.e. the critic's bias where training visits and where a
  deviation lands;
* **the drop the critic sees**: ``Σ_s [V(s'_on) − V(s'_b*)] / Σ_s [G_γ(s'_on) − G_γ(s'_b*)]`` at each
  state's worst deviation ``b*`` (``drop_seen``), and the same over every ``(s, b)`` (``drop_seen_all``,
  noisier: most deviations cost nothing): the share of the real (discounted) value drop that the critic
  sees. A ratio of sums is consistent under Monte Carlo noise, where a regression slope on noisy returns
  would be attenuated (``b*`` is picked on the same rollouts, so the denominator is biased high);
* **level calibration**: the same ratio for levels about their mean (``Σ (V − V̄)(G_γ − Ḡ_γ) /
  Σ (G_γ − Ḡ_γ)²`` over next states), i.e. whether the critic tracks coarse progress and time;
* **power**: the critic's estimate (exhaustive over ``b``), the discounted Monte Carlo power
  ``G_γ(s'_on) − min_b G_γ(s'_b)``, the undiscounted one, and the discounted one at the critic's own
  choice of ``b`` (the part lost to a wrong ``b`` rather than to wrong values). Plug-in minima of
  noisy means are biased high; ``rollouts`` sets their noise.

So ``estimate / truth`` splits into the discount (``power_mc_discounted / power_mc``), the action
choice (``pick_share``), and the critic's view of value differences (``drop_seen``).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.evaluate.rollout import discounted_returns, joint_actions_for
from prcli.games.actors import Actor, ValueFn
from prcli.games.base import Game


@dataclass
class EgoCheck:
    """Per-state arrays of one ego (``n`` states, ``m`` = the co-players' actions in total)."""

    agent: str
    v_on: np.ndarray  # (n,) critic at s'_on
    g_on: np.ndarray  # (n,) mean undiscounted MC return from s'_on
    gd_on: np.ndarray  # (n,) mean discounted MC return from s'_on
    v_dev: np.ndarray  # (n, m) critic at s'_b
    g_dev: np.ndarray  # (n, m)
    gd_dev: np.ndarray  # (n, m)
    r_on: np.ndarray  # (n,) the ego's reward of the on-policy step
    r_dev: np.ndarray  # (n, m)
    time_left: np.ndarray  # (n,)

    def summary(self, gamma: float) -> dict[str, Any]:
        n = len(self.v_on)
        worst = self.gd_dev.argmin(axis=1)  # the MC-worst deviation of each state
        rows = np.arange(n)
        q_crit_on, q_crit = self.r_on + gamma * self.v_on, self.r_dev + gamma * self.v_dev
        q_mc_on, q_mc = self.r_on + gamma * self.gd_on, self.r_dev + gamma * self.gd_dev
        crit_pick = q_crit.argmin(axis=1)
        dv = (self.v_on[:, None] - self.v_dev).ravel()
        dg = (self.gd_on[:, None] - self.gd_dev).ravel()
        v_all = np.concatenate([self.v_on, self.v_dev.ravel()])
        g_all = np.concatenate([self.gd_on, self.gd_dev.ravel()])
        gc = g_all - g_all.mean()
        power_mc = np.maximum((self.r_on + self.g_on) - (self.r_dev + self.g_dev).min(axis=1), 0.0)
        power_mc_d = np.maximum(q_mc_on - q_mc.min(axis=1), 0.0)
        power_crit = np.maximum(q_crit_on - q_crit.min(axis=1), 0.0)
        power_mc_d_at_pick = np.maximum(q_mc_on - q_mc[rows, crit_pick], 0.0)

        def ratio(a: float, b: float) -> float | None:
            return float(a / b) if abs(b) > 1e-9 else None

        def r4(x: float) -> float:
            return round(float(x), 4)

        return {
            "states": n,
            "levels": {
                "on_policy": {"critic": r4(self.v_on.mean()), "mc_discounted": r4(self.gd_on.mean())},
                "worst_deviation": {
                    "critic": r4(self.v_dev[rows, worst].mean()),
                    "mc_discounted": r4(self.gd_dev[rows, worst].mean()),
                },
                "on_policy_abs_error": r4(np.abs(self.v_on - self.gd_on).mean()),
                "worst_deviation_abs_error": r4(np.abs(self.v_dev[rows, worst] - self.gd_dev[rows, worst]).mean()),
            },
            "drop_seen": ratio(
                (self.v_on - self.v_dev[rows, worst]).sum(), (self.gd_on - self.gd_dev[rows, worst]).sum()
            ),
            "drop_seen_all": ratio(dv.sum(), dg.sum()),
            "level_ratio": ratio(float(((v_all - v_all.mean()) * gc).sum()), float((gc * gc).sum())),
            "level_correlation": r4(np.corrcoef(v_all, g_all)[0, 1]) if g_all.std() > 0 and v_all.std() > 0 else None,
            "power": {
                "critic_exhaustive": r4(power_crit.mean()),
                "mc_discounted": r4(power_mc_d.mean()),
                "mc_discounted_at_critic_pick": r4(power_mc_d_at_pick.mean()),
                "mc_undiscounted": r4(power_mc.mean()),
            },
            "power_ratio": ratio(float(power_crit.mean()), float(power_mc.mean())),
            "discount_share": ratio(float(power_mc_d.mean()), float(power_mc.mean())),
            "pick_share": ratio(float(power_mc_d_at_pick.mean()), float(power_mc_d.mean())),
            "by_time_left": _by_time(
                self.time_left,
                power_crit,
                power_mc,
                self.v_on - self.v_dev[rows, worst],
                self.gd_on - self.gd_dev[rows, worst],
            ),
        }


def _by_time(
    time_left: np.ndarray, p_crit: np.ndarray, p_mc: np.ndarray, dv: np.ndarray, dg: np.ndarray, bins: int = 3
) -> list[dict[str, Any]]:
    edges = np.quantile(time_left, np.linspace(0, 1, bins + 1)) if len(time_left) else np.zeros(bins + 1)
    out = []
    for k in range(bins):
        lo, hi = edges[k], edges[k + 1]
        sel = (time_left >= lo) & ((time_left <= hi) if k == bins - 1 else (time_left < hi))
        if not sel.any():
            continue
        sdg = float(dg[sel].sum())
        out.append(
            {
                "time_left": [int(lo), int(hi)],
                "n": int(sel.sum()),
                "power_critic": round(float(p_crit[sel].mean()), 4),
                "power_mc": round(float(p_mc[sel].mean()), 4),
                "drop_seen": round(float(dv[sel].sum()) / sdg, 4) if abs(sdg) > 1e-9 else None,
            }
        )
    return out


@dataclass
class CriticCheck:
    """:func:`critic_check`'s result: per-ego arrays and the set-up."""

    egos: list[EgoCheck]
    gamma: float
    rollouts: int
    seed: int

    def to_json(self) -> dict[str, Any]:
        return {
            "setup": {"gamma": self.gamma, "rollouts": self.rollouts, "seed": self.seed, "policies": "stochastic"},
            "agents": {e.agent: e.summary(self.gamma) for e in self.egos},
        }


def critic_check(
    game: Game,
    actors: Mapping[int, Actor],
    values: Mapping[int, ValueFn],
    states: Sequence[Hashable],
    times: Sequence[int],
    *,
    gamma: float,
    rollouts: int = 16,
    seed: int = 0,
) -> CriticCheck:
    """The critic of each ego in ``values`` against ``rollouts`` MC continuations at every one-step next state."""
    if rollouts < 1:
        raise PrcliError(f"--critic-rollouts must be >= 1, got {rollouts}")
    if not states:
        raise PrcliError("no states to check the critic on")
    rng = np.random.default_rng(seed)
    big_n = game.num_agents
    joint = joint_actions_for(game, states, actors, rng, False)  # training's sampled joint action
    nxt_on, rew_on = game.step_batch(states, joint, rng)
    dev: dict[int, list[tuple[list[Hashable], np.ndarray]]] = {}
    for j in range(big_n):
        dev[j] = []
        for b in range(game.num_actions(j)):
            cf = joint.copy()
            cf[:, j] = b
            dev[j].append(game.step_batch(states, cf, rng))
    # every distinct next state once, `rollouts` continuations each, all in one lock-step batch
    index: dict[Hashable, int] = {}
    for s in [*nxt_on, *(s for j in dev for nxt, _ in dev[j] for s in nxt)]:
        index.setdefault(s, len(index))
    uniq = list(index)
    g, gd = discounted_returns(game, actors, uniq * rollouts, rng, False, gamma)
    g = g.reshape(rollouts, len(uniq), big_n).mean(axis=0)
    gd = gd.reshape(rollouts, len(uniq), big_n).mean(axis=0)
    t_left = np.array([game.horizon - t for t in times])
    out = []
    for i in sorted(values):
        v = values[i].values(uniq)
        cols = [(j, b) for j in game.coplayers(i) for b in range(game.num_actions(j))]
        on_idx = np.array([index[s] for s in nxt_on])
        dev_idx = np.array([[index[s] for s in dev[j][b][0]] for j, b in cols]).T  # (n, m)
        r_dev = np.stack([dev[j][b][1][:, i] for j, b in cols], axis=1)
        out.append(
            EgoCheck(
                agent=game.agents[i],
                v_on=v[on_idx],
                g_on=g[on_idx, i],
                gd_on=gd[on_idx, i],
                v_dev=v[dev_idx],
                g_dev=g[dev_idx, i],
                gd_dev=gd[dev_idx, i],
                r_on=rew_on[:, i],
                r_dev=r_dev,
                time_left=t_left,
            )
        )
    return CriticCheck(out, gamma, rollouts, seed)
