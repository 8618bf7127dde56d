"""``power_estimator: distilled``: a power network fitted to ground-truth labels of a fraction of the visited steps.

At each rollout's end a random ``exact_power_fraction`` of its steps is valued by the ground-truth
estimator (:mod:`prcli.train.estimators.ground_truth`); the network (:class:`prcli.train.power_net.PowerNet`)
regresses on them and predicts the power of every other step.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch

from prcli.errors import PrcliError
from prcli.evaluate.diagnose import PowerEstimator
from prcli.games.actors import Actor
from prcli.games.base import Game
from prcli.train.ego_context import EgoContext, MethodConfig
from prcli.train.estimators.base import Estimator
from prcli.train.estimators.ground_truth import GroundTruthPowerReward, settled_kwargs
from prcli.train.hooks import RewardHook
from prcli.train.power_net import PowerNet


class DistilledPowerReward(GroundTruthPowerReward):
    """``−λ·P̂_i(s_t, a_t)`` from a power network distilled from exact labels on a fraction of the steps.

    At each rollout's end a random ``fraction`` of its steps is valued exactly (:meth:`GroundTruthPowerReward.power`,
    the labels); the network (:class:`prcli.train.power_net.PowerNet`) adds them to its replay and regresses,
    then predicts the power of every other step. A labelled step keeps its exact label. The cost is the
    ground-truth estimator's times ``fraction``, plus one small regression per rollout. Its state
    (``stateful``) is the network, checkpointed, and the replay, kept for resuming only.
    """

    stateful = True

    def __init__(self, *args: Any, net: PowerNet, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.net = net

    def settle(self) -> tuple[np.ndarray, np.ndarray]:
        if not self._steps:
            return np.zeros((0, 0)), np.zeros((0, 0))
        steps, n, times, states, joint, weights, on = self._take_steps()
        if not on.any():  # before λ's schedule starts: no labels, no fit, no predictions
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


class Distilled(Estimator):
    """A power net distilled from ground-truth labels of a fraction of the steps."""

    name = "distilled"
    summary = "a power network trained on ground-truth labels of a fraction (exact_power_fraction) of the visited steps"
    run_tag = "distilled"
    uses_fraction = True

    def hook(self, ctx: EgoContext) -> RewardHook:
        cfg = ctx.cfg
        net = PowerNet(ctx.game, ctx.ego, cfg.network.hidden, seed=cfg.seed + 7 * ctx.ego)
        return DistilledPowerReward(
            cfg.lam, ctx.game, ctx.ego, ctx.actors, ctx.rng, cfg.aggregate, net=net, **settled_kwargs(ctx)
        )

    def rebuild(
        self, cfg: MethodConfig, game: Game, ego: int, actors: Mapping[int, Actor], reward_state: Path
    ) -> PowerEstimator | None:
        """The run's saved power net (``reward_state``)."""
        if not reward_state.is_file():
            raise PrcliError(f"{reward_state.parent.parent}: no {reward_state.name} (the distilled power net) in models/")
        net = PowerNet(game, ego, cfg.network.hidden)
        net.load_state_dict(torch.load(reward_state, weights_only=False))
        return net.predict
