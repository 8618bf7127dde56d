"""``prcli eval``, ``render`` and ``strategy``: ground truth of trained, scripted or fixed policies."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from prcli.cli.common import ForceOpt, boundary, console, dumps_json, policy_overrides, print_table
from prcli.errors import PrcliError
from prcli.train.rundir import RunDir

if TYPE_CHECKING:
    from prcli.games.actors import Actor
    from prcli.games.base import Game


@boundary
def eval_cmd(
    run_dir: Annotated[Path | None, typer.Argument(help="A run directory written by `prcli train`.")] = None,
    env: Annotated[
        str | None,
        typer.Option("--env", help="Fixed policies on this game; with a run: its policies in this game."),
    ] = None,
    policy: Annotated[
        list[str] | None,
        typer.Option(
            "--policy",
            help="AGENT=ACTION: that agent always plays ACTION (a name or index); AGENT=random: uniform; "
            "AGENT=default: the game's own policy. Once per agent.",
        ),
    ] = None,
    scripted: Annotated[str | None, typer.Option(help="Kitchens: both chefs play a scripted strategy.")] = None,
    lam: Annotated[float | None, typer.Option("--lambda", help="λ for the PR objective (default: the run's).")] = None,
    episodes: Annotated[int, typer.Option(help="Episodes (the exact evaluator needs one).")] = 1,
    stochastic: Annotated[bool, typer.Option("--stochastic", help="Sample the policies instead of determinising them.")] = False,
    samples: Annotated[
        int,
        typer.Option(
            "--samples",
            help="With --stochastic on a rollout-evaluated game: rollouts per value (even, >= 2) for the bracketing "
            "estimator with 95% CIs (prcli/evaluate/stochastic.py); 1 = one rollout per branch (biased high).",
        ),
    ] = 1,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    kitchen_engine: Annotated[
        str | None,
        typer.Option(
            "--kitchen-engine",
            metavar="fast|simulator",
            help="Kitchens: step with prcli's fast engine or the overcooked simulator (the reference); "
            "same results. Default: the run's config, else fast.",
        ),
    ] = None,
) -> None:
    """Ground-truth task reward, power on each agent and PR objective (Table 4's columns)."""
    from prcli.errors import check_lambda
    from prcli.evaluate.stochastic import ground_truth
    from prcli.io import atomic_write_json
    from prcli.train.run_actors import resolve_actors

    if episodes < 1:
        raise PrcliError(f"--episodes must be >= 1, got {episodes}")
    cfg, game, actors = resolve_actors(run_dir, env, None, scripted, kitchen_engine)
    actors.update(policy_overrides(game, policy))
    if run_dir is None:
        _say_default_policies(game, actors)
    elif not RunDir(run_dir).is_finished:
        _warn_unfinished(run_dir)
    lam_value = (cfg.lam if cfg is not None else 0.0) if lam is None else lam
    aggregate = cfg.aggregate if cfg is not None else "mean"
    res = ground_truth(
        game, actors, check_lambda(lam_value), stochastic=stochastic, episodes=episodes, samples=samples, aggregate=aggregate
    )
    if run_dir is not None and RunDir(run_dir).is_finished:
        other_game = None if cfg is None or game.name == cfg.env else game.name
        atomic_write_json(RunDir(run_dir).eval_variant(other_game, stochastic), res)
    if as_json:
        sys.stdout.write(dumps_json(res) + "\n")
        return
    _print_eval_table(game, res, stochastic)
    if "stochastic" in res:
        est = res["stochastic"]
        extra = Table(
            "agent",
            "task reward",
            "power (plug-in, high)",
            "power (cross-fitted, low)",
            title=f"stochastic policies: {est['episodes']} episodes × {est['samples']} rollouts per value, ± 95% CI",
        )
        for a in game.agents:
            cells = [est[k][a] for k in ("task_reward", "power_plugin", "power_crossfit")]
            extra.add_row(a, *(f"{c['mean']:.4g} ± {c['ci95']:.2g}" for c in cells))
        print_table(extra)


def _print_eval_table(game: Game, res: dict[str, Any], stochastic: bool) -> None:
    """The ground-truth table: the determinised policies' (with each one's greedy first action), or the sampled ones'."""
    which = "stochastic (sampled) policies" if stochastic else "determinised policies"
    columns = ["agent", "task reward", "power on agent", "PR objective"] + ([] if stochastic else ["greedy first action"])
    table = Table(*columns, title=f"{game.name}: ground truth of the {which} ({res['evaluator']}), λ = {res['lambda']:g}")
    for a in game.agents:
        cells = [f"{res[k][a]:.4g}" for k in ("task_reward_per_agent", "power", "pr_objective")]
        table.add_row(a, *cells, *([] if stochastic else [res["greedy_actions"][a]]))
    print_table(table)


def _warn_unfinished(run_dir: Path) -> None:
    """An unfinished run is evaluated at its last checkpoint, and nothing is written into it (it would go stale)."""
    from prcli.cli.common import err_console
    from prcli.train.rundir import checkpoint_progress

    progress = checkpoint_progress(run_dir)
    at = f"iteration {progress[0]}/{progress[1]}" if progress is not None else "an unknown iteration"
    err_console.print(
        f"warning: {run_dir} is unfinished (no eval.json): evaluating its last checkpoint ({at}); nothing is written "
        "into the run directory (an eval file there would go stale when the run resumes); keep this one with "
        f"--json > FILE, or finish the run first (`prcli train --resume {run_dir}`)",
        highlight=False,
        soft_wrap=True,
    )


def _say_default_policies(game: Game, actors: dict[int, Actor]) -> None:
    """Name the agents that no --policy/--scripted fixed: they play the game file's own policy (on stderr)."""
    from prcli.cli.common import err_console
    from prcli.games.actors import GameDefaultActor
    from prcli.games.coins import CoinDivisionGame
    from prcli.games.markov import MarkovGame
    from prcli.games.matrix import MatrixGame

    left = [game.agents[i] for i, a in sorted(actors.items()) if isinstance(a, GameDefaultActor)]
    if left:
        who = ", ".join(left)
        from_file = isinstance(game, MatrixGame | CoinDivisionGame | MarkovGame)  # the games whose file can name one
        what = "its on_policy in the game file; uniform where it names none" if from_file else "uniform random"
        err_console.print(
            f"note: {who} {'plays' if len(left) == 1 else 'play'} the game's default policy ({what}); fix "
            f"{'it' if len(left) == 1 else 'them'} with --policy AGENT=ACTION",
            highlight=False,
            soft_wrap=True,
        )


@boundary
def render_cmd(
    run_dir: Annotated[Path | None, typer.Argument(help="A run directory written by `prcli train`.")] = None,
    env: Annotated[str | None, typer.Option("--env", help="Render scripted/fixed policies on this kitchen instead.")] = None,
    scripted: Annotated[
        str | None, typer.Option(help="Both chefs play a scripted strategy (assembly_line, one_shared, both_private).")
    ] = None,
    policy: Annotated[
        list[str] | None, typer.Option("--policy", help="AGENT=ACTION (or random, default): that agent's policy.")
    ] = None,
    out: Annotated[
        Path | None, typer.Option(help="Output directory (default RUN_DIR/render or results/renders/<game>_<strategy>).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed (matters only for stochastic parts).")] = 0,
    force: ForceOpt = False,
) -> None:
    """An episode as PNG frames + GIF, each frame annotated with the step's ground-truth power on each agent."""
    from prcli.io import no_clobber
    from prcli.report.render import render_episode
    from prcli.train.run_actors import resolve_actors

    cfg, game, actors = resolve_actors(run_dir, env, None, scripted)
    actors.update(policy_overrides(game, policy))
    if not game.is_kitchen:
        raise PrcliError(
            f"{game.name!r} is not an Overcooked kitchen: `prcli render` draws kitchens only; `prcli eval` gives this "
            "game's ground truth (task, power on each agent) and `prcli diagnose RUN_DIR` its power step by step"
        )
    if out is None:
        out = run_dir / "render" if run_dir is not None else Path("results/renders") / f"{game.name}_{scripted or 'policy'}"
    with no_clobber(force, hint="render elsewhere with --out"):
        summary = render_episode(game, actors, out, aggregate=cfg.aggregate if cfg is not None else "mean", seed=seed)
    console.print(
        f"{summary['steps']} frames, task return {summary['task_return']:g}, power {summary['power_total']}; "
        f"peak power at step {summary['peak_power_step']}: {summary['peak_state']}"
    )
    from prcli.io import wrote

    console.print(wrote(out / "episode.gif", f"{out}/episode.gif, {out}/frame_*.png, {out}/power.json"), highlight=False)


@boundary
def strategy_cmd(
    path: Annotated[Path, typer.Argument(help="A kitchen run directory, or a directory of runs (a sweep's).")],
    out: Annotated[Path | None, typer.Option(help="Also write the markdown table here.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object per run.")] = False,
    force: ForceOpt = False,
) -> None:
    """Kitchens: the strategy each run's determinised chefs play (assembly line / one shared / both private).

    Each run's reading is written to RUN/strategy.json (and the table to --out); an existing file with
    other content is not replaced without --force, and then nothing at all is written.
    """
    from prcli.evaluate.strategy import read_strategy, strategy_table
    from prcli.games.overcooked import OvercookedGame
    from prcli.io import atomic_write_json, atomic_write_text, no_clobber
    from prcli.report.run_index import find_runs
    from prcli.train.run_actors import load_run_actors

    # any run with saved models: a pilot stopped early has its checkpoint but no eval.json
    records = [r for r in find_runs(path, finished_only=False) if RunDir(r.run_dir).has_models]
    if not records:
        raise PrcliError(f"no runs with saved models under {path}")
    readings, lines = [], []
    with no_clobber(force, hint="write the table elsewhere with --out"):
        for rec in records:
            _, game, actors = load_run_actors(rec.run_dir)
            if not isinstance(game, OvercookedGame):
                raise PrcliError(
                    f"{rec.run_dir}: {game.name!r} is not an Overcooked kitchen: strategies (assembly line, one shared, "
                    f"both private) are read in kitchens only; `prcli eval {rec.run_dir}` gives its greedy first actions "
                    "and ground truth"
                )
            reading = read_strategy(game, actors)
            atomic_write_json(RunDir(rec.run_dir).strategy, reading.to_json())
            readings.append((rec.run_dir.name, rec.display, rec.seed, reading))
            lines.append(dumps_json({"run": str(rec.run_dir), **reading.to_json()}) + "\n")
        text = strategy_table(readings)
        if out is not None:
            command = shlex.join(["prcli", "strategy", str(path), "--out", str(out)])
            header = f"# Strategies of the determinised chefs: {path}\n\n"
            header += f"Regenerate with `{command}` (needs the runs' models).\n\n"
            atomic_write_text(out, header + text)
    # markdown as is: a console would wrap the long rows
    sys.stdout.write("".join(lines) if as_json else text)
