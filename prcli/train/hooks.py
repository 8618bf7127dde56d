"""The two hooks a method plugs into an ego's env (:mod:`prcli.train.ego_vec_env`), and their sum.

* an :class:`ActionHook` may replace co-player actions before the joint step (SBPR's injection);
* a :class:`RewardHook` adds an intrinsic term to the ego's reward after it (PRIM's power penalty,
  the kitchens' training-only shaping).

Every hook also has ``take_metrics() -> dict[str, float]``: counters since the last call, which the
trainer logs per ego and iteration (e.g. SBPR's injected steps) without knowing the method.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from prcli.train.ego_vec_env import EgoVecEnv


class ActionHook(Protocol):
    """Rewrites the joint actions of a vector step (rows = envs, columns = agents)."""

    def on_reset(self, env: EgoVecEnv, env_ids: np.ndarray) -> None:
        """Called after envs ``env_ids`` start a new episode."""
        ...

    def perturb(self, env: EgoVecEnv, states: Sequence[Hashable], joint: np.ndarray) -> np.ndarray:
        """Return the joint actions to execute (may modify ``joint`` in place)."""
        ...

    def take_metrics(self) -> dict[str, float]:
        """Counters since the last call, logged per ego and iteration (``{}``: none)."""
        ...


class RewardHook(Protocol):
    """Adds an intrinsic term to the ego's reward for a vector step."""

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        """Per-env term added to the task reward ``rewards[:, env.ego]``."""
        ...

    def take_metrics(self) -> dict[str, float]:
        """Counters since the last call, logged per ego and iteration (``{}``: none)."""
        ...


class SumOfRewardHooks:
    """Several reward hooks added together (e.g. PRIM's power penalty plus shaping)."""

    def __init__(self, hooks: Sequence[RewardHook]) -> None:
        self.hooks = list(hooks)

    def intrinsic(
        self,
        env: EgoVecEnv,
        states: Sequence[Hashable],
        joint: np.ndarray,
        next_states: Sequence[Hashable],
        rewards: np.ndarray,
    ) -> np.ndarray:
        return np.sum([h.intrinsic(env, states, joint, next_states, rewards) for h in self.hooks], axis=0)

    def take_metrics(self) -> dict[str, float]:
        return hook_metrics(*self.hooks)


def combine(hooks: Sequence[RewardHook]) -> RewardHook | None:
    """One reward hook for several (None for none)."""
    if not hooks:
        return None
    return hooks[0] if len(hooks) == 1 else SumOfRewardHooks(hooks)


def hook_metrics(*hooks: ActionHook | RewardHook | None) -> dict[str, float]:
    """The ``take_metrics()`` counters of the given hooks (None: skipped)."""
    out: dict[str, float] = {}
    for hook in hooks:
        if hook is not None:
            out.update(hook.take_metrics())
    return out
