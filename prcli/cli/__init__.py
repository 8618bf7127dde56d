"""The ``prcli`` command line: a thin shell over the library with one error boundary."""

from __future__ import annotations

import json
import shlex
import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from prcli.errors import PrcliError

app = typer.Typer(
    help="Power regularisation in cooperative multi-agent RL (Li & Dennis, AAMAS 2023).",
    no_args_is_help=True,
    rich_markup_mode="rich",
    pretty_exceptions_enable=False,
)
plot_app = typer.Typer(help="Regenerate figures.", no_args_is_help=True)
app.add_typer(plot_app, name="plot")
console = Console()
err_console = Console(stderr=True)
F = TypeVar("F", bound=Callable[..., Any])

GameArg = Annotated[str, typer.Argument(help="A game name in envs/ (see `prcli games`) or a path to a game file.")]
EgoOpt = Annotated[str, typer.Option("--ego", help="Ego agent, by name or index.")]
AggOpt = Annotated[str, typer.Option("--aggregate", help="Combine power over co-players: mean | max | sum.")]
GammaOpt = Annotated[float, typer.Option("--gamma", help="Discount on task reward and power, in (0, 1].")]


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


def _check_gamma(gamma: float) -> float:
    if not 0 < gamma <= 1:
        raise PrcliError(f"gamma must be in (0, 1], got {gamma}")
    return gamma


@app.command("games")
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
    console.print(table)


@app.command("check")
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


@app.command("solve")
@boundary
def solve_cmd(
    game: GameArg,
    lambdas: Annotated[list[float], typer.Option("--lambda", "-l", help="λ values (repeat the option).")],
    ego: EgoOpt = "0",
    lambda_max: Annotated[float | None, typer.Option(help="Search switch points in [0, λ_max] (default max(1, λ)).")] = None,
    aggregate: AggOpt = "mean",
    gamma: GammaOpt = 1.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of tables.")] = False,
) -> None:
    """Exact task value, power and regularised objective of each pure ego action."""
    from prcli.exact.power import check_aggregate
    from prcli.exact.solve import solve
    from prcli.games import load_game

    sol = solve(
        load_game(game), lambdas, ego=ego, lambda_max=lambda_max, gamma=_check_gamma(gamma), aggregate=check_aggregate(aggregate)
    )
    out = sol.to_json()
    if as_json:
        sys.stdout.write(json.dumps(out) + "\n")
        return
    for res in out["results"]:
        table = Table("action", "task", "power", "objective", title=f"{out['game']} — ego {out['ego']}, λ = {res['lambda']:g}")
        for a in sorted(res["actions"], key=lambda a: -a["objective"])[:15]:
            mark = " ★" if a["name"] == res["best_action"] else ""
            table.add_row(a["name"] + mark, f"{a['task']:.4g}", f"{a['power']:.4g}", f"{a['objective']:.4g}")
        if len(res["actions"]) > 15:
            table.caption = f"top 15 of {len(res['actions'])} actions"
        console.print(table)
    switches = ", ".join(f"λ={s['lambda']:.4g}: {s['from']}→{s['to']}" for s in out["switches"]) or "none"
    console.print(f"best action switches in [0, {out['lambda_max']:g}]: {switches}")
    console.print(f"non-dominated (task, power) actions: {', '.join(out['pareto'])}")


