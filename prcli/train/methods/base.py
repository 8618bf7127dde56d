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
from typing import ClassVar

# the config as a method reads it and the ego's context live below the methods and the estimators both
from prcli.train.ego_context import EgoContext, LambdaRamp, LambdaSourceLike, MethodConfig
from prcli.train.hooks import ActionHook, RewardHook

__all__ = ["EgoContext", "LambdaRamp", "LambdaSourceLike", "Method", "MethodConfig"]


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
