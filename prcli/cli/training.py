"""``prcli train`` and ``prcli validate``: training runs, and the small-game grid checked against exact answers."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass
from functools import wraps
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, get_type_hints

import typer

from prcli.cli.common import ForceOpt, boundary, config_overrides, console
from prcli.errors import PrcliError
from prcli.train.resolve import DEFAULT_ENV, actual_steps, resolve_run_config

if TYPE_CHECKING:
    from prcli.train.config import TrainConfig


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


def _floor_value(text: str) -> float:
    """``--task-floor``'s number (one line if it is none, or outside (0, 1])."""
    try:
        floor = float(text)
    except ValueError:
        raise PrcliError(f"--task-floor: {text!r} is not a number; give a share of the reference in (0, 1], e.g. 0.9") from None
    if not 0 < floor <= 1:
        raise PrcliError(f"--task-floor: {floor:g} is outside (0, 1]; give a share of the reference, e.g. 0.9")
    return floor


def _shown(value: Any) -> str:
    """A built-in default as ``--help`` shows it: ``0.25``, ``20,000``, ``off``, ``none``."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, int):
        return f"{value:,}"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _field(key: str) -> tuple[str, str, Any]:
    """The TrainConfig field behind a dotted config key: its Python name, description and built-in default."""
    from prcli.train.config import TrainConfig

    node: Any = TrainConfig.model_validate({})
    *parents, leaf = key.split(".")
    for part in parents:
        node = getattr(node, part)
    fields = type(node).model_fields
    name = next(n for n, f in fields.items() if leaf in (n, f.alias))
    return name, fields[name].description or "", getattr(node, name)


@dataclass(frozen=True)
class ConfigFlag:
    """A ``prcli train`` option that sets one config key, declared once in :data:`CONFIG_FLAGS`.

    Its ``--help`` is the config field's description, the default (the config's value, with the built-in
    default in parentheses, or the ``default`` sentence given), then the option's own ``note``. ``parse``
    turns what typer read into the config's value (a :class:`PrcliError` of one line if it cannot).
    """

    flag: str
    key: str
    type: type
    note: str = ""
    default: str | None = None
    parse: Callable[[Any], Any] | None = None

    @property
    def param(self) -> str:
        """The function parameter typer fills: the field's Python name (``lam`` for ``lambda``)."""
        return _field(self.key)[0]

    @property
    def help(self) -> str:
        _, description, builtin = _field(self.key)
        description = description if description.endswith(".") else description + "."
        default = self.default or f"Default: the config's ({_shown(builtin)})."
        return " ".join(part for part in (description, default, self.note) if part)

    def parameter(self) -> inspect.Parameter:
        annotation = Annotated[self.type | None, typer.Option(self.flag, help=self.help)]  # type: ignore[name-defined]
        return inspect.Parameter(self.param, inspect.Parameter.KEYWORD_ONLY, default=None, annotation=annotation)


#: ``prcli train``'s options that set config keys: option, dotted config key, type (and its own words)
CONFIG_FLAGS = (
    ConfigFlag(
        "--env", "env", str,
        default=f"Default: the config's env; with no --config either, {DEFAULT_ENV} (the flagship kitchen) and its "
        "shipped config.",
    ),
    ConfigFlag("--method", "method", str),
    ConfigFlag("--lambda", "lambda", float),
    ConfigFlag("--seed", "seed", int),
    ConfigFlag(
        "--steps", "total_steps", int,
        note="The budget is rounded up to whole iterations (agent_phase_steps each, said when it happens); a "
        "budget other than the config's gets its own run directory (__steps<N>). The first line says roughly how "
        "long a kitchen run takes; 1,536-20,000 is plenty on the small games.",
    ),
    ConfigFlag("--no-adversary", "ablation.no_adversary", bool, note="An ablation."),
    ConfigFlag("--no-adversary-norm", "ablation.no_adversary_norm", bool, note="An ablation."),
    ConfigFlag("--no-value-function", "ablation.no_value_function", bool, note="An ablation."),
    ConfigFlag("--adversary-action", "ablation.fixed_adversary_action", str, note="An ablation, e.g. INTERACT."),
    ConfigFlag("--power-estimator", "power_estimator", str),
    ConfigFlag("--init-policies", "init_policies", str),
    ConfigFlag("--task-floor", "task_floor", str, note="With it, --lambda is refused.", parse=_floor_value),
    ConfigFlag("--task-reference", "task_reference", str),
)  # fmt: skip
#: the config keys ``prcli train``'s options set, by the option's name (errors in them name the option)
OPTION_KEYS = {f.flag: f.key for f in CONFIG_FLAGS}


