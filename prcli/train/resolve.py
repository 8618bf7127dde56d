"""One resolution of a training run's config: ``prcli train``, :func:`prcli.api.train` and sweeps.

A run's config is built in layers, each merged over the ones before it (:func:`layered`):

1. the built-in defaults (:class:`~prcli.train.config.TrainConfig`);
2. the config file: the one given, else the game's shipped ``configs/<game>.yaml``;
3. for a kitchen with neither, the kitchen set-up scaled to its horizon (:mod:`prcli.train.kitchen_defaults`);
4. the options given (``--lambda``, ``lam=``, ...). An option not given keeps the config's value.

With neither a game nor a config, the run is the paper's flagship kitchen (:data:`DEFAULT_ENV`) with its
shipped config. :func:`resolve_run_config` does all of this and names the run directory; ``prcli train``
and ``prcli.api.train`` both call it, so the same arguments give the same ``config.yaml``. A sweep's rows
are the same layers over the sweep's ``base`` (an explicit file; no shipped default, no kitchen set-up):
base, the sweep's ``overrides``, the row's keys, then the grid's method, λ and seed, merged by
:func:`layered`; sweeps name their runs ``<row>__lam<λ>__seed<s>`` themselves.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from prcli.config_files import merge_mappings
from prcli.errors import PrcliError
from prcli.games import Game
from prcli.train.config import TrainConfig

#: the game of a run given neither a game nor a config: the paper's flagship kitchen
DEFAULT_ENV = "close_pot_far_pot"


def layered(*layers: Mapping[str, Any]) -> dict[str, Any]:
    """Config data: the layers merged in order, each nested key of a later one over an earlier one's."""
    data: dict[str, Any] = {}
    for layer in layers:
        data = merge_mappings(data, dict(layer))
    return data


def actual_steps(cfg: TrainConfig) -> int:
    """Env steps per learning agent the run will take: whole iterations of whole PPO rollouts."""
    rollout = cfg.ppo.n_steps * cfg.n_envs
    return cfg.iterations * -(-cfg.phase_steps // rollout) * rollout


@dataclass(frozen=True)
class ResolvedRun:
    """A new run's resolved config, where it came from, and its run directory's name.

    Args:
        config: the config the run trains with (what its ``config.yaml`` holds).
        path: the config file under the options (None: the built-in defaults or the kitchen set-up).
        name: the run directory's name under ``results/runs/`` (:func:`~prcli.train.rundir.train_run_name`).
        game: the loaded game, checked against the config.
        kitchen: the kitchen set-up scaled to the game's horizon stood in for a config file.
        flagship: neither a game nor a config was given: :data:`DEFAULT_ENV` with its shipped config.
    """

    config: TrainConfig
    path: Path | None
    name: str
    game: Game
    kitchen: bool = False
    flagship: bool = False


def resolve_run_config(
    env: str | None = None,
    config: str | Path | None = None,
    *,
    steps: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    flags: Mapping[str, str] | None = None,
) -> ResolvedRun:
    """The config and run-directory name of a new run (nothing is written): the layers of the module docstring.

    Args:
        env: the game (any ``--env`` spelling); None: the config's, or :data:`DEFAULT_ENV` without a config.
        config: a YAML config; None: ``configs/<game>.yaml``, else for a kitchen its scaled set-up, else the
            built-in defaults.
        steps: env steps per learning agent (``total_steps``); None: the config's. A budget whose rounded
            steps differ from the config's gets its own name (``__steps<N>``).
        overrides: further config keys, nested as in the YAML (``{"lambda": 0.5, "ablation": {...}}``).
        flags: the name the caller gave each dotted key by (``{"lambda": "--lambda"}``): an error in a value
            given names it instead of the config file.
    """
    from prcli.errors import unknown_choice
    from prcli.games import load_game
    from prcli.train.config import default_config_for, load_config
    from prcli.train.kitchen_defaults import kitchen_defaults
    from prcli.train.methods import METHODS
    from prcli.train.rundir import train_run_name

    flags = dict(flags or {})
    options = dict(overrides or {})
    if (method := options.get("method")) is not None and method not in METHODS:
        raise unknown_choice("method", method, METHODS)
    flagship = env is None and config is None
    path = Path(config) if config is not None else default_config_for(env or DEFAULT_ENV)
    kitchen = kitchen_defaults(env) if path is None and env is not None else None  # a kitchen without a config
    if env is not None or flagship:
        options["env"] = env or DEFAULT_ENV
    lam_name = flags.get("lambda", "lambda")
    floor_lambda = PrcliError(
        f"{lam_name} with a task floor: the floor sets λ during training; drop {lam_name} (or the floor, for a fixed λ)"
    )
    if "task_floor" in options and "lambda" in options:
        raise floor_lambda

    def load(budget: int | None) -> TrainConfig:
        given = options if budget is None else {**options, "total_steps": budget}
        return load_config(path, layered(kitchen or {}, given), flags=flags)

    cfg = load(steps)
    if cfg.task_floor is not None and "lambda" in options:  # a floor from the config file
        raise floor_lambda
    game = load_game(cfg.env)  # fail on an unknown game before creating anything
    if problems := cfg.problems_with(game):  # what the config asks of the game that it lacks
        raise PrcliError(f"{path or cfg.env}: " + "; ".join(problems))
    tag = None
    if steps is not None and actual_steps(cfg) != actual_steps(load(None)):  # another budget: another job
        tag = actual_steps(cfg)
    name = train_run_name(cfg, path, steps=tag)
    return ResolvedRun(cfg, path, name, game, kitchen=kitchen is not None, flagship=flagship)
