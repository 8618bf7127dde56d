"""The ``prcli`` command line: a thin shell over the library, every command registered here.

Each command group lives in one module of this package (``games``, ``training``, ``evaluation``,
``stress``, ``sweep``, ``atlas``, ``diagnose``, ``demo``) and raises :class:`~prcli.errors.PrcliError` on bad input; the
shared :func:`~prcli.cli.common.boundary` turns that into one line on stderr and exit code 2.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import typer

from prcli.cli.atlas import atlas_cmd
from prcli.cli.common import boundary, help_text, one_line_usage_errors
from prcli.cli.demo import demo_cmd
from prcli.cli.diagnose import diagnose_cmd, diagnose_table_cmd
from prcli.cli.evaluation import eval_cmd, render_cmd, strategy_cmd
from prcli.cli.games import check_cmd, equilibrium_cmd, games_cmd, plot_payoffs_cmd, solve_cmd
from prcli.cli.stress import plot_stress_cmd, stress_cmd, stress_table_cmd
from prcli.cli.sweep import export_cmd, plot_adversary_cmd, plot_curves_cmd, sweep_cmd, table_cmd
from prcli.cli.training import train_cmd, validate_cmd

app = typer.Typer(
    help="Power regularisation in cooperative multi-agent RL (Li & Dennis, AAMAS 2023).",
    no_args_is_help=True,
    rich_markup_mode="rich",
    pretty_exceptions_enable=False,
)
one_line_usage_errors()
plot_app = typer.Typer(help="Regenerate figures.", no_args_is_help=True)
app.add_typer(plot_app, name="plot")


def _register(group: typer.Typer, name: str, fn: Callable[..., Any]) -> None:
    """``group.command(name)(fn)``, with the docstring's paragraphs unwrapped for ``--help``."""
    group.command(name, help=help_text(fn))(fn)


_register(app, "games", games_cmd)
_register(app, "check", check_cmd)
_register(app, "solve", solve_cmd)
_register(app, "equilibrium", equilibrium_cmd)
_register(app, "train", train_cmd)
_register(app, "eval", eval_cmd)
_register(app, "render", render_cmd)
_register(app, "validate", validate_cmd)
_register(app, "demo", demo_cmd)
_register(app, "stress-table", stress_table_cmd)
_register(app, "stress", stress_cmd)
_register(app, "strategy", strategy_cmd)
_register(app, "diagnose", diagnose_cmd)
_register(app, "diagnose-table", diagnose_table_cmd)
_register(app, "sweep", boundary(sweep_cmd))
_register(app, "table", boundary(table_cmd))
_register(app, "atlas", atlas_cmd)
_register(app, "export", boundary(export_cmd))
_register(plot_app, "payoffs", plot_payoffs_cmd)
_register(plot_app, "stress", plot_stress_cmd)
_register(plot_app, "curves", boundary(plot_curves_cmd))
_register(plot_app, "adversary", boundary(plot_adversary_cmd))


def main() -> None:
    """Console-script entry point."""
    app()


__all__ = ["app", "main"]
