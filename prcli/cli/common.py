"""What every command module shares: the error boundary, the consoles and common options."""

from __future__ import annotations

from collections.abc import Callable
from functools import wraps
from typing import Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from prcli.errors import PrcliError

# soft_wrap: a long line of data (a path, a dict) is never broken at the terminal's width
console = Console(soft_wrap=True)
err_console = Console(stderr=True, soft_wrap=True)
F = TypeVar("F", bound=Callable[..., Any])

GameArg = Annotated[str, typer.Argument(help="A game name in envs/ (see `prcli games`) or a path to a game file.")]
EgoOpt = Annotated[str, typer.Option("--ego", help="Ego agent, by name or index.")]
AggOpt = Annotated[str, typer.Option("--aggregate", help="Combine power over co-players: mean | max | sum.")]
GammaOpt = Annotated[float, typer.Option("--gamma", help="Discount on task reward and power, in (0, 1].")]
ForceOpt = Annotated[bool, typer.Option("--force", help="Replace existing output files whose content differs (default: refuse).")]


def help_text(fn: Callable[..., Any]) -> str:
    """A command's docstring as ``--help`` should show it: each paragraph one line, for the console to wrap.

    typer's rich mode keeps a docstring's line breaks, so a paragraph wrapped at the source's width
    would print with ragged breaks on an 80-column terminal.
    """
    import inspect

    paragraphs = inspect.cleandoc(fn.__doc__ or "").split("\n\n")
    return "\n\n".join(" ".join(line.strip() for line in p.splitlines()) for p in paragraphs)


def boundary(fn: F) -> F:
    """Turn a :class:`PrcliError` into one line on stderr and exit code 2 (no traceback)."""

    @wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except PrcliError as e:
            err_console.print(f"[bold red]error:[/] {escape(str(e))}", highlight=False, soft_wrap=True)
            raise typer.Exit(code=2) from None

    return wrapper  # type: ignore[return-value]


def print_table(table: Table) -> None:
    """Print a rich table at its natural width, however narrow the terminal: names are data, never cut to "…"."""
    from rich.measure import Measurement

    for col in table.columns:
        col.no_wrap = True
    wide = console.options.update(width=10_000, max_width=10_000)
    need = Measurement.get(console, wide, table).maximum
    if need <= console.width:
        console.print(table)
        return
    saved = console._width  # noqa: SLF001 - rich keeps the fixed width (None = auto) here
    console.width = need
    try:
        console.print(table)
    finally:
        console._width = saved  # noqa: SLF001


def check_gamma(gamma: float) -> float:
    """A discount in (0, 1], or ``PrcliError``."""
    if not 0 < gamma <= 1:
        raise PrcliError(f"gamma must be in (0, 1], got {gamma}")
    return gamma


def config_overrides(**kw: Any) -> dict[str, Any]:
    """Nested config overrides from CLI options that were given (None = not given)."""
    out: dict[str, Any] = {}
    for key, value in kw.items():
        if value is None:
            continue
        node = out
        *parents, leaf = key.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return out
