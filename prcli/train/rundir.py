"""Run directories: naming, loading their config and policies for evaluation."""

from __future__ import annotations

from pathlib import Path

import yaml
from stable_baselines3 import PPO

from prcli.errors import PrcliError
from prcli.exact.actors import Actor, FixedActionActor, GameDefaultActor, ModelActor
from prcli.games import Game, load_game
from prcli.train.config import TrainConfig, load_config


def run_name(cfg: TrainConfig) -> str:
    """``{env}__{method}__lam{λ}__seed{seed}`` (CleanRL-style, stable across sessions)."""
    return f"{Path(cfg.env).stem}__{cfg.method}__lam{cfg.lam:g}__seed{cfg.seed}"


def train_run_name(cfg: TrainConfig, config: Path | None) -> str:
    """The run directory name of ``prcli train``: :func:`run_name`, tagged with what configured it.

    No tag for the game's shipped config (``configs/<game>.yaml``), ``__<config stem>`` for another
    config file, ``__defaults`` for the built-in defaults, so that two different jobs never share a name.
    Sweeps and ``prcli validate`` name their runs themselves (unchanged).
    """
    env = Path(cfg.env).stem
    if config is None:
        tag = "__defaults"
    elif Path(config).stem == env and Path(config).parent.name == "configs":
        tag = ""
    else:
        tag = f"__{Path(config).stem}"
    return f"{env}__{cfg.method}{tag}__lam{cfg.lam:g}__seed{cfg.seed}"


def load_run_config(run_dir: Path) -> TrainConfig:
    """The resolved config of a run directory (``PrcliError`` if missing or corrupt)."""
    if not run_dir.is_dir():
        raise PrcliError(f"run directory {str(run_dir)!r} does not exist")
    path = run_dir / "config.yaml"
    if not path.is_file():
        raise PrcliError(f"{run_dir} is not a prcli run directory (no config.yaml)")
    try:
        yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise PrcliError(f"{path}: corrupt config ({str(e).splitlines()[0]})") from None
    return load_config(path)


def load_run_actors(run_dir: Path) -> tuple[TrainConfig, Game, dict[int, Actor]]:
    """Config, game and every agent's policy (trained model, or the game's policy for non-learners)."""
    cfg = load_run_config(run_dir)
    game = load_game(cfg.env)
    actors: dict[int, Actor] = {i: GameDefaultActor(game, i) for i in range(game.num_agents)}
    learners = range(game.num_agents) if cfg.learners is None else [game.agent_index(n) for n in cfg.learners]
    for i in learners:
        path = run_dir / "models" / f"agent_{game.agents[i]}.zip"
        if not path.is_file():
            raise PrcliError(f"{run_dir}: no saved model for {game.agents[i]} ({path.name} missing); the run never checkpointed")
        try:
            actors[i] = ModelActor(PPO.load(path, device="cpu"))
        except Exception as e:  # noqa: BLE001 - any unzip/unpickle failure means a corrupt file
            raise PrcliError(f"{path}: corrupt model file ({type(e).__name__})") from None
    return cfg, game, actors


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
    """Both chefs of a kitchen playing one of ``prcli.games.scripted.STRATEGIES`` (e.g. ``one_shared``)."""
    if not game.is_kitchen:
        raise PrcliError(f"scripted strategies are for the Overcooked kitchens; {game.name!r} is not one")
    from prcli.games.scripted import STRATEGIES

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
    run_dir: Path | None, env: str | None, policy: list[str] | None, scripted: str | None
) -> tuple[TrainConfig | None, Game, dict[int, Actor]]:
    """The policies a command evaluates: a run's models, or a game's default/scripted/fixed policies."""
    cfg: TrainConfig | None = None
    if run_dir is not None:
        cfg, game, actors = load_run_actors(run_dir)
        if env is not None and env != cfg.env:  # the run's policies in another game of the same shapes
            target = load_game(env)
            game, actors = target, transfer_actors(cfg, game, actors, target)
    elif env is not None:
        game = load_game(env)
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
            path = run_dir / "models" / f"adversary_{cop}_vs_{ego}.zip"
            if i == j or not path.is_file():
                continue
            try:
                out[(i, j)] = ModelActor(PPO.load(path, device="cpu"))
            except Exception as e:  # noqa: BLE001 - any unzip/unpickle failure means a corrupt file
                raise PrcliError(f"{path}: corrupt model file ({type(e).__name__})") from None
    return out
