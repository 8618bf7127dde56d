"""``prcli games``, ``check``, ``solve``, ``equilibrium`` and ``plot payoffs``: the games and their exact answers."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from prcli.cli.common import (
    AggOpt,
    EgoOpt,
    ForceOpt,
    GameArg,
    GammaOpt,
    boundary,
    check_gamma,
    console,
    dumps_json,
    print_table,
)
from prcli.errors import PrcliError
from prcli.exact.state_space import DEFAULT_MAX_PAIRS, DEFAULT_MAX_STATES

MaxStatesOpt = Annotated[
    int,
    typer.Option(
        "--max-states",
        help="Refuse a game with more reachable states (counted first, breadth first, under every joint action).",
    ),
]


@boundary
def games_cmd() -> None:
    """List the games in envs/."""
    from prcli.games import list_games, load_game

    table = Table("name", "type", "agents", "actions", "horizon")
    for name, path in list_games().items():
        g = load_game(path)
        table.add_row(
            name,
            type(g).__name__,
            ", ".join(g.agents),
            " × ".join(str(g.num_actions(i)) for i in range(g.num_agents)),
            str(g.horizon),
        )
    print_table(table)


@boundary
def check_cmd(game: GameArg) -> None:
    """Run the conformance checks (PettingZoo parallel_api_test, seeding, pure transitions) on a game."""
    from prcli.games import load_game
    from prcli.games.checks import check_game

    g = load_game(game)
    try:
        check_game(g)
    except AssertionError as e:
        raise PrcliError(f"{game}: conformance check failed: {e}") from e
    console.print(f"{g.name}: all conformance checks passed")


@boundary
def solve_cmd(
    game: GameArg,
    lambdas: Annotated[list[float], typer.Option("--lambda", "-l", help="λ values (repeat the option).")],
    ego: EgoOpt = "0",
    lambda_max: Annotated[float | None, typer.Option(help="Search switch points in [0, λ_max] (default max(1, λ)).")] = None,
    aggregate: AggOpt = "mean",
    gamma: GammaOpt = 1.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables.")] = False,
    max_states: MaxStatesOpt = DEFAULT_MAX_STATES,
) -> None:
    """Exact task value, power and regularised objective of each pure ego action.

    The game's reachable states are counted first (breadth first, every joint action): past --max-states it
    refuses in one line, before any value is computed. Small games (matrix, coin division, Markov, tiny
    PettingZoo envs) fit; a kitchen does not: `prcli eval` gives its ground truth along a policy instead.
    """
    from prcli.exact.power import check_aggregate
    from prcli.exact.solve import solve
    from prcli.games import load_game

    g = load_game(game)
    sol = solve(
        g,
        lambdas,
        ego=ego,
        lambda_max=lambda_max,
        gamma=check_gamma(gamma),
        aggregate=check_aggregate(aggregate),
        max_states=max_states,
    )
    out = sol.to_json()
    if as_json:
        sys.stdout.write(dumps_json(out) + "\n")
        return
    for res in out["results"]:
        table = Table("action", "task", "power", "objective", title=f"{out['game']} — ego {out['ego']}, λ = {res['lambda']:g}")
        for a in sorted(res["actions"], key=lambda a: -a["objective"])[:15]:
            mark = " ★" if a["name"] == res["best_action"] else ""
            table.add_row(a["name"] + mark, f"{a['task']:.4g}", f"{a['power']:.4g}", f"{a['objective']:.4g}")
        if len(res["actions"]) > 15:
            table.caption = f"top 15 of {len(res['actions'])} actions"
        print_table(table)
    switches = ", ".join(f"λ={s['lambda']:.4g}: {s['from']}→{s['to']}" for s in out["switches"]) or "none"
    console.print(f"best action switches in [0, {out['lambda_max']:g}]: {switches}")
    console.print(f"non-dominated (task, power) actions: {', '.join(out['pareto'])}")


@boundary
def equilibrium_cmd(
    game: GameArg,
    lam: Annotated[float, typer.Option("--lambda", "-l", help="λ of the power-regularised objective.")],
    aggregate: AggOpt = "mean",
    gamma: GammaOpt = 1.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    max_states: MaxStatesOpt = DEFAULT_MAX_STATES,
    max_pairs: Annotated[
        int,
        typer.Option(
            "--max-pairs",
            help="Refuse a game with more (state, joint action) pairs at its non-terminal states (each a stage payoff).",
        ),
    ] = DEFAULT_MAX_PAIRS,
) -> None:
    """Find a pure power-regularising equilibrium (Definition 3) by backward induction, or say none is pure.

    The reachable states and their (state, joint action) pairs are counted first: past --max-states or
    --max-pairs it refuses in one line, before any stage is solved.
    """
    from prcli.errors import check_lambda
    from prcli.exact.equilibrium import describe_policy, find_pure_pre
    from prcli.exact.power import check_aggregate
    from prcli.games import load_game

    g = load_game(game)
    res = find_pure_pre(
        g,
        check_lambda(lam),
        gamma=check_gamma(gamma),
        aggregate=check_aggregate(aggregate),
        max_states=max_states,
        max_pairs=max_pairs,
    )
    out = {
        "game": g.name,
        "lambda": lam,
        "found": res.found,
        "definitive": res.definitive,
        "message": res.message,
        "values": dict(zip(g.agents, res.values, strict=True)) if res.values is not None else None,
        "policy": describe_policy(g, res) if res.found else None,
    }
    if as_json:
        sys.stdout.write(dumps_json(out) + "\n")
        return
    console.print(res.message)
    if res.found:
        for agent, table in describe_policy(g, res).items():
            console.print(f"  {agent}: " + ", ".join(f"{s} → {a}" for s, a in table.items()))


@boundary
def plot_payoffs_cmd(
    game: GameArg,
    ego: EgoOpt = "0",
    lambda_max: Annotated[float, typer.Option(help="Right end of the λ axis.")] = 1.0,
    aggregate: AggOpt = "mean",
    out: Annotated[Path, typer.Option(help="Directory for the PNGs.")] = Path("results/figures"),
    force: ForceOpt = False,
) -> None:
    """Each action's regularised value vs λ (Fig 2a/2b) and the task-vs-power Pareto frontier (Fig 2c).

    An existing figure with different content (e.g. a committed one in results/figures) is not replaced without --force.
    """
    from prcli.exact.power import check_aggregate
    from prcli.exact.solve import solve
    from prcli.games import load_game
    from prcli.io import no_clobber, wrote
    from prcli.report.payoff_plots import plot_payoffs

    g = load_game(game)
    sol = solve(g, [0.0], ego=ego, lambda_max=lambda_max, aggregate=check_aggregate(aggregate))
    with no_clobber(force):
        paths = plot_payoffs(sol, out, g)
    for path in paths:
        console.print(wrote(path), highlight=False)
