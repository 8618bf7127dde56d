"""A bounded buffer of visited states, from which the adversaries' one-step episodes start."""

from __future__ import annotations

from collections.abc import Hashable, Iterable

import numpy as np


class StateBuffer:
    """Ring buffer of the most recent ``capacity`` states (Sec. 6.3: adversaries train on visited states)."""

    def __init__(self, capacity: int = 20_000) -> None:
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        self.capacity = capacity
        self._items: list[Hashable] = []
        self._next = 0

    def __len__(self) -> int:
        return len(self._items)

    def extend(self, states: Iterable[Hashable]) -> None:
        """Record states, overwriting the oldest once full."""
        for s in states:
            if len(self._items) < self.capacity:
                self._items.append(s)
            else:
                self._items[self._next] = s
                self._next = (self._next + 1) % self.capacity

    def sample(self, n: int, rng: np.random.Generator) -> list[Hashable]:
        """``n`` states drawn uniformly with replacement (raises if empty)."""
        if not self._items:
            raise RuntimeError("state buffer is empty: train the agents before their adversaries")
        return [self._items[k] for k in rng.integers(len(self._items), size=n)]
