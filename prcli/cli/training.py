"""``prcli train`` and ``prcli validate``: training runs, and the small-game grid checked against exact answers."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from prcli.cli.common import ForceOpt, boundary, config_overrides, console
from prcli.errors import PrcliError
from prcli.train.methods import METHODS

if TYPE_CHECKING:
    from prcli.train.config import TrainConfig


#: the job ``prcli train`` runs when neither --env nor --config is given: the paper's flagship kitchen
DEFAULT_ENV = "close_pot_far_pot"


def _estimate(cfg: TrainConfig) -> str:
    """A rough wall time for a kitchen run on one core, from the committed Table 4 runs; "" if none apply."""
    import json
    import statistics

    from prcli.io import REPO_ROOT

    if Path(cfg.env).stem != DEFAULT_ENV:
        return ""
    sweep = REPO_ROOT / "results" / "sweeps" / "table4_close_pot_far_pot"
    rates = []
    for method in (cfg.method, "prim"):
        for f in sorted(sweep.glob(f"{method}__*/eval.json")):
            t = json.loads(f.read_text()).get("training", {})
            steps = sum(t.get("env_steps", {}).values())
            if steps and t.get("elapsed_s"):
                rates.append(t["elapsed_s"] / steps)
        if rates:
            break
    if not rates:
        return ""
    learners = 2 if cfg.learners is None else len(cfg.learners)
    minutes = statistics.median(rates) * _actual_steps(cfg) * learners / 60
    return f", roughly {minutes:.0f} min on one core" if minutes >= 1 else ", under a minute"


def _actual_steps(cfg: TrainConfig) -> int:
    """Env steps per learning agent the run will take: whole iterations of whole PPO rollouts."""
    rollout = cfg.ppo.n_steps * cfg.n_envs
    return cfg.iterations * -(-cfg.phase_steps // rollout) * rollout


@boundary
def train_cmd(
    env: Annotated[
        str | None,
        typer.Option(
            "--env",
            help=f"Game name in envs/ or path to a game file. Default: the config's env; with no --config either, "
            f"{DEFAULT_ENV} (the flagship kitchen) and its shipped config.",
        ),
    ] = None,
    method: Annotated[
        str | None, typer.Option("--method", help=f"{' | '.join(METHODS)}. Default: the config's (prim).")
    ] = None,
    lam: Annotated[
        float | None,
        typer.Option(
            "--lambda", help="λ (PRIM weight; SBPR injection probability). Default: the config's (0.25 in the shipped configs)."
        ),
    ] = None,
    seed: Annotated[int | None, typer.Option(help="Seed for every RNG. Default: the config's (0).")] = None,
    steps: Annotated[
        int | None,
        typer.Option(
            "--steps",
            help="Env steps per learning agent, rounded up to whole iterations (agent_phase_steps each, said when it "
            "happens). Default: the config's total_steps (241,920 for the kitchen, ~10 min per run; 1,536-20,000 "
            "is plenty on the small games).",
        ),
    ] = None,
    config: Annotated[Path | None, typer.Option("--config", help="YAML config in configs/ (CLI options override it).")] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            help="Run directory (default results/runs/<env>__<method>[__<config>|__defaults]__lam<λ>__seed<s>: "
            "no tag for the game's shipped config)."
        ),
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
    power_estimator: Annotated[
        str | None,
        typer.Option(
            "--power-estimator",
            help="PRIM: counterfactual (the paper: one counterfactual step, critic + learned adversary) | exact (the "
            "ground-truth power of the current determinised policies; no adversary). Default: the config's (counterfactual).",
        ),
    ] = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train agents (and their adversaries) with the task-only baseline, SBPR or PRIM.

    With neither --env nor --config: the paper's flagship kitchen (close_pot_far_pot), its shipped config.

    The first line says what runs, its budget and a rough time.
    """
    from prcli.errors import unknown_choice
    from prcli.train.config import default_config_for, load_config
    from prcli.train.rundir import train_run_name
    from prcli.train.runs import resume_run, start_run

    if resume is not None:
        given = [
            env, method, lam, seed, steps, config, out, no_adversary, no_adversary_norm, no_value_function, adversary_action,
            power_estimator,
        ]  # fmt: skip
        if any(v is not None for v in given):
            raise PrcliError("--resume continues a run with its saved config; drop the other options")
        final = resume_run(resume, progress=progress)
        run_dir = resume
    else:
        if method is not None and method not in METHODS:
            raise unknown_choice("method", method, METHODS)
        flagship = env is None and config is None
        if config is None and (default := default_config_for(env or DEFAULT_ENV)) is not None:
            config = default  # the game's own base config, e.g. configs/close_pot_far_pot.yaml (CNN, DR)
        cfg = load_config(
            config,
            config_overrides(
                **{
                    "env": env or (DEFAULT_ENV if flagship else None),
                    "method": method,
                    "lambda": lam,
                    "seed": seed,
                    "total_steps": steps,
                    "ablation.no_adversary": no_adversary,
                    "ablation.no_adversary_norm": no_adversary_norm,
                    "ablation.no_value_function": no_value_function,
                    "ablation.fixed_adversary_action": adversary_action,
                    "power_estimator": power_estimator,
                }
            ),
        )
        from prcli.games import load_game

        load_game(cfg.env)  # fail on an unknown game before creating anything
        actual = _actual_steps(cfg)
        source = f"config {config}" if config is not None else "built-in defaults (no configs/<game>.yaml)"
        what = f"{cfg.env} {cfg.method} λ={cfg.lam:g} seed {cfg.seed}"
        if flagship:
            what = f"no --env or --config: the paper's flagship kitchen, {what}"
        console.print(
            f"training {what} with {source}: {actual:,} env steps per agent ({cfg.iterations} iterations){_estimate(cfg)}",
            highlight=False,
            soft_wrap=True,
        )
        if actual != cfg.total_steps:
            console.print(
                f"note: {cfg.total_steps:,} steps round up to {actual:,} per agent: {cfg.iterations} whole iterations of "
                f"{actual // cfg.iterations:,} (agent_phase_steps {cfg.agent_phase_steps:,} in whole PPO rollouts of "
                f"{cfg.ppo.n_steps} × {cfg.n_envs} envs)",
                highlight=False,
                soft_wrap=True,
            )
        run_dir = out if out is not None else Path("results/runs") / train_run_name(cfg, config)
        final = start_run(cfg, run_dir, progress=progress)
    console.print_json(data=final)
    console.print(f"run directory: {run_dir}", soft_wrap=True)


