"""The one exception family prcli raises on bad user input.

Library code raises :class:`PrcliError` (or a subclass); only ``prcli.cli`` catches it, prints the
message as one line and exits with code 2. Messages name the bad value, the allowed values and the fix.
"""

from __future__ import annotations

from collections.abc import Iterable


class PrcliError(Exception):
    """Bad user input: an unknown name, a malformed file, an out-of-range value."""


class GameFileError(PrcliError):
    """A game file that cannot be parsed or does not describe a valid game."""


def unknown_choice(kind: str, value: object, allowed: Iterable[object]) -> PrcliError:
    """Build the standard "unknown X 'v'; expected one of [...]" error."""
    return PrcliError(f"unknown {kind} {value!r}; expected one of {sorted(map(str, allowed))}")


def check_lambda(lam: float, *, upper: float | None = None, name: str = "lambda") -> float:
    """Validate a regularisation weight: finite, ≥ 0 and, where given, ≤ ``upper``."""
    import math

    if not math.isfinite(lam) or lam < 0:
        raise PrcliError(f"{name} must be a finite number >= 0, got {lam}")
    if upper is not None and lam > upper:
        raise PrcliError(f"{name} must be <= {upper}, got {lam}")
    return float(lam)
