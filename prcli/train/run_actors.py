"""The policies that commands play: a run's saved models as actors, in its own game or another, or a game's own.

:func:`load_run_actors` gives a run's config, game and policies (its learners' PPO models, the game's policy for
the others) and :func:`load_adversaries` its learned adversaries; :func:`resolve_actors` is what ``prcli eval``,
``render`` and ``stress`` play: a run's policies (moved to another game of the same shapes by
:func:`transfer_actors`), or a game's default policies, with a kitchen's scripted chefs
(:func:`~prcli.games.overcooked.scripted.scripted_actors`) and fixed actions (``--policy AGENT=ACTION``,
:func:`parse_policy_overrides`) over them.
"""

from __future__ import annotations

from pathlib import Path

from prcli.errors import PrcliError
from prcli.games import Game, load_game
from prcli.games.actors import Actor, FixedActionActor, GameDefaultActor, ModelActor
from prcli.games.base import check_kitchen_engine
from prcli.train.config import TrainConfig
from prcli.train.model_files import load_ppo
from prcli.train.rundir import RunDir, adversary_model_name, agent_model_name, load_run_config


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
        from prcli.games.overcooked.scripted import scripted_actors  # on demand: it builds on the kitchens

        actors.update(scripted_actors(game, scripted))
    actors.update(parse_policy_overrides(game, policy or []))
    return cfg, game, actors
