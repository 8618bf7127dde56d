"""``prcli train`` and ``prcli validate``: training runs, and the small-game grid checked against exact answers."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from prcli.cli.common import GAME_SPELLINGS, ForceOpt, boundary, config_overrides, console
from prcli.errors import PrcliError
from prcli.train.methods import METHODS

if TYPE_CHECKING:
    from prcli.train.config import TrainConfig


#: the job ``prcli train`` runs when neither --env nor --config is given: the paper's flagship kitchen
DEFAULT_ENV = "close_pot_far_pot"
#: the committed runs whose training times estimate a kitchen run's (the tables' current sweeps, current code)
TIMING_RUNS = {
    "close_pot_far_pot": "results/sweeps/table4_close_pot_far_pot_1200k",
    "explosion": "results/sweeps/table5_explosion_1200k",
}
#: the sweep configs that reproduce the paper's tables; a game's shipped config is the quick set-up
TABLE_CONFIGS = {
    "close_pot_far_pot": ("Table 4", "configs/table4_close_pot_far_pot.yaml"),
    "explosion": ("Table 5", "configs/table5_explosion.yaml"),
}


def run_time_estimate(cfg: TrainConfig) -> float | None:
    """Seconds a run of ``cfg`` takes on one free core, from the committed runs in :data:`TIMING_RUNS`; None if none apply.

    The one source of ``prcli train``'s "roughly N min" (and of the README's figure for the default job): the
    median training time per env step of that sweep's runs of the same method (PRIM's where it has none),
    times this run's steps. Ablations and other power estimators cost differently: no estimate.
    """
    import json
    import statistics

    from prcli.games.refs import is_overcooked_ref
    from prcli.io import REPO_ROOT

    sweep = TIMING_RUNS.get(Path(cfg.env).stem)
    if sweep is None and is_overcooked_ref(cfg.env):  # a package layout steps on the same engine: that kitchen's rate
        sweep = TIMING_RUNS["close_pot_far_pot"]
    ablated = any(cfg.ablation.model_dump().values())  # every ablation is off by default (False / None)
    if sweep is None or cfg.power_estimator != "counterfactual" or ablated:
        return None
    rates: list[float] = []
    for method in (cfg.method, "prim"):
        for f in sorted((REPO_ROOT / sweep).glob(f"{method}__*/eval.json")):
            t = json.loads(f.read_text()).get("training", {})
            steps = sum(t.get("env_steps", {}).values())
            if steps and t.get("elapsed_s"):
                rates.append(t["elapsed_s"] / steps)
        if rates:
            break
    if not rates:
        return None
    learners = 2 if cfg.learners is None else len(cfg.learners)
    return float(statistics.median(rates) * actual_steps(cfg) * learners)


def describe_run_time(seconds: float | None) -> str:
    """``", roughly 3 min on one core"``, ``", under a minute on one core"``, or "" without an estimate."""
    if seconds is None:
        return ""
    minutes = round(seconds / 60)
    return f", roughly {minutes} min on one core" if minutes >= 1 else ", under a minute on one core"


def _iteration_words(cfg: TrainConfig) -> str:
    """What one iteration's length comes from: agent_phase_steps, or the budget where it is shorter."""
    if cfg.phase_steps < cfg.agent_phase_steps:
        return f"the budget, as it is below agent_phase_steps {cfg.agent_phase_steps:,}"
    return f"agent_phase_steps {cfg.agent_phase_steps:,}"


def no_estimate_note(cfg: TrainConfig) -> str:
    """Why a PettingZoo env's first line has no time estimate (its step cost is its own); "" for other games."""
    from prcli.games.refs import is_factory_ref

    if not is_factory_ref(cfg.env):
        return ""
    return "; no time estimate (a PettingZoo env's steps cost what the env makes them: the progress bar shows the rate)"


