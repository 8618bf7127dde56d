"""What a method's hooks are built from: the config as they read it, the ego's context, and the λ they weigh by.

It sits below both :mod:`prcli.train.methods` (which choose the hooks) and :mod:`prcli.train.estimators`
(PRIM's power estimators, which build its reward hook), so that neither needs the other's package:

* :class:`MethodConfig`: a run's config as a method or an estimator reads it (a Protocol that
  :class:`prcli.train.config.TrainConfig` satisfies: the config validates its options by asking the
  registries, so they are typed against this rather than the config class);
* :class:`EgoContext`: the game, ego, actors, adversaries, value function and generator of one ego's hooks;
* :class:`LambdaRamp`: the penalty weight over training (PRIM's λ, SBPR's p): the fixed λ or a task floor's
  (:mod:`prcli.train.task_floor`, a :class:`LambdaSourceLike`), times a :class:`prcli.train.schedule.Schedule`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from prcli.errors import check_lambda
from prcli.exact.power import Aggregate
from prcli.games.actors import Actor, ValueFn
from prcli.games.base import Game
from prcli.train.schedule import Schedule


class AblationOptions(Protocol):
    """The ablation switches a method reads (``TrainConfig.ablation``)."""

    @property
    def no_adversary(self) -> bool: ...
    @property
    def no_adversary_norm(self) -> bool: ...
    @property
    def no_value_function(self) -> bool: ...
    @property
    def fixed_adversary_action(self) -> str | None: ...


class PPOOptions(Protocol):
    """The PPO settings a method reads (``TrainConfig.ppo``)."""

    @property
    def gamma(self) -> float: ...


class NetworkOptions(Protocol):
    """The network settings a method reads (``TrainConfig.network``)."""

    @property
    def hidden(self) -> Sequence[int]: ...


class MethodConfig(Protocol):
    """A run's config as a method sees it: what ``Method.check``, ``Method.hooks`` and an estimator's ``hook`` read.

    :class:`prcli.train.config.TrainConfig` satisfies it (mypy checks that wherever the config passes
    itself, or sits in an :class:`EgoContext`). The config validates a method's options by asking the
    registry, so the methods are typed against this Protocol rather than the config class: a type
    needed only for annotations is no reason for an import circle. A method that reads another option
    adds it here.
    """

    @property
    def lam(self) -> float: ...
    @property
    def seed(self) -> int: ...
    @property
    def aggregate(self) -> Aggregate: ...
    @property
    def adversary_sampling(self) -> str: ...
    @property
    def power_value(self) -> str: ...
    @property
    def power_estimator(self) -> str: ...
    @property
    def exact_power_fraction(self) -> float: ...
    @property
    def lambda_ramp_steps(self) -> int: ...
    @property
    def lambda_ramp_start(self) -> int: ...
    @property
    def lambda_schedule(self) -> Schedule: ...
    @property
    def task_floor(self) -> float | None: ...
    @property
    def ablation(self) -> AblationOptions: ...
    @property
    def ppo(self) -> PPOOptions: ...
    @property
    def network(self) -> NetworkOptions: ...


@dataclass(frozen=True)
class EgoContext:
    """What a method may use when it builds one ego's hooks.

    Args:
        adversaries: per co-player j, the actor that plays j against the ego (looked up at call time,
            so learned adversaries created after the env are seen).
        value: the continuation estimate ``V_ego`` (the ego's critic by default).
        actors: every agent's current policy (looked up at call time, like ``adversaries``).
    """

    cfg: MethodConfig
    game: Game
    ego: int
    coplayers: Sequence[int]
    adversaries: Mapping[int, Actor]
    value: ValueFn
    rng: np.random.Generator
    actors: Mapping[int, Actor] = field(default_factory=dict)
    #: a task floor's λ, read at every step instead of ``cfg.lam`` (None: the fixed λ)
    lambda_source: LambdaSourceLike | None = None


class LambdaSourceLike(Protocol):
    """A λ that changes during training (a task floor's multiplier): read ``value`` at every step."""

    @property
    def value(self) -> float: ...


class LambdaRamp:
    """The penalty weight ``λ · schedule.value(steps)``; ``steps`` are the ego's env steps.

    The schedule (:class:`prcli.train.schedule.Schedule`, ``cfg.lambda_schedule``) is the factor: by default 1
    throughout (λ from the start); ``Schedule(start=s, ramp=r)`` is 0 before s, then rises to 1 over r steps
    (r 0: a step at s). With a ``source`` (a task floor), λ is its current ``value`` instead of the fixed ``lam``.
    """

    def __init__(self, lam: float, schedule: Schedule | None = None, source: LambdaSourceLike | None = None) -> None:
        self.lam, self.schedule = check_lambda(lam), Schedule() if schedule is None else schedule
        self.source = source
        self.steps = 0  # restored from the ego's step count on resume (trainer.load_checkpoint)

    def started(self) -> bool:
        """Whether the penalty is on (``steps ≥ start``); before, the settled estimators compute nothing."""
        return self.schedule.started(self.steps)

    def weight(self) -> float:
        if not self.started():
            return 0.0
        lam = self.lam if self.source is None else self.source.value
        return lam * self.schedule.value(self.steps)
