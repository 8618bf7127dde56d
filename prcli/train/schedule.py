"""One schedule for every value that changes over training: the λ and penalty ramps, shaping, entropy, learning rate, DR.

A :class:`Schedule` holds ``initial`` until ``start``, then moves to ``final`` over ``ramp`` steps of its
clock (``linear`` or ``cosine``), and holds ``final`` after; ``ramp`` 0 is a step at ``start``. The clock
is whatever its user counts: the ego's env steps (λ, penalty, shaping), the model's total steps
(entropy, learning rate) or the iteration (DR). :class:`prcli.train.config.TrainConfig` builds each
one from its flat keys (``lambda_schedule``, ``penalty_schedule``, …).

A ramp of a level (λ, the shaping weight) is a factor schedule (0 → 1 or 1 → 0) that the user
multiplies by the level, so that a level read at every step (a task floor's λ) is ramped the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

Shape = Literal["linear", "cosine"]


@dataclass(frozen=True, slots=True)
class Schedule:
    """``initial`` before ``start``, then to ``final`` over ``ramp`` steps, then ``final``.

    The defaults are the factor that is on from the start: ``Schedule()`` is 1 throughout,
    ``Schedule(ramp=n)`` rises from 0 to 1 over n steps, ``Schedule(start=n)`` steps from 0 to 1 at n.
    """

    start: int = 0
    ramp: int = 0
    initial: float = 0.0
    final: float = 1.0
    shape: Shape = "linear"

    def __post_init__(self) -> None:
        if self.start < 0 or self.ramp < 0:
            raise ValueError(f"a schedule's start and ramp are steps >= 0, got start={self.start}, ramp={self.ramp}")
        if self.shape not in ("linear", "cosine"):
            raise ValueError(f"a schedule's shape is 'linear' or 'cosine', got {self.shape!r}")

    @classmethod
    def constant(cls, value: float) -> Schedule:
        """``value`` throughout."""
        return cls(initial=value, final=value)

    def started(self, steps: int) -> bool:
        """Whether the clock has reached ``start``."""
        return steps >= self.start

    def progress(self, steps: int) -> float:
        """How far along the ramp ``steps`` is: 0 until ``start``, 1 from ``start + ramp`` on (after the shape)."""
        if steps < self.start:
            return 0.0
        if self.ramp == 0:
            return 1.0
        frac = min(1.0, (steps - self.start) / self.ramp)
        if self.shape == "cosine":
            return 0.5 * (1.0 - math.cos(math.pi * frac))
        return frac

    def value(self, steps: int) -> float:
        """The scheduled value at ``steps`` of its clock."""
        if steps < self.start:
            return self.initial
        if self.ramp == 0:
            return self.final
        return self.initial + (self.final - self.initial) * self.progress(steps)