@app.command("equilibrium")
@boundary
def equilibrium_cmd(
    game: GameArg,
    lam: Annotated[float, typer.Option("--lambda", "-l", help="λ of the power-regularised objective.")],
    aggregate: AggOpt = "mean",
    gamma: GammaOpt = 1.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Find a pure power-regularising equilibrium (Definition 3) by backward induction, or say none is pure."""
    from prcli.errors import check_lambda
    from prcli.exact.equilibrium import describe_policy, find_pure_pre
    from prcli.exact.power import check_aggregate
    from prcli.games import load_game

    g = load_game(game)
    res = find_pure_pre(g, check_lambda(lam), gamma=_check_gamma(gamma), aggregate=check_aggregate(aggregate))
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
        sys.stdout.write(json.dumps(out) + "\n")
        return
    console.print(res.message)
    if res.found:
        for agent, table in describe_policy(g, res).items():
            console.print(f"  {agent}: " + ", ".join(f"{s} → {a}" for s, a in table.items()))


@plot_app.command("payoffs")
@boundary
def plot_payoffs_cmd(
    game: GameArg,
    ego: EgoOpt = "0",
    lambda_max: Annotated[float, typer.Option(help="Right end of the λ axis.")] = 1.0,
    aggregate: AggOpt = "mean",
    out: Annotated[Path, typer.Option(help="Directory for the PNGs.")] = Path("results/figures"),
) -> None:
    """Each action's regularised value vs λ (Fig 2a/2b) and the task-vs-power Pareto frontier (Fig 2c)."""
    from prcli.exact.power import check_aggregate
    from prcli.exact.solve import solve
    from prcli.games import load_game
    from prcli.report.payoff_plots import plot_payoffs

    sol = solve(load_game(game), [0.0], ego=ego, lambda_max=lambda_max, aggregate=check_aggregate(aggregate))
    for path in plot_payoffs(sol, out):
        console.print(f"wrote {path}")


def _overrides(**kw: Any) -> dict[str, Any]:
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


@app.command("train")
@boundary
def train_cmd(
    env: Annotated[str | None, typer.Option("--env", help="Game name in envs/ or path to a game file.")] = None,
    method: Annotated[str | None, typer.Option("--method", help="baseline | sbpr | prim.")] = None,
    lam: Annotated[float | None, typer.Option("--lambda", help="λ (PRIM weight; SBPR injection probability).")] = None,
    seed: Annotated[int | None, typer.Option(help="Seed for every RNG.")] = None,
    steps: Annotated[int | None, typer.Option("--steps", help="Env steps per learning agent.")] = None,
    config: Annotated[Path | None, typer.Option("--config", help="YAML config in configs/ (CLI options override it).")] = None,
    out: Annotated[
        Path | None, typer.Option(help="Run directory (default results/runs/<env>__<method>__lam<λ>__seed<s>).")
    ] = None,
    resume: Annotated[Path | None, typer.Option(help="Continue the interrupted run in this directory.")] = None,
    no_adversary: Annotated[
        bool | None, typer.Option("--no-adversary", help="Ablation: exhaustive search instead of a learned adversary.")
    ] = None,
    no_adversary_norm: Annotated[
        bool | None, typer.Option("--no-adversary-norm", help="Ablation: adversary reward without V_i(s).")
    ] = None,
    no_value_function: Annotated[
        bool | None, typer.Option("--no-value-function", help="Ablation (PRIM): rollouts instead of the critic.")
    ] = None,
    adversary_action: Annotated[
        str | None, typer.Option("--adversary-action", help="Ablation: a fixed-action adversary (e.g. INTERACT).")
    ] = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train agents (and their adversaries) with the task-only baseline, SBPR or PRIM."""
    from prcli.errors import unknown_choice
    from prcli.train.config import default_config_for, load_config
    from prcli.train.methods import METHODS
    from prcli.train.rundir import run_name
    from prcli.train.trainer import resume_run, start_run

    if resume is not None:
        given = [env, method, lam, seed, steps, config, out, no_adversary, no_adversary_norm, no_value_function, adversary_action]
        if any(v is not None for v in given):
            raise PrcliError("--resume continues a run with its saved config; drop the other options")
        final = resume_run(resume, progress=progress)
        run_dir = resume
    else:
        if method is not None and method not in METHODS:
            raise unknown_choice("method", method, METHODS)
        if config is None and env is not None and (default := default_config_for(env)) is not None:
            config = default  # the game's own base config, e.g. configs/close_pot_far_pot.yaml (CNN, DR)
            console.print(f"using {config} as the base config for {env}")
        cfg = load_config(
            config,
            _overrides(
                **{
                    "env": env,
                    "method": method,
                    "lambda": lam,
                    "seed": seed,
                    "total_steps": steps,
                    "ablation.no_adversary": no_adversary,
                    "ablation.no_adversary_norm": no_adversary_norm,
                    "ablation.no_value_function": no_value_function,
                    "ablation.fixed_adversary_action": adversary_action,
                }
            ),
        )
        from prcli.games import load_game

        load_game(cfg.env)  # fail on an unknown game before creating anything
        run_dir = out if out is not None else Path("results/runs") / run_name(cfg)
        final = start_run(cfg, run_dir, progress=progress)
    console.print_json(data=final)
    console.print(f"run directory: {run_dir}")


@app.command("eval")
@boundary
def eval_cmd(
    run_dir: Annotated[Path | None, typer.Argument(help="A run directory written by `prcli train`.")] = None,
    env: Annotated[
        str | None,
        typer.Option("--env", help="Fixed policies on this game; with a run: its policies in this game."),
    ] = None,
    policy: Annotated[list[str] | None, typer.Option("--policy", help="AGENT=ACTION: that agent always plays ACTION.")] = None,
    scripted: Annotated[str | None, typer.Option(help="Kitchens: both chefs play a scripted strategy.")] = None,
    lam: Annotated[float | None, typer.Option("--lambda", help="λ for the PR objective (default: the run's).")] = None,
    episodes: Annotated[int, typer.Option(help="Episodes (the exact evaluator needs one).")] = 1,
    stochastic: Annotated[bool, typer.Option("--stochastic", help="Sample the policies instead of determinising them.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Ground-truth task reward, power on each agent and PR objective (Table 4's columns)."""
    from prcli.errors import check_lambda
    from prcli.evaluate.evaluation import evaluate
    from prcli.io import atomic_write_json
    from prcli.train.rundir import resolve_actors

    if episodes < 1:
        raise PrcliError(f"--episodes must be >= 1, got {episodes}")
    cfg, game, actors = resolve_actors(run_dir, env, policy, scripted)
    lam_value = (cfg.lam if cfg is not None else 0.0) if lam is None else lam
    aggregate = cfg.aggregate if cfg is not None else "mean"
    res = evaluate(
        game, actors, check_lambda(lam_value), deterministic=not stochastic, aggregate=aggregate, episodes=episodes
    ).to_json()
    if run_dir is not None:
        where = "" if cfg is None or game.name == cfg.env else f"{game.name}_"
        atomic_write_json(run_dir / f"eval_{where}{'stochastic' if stochastic else 'deterministic'}.json", res)
    if as_json:
        sys.stdout.write(json.dumps(res) + "\n")
        return
    table = Table(
        "agent",
        "task reward",
        "power on agent",
        "PR objective",
        "greedy first action",
        title=f"{game.name}: ground truth ({res['method']}), λ = {res['lambda']:g}",
    )
    for a in game.agents:
        table.add_row(
            a,
            f"{res['task_reward_per_agent'][a]:.4g}",
            f"{res['power'][a]:.4g}",
            f"{res['pr_objective'][a]:.4g}",
            res["greedy_actions"][a],
        )
    console.print(table)


@app.command("render")
@boundary
def render_cmd(
    run_dir: Annotated[Path | None, typer.Argument(help="A run directory written by `prcli train`.")] = None,
    env: Annotated[str | None, typer.Option("--env", help="Render scripted/fixed policies on this kitchen instead.")] = None,
    scripted: Annotated[
        str | None, typer.Option(help="Both chefs play a scripted strategy (assembly_line, one_shared, both_private).")
    ] = None,
    policy: Annotated[list[str] | None, typer.Option("--policy", help="AGENT=ACTION: that agent always plays ACTION.")] = None,
    out: Annotated[
        Path | None, typer.Option(help="Output directory (default RUN_DIR/render or results/renders/<game>_<strategy>).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed (matters only for stochastic parts).")] = 0,
) -> None:
    """An episode as PNG frames + GIF, each frame annotated with the step's ground-truth power on each agent."""
    from prcli.report.render import render_episode
    from prcli.train.rundir import resolve_actors

    cfg, game, actors = resolve_actors(run_dir, env, policy, scripted)
    if out is None:
        out = run_dir / "render" if run_dir is not None else Path("results/renders") / f"{game.name}_{scripted or 'policy'}"
    summary = render_episode(game, actors, out, aggregate=cfg.aggregate if cfg is not None else "mean", seed=seed)
    console.print(
        f"{summary['steps']} frames, task return {summary['task_return']:g}, power {summary['power_total']}; "
        f"peak power at step {summary['peak_power_step']}: {summary['peak_state']}"
    )
    console.print(f"wrote {out}/episode.gif, {out}/frame_*.png, {out}/power.json")


@app.command("validate")
@boundary
def validate_cmd(
    spec: Annotated[Path, typer.Argument(help="Validation grid (YAML).")] = Path("configs/small_games.yaml"),
    out: Annotated[Path, typer.Option(help="Markdown report (a .json twin is written beside it).")] = Path(
        "results/small_games.md"
    ),
    runs_dir: Annotated[Path, typer.Option(help="Where the grid's run directories go.")] = Path("results/runs/small_games"),
) -> None:
    """Train PRIM/SBPR on the small games and check the learned actions against `prcli solve`."""
    from prcli.experiments.validation import load_spec, validate, write_report

    rows = validate(load_spec(spec), runs_dir, log=console.print)
    command = f"prcli validate {spec}" + (f" --out {out}" if out != Path("results/small_games.md") else "")
    for path in write_report(rows, out, command):
        console.print(f"wrote {path}")
    bad = [r for r in rows if not r["match"]]
    console.print(f"{len(rows) - len(bad)}/{len(rows)} runs match the exact solution")


@app.command("demo")
@boundary
def demo_cmd(
    out: Annotated[Path, typer.Option(help="Directory for the demo's outputs.")] = Path("results/demo"),
) -> None:
    """The small default job (a few minutes): exact solve + figures, then train, eval and tabulate.

    Trains the task-only baseline, SBPR and PRIM at λ = 0.3 on the Larger Attack-Defense game
    (configs/larger_attack_defense.yaml), evaluates each with ground-truth power and writes a table
    of learned vs exact values; then one short PRIM iteration on the Close-Pot-Far-Pot kitchen, its
    ground truth and a rendered episode. Finished runs in OUT are reused, interrupted ones resumed.
    """
    from prcli.configs import find_config
    from prcli.exact.solve import solve
    from prcli.games import load_game
    from prcli.io import atomic_write_json, atomic_write_text
    from prcli.report.payoff_plots import plot_payoffs
    from prcli.train.config import load_config
    from prcli.train.rundir import run_name
    from prcli.train.trainer import run_or_reuse

    lambdas = [0.0, 0.1, 0.25, 0.5, 0.8]
    for name, ego in [("attack_defense", "0"), ("larger_attack_defense", "0"), ("coin_division", "P0")]:
        sol = solve(load_game(name), lambdas, ego=ego)
        path = atomic_write_json(out / f"solve_{name}.json", sol.to_json())
        console.print(f"[bold]{name}[/]: best " + ", ".join(f"λ={lam:g}→{sol.best(lam).name}" for lam in lambdas))
        for fig in plot_payoffs(sol, out / "figures"):
            console.print(f"  wrote {fig}")
        console.print(f"  wrote {path}")
    lam = 0.3
    exact = {a.name: a for a in solve(load_game("larger_attack_defense"), [lam]).actions}
    lines = [
        f"| method | greedy actions | task | power on player_0 | PR objective player_0 | exact best (λ={lam}) |",
        "|---|---|---|---|---|---|",
    ]
    for method in ["baseline", "sbpr", "prim"]:
        cfg = load_config(find_config("larger_attack_defense"), {"method": method, "lambda": lam})
        final, how = run_or_reuse(cfg, out / "runs" / run_name(cfg), progress=True)
        acts = final["greedy_actions"]
        lines.append(
            f"| {method} | {acts['player_0']}, {acts['player_1']} | {final['task_reward']:g} | "
            f"{final['power']['player_0']:g} | {final['pr_objective']['player_0']:g} | "
            f"B (objective {exact['B'].objective(lam):g}) |"
        )
        console.print(f"{method}: {how} → greedy {acts}, PR objective {final['pr_objective']}")
    table = "\n".join(lines) + "\n"
    atomic_write_text(out / "table.md", table)
    console.print(table)
    console.print(f"wrote {out / 'table.md'}")
    # The kitchen end to end: a (very) short PRIM run, its ground truth and a rendered episode.
    from prcli.report.render import render_episode
    from prcli.train.rundir import load_run_actors

    cfg = load_config(
        find_config("close_pot_far_pot"),
        {"method": "prim", "lambda": 0.25, "total_steps": 3360, "adversary_phase_steps": 512},
    )
    run_dir = out / "runs" / run_name(cfg)
    final, how = run_or_reuse(cfg, run_dir, progress=True)
    console.print(
        f"close_pot_far_pot prim: {how} → task {final['task_reward']:g}, power {final['power']} (untrained: a smoke run)"
    )
    _, game, actors = load_run_actors(run_dir)
    summary = render_episode(game, actors, run_dir / "render")
    console.print(f"rendered {summary['steps']} frames to {run_dir / 'render'}/episode.gif")


@app.command("stress-table")
@boundary
def stress_table_cmd(
    results: Annotated[list[Path], typer.Argument(help="`prcli stress --out` JSON files of one game (one per policy).")],
    out: Annotated[Path, typer.Option(help="Markdown file to write.")],
) -> None:
    """Tabulate stress results: rows = policies (methods), columns = fault models."""
    from prcli.io import atomic_write_text
    from prcli.report.stress_tables import load_results, stress_markdown

    loaded = load_results(results)
    command = "prcli stress-table " + " ".join(str(p) for p in results) + f" --out {out}"
    atomic_write_text(out, stress_markdown(loaded, command))
    console.print(f"wrote {out}")


@plot_app.command("stress")
@boundary
def plot_stress_cmd(
    results: Annotated[list[Path], typer.Argument(help="`prcli stress --out` JSON files named <game>__<policy>__<tag>.json.")],
    out: Annotated[Path, typer.Option(help="PNG to write.")],
) -> None:
    """Ego return vs random-fault probability q and vs adversarial deviation length k, one line per policy."""
    from prcli.report.stress_tables import load_results, plot_stress

    console.print(f"wrote {plot_stress(load_results(results), out)}")


def main() -> None:
    """Console-script entry point."""
    app()


from prcli.cli.stress import stress_cmd  # noqa: E402

app.command("stress")(stress_cmd)


@app.command("strategy")
@boundary
def strategy_cmd(
    path: Annotated[Path, typer.Argument(help="A kitchen run directory, or a directory of runs (a sweep's).")],
    out: Annotated[Path | None, typer.Option(help="Also write the markdown table here.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object per run.")] = False,
) -> None:
    """Kitchens: the strategy each run's determinised chefs play (assembly line / one shared / both private)."""
    from prcli.evaluate.strategy import read_strategy, strategy_table
    from prcli.games.overcooked import OvercookedGame
    from prcli.io import atomic_write_json, atomic_write_text
    from prcli.report.run_index import find_runs
    from prcli.train.rundir import load_run_actors

    # any run with saved models: a pilot stopped early has its checkpoint but no eval.json
    records = [r for r in find_runs(path, finished_only=False) if (r.run_dir / "models").is_dir()]
    if not records:
        raise PrcliError(f"no runs with saved models under {path}")
    readings = []
    for rec in records:
        _, game, actors = load_run_actors(rec.run_dir)
        if not isinstance(game, OvercookedGame):
            raise PrcliError(f"{rec.run_dir}: strategies are read in kitchens only, not in {game.name!r}")
        reading = read_strategy(game, actors)
        atomic_write_json(rec.run_dir / "strategy.json", reading.to_json())
        readings.append((rec.run_dir.name, rec.display, rec.seed, reading))
        if as_json:
            sys.stdout.write(json.dumps({"run": str(rec.run_dir), **reading.to_json()}) + "\n")
    text = strategy_table(readings)
    if out is not None:
        command = shlex.join(["prcli", "strategy", str(path), "--out", str(out)])
        header = f"# Strategies of the determinised chefs: {path}\n\nRegenerate with `{command}` (needs the runs' models).\n\n"
        atomic_write_text(out, header + text)
    if not as_json:
        sys.stdout.write(text)  # markdown as is: a console would wrap the long rows


# ---- experiment grids (issue 5): the commands live in prcli.cli.sweep, wrapped in this module's boundary ----
from prcli.cli.sweep import export_cmd, plot_adversary_cmd, plot_curves_cmd, sweep_cmd, table_cmd  # noqa: E402

app.command("sweep")(boundary(sweep_cmd))
app.command("table")(boundary(table_cmd))
app.command("export")(boundary(export_cmd))
plot_app.command("curves")(boundary(plot_curves_cmd))
plot_app.command("adversary")(boundary(plot_adversary_cmd))
