"""What a power estimator is: PRIM's plug-in for the ``power_t`` in its reward ``r_task − λ·power_t``.

An estimator declares what it uses (a learned adversary, a value function ``V_i``, a fraction of the
steps), builds one ego's reward hook during training, and rebuilds its estimate of a saved run for
``prcli diagnose``. PRIM (:mod:`prcli.train.methods.prim`) asks the registry
(:mod:`prcli.train.estimators`) for the config's ``power_estimator`` and never compares its name.

Adding an estimator: write one module beside :mod:`prcli.train.estimators.counterfactual` with an
:class:`Estimator` subclass, add it to ``REGISTRY`` in :mod:`prcli.train.estimators`, and test it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import ClassVar

from prcli.evaluate.diagnose import PowerEstimator
from prcli.games.actors import Actor
from prcli.games.base import Game
from prcli.train.ego_context import EgoContext, MethodConfig
from prcli.train.hooks import RewardHook


class Estimator(ABC):
    """A power estimator: its name, what it uses, the reward hook it gives an ego, and its rebuild for diagnosis."""

    #: the value of ``power_estimator:`` in a config and of ``prcli train --power-estimator``
    name: ClassVar[str]
    #: one line for ``--help`` and the docs
    summary: ClassVar[str]
    #: the tag of ``prcli train``'s run directory names (``{env}__prim-{tag}__...``); "" for none
    run_tag: ClassVar[str] = ""
    #: whether it plays a learned adversary (or, ablated, exhaustive search or a fixed action) for co-player j
    uses_adversary: ClassVar[bool] = False
    #: whether it values continuations with ``V_i`` (the critic, a task-value net, or rollouts: ``power_value``)
    uses_value: ClassVar[bool] = False
    #: whether it values a fraction of the visited steps (``exact_power_fraction``)
    uses_fraction: ClassVar[bool] = False

    @abstractmethod
    def hook(self, ctx: EgoContext) -> RewardHook:
        """The ego's reward hook: ``−λ·power_t`` at every step, or settled at each rollout's end."""

    def rebuild(
        self, cfg: MethodConfig, game: Game, ego: int, actors: Mapping[int, Actor], reward_state: Path
    ) -> PowerEstimator | None:
        """The ego's estimate of a saved run for ``prcli diagnose``, ``(states, joint) -> power``.

        ``reward_state`` is where the run saved the ego's reward-hook state (a stateful estimator's). None
        (the default): the diagnosis rebuilds the estimate itself from the run's critic and adversaries.
        """
        return None
