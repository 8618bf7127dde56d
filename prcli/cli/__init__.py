"""The ``prcli`` command line: a thin shell over the library, every command registered here.

Each command group lives in one module of this package (``games``, ``training``, ``evaluation``,
``stress``, ``sweep``, ``diagnose``, ``demo``) and raises :class:`~prcli.errors.PrcliError` on bad input; the
shared :func:`~prcli.cli.common.boundary` turns that into one line on stderr and exit code 2.
"""

from __future__ import annotations

import typer

from prcli.cli.common import boundary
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
plot_app = typer.Typer(help="Regenerate figures.", no_args_is_help=True)
app.add_typer(plot_app, name="plot")

app.command("games")(games_cmd)
app.command("check")(check_cmd)
app.command("solve")(solve_cmd)
app.command("equilibrium")(equilibrium_cmd)
app.command("train")(train_cmd)
app.command("eval")(eval_cmd)
app.command("render")(render_cmd)
app.command("validate")(validate_cmd)
app.command("demo")(demo_cmd)
app.command("stress-table")(stress_table_cmd)
app.command("stress")(stress_cmd)
app.command("strategy")(strategy_cmd)
app.command("diagnose")(diagnose_cmd)
app.command("diagnose-table")(diagnose_table_cmd)
app.command("sweep")(boundary(sweep_cmd))
app.command("table")(boundary(table_cmd))
app.command("export")(boundary(export_cmd))
plot_app.command("payoffs")(plot_payoffs_cmd)
plot_app.command("stress")(plot_stress_cmd)
plot_app.command("curves")(boundary(plot_curves_cmd))
plot_app.command("adversary")(boundary(plot_adversary_cmd))


def main() -> None:
    """Console-script entry point."""
    app()


__all__ = ["app", "main"]
