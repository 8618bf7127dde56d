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

#: every spelling of a game (prcli.games.refs), said wherever a game is asked for
GAME_SPELLINGS = (
    "a game in envs/ by name (`prcli games`), a game file's path (.toml, .layout), overcooked:LAYOUT (a layout "
    "the overcooked package ships) or module:factory[(key=value, ...)] (a PettingZoo ParallelEnv)"
)
GameArg = Annotated[str, typer.Argument(help=f"The game: {GAME_SPELLINGS}.")]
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


def one_line_usage_errors() -> None:
    """Have typer print a usage error (unknown option, bad value, missing argument) as one line, exit code 2.

    typer draws a ClickException as a framed rich panel under the usage text; its own error path calls
    ``typer.rich_utils.rich_format_error`` at the time of the error, so replacing that one function gives the
    same one line as :func:`boundary` ("error: ..."), with the --help to read.
    """
    from typer import rich_utils

    def one_line(e: Any) -> None:
        ctx = getattr(e, "ctx", None)
        see = f" (`{ctx.command_path} --help` lists the options)" if ctx is not None else ""
        err_console.print(f"[bold red]error:[/] {escape(e.format_message())}{see}", highlight=False, soft_wrap=True)

    rich_utils.rich_format_error = one_line  # type: ignore[assignment]  # same call, looser parameter type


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


def dumps_json(obj: Any) -> str:
    """Standard JSON (RFC 8259) of ``obj``: NaN and ±inf, which ``json.dumps`` would write bare, become ``null``."""
    import json
    import math

    def clean(x: Any) -> Any:
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list | tuple):
            return [clean(v) for v in x]
        return x

    return json.dumps(clean(obj), allow_nan=False)


def policy_overrides(game: Any, specs: list[str] | None) -> dict[int, Any]:
    """``--policy AGENT=SPEC`` as actors, with the Python API's forms (an action name or index, ``random``, ``default``).

    Raises:
        PrcliError: for a malformed spec, an unknown agent or action, or an agent given twice.
    """
    from prcli.api import policy

    out: dict[int, Any] = {}
    given: dict[int, str] = {}
    for spec in specs or []:
        if "=" not in spec:
            raise PrcliError(f"--policy expects AGENT=ACTION, got {spec!r}")
        agent, action = spec.split("=", 1)
        i = game.agent_index(agent)
        if i in given:
            raise PrcliError(f"--policy gives {game.agents[i]} twice ({given[i]!r} and {spec!r}); give each agent one --policy")
        given[i] = spec
        try:
            out[i] = policy(game, i, action)
        except PrcliError as e:
            if not str(e).startswith("unknown action"):
                raise
            raise PrcliError(f"{e}, or 'random' (uniform) or 'default' (the game's own policy)") from None
    return out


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
