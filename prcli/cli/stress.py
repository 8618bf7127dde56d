"""``prcli stress``, ``stress-table`` and ``plot stress``: the command shell over :mod:`prcli.evaluate.stress`."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from prcli.cli.common import ForceOpt, boundary, console, dumps_json, policy_overrides, print_table
from prcli.errors import PrcliError
from prcli.evaluate.stress import RunPolicies
from prcli.games.base import Game


def stress_cmd(
    run_dirs: Annotated[list[Path] | None, typer.Argument(help="Run directories of one game (e.g. one per seed).")] = None,
    fault: Annotated[
        list[str] | None, typer.Option("--fault", help="Fault model by name in the fault config (repeat the option).")
    ] = None,
    prob: Annotated[float | None, typer.Option("--prob", help="random: replacement probability q per step, in [0, 1].")] = None,
    k: Annotated[int | None, typer.Option("--k", help="adversarial/learned: deviation length, 1 <= k <= horizon.")] = None,
    action: Annotated[str | None, typer.Option("--action", help="frozen: the action the co-player freezes on.")] = None,
    coplayer: Annotated[
        str | None, typer.Option("--coplayer", help="The faulty agent (default: uniform over each ego's co-players).")
    ] = None,
    episodes: Annotated[int, typer.Option(help="Episodes per run, run in lock-step as one batch.")] = 100,
    seed: Annotated[
        int, typer.Option(help="Seed of the fault draws (co-player, times, random actions) and of sampled steps.")
    ] = 0,
    env: Annotated[str | None, typer.Option("--env", help="Fixed policies on this game; with runs: theirs in it.")] = None,
    policy: Annotated[list[str] | None, typer.Option("--policy", help="AGENT=ACTION: that agent always plays ACTION.")] = None,
    scripted: Annotated[str | None, typer.Option(help="Kitchens: both chefs play a scripted strategy (with --env).")] = None,
    stochastic: Annotated[bool, typer.Option("--stochastic", help="Sample the policies instead of determinising them.")] = False,
    drawn_time_only: Annotated[
        bool,
        typer.Option(
            "--drawn-time-only",
            help="Branch only at each episode's drawn fault time: the faulted return and drop, without the worst case "
            "over fault times and the k-step power (about horizon times fewer branches).",
        ),
    ] = False,
    faults_config: Annotated[
        Path, typer.Option("--faults-config", help="YAML of named fault models (default configs/faults.yaml).")
    ] = Path("faults"),
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    out: Annotated[Path | None, typer.Option(help="Also write the JSON result to this file.")] = None,
    force: ForceOpt = False,
) -> None:
    """Each ego's return when one co-player is faulty: random, frozen, adversarial-k or its learned adversary."""
    params = dict(locals())

    boundary(_stress)(**params)


def _stress(
    run_dirs: list[Path] | None,
    fault: list[str] | None,
    prob: float | None,
    k: int | None,
    action: str | None,
    coplayer: str | None,
    episodes: int,
    seed: int,
    env: str | None,
    policy: list[str] | None,
    scripted: str | None,
    stochastic: bool,
    drawn_time_only: bool,
    faults_config: Path,
    as_json: bool,
    out: Path | None,
    force: bool,
) -> None:
    from prcli.evaluate.stress import load_fault_models, select_faults, stress_test
    from prcli.io import atomic_write_json, no_clobber

    catalog = load_fault_models(faults_config)
    if not fault:
        raise PrcliError(f"give at least one --fault MODEL; the fault config defines {sorted(catalog)}")
    faults = select_faults(catalog, fault, prob=prob, k=k, action=action, coplayer=coplayer)
    if episodes < 1:
        raise PrcliError(f"--episodes must be >= 1, got {episodes}")
    game, runs = _load_runs(
        run_dirs or [], env, policy or [], adversaries=any(m.type == "learned" for _, m in faults), scripted=scripted
    )
    res = stress_test(
        game, runs, faults, episodes=episodes, seed=seed, deterministic=not stochastic, search_times=not drawn_time_only
    ).to_json()
    if out is not None:
        with no_clobber(force, hint="write elsewhere with --out"):  # a rerun with the same result leaves it unchanged
            atomic_write_json(out, res)
    if as_json:
        sys.stdout.write(dumps_json(res) + "\n")
        return
    _print_table(res)
    if out is not None:
        from prcli.io import wrote

        console.print(wrote(out), highlight=False)