def with_config_flags(fn: Callable[..., None]) -> Callable[..., None]:
    """Give ``fn`` one typer option per :data:`CONFIG_FLAGS` entry, before its own parameters.

    ``fn``'s first parameter receives ``{option: value}`` of every config option (None: not given, else
    parsed); typer sees the options' parameters followed by ``fn``'s other ones.
    """
    hints = get_type_hints(fn, include_extras=True)
    own = list(inspect.signature(fn).parameters.values())[1:]
    params = [f.parameter() for f in CONFIG_FLAGS] + [
        p.replace(kind=inspect.Parameter.KEYWORD_ONLY, annotation=hints[p.name]) for p in own
    ]

    @wraps(fn)
    def command(**kwargs: Any) -> None:
        values = {}
        for f in CONFIG_FLAGS:
            value = kwargs.pop(f.param)
            values[f.flag] = f.parse(value) if f.parse is not None and value is not None else value
        fn(values, **kwargs)

    del command.__wrapped__  # typer reads the signature below, not fn's
    command.__signature__ = inspect.Signature(params, return_annotation=None)  # type: ignore[attr-defined]
    command.__annotations__ = {p.name: p.annotation for p in params} | {"return": None}
    return command


@boundary
@with_config_flags
def train_cmd(
    options: dict[str, Any],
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
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Train agents (and their adversaries) with the task-only baseline, SBPR or PRIM.

    With neither --env nor --config: the paper's flagship kitchen (close_pot_far_pot), its shipped config. An
    option not given takes the config's value; the built-in default is in parentheses.

    The first line says what runs, its budget and a rough time. Ctrl-C (or SIGTERM) stops it at any point; the
    last checkpoint is kept, and the message says how to continue (--resume).
    """
    from prcli.errors import sigterm_interrupts
    from prcli.train.runs import resume_run, start_run

    with sigterm_interrupts():
        if resume is not None:
            if any(v is not None for v in [*options.values(), config, out]):
                raise PrcliError("--resume continues a run with its saved config; drop the other options")
            run_dir = resume
            try:
                final = resume_run(resume, progress=progress)
            except KeyboardInterrupt as e:
                raise _interrupted(run_dir, e) from None
        else:
            cfg, config, run_dir = _new_run(options, config, out)
            try:
                final = start_run(cfg, run_dir, progress=progress)
            except KeyboardInterrupt as e:
                raise _interrupted(run_dir, e) from None
    console.print_json(data=final)
    console.print(f"run directory: {run_dir}", soft_wrap=True)


def _new_run(options: dict[str, Any], config: Path | None, out: Path | None) -> tuple[TrainConfig, Path | None, Path]:
    """The config and run directory of a new ``prcli train`` run, announced (after the checks: nothing is written).

    ``options``: ``{option: value}`` (None: not given); the config is :func:`~prcli.train.resolve.resolve_run_config`'s.
    """
    from prcli.errors import plural
    from prcli.train.kitchen_defaults import describe_source
    from prcli.train.runs import refuse_existing_run

    given = {OPTION_KEYS[flag]: value for flag, value in options.items() if value is not None}
    flags = {OPTION_KEYS[flag]: flag for flag, value in options.items() if value is not None}
    env, steps = given.pop("env", None), given.pop("total_steps", None)
    run = resolve_run_config(env, config, steps=steps, overrides=config_overrides(**given), flags=flags)
    cfg, config, game = run.config, run.path, run.game
    actual = actual_steps(cfg)
    run_dir = out if out is not None else Path("results/runs") / run.name
    refuse_existing_run(run_dir)  # before the announcement: a refused run announces nothing
    source = f"config {config}" if config is not None else "built-in defaults (no configs/<game>.yaml)"
    if run.kitchen:
        source = describe_source(cfg.env, game.horizon)
    what = f"{cfg.env} {cfg.method} λ={cfg.lam:g} seed {cfg.seed}"
    if run.flagship:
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
