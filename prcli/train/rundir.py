"""Run directories: the one module that knows their layout and their names.

A run directory written by ``prcli train`` (or a sweep) holds::

    config.yaml         the resolved TrainConfig (``lambda`` spelled out); its presence makes it a run
    models/             the last checkpoint, swapped in atomically (models.tmp → models, models.old kept
                        for the instant between the two renames): agent_<agent>.zip,
                        adversary_<coplayer>_vs_<ego>.zip, task_value_<agent>.pt, reward_state_<agent>.pt
                        (a stateful reward hook's state: PRIM's distilled power net), reward_replay_<agent>.pt
                        (its label replay; resume only, not exported), state.json
    logs/<model>/       SB3's progress.csv and TensorBoard events, one directory per model
    metrics.jsonl       one row per iteration (training returns, power estimates, evaluations, timing)
    eval.json           the final ground-truth evaluation; its presence makes the run finished
    eval_*.json, strategy.json, render/, sweep_row.json, provenance.json
                        what later commands (``prcli eval``, ``strategy``, ``render``, ``sweep``) add

An exported run (``prcli export --models``, ``prcli sweep --export-dir``) has the same layout without
``logs/`` and ``models/state.json``, and its model zips are slim (no optimizer state,
:mod:`prcli.train.model_files`): every loader of a run reads both kinds.

Every module that reads or writes one of these goes through :class:`RunDir`; this module also names runs and
their models and reads a run's config and checkpoint progress. What is built from a run lives elsewhere: its
policies and adversaries in :mod:`prcli.train.run_actors`, its ``eval_stochastic.json`` in
:mod:`prcli.train.stochastic_eval`, its PRIM estimate for ``prcli diagnose`` in :mod:`prcli.train.run_estimators`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from prcli.errors import PrcliError
from prcli.games.refs import env_slug
from prcli.train.config import TrainConfig, load_config
from prcli.train.estimators import get_estimator

if TYPE_CHECKING:
    pass


@dataclass(frozen=True)
class RunDir:
    """The paths of one run directory (nothing is read or created by building one)."""

    path: Path

    @property
    def config(self) -> Path:
        return self.path / "config.yaml"

    @property
    def eval(self) -> Path:
        return self.path / "eval.json"

    @property
    def metrics(self) -> Path:
        return self.path / "metrics.jsonl"

    @property
    def models(self) -> Path:
        return self.path / "models"

    @property
    def models_tmp(self) -> Path:
        return self.path / "models.tmp"

    @property
    def models_old(self) -> Path:
        return self.path / "models.old"

    @property
    def strategy(self) -> Path:
        return self.path / "strategy.json"

    @property
    def sweep_row(self) -> Path:
        return self.path / "sweep_row.json"

    @property
    def provenance(self) -> Path:
        """Code commit, host, versions and times of a sweep's run (``prcli.experiments.provenance``)."""
        return self.path / "provenance.json"

    def logs(self, model_name: str) -> Path:
        """SB3's log directory of one model."""
        return self.path / "logs" / model_name

    def model(self, model_name: str, models: Path | None = None) -> Path:
        """A saved model's zip in ``models/`` (or another checkpoint directory)."""
        return (models or self.models) / f"{model_name}.zip"

    def task_value(self, agent: str, models: Path | None = None) -> Path:
        """A task-value net's weights (``power_value: task``)."""
        return (models or self.models) / f"task_value_{agent}.pt"

    def reward_state(self, agent: str, models: Path | None = None) -> Path:
        """A stateful reward hook's state (``power_estimator: distilled``: the power net)."""
        return (models or self.models) / f"reward_state_{agent}.pt"

    def reward_replay(self, agent: str, models: Path | None = None) -> Path:
        """A stateful reward hook's replay (resume only; ``prcli export`` leaves it out)."""
        return (models or self.models) / f"reward_replay_{agent}.pt"

    def state(self, models: Path | None = None) -> Path:
        """The trainer state of a checkpoint (iteration, step counts, elapsed time)."""
        return (models or self.models) / "state.json"

    def eval_variant(self, game: str | None, stochastic: bool) -> Path:
        """``prcli eval``'s output: ``eval_[<game>_]{deterministic,stochastic}.json``."""
        where = f"{game}_" if game else ""
        return self.path / f"eval_{where}{'stochastic' if stochastic else 'deterministic'}.json"

    @property
    def is_run(self) -> bool:
        return self.config.is_file()

    @property
    def is_finished(self) -> bool:
        return self.eval.is_file()

    @property
    def has_models(self) -> bool:
        return self.models.is_dir()


def agent_model_name(agent: str) -> str:
    """The name of an agent's model (its zip in ``models/`` and its ``logs/`` directory)."""
    return f"agent_{agent}"


def adversary_model_name(coplayer: str, ego: str) -> str:
    """The name of the adversary that plays ``coplayer`` against ``ego``."""
    return f"adversary_{coplayer}_vs_{ego}"


def run_name(cfg: TrainConfig) -> str:
    """``{env}__{method}__lam{λ}__seed{seed}`` (CleanRL-style, stable across sessions)."""
    return f"{env_slug(cfg.env)}__{cfg.method}__lam{cfg.lam:g}__seed{cfg.seed}"


def train_run_name(cfg: TrainConfig, config: Path | None, *, steps: int | None = None) -> str:
    """The run directory name of ``prcli train``: :func:`run_name`, tagged with what configured it.

    No tag for the game's shipped config (``configs/<game>.yaml``), ``__<config stem>`` for another
    config file, ``__defaults`` for the built-in defaults, and ``__steps<N>`` for ``steps``, a budget
    (env steps per agent) other than the config's, so that two different jobs never share a name.
    Sweeps and ``prcli validate`` name their runs themselves (unchanged).
    """
    env = env_slug(cfg.env)  # a file's stem; overcooked:NAME and module:factory made file-name safe
    if config is None:
        tag = "__defaults"
    elif Path(config).stem == env and Path(config).parent.name == "configs":
        tag = ""
    else:
        tag = f"__{Path(config).stem}"
    estimator = get_estimator(cfg.power_estimator).run_tag  # "exact" for ground_truth: the committed runs' names
    method = f"{cfg.method}-{estimator}" if estimator else cfg.method
    budget = "" if steps is None else f"__steps{steps}"
    lam = f"lam{cfg.lam:g}" if cfg.task_floor is None else f"floor{cfg.task_floor:g}"
    return f"{env}__{method}{tag}__{lam}__seed{cfg.seed}{budget}"


def load_run_config(run_dir: Path) -> TrainConfig:
    """The resolved config of a run directory (``PrcliError`` if missing or corrupt)."""
    if not run_dir.is_dir():
        raise PrcliError(f"run directory {str(run_dir)!r} does not exist")
    path = RunDir(run_dir).config
    if not path.is_file():
        raise PrcliError(f"{run_dir} is not a prcli run directory (no config.yaml)")
    try:
        yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise PrcliError(f"{path}: corrupt config ({str(e).splitlines()[0]})") from None
    return load_config(path)


def checkpoint_progress(run_dir: Path) -> tuple[int, int] | None:
    """(iterations done, iterations in all) of the run's last checkpoint; None without a readable one.

    The checkpoint a resume would load: ``models/``, or ``models.old`` when killed between the two renames.
    """
    import json

    layout = RunDir(run_dir)
    state_file = layout.state() if layout.models.is_dir() else layout.state(layout.models_old)
    try:
        state = json.loads(state_file.read_text())
        return int(state["iteration"]), int(state["iterations"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
