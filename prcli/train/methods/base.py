"""What a training method is: the plug-in contract the alternating trainer is written against.

A method contributes, for each ego, at most one :class:`~prcli.train.hooks.ActionHook` (it rewrites
co-player actions before the joint step: SBPR's injection) and one
:class:`~prcli.train.hooks.RewardHook` (it adds an intrinsic term after it: PRIM's power penalty), says
whether it trains learned adversaries, and checks its own config options. The trainer never asks
which method it runs.

Adding a method: write one module beside :mod:`prcli.train.methods.prim` with a :class:`Method`
subclass, add it to ``REGISTRY`` in :mod:`prcli.train.methods`, and test it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np

from prcli.exact.power import Aggregate
from prcli.games.actors import Actor, ValueFn
from prcli.games.base import Game
from prcli.train.hooks import ActionHook, RewardHook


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
    """A run's config as a method sees it: what :meth:`Method.check` and :meth:`Method.hooks` read.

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


class Method(ABC):
    """A training method: its name, its config checks and the hooks it gives each ego's env."""

    #: the value of ``method:`` in a config and of ``prcli train --method``
    name: ClassVar[str]
    #: one line for ``--help`` and the docs
    summary: ClassVar[str]
    #: whether the method learns adversaries (unless an ablation replaces them)
    adversarial: ClassVar[bool] = True

    def check(self, cfg: MethodConfig) -> list[str]:
        """Problems with ``cfg`` for this method, as ``key: message`` clauses (empty: fine)."""
        return []

    def uses_adversary(self, cfg: MethodConfig) -> bool:
        """Whether learned adversaries are trained for ``cfg``."""
        ab = cfg.ablation
        return self.adversarial and not ab.no_adversary and ab.fixed_adversary_action is None

    @abstractmethod
    def hooks(self, ctx: EgoContext) -> tuple[ActionHook | None, RewardHook | None]:
        """The ego's action hook and reward hook (None: none)."""