@boundary
def validate_cmd(
    spec: Annotated[Path, typer.Argument(help="Validation grid (YAML).")] = Path("configs/small_games.yaml"),
    out: Annotated[Path, typer.Option(help="Markdown report (a .json twin is written beside it).")] = Path(
        "results/small_games.md"
    ),
    runs_dir: Annotated[Path, typer.Option(help="Where the grid's run directories go.")] = Path("results/runs/small_games"),
    force: ForceOpt = False,
) -> None:
    """Train PRIM/SBPR on the small games and check the learned actions against `prcli solve`.

    A report that differs from an existing one (e.g. the committed results/small_games.md) is not
    written without --force; the runs stay in --runs-dir either way.
    """
    from prcli.experiments.validation import load_spec, validate, write_report
    from prcli.io import no_clobber, wrote

    if out.exists() and not force:  # say so before the (long) training, not only after it
        console.print(f"{out} exists: it is replaced only if the new report is identical, or with --force", highlight=False)
    rows = validate(load_spec(spec), runs_dir, log=console.print)
    command = f"prcli validate {spec}" + (f" --out {out}" if out != Path("results/small_games.md") else "")
    with no_clobber(force, hint=f"the new report differs from {out}; write it elsewhere with --out"):
        paths = write_report(rows, out, command)
    for path in paths:
        console.print(wrote(path), highlight=False)
    bad = [r for r in rows if not r["match"]]
    console.print(f"{len(rows) - len(bad)}/{len(rows)} runs match the exact solution")
