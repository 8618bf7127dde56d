"""Run directories: the one module that knows their layout, their names and how to load what is in them.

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
:mod:`prcli.train.model_files`): every loader below reads both kinds.

Every module that reads or writes one of these goes through :class:`RunDir`; the loaders below give a
run's policies (:func:`load_run_actors`), learned adversaries and critics (:func:`load_run_values`).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import yaml

from prcli.errors import PrcliError
from prcli.games import Game, load_game
from prcli.games.actors import Actor, FixedActionActor, GameDefaultActor, ModelActor, ValueFn
from prcli.games.base import check_kitchen_engine
from prcli.games.refs import env_slug
from prcli.train.config import TrainConfig, load_config
from prcli.train.model_files import load_ppo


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
        """A stateful reward hook's state (``power_estimator: distilled``: the power net and its replay)."""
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
    method = cfg.method if cfg.power_estimator == "counterfactual" else f"{cfg.method}-{cfg.power_estimator}"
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


def load_run_actors(run_dir: Path, kitchen_engine: str | None = None) -> tuple[TrainConfig, Game, dict[int, Actor]]:
    """Config, game and every agent's policy (trained model, or the game's policy for non-learners).

    The game steps with ``kitchen_engine``, default the run config's (``fast`` for runs that predate the key).
    """
    cfg = load_run_config(run_dir)
    game = cfg.load_game(kitchen_engine)
    actors: dict[int, Actor] = {i: GameDefaultActor(game, i) for i in range(game.num_agents)}
    learners = range(game.num_agents) if cfg.learners is None else [game.agent_index(n) for n in cfg.learners]
    for i in learners:
        path = RunDir(run_dir).model(agent_model_name(game.agents[i]))
        if not path.is_file():
            raise PrcliError(f"{run_dir}: no saved model for {game.agents[i]} ({path.name} missing); the run never checkpointed")
        try:
            actors[i] = ModelActor(load_ppo(path))
        except Exception as e:  # noqa: BLE001 - any unzip/unpickle failure means a corrupt file
            raise PrcliError(f"{path}: corrupt model file ({type(e).__name__})") from None
    return cfg, game, actors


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


def stochastic_eval_matches(run_dir: Path, episodes: int, samples: int) -> bool:
    """Whether the run's ``eval_stochastic.json`` exists and was made with these episodes and samples."""
    import json

    try:
        res = json.loads(RunDir(run_dir).eval_variant(None, True).read_text())
    except (OSError, ValueError):
        return False
    if res.get("episodes") != episodes:
        return False
    if res.get("evaluator") == "exact":  # an enumerable game: samples do not apply
        return True
    return (res.get("stochastic") or {}).get("samples", 1) == samples


def write_stochastic_eval(run_dir: Path, *, episodes: int, samples: int) -> Path:
    """``prcli eval RUN --stochastic --episodes E --samples M``'s file, ``eval_stochastic.json``, written into the run.

    ``samples`` applies to games evaluated by rollouts; an enumerable game's stochastic truth is exact and
    takes ``samples`` 1.
    """
    from prcli.evaluate.stochastic import ground_truth
    from prcli.io import atomic_write_json

    cfg, game, actors = load_run_actors(run_dir)
    res = ground_truth(
        game, actors, cfg.lam, stochastic=True, episodes=episodes, samples=samples if not game.enumerable else 1,
        aggregate=cfg.aggregate,
    )  # fmt: skip
    path = RunDir(run_dir).eval_variant(None, True)
    atomic_write_json(path, res)
    return path


def parse_policy_overrides(game: Game, specs: list[str]) -> dict[int, Actor]:
    """``agent=ACTION`` strings into fixed-action actors."""
    out: dict[int, Actor] = {}
    for spec in specs:
        if "=" not in spec:
            raise PrcliError(f"--policy expects AGENT=ACTION, got {spec!r}")
        agent, action = spec.split("=", 1)
        i = game.agent_index(agent)
        out[i] = FixedActionActor(game.action_index(i, action), game.num_actions(i))
    return out


