"""The two hooks a method plugs into an ego's env (:mod:`prcli.train.ego_vec_env`, which defines them), and their sum.

* an :class:`ActionHook` may replace co-player actions before the joint step (SBPR's injection);
* a :class:`RewardHook` adds an intrinsic term to the ego's reward after it (PRIM's power penalty,
  the kitchens' training-only shaping).

A reward hook may also *settle* its terms at the end of each PPO rollout instead of at every step: it
returns 0 from ``intrinsic`` and has ``settle() -> (rewards, power)``, two ``(n_steps, n_envs)`` arrays
that the trainer adds to the rollout buffer before the advantages are recomputed
(:func:`settle_rollout`; PRIM's exact power values a whole rollout in one engine run).

Every hook also has ``take_metrics() -> dict[str, float]``: counters since the last call, which the
trainer logs per ego and iteration (e.g. SBPR's injected steps) without knowing the method.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np

# The two protocols live beside the env that calls them (so that it needs nothing from here); they are
# re-exported here, where a method looks for them.
from prcli.train.ego_vec_env import ActionHook, EgoVecEnv, RewardHook

__all__ = [
    "ActionHook", "RewardHook", "SumOfRewardHooks", "combine", "hook_metrics", "restore_step_counts", "settles", "stateful_part",
]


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

    @property
    def settles(self) -> bool:
        """Whether any of the hooks settles its reward at rollout end."""
        return any(settles(h) for h in self.hooks)

    def settle(self) -> tuple[np.ndarray, np.ndarray | None]:
        rewards, power = None, None
        for h in self.hooks:
            if settles(h):
                r, p = h.settle()  # type: ignore[attr-defined]
                rewards = r if rewards is None else rewards + r
                power = p if power is None else power
        assert rewards is not None
        return rewards, power


def settles(hook: RewardHook | None) -> bool:
    """Whether ``hook`` settles (part of) its reward at rollout end (``settle()``) rather than per step."""
    if isinstance(hook, SumOfRewardHooks):
        return hook.settles
    return hook is not None and callable(getattr(hook, "settle", None))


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


def restore_step_counts(hook: RewardHook | ActionHook | None, steps: int) -> None:
    """Set the step clock (``steps``: shaping anneal, penalty and λ ramps) of ``hook`` and its parts on resume."""
    parts = hook.hooks if isinstance(hook, SumOfRewardHooks) else [hook]
    for part in parts:
        if part is not None and hasattr(part, "steps"):
            part.steps = steps  # type: ignore[union-attr]


def stateful_part(hook: RewardHook | None) -> object | None:
    """The part of ``hook`` with a checkpointed state (``state_dict``/``load_state_dict``), or None."""
    parts = hook.hooks if isinstance(hook, SumOfRewardHooks) else [hook]
    found = [p for p in parts if p is not None and callable(getattr(p, "state_dict", None))]
    return found[0] if found else None
