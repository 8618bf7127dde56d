"""The one exception family prcli raises on bad user input.

Library code raises :class:`PrcliError` (or a subclass); only ``prcli.cli`` catches it, prints the
message as one line and exits with code 2. Messages name the bad value, the allowed values and the fix.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager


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


def unknown_keys(keys: Iterable[str], allowed: Iterable[str], where: str = "") -> list[str]:
    """The problem clause for the keys not in ``allowed`` (``[]`` if none): all of them, the allowed list once.

    ``where`` is the table they sit in (``transition[2]``), empty at the top level of a file.
    """
    known = set(allowed)
    bad = [k for k in keys if k not in known]
    if not bad:
        return []
    at = f"{where}: " if where else ""
    what = f"unknown key {bad[0]!r}" if len(bad) == 1 else f"unknown keys {bad}"
    return [f"{at}{what}; expected one of {sorted(known)}"]


def plural(n: int, word: str) -> str:
    """``"1 iteration"``, ``"18 iterations"`` (words that take an -s)."""
    return f"{n:,} {word}{'' if n == 1 else 's'}"


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, a job scheduler's stop) reached the process: it stops as Ctrl-C stops it."""

    exit_code = 143  # 128 + SIGTERM, what a shell reports for a process the signal killed


def _raise_terminated(signum: int, _frame: object) -> None:
    raise Terminated(f"signal {signum}")


@contextmanager
def sigterm_interrupts() -> Iterator[None]:
    """Within the block SIGTERM raises :class:`Terminated` (a ``KeyboardInterrupt``), so cleanup and messages run.

    Only the main thread can install a signal handler; elsewhere the block changes nothing.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