def scripted_actors(game: Game, strategy: str) -> dict[int, Actor]:
    """Both chefs of a kitchen playing one of ``prcli.games.overcooked.scripted.STRATEGIES`` (e.g. ``one_shared``)."""
    if not game.is_kitchen:
        raise PrcliError(f"scripted strategies are for the Overcooked kitchens; {game.name!r} is not one")
    from prcli.games.overcooked.scripted import STRATEGIES

    if strategy not in STRATEGIES:
        raise PrcliError(f"unknown strategy {strategy!r}; expected one of {sorted(STRATEGIES)}")
    return dict(enumerate(STRATEGIES[strategy](game)))


def transfer_actors(cfg: TrainConfig, trained: Game, actors: dict[int, Actor], game: Game) -> dict[int, Actor]:
    """A run's policies acting in ``game`` (e.g. Close-Pot-Far-Pot chefs in the Explosion kitchen).

    The games must agree on agents, action counts and observation shapes; agents that did not learn
    play ``game``'s own policy.
    """
    same = trained.num_agents == game.num_agents and all(
        trained.num_actions(i) == game.num_actions(i) and trained.observation_shape(i) == game.observation_shape(i)
        for i in range(game.num_agents)
    )
    if not same:
        raise PrcliError(
            f"the run's policies were trained on {trained.name!r}; {game.name!r} has other agents, actions or observations"
        )
    learners = range(game.num_agents) if cfg.learners is None else [game.agent_index(n) for n in cfg.learners]
    out: dict[int, Actor] = {i: GameDefaultActor(game, i) for i in range(game.num_agents)}
    out.update({i: actors[i] for i in learners})
    return out


def resolve_actors(
    run_dir: Path | None,
    env: str | None,
    policy: list[str] | None,
    scripted: str | None,
    kitchen_engine: str | None = None,
) -> tuple[TrainConfig | None, Game, dict[int, Actor]]:
    """The policies a command evaluates: a run's models, or a game's default/scripted/fixed policies.

    ``kitchen_engine`` (default: the run config's, else ``fast``) is how a kitchen steps.
    """
    cfg: TrainConfig | None = None
    if kitchen_engine is not None:
        check_kitchen_engine(kitchen_engine)  # before any loading
    if run_dir is not None:
        cfg, game, actors = load_run_actors(run_dir, kitchen_engine)
        if env is not None and env != cfg.env:  # the run's policies in another game of the same shapes
            target = load_game(env, kitchen_engine=kitchen_engine or cfg.kitchen_engine, time_feature=cfg.time_feature)
            game, actors = target, transfer_actors(cfg, game, actors, target)
    elif env is not None:
        game = load_game(env, kitchen_engine=kitchen_engine)
        actors = {i: GameDefaultActor(game, i) for i in range(game.num_agents)}
    else:
        raise PrcliError("give a run directory, or --env GAME (with --scripted STRATEGY or --policy AGENT=ACTION)")
    if scripted is not None:
        actors.update(scripted_actors(game, scripted))
    actors.update(parse_policy_overrides(game, policy or []))
    return cfg, game, actors


def load_adversaries(run_dir: Path, game: Game) -> dict[tuple[int, int], Actor]:
    """The learned adversaries ``models/adversary_<j>_vs_<i>.zip`` a run saved, keyed ``(ego i, coplayer j)``."""
    out: dict[tuple[int, int], Actor] = {}
    for i, ego in enumerate(game.agents):
        for j, cop in enumerate(game.agents):
            path = RunDir(run_dir).model(adversary_model_name(cop, ego))
            if i == j or not path.is_file():
                continue
            try:
                out[(i, j)] = ModelActor(load_ppo(path))
            except Exception as e:  # noqa: BLE001 - any unzip/unpickle failure means a corrupt file
                raise PrcliError(f"{path}: corrupt model file ({type(e).__name__})") from None
    return out