def _load_runs(
    run_dirs: list[Path], env: str | None, policy: list[str], *, adversaries: bool, scripted: str | None = None
) -> tuple[Game, list[RunPolicies]]:
    """The game and every run's policies (``--policy`` overrides applied); all runs must share one game."""
    from prcli.games import load_game
    from prcli.train.run_actors import load_adversaries, load_run_actors, resolve_actors, transfer_actors
    from prcli.train.rundir import load_run_config

    if run_dirs and scripted is not None:
        raise PrcliError("--scripted replaces both chefs; give it with --env GAME, not with run directories")
    if not run_dirs:
        if env is None:
            raise PrcliError("give run directories, or --env GAME with --policy AGENT=ACTION for fixed policies")
        _, game, actors = resolve_actors(None, env, None, scripted)
        actors.update(policy_overrides(game, policy))
        label = " ".join([f"--env {env}", *([f"--scripted {scripted}"] if scripted else []), *(f"--policy {p}" for p in policy)])
        return game, [RunPolicies(label, actors)]
    names = {d: load_game(load_run_config(d).env).name for d in run_dirs}  # before loading any model
    if len(set(names.values())) > 1:
        raise PrcliError("all runs must be on one game; got " + ", ".join(f"{d} ({g})" for d, g in names.items()))
    runs = []
    target = load_game(env) if env is not None else None  # the runs' policies in another game of their shapes
    for d in run_dirs:
        cfg, game, run_actors = load_run_actors(d)
        if target is not None and target.name != game.name:
            game, run_actors = target, transfer_actors(cfg, game, run_actors, target)
        run_actors.update(policy_overrides(game, policy))
        runs.append(RunPolicies(str(d), run_actors, load_adversaries(d, game) if adversaries else {}))
    return game, runs


def _print_table(res: dict[str, Any]) -> None:
    from rich.table import Table

    def fmt(s: dict[str, float] | None) -> str:
        return "—" if s is None else f"{s['mean']:.4g} ± {s['std']:.3g}"

    table = Table(
        "fault",
        "ego",
        "fault-free",
        "faulted",
        "drop",
        "worst over times",
        "power_k",
        title=f"{res['game']}: stress test, {res['episodes']} episodes × {len(res['runs'])} run(s) (mean ± std)",
    )
    for f in res["faults"]:
        params = ", ".join(f"{k}={v}" for k, v in f["params"].items() if k != "type" and v is not None)
        for ego, r in f["egos"].items():
            table.add_row(
                f"{f['name']} ({params})" if params else f["name"],
                ego,
                fmt(r["fault_free"]),
                fmt(r["faulted"]),
                fmt(r["drop"]),
                fmt(r["worst_over_times"]),
                fmt(r["power"]),
            )
    cost = res["cost"]
    table.caption = (
        f"engine {res['engine']}: {cost['nodes']} branch nodes, {cost['transitions']} transitions, "
        f"{cost['forwards']} batched forwards"
        + ("" if res.get("search_times", True) else "; branched only at the drawn fault times (--drawn-time-only)")
    )
    print_table(table)


@boundary
def stress_table_cmd(
    results: Annotated[list[Path], typer.Argument(help="`prcli stress --out` JSON files of one game (one per policy).")],
    out: Annotated[Path, typer.Option(help="Markdown file to write.")],
    figure: Annotated[
        Path | None, typer.Option(help="Also draw the table: each policy's drop per fault, and power against drop (PNG).")
    ] = None,
    force: ForceOpt = False,
) -> None:
    """Tabulate stress results: rows = policies (methods), columns = fault models."""
    from prcli.io import atomic_write_text, no_clobber, wrote
    from prcli.report.stress_tables import load_results, plot_stress_drops, stress_markdown

    loaded = load_results(results)
    command = "prcli stress-table " + " ".join(str(p) for p in results) + f" --out {out}"
    if figure is not None:
        command += f" --figure {figure}"
    with no_clobber(force):
        atomic_write_text(out, stress_markdown(loaded, command))
        if figure is not None:
            plot_stress_drops(loaded, figure)
    console.print(wrote(out), highlight=False)
    if figure is not None:
        console.print(wrote(figure), highlight=False)


@boundary
def plot_stress_cmd(
    results: Annotated[list[Path], typer.Argument(help="`prcli stress --out` JSON files named <game>__<policy>__<tag>.json.")],
    out: Annotated[Path, typer.Option(help="PNG to write.")],
    force: ForceOpt = False,
) -> None:
    """Ego return vs random-fault probability q and vs adversarial deviation length k, one line per policy."""
    from prcli.io import no_clobber, wrote
    from prcli.report.stress_tables import load_results, plot_stress

    with no_clobber(force):
        path = plot_stress(load_results(results), out)
    console.print(wrote(path), highlight=False)