def actual_steps(cfg: TrainConfig) -> int:
    """Env steps per learning agent the run will take: whole iterations of whole PPO rollouts."""
    rollout = cfg.ppo.n_steps * cfg.n_envs
    return cfg.iterations * -(-cfg.phase_steps // rollout) * rollout


#: the config keys ``prcli train``'s options set, by the option's name (errors in them name the option)
OPTION_KEYS = {
    "--env": "env",
    "--method": "method",
    "--lambda": "lambda",
    "--seed": "seed",
    "--steps": "total_steps",
    "--no-adversary": "ablation.no_adversary",
    "--no-adversary-norm": "ablation.no_adversary_norm",
    "--no-value-function": "ablation.no_value_function",
    "--adversary-action": "ablation.fixed_adversary_action",
    "--power-estimator": "power_estimator",
    "--init-policies": "init_policies",
    "--task-floor": "task_floor",
    "--task-reference": "task_reference",
}


def _quick_setup_note(cfg: TrainConfig, config: Path | None) -> str | None:
    """For a kitchen's shipped config: say that it is the quick set-up, and which config reproduces the table."""
    from prcli.train.config import default_config_for

    game = Path(cfg.env).stem
    if game not in TABLE_CONFIGS or config is None or default_config_for(game) != config:
        return None
    table, sweep = TABLE_CONFIGS[game]
    dr = "domain randomisation off" if cfg.dr_prob == 0 and cfg.dr_prob_final is None else "its domain randomisation"
    return (
        f"note: {config} is the quick set-up ({actual_steps(cfg):,} steps per agent, {dr}), not the procedure of "
        f"{table}; {sweep} reproduces {table}: `prcli sweep {sweep}`"
    )


def _interrupted(run_dir: Path, e: KeyboardInterrupt) -> typer.Exit:
    """Say where an interrupted run stands and how to continue it; the exit (130 for Ctrl-C, 143 for SIGTERM)."""
    from prcli.cli.common import err_console
    from prcli.train.runs import interruption_note

    err_console.print(interruption_note(run_dir), highlight=False, soft_wrap=True)
    return typer.Exit(code=getattr(e, "exit_code", 130))


@boundary
def train_cmd(
    env: Annotated[
        str | None,
        typer.Option(
            "--env",
            help=f"The game: {GAME_SPELLINGS}. Default: the config's env; with no --config either, "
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
            "happens). Default: the config's total_steps (241,920 for the kitchen, whose first line says roughly how "
            "long; 1,536-20,000 is plenty on the small games). A budget other than the config's gets its own run "
            "directory (__steps<N>).",
        ),
    ] = None,
    config: Annotated[Path | None, typer.Option("--config", help="YAML config in configs/ (CLI options override it).")] = None,
    out: Annotated[
        Path | None,
        typer.Option(
            help="Run directory. Default: results/runs/ and <env>__<method>, then __<config> for a config other "
            "than the game's shipped one (__defaults for none), __lam<λ>__seed<s>, and __steps<N> when --steps "
            "changes the config's budget."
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
            "ground-truth power of the current determinised policies; no adversary) | distilled (a power net trained on "
            "exact labels of a fraction of the steps). Default: the config's (counterfactual).",
        ),
    ] = None,
    init_policies: Annotated[
        str | None,
        typer.Option(
            "--init-policies",
            help="Start every learner from this run's policy of the same agent (actor and critic weights; a full or "
            "exported run directory; {seed} becomes the seed). Optimizer and schedules start fresh. Default: the "
            "config's (none: random weights).",
        ),
    ] = None,
    task_floor: Annotated[
        str | None,
        typer.Option(
            "--task-floor",
            help="PRIM/SBPR: keep the team's task return at or above this share (0-1] of a reference and lower the "
            "power as far as that allows; λ is then set every iteration (docs/methods.md, 'The task floor'), so --lambda "
            "is refused with it. The reference is the task before lambda_ramp_start, or --task-reference.",
        ),
    ] = None,
    task_reference: Annotated[
        str | None,
        typer.Option(
            "--task-reference",
            help="With --task-floor: the task return to keep a share of: a number, or a finished (e.g. baseline) run "
            "directory whose eval.json task is used. Default: the team's own before the penalty starts.",
        ),
    ] = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train agents (and their adversaries) with the task-only baseline, SBPR or PRIM.

    With neither --env nor --config: the paper's flagship kitchen (close_pot_far_pot), its shipped config.

    The first line says what runs, its budget and a rough time. Ctrl-C (or SIGTERM) stops it at any point; the
    last checkpoint is kept, and the message says how to continue (--resume).
    """
    from prcli.errors import sigterm_interrupts
    from prcli.train.runs import resume_run, start_run

    with sigterm_interrupts():
        if resume is not None:
            given = [
                env, method, lam, seed, steps, config, out, no_adversary, no_adversary_norm, no_value_function,
                adversary_action, power_estimator, init_policies, task_floor, task_reference,
            ]  # fmt: skip
            if any(v is not None for v in given):
                raise PrcliError("--resume continues a run with its saved config; drop the other options")
            run_dir = resume
            try:
                final = resume_run(resume, progress=progress)
            except KeyboardInterrupt as e:
                raise _interrupted(run_dir, e) from None
        else:
            options = {
                "--env": env, "--method": method, "--lambda": lam, "--seed": seed, "--steps": steps,
                "--no-adversary": no_adversary, "--no-adversary-norm": no_adversary_norm,
                "--no-value-function": no_value_function, "--adversary-action": adversary_action,
                "--power-estimator": power_estimator, "--init-policies": init_policies,
                "--task-floor": _floor_value(task_floor), "--task-reference": task_reference,
            }  # fmt: skip
            cfg, config, run_dir = _new_run(options, config, out)
            try:
                final = start_run(cfg, run_dir, progress=progress)
            except KeyboardInterrupt as e:
                raise _interrupted(run_dir, e) from None
    console.print_json(data=final)
    console.print(f"run directory: {run_dir}", soft_wrap=True)


def _floor_value(text: str | None) -> float | None:
    """``--task-floor``'s number (one line if it is none, or outside (0, 1])."""
    if text is None:
        return None
    try:
        floor = float(text)
    except ValueError:
        raise PrcliError(f"--task-floor: {text!r} is not a number; give a share of the reference in (0, 1], e.g. 0.9") from None
    if not 0 < floor <= 1:
        raise PrcliError(f"--task-floor: {floor:g} is outside (0, 1]; give a share of the reference, e.g. 0.9")
    return floor


def _new_run(options: dict[str, Any], config: Path | None, out: Path | None) -> tuple[TrainConfig, Path | None, Path]:
    """The config and run directory of a new ``prcli train`` run, announced (after the checks: nothing is written)."""
    from prcli.configs import merge_mappings
    from prcli.errors import plural, unknown_choice
    from prcli.games import load_game
    from prcli.train.config import default_config_for, load_config
    from prcli.train.kitchen_defaults import describe_source, kitchen_defaults
    from prcli.train.rundir import train_run_name
    from prcli.train.runs import refuse_existing_run

    method, env = options["--method"], options["--env"]
    if method is not None and method not in METHODS:
        raise unknown_choice("method", method, METHODS)
    flagship = env is None and config is None
    if config is None and (default := default_config_for(env or DEFAULT_ENV)) is not None:
        config = default  # the game's own base config, e.g. configs/close_pot_far_pot.yaml
    kitchen = kitchen_defaults(env) if config is None and env is not None else None  # a kitchen without a config
    given = {flag: value for flag, value in options.items() if value is not None}
    flags = {OPTION_KEYS[flag]: flag for flag in given}  # a bad value the user gave is blamed on the option
    if flagship:
        given["--env"] = DEFAULT_ENV
    overrides = config_overrides(**{OPTION_KEYS[flag]: value for flag, value in given.items()})
    overrides = merge_mappings(kitchen or {}, overrides)  # the kitchen set-up under the options given
    floor_lambda = PrcliError(
        "--lambda with a task floor: the floor sets λ during training; drop --lambda (or the floor, for a fixed λ)"
    )
    if "--task-floor" in given and "--lambda" in given:
        raise floor_lambda
    cfg = load_config(config, overrides, flags=flags)
    if cfg.task_floor is not None and "--lambda" in given:  # a floor from the config file
        raise floor_lambda
    game = load_game(cfg.env)  # fail on an unknown game before creating anything
    if problems := cfg.problems_with(game):  # what the config asks of the game that it lacks
        raise PrcliError(f"{config or cfg.env}: " + "; ".join(problems))
    actual = actual_steps(cfg)
    steps_tag = None
    if "--steps" in given:  # a budget other than the config's is another job: its own directory
        without = config_overrides(**{OPTION_KEYS[f]: v for f, v in given.items() if f != "--steps"})
        without = merge_mappings(kitchen or {}, without)
        if actual != actual_steps(load_config(config, without, flags=flags)):
            steps_tag = actual
    run_dir = out if out is not None else Path("results/runs") / train_run_name(cfg, config, steps=steps_tag)
    refuse_existing_run(run_dir)  # before the announcement: a refused run announces nothing
    source = f"config {config}" if config is not None else "built-in defaults (no configs/<game>.yaml)"
    if kitchen is not None:
        source = describe_source(cfg.env, game.horizon)
    what = f"{cfg.env} {cfg.method} λ={cfg.lam:g} seed {cfg.seed}"
    if flagship:
        what = f"no --env or --config: the paper's flagship kitchen, {what}"
    console.print(
        f"training {what} with {source}: {actual:,} env steps per agent ({plural(cfg.iterations, 'iteration')})"
        f"{describe_run_time(run_time_estimate(cfg)) or no_estimate_note(cfg)}",
        highlight=False,
        soft_wrap=True,
    )
    if settings := game.describe():  # e.g. a kitchen's horizon, cook times and rewards, and which are defaults
        console.print(settings, highlight=False, soft_wrap=True)
    if (note := _quick_setup_note(cfg, config)) is not None:
        console.print(note, highlight=False, soft_wrap=True)
    if actual != cfg.total_steps:
        console.print(
            f"note: {cfg.total_steps:,} steps round up to {actual:,} per agent: {plural(cfg.iterations, 'whole iteration')} "
            f"of {actual // cfg.iterations:,} ({_iteration_words(cfg)}, in whole PPO rollouts of "
            f"{cfg.ppo.n_steps} × {cfg.n_envs} envs = {cfg.ppo.n_steps * cfg.n_envs:,} steps)",
            highlight=False,
            soft_wrap=True,
        )
    return cfg, config, run_dir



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