def load_run_values(
    run_dir: Path, cfg: TrainConfig, game: Game, actors: Mapping[int, Actor], rng: np.random.Generator
) -> dict[int, ValueFn]:
    """Each learner's ``V`` as its PRIM hook used it: the PPO critic, the task-value net, or rollouts."""
    from prcli.train.values import CriticValue, RolloutValue

    learners = range(game.num_agents) if cfg.learners is None else [game.agent_index(n) for n in cfg.learners]
    out: dict[int, ValueFn] = {}
    for i in learners:
        if cfg.ablation.no_value_function:
            out[i] = RolloutValue(game, i, actors, cfg.ppo.gamma, rng)
        elif cfg.power_value == "task":
            import torch

            from prcli.train.task_value import TaskValueNet

            net = TaskValueNet(game, i, cfg.network.hidden, gamma=cfg.ppo.gamma)
            path = RunDir(run_dir).task_value(game.agents[i])
            try:
                net.net.load_state_dict(torch.load(path))
            except (OSError, RuntimeError, ValueError) as e:
                raise PrcliError(f"{path}: missing or corrupt task-value net ({type(e).__name__})") from None
            out[i] = net
        else:
            actor = actors[i]
            if not isinstance(actor, ModelActor):
                raise PrcliError(f"{run_dir}: {game.agents[i]} has no saved PPO model, so no critic to diagnose")
            out[i] = CriticValue(game, i, actor.model)
    return out


def load_run_adversaries(run_dir: Path, cfg: TrainConfig, game: Game, egos: Sequence[int]) -> dict[tuple[int, int], Actor] | None:
    """The adversaries the run's PRIM estimate used: learned (saved models), a fixed action, or None (exhaustive)."""
    pairs = [(i, j) for i in egos for j in game.coplayers(i)]
    if not cfg.uses_adversary and cfg.ablation.fixed_adversary_action is None:
        return None
    if (fixed := cfg.ablation.fixed_adversary_action) is not None:
        return {(i, j): FixedActionActor(game.action_index(j, fixed), game.num_actions(j)) for i, j in pairs}
    learned = load_adversaries(run_dir, game)
    names = {(i, j): adversary_model_name(game.agents[j], game.agents[i]) for i, j in pairs}
    missing = [RunDir(run_dir).model(names[p]).name for p in pairs if p not in learned]
    if missing:
        raise PrcliError(f"{run_dir}: a {cfg.method} run without its learned adversary ({missing[0]} missing in models/)")
    return {p: learned[p] for p in pairs}


def load_run_power_estimators(
    run_dir: Path, cfg: TrainConfig, game: Game, actors: Mapping[int, Actor], egos: Sequence[int]
) -> dict[int, Callable[[Sequence[Hashable], np.ndarray], np.ndarray]]:
    """Each ego's own power estimator for ``prcli diagnose``: PRIM's exact power, or its saved power net.

    Empty for the paper's counterfactual estimator (the diagnosis rebuilds it from the critic and the
    adversaries). ``(states, joint) -> power``; the exact estimator reads each state's time step.
    """
    if cfg.method != "prim" or cfg.power_estimator == "counterfactual":
        return {}
    out: dict[int, Callable[[Sequence[Hashable], np.ndarray], np.ndarray]] = {}
    for i in egos:
        if cfg.power_estimator == "exact":
            from prcli.evaluate.diagnose import state_time
            from prcli.train.methods.prim import ExactPowerReward

            hook = ExactPowerReward(cfg.lam, game, i, actors, np.random.default_rng(0), cfg.aggregate)

            def exact(states: Sequence[Hashable], joint: np.ndarray, h: ExactPowerReward = hook) -> np.ndarray:
                return h.power(np.array([state_time(s) for s in states]), states, joint)

            out[i] = exact
        else:
            from prcli.train.power_net import PowerNet

            path = RunDir(run_dir).reward_state(game.agents[i])
            if not path.is_file():
                raise PrcliError(f"{run_dir}: no {path.name} (the distilled power net) in models/")
            net = PowerNet(game, i, cfg.network.hidden)
            net.load_state_dict(torch.load(path, weights_only=False))
            out[i] = net.predict
    return out
