"""prcli from Python: load a game, measure the power of given policies, train the baseline, SBPR or PRIM.

The same jobs as ``prcli check``/``eval``/``train``, with the same games, configs and run directories::

    import prcli.api as pr

    game = pr.load("overcooked:cramped_room")  # envs/ name, game file, overcooked:LAYOUT or module:factory
    res = pr.evaluate(game, {"player_0": "STAY", "player_1": "random"}, lam=0.25)
    print(res.task_reward, res.power)  # ground truth: task reward and power on each agent
    run = pr.train("attack_defense", method="prim", lam=0.25, steps=2_000, out="results/runs/ad_prim")
    print(pr.evaluate(run.game, run.policies, lam=0.25).pr_objective)

A policy is given per agent (by name or index) as: an action name or index (always that action);
``"random"`` (uniform; an action of that name wins); ``None`` or ``"default"`` (the game's own behaviour,
uniform unless the game file says otherwise); an SB3 model; anything with ``probs(states, obs)`` (an
:class:`~prcli.games.actors.Actor`); anything with SB3's ``predict(obs, deterministic=True)``; or a function
from one observation to an action index. Agents left out play the game's default.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from prcli.errors import PrcliError, check_lambda
from prcli.evaluate.evaluation import EvalResult
from prcli.evaluate.evaluation import evaluate as _evaluate
from prcli.games import Game, load_game
from prcli.games.actors import Actor, FixedActionActor, GameDefaultActor, ModelActor, UniformActor
from prcli.games.checks import check_game
from prcli.train.config import TrainConfig

__all__ = ["EvalResult", "Run", "check", "evaluate", "load", "load_run", "policy", "train"]


def _typed(value: Any, name: str, kinds: type | tuple[type, ...], what: str) -> Any:
    """``value`` if it is one of ``kinds`` (never a bool for a number), else ``PrcliError`` naming the argument."""
    allowed = kinds if isinstance(kinds, tuple) else (kinds,)
    if isinstance(value, allowed) and not (isinstance(value, bool) and bool not in allowed):
        return value
    raise PrcliError(f"{name} must be {what}, got {type(value).__name__} {value!r}")


def _number(value: Any, name: str) -> float:
    """A real number (int or float, not a string or bool), for λ and the like."""
    return float(_typed(value, name, (int, float, np.integer, np.floating), "a number"))


def _count(value: Any, name: str) -> int:
    """An int (not a string, float or bool), for steps, seeds and episodes."""
    return int(_typed(value, name, (int, np.integer), "an int"))


def load(env: str | Path | Game) -> Game:
    """A game by any ``--env`` spelling (:mod:`prcli.games.refs`); a :class:`Game` passes through."""
    if isinstance(env, Game):
        return env
    return load_game(_typed(env, "env", (str, Path), "a game name, a game file's path, overcooked:LAYOUT or module:factory"))


def check(env: str | Path | Game) -> Game:
    """:func:`load` and run ``prcli check``'s conformance checks (``AssertionError`` names a failure)."""
    game = load(env)
    check_game(game)
    return game


class _Predictor:
    """An object with SB3's ``predict(obs, deterministic=True)``, or a function of one observation, as an Actor."""

    def __init__(self, fn: Callable[[np.ndarray], Any], n_actions: int) -> None:
        self.fn, self.eye = fn, np.eye(n_actions)

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        return np.stack([self.eye[int(np.asarray(self.fn(o)).reshape(-1)[0])] for o in obs])


def policy(game: Game, agent: str | int, spec: Any) -> Actor:
    """One agent's policy as an :class:`~prcli.games.actors.Actor` (the forms are in the module docstring)."""
    i = game.agent_index(agent)
    n = game.num_actions(i)
    if spec is None or (isinstance(spec, str) and spec == "default" and "default" not in game.action_names(i)):
        return GameDefaultActor(game, i)
    if isinstance(spec, str) and spec == "random" and "random" not in game.action_names(i):
        return UniformActor(n)
    if isinstance(spec, str | int | np.integer) and not isinstance(spec, bool):
        return FixedActionActor(game.action_index(i, spec if isinstance(spec, str) else int(spec)), n)
    from stable_baselines3.common.base_class import BaseAlgorithm

    if isinstance(spec, BaseAlgorithm):
        return ModelActor(spec)
    if callable(getattr(spec, "probs", None)):
        return spec  # type: ignore[no-any-return]
    if callable(getattr(spec, "predict", None)):
        return _Predictor(lambda o: spec.predict(o, deterministic=True)[0], n)
    if callable(spec):
        return _Predictor(spec, n)
    raise PrcliError(
        f"policy for {game.agents[i]}: {spec!r} is none of: an action name or index, 'random', 'default', an SB3 model, "
        "an Actor (probs), a predictor (predict) or a function of an observation"
    )


def evaluate(
    env: str | Path | Game,
    policies: Mapping[str | int, Any] | None = None,
    lam: float = 0.0,
    *,
    stochastic: bool = False,
    episodes: int = 1,
    seed: int = 0,
) -> EvalResult:
    """``prcli eval``'s ground truth of ``policies``: task reward, power on each agent, PR objective at ``lam``.

    Learned policies are determinised (as the paper does) unless ``stochastic``; fixed, random and default
    policies play as they are. Exact on the small games, the paper's branch-and-roll-out walk elsewhere.
    """
    game = load(env)
    lam = _number(lam, "lam")
    episodes, seed = _count(episodes, "episodes"), _count(seed, "seed")
    if policies is not None and not isinstance(policies, Mapping):
        raise PrcliError(
            f"policies must be a mapping from agent (name or index) to policy, e.g. {{{game.agents[0]!r}: 'random'}}; "
            f"got {type(policies).__name__} {policies!r}"
        )
    actors: dict[int, Actor] = {i: GameDefaultActor(game, i) for i in range(game.num_agents)}
    for agent, spec in (policies or {}).items():
        actors[game.agent_index(agent)] = policy(game, agent, spec)
    if episodes < 1:
        raise PrcliError(f"episodes must be >= 1, got {episodes}")
    return _evaluate(game, actors, check_lambda(lam), deterministic=not stochastic, episodes=episodes, seed=seed)


@dataclass
class Run:
    """A finished training run: its directory, resolved config, result, game and the trained policies."""

    run_dir: Path
    config: TrainConfig
    result: dict[str, Any]
    game: Game
    policies: dict[int, Actor]


def load_run(run_dir: str | Path) -> Run:
    """A run directory written by ``prcli train`` (or :func:`train`), with its policies loaded."""
    import json

    from prcli.train.run_actors import load_run_actors
    from prcli.train.rundir import RunDir

    path = Path(_typed(run_dir, "run_dir", (str, Path), "a run directory's path"))
    cfg, game, actors = load_run_actors(path)
    eval_file = RunDir(path).eval
    result = json.loads(eval_file.read_text()) if eval_file.is_file() else {}
    return Run(path, cfg, result, game, actors)


def train(
    env: str | Path | None = None,
    *,
    method: str | None = None,
    lam: float | None = None,
    steps: int | None = None,
    seed: int | None = None,
    config: str | Path | None = None,
    out: str | Path | None = None,
    progress: bool = False,
    **options: Any,
) -> Run:
    """``prcli train``: the same config resolution, run directory and ground-truth evaluation at the end.

    The config is :func:`prcli.train.resolve.resolve_run_config`'s, as ``prcli train``'s: an argument left
    None takes the config's value, so ``train(env, lam=0.5)`` writes the ``config.yaml`` that
    ``prcli train --env ENV --lambda 0.5`` writes.

    Args:
        env: any ``--env`` spelling (a :class:`Game` object cannot be written into the run's config); None:
            the config's, or with no config either the flagship kitchen (close_pot_far_pot).
        method: ``baseline``, ``sbpr`` or ``prim``; None: the config's.
        lam: λ, PRIM's penalty weight or SBPR's injection probability; None: the config's.
        seed: the seed of every RNG; None: the config's.
        progress: show a progress bar.
        steps: env steps per learning agent (rounded up to whole iterations); None: the config's.
        config: a YAML config; None: ``configs/<game>.yaml``, else for a kitchen the kitchen set-up scaled to
            its horizon (:mod:`prcli.train.kitchen_defaults`), else the built-in defaults.
        out: the run directory; None: ``results/runs/<name>`` as ``prcli train`` names it (it must not hold a run).
        options: further config keys, nested as in the YAML (``n_envs=4``, ``ppo={"n_steps": 16}``,
            ``task_floor=0.9``, ``ablation={"no_adversary": True}``).
    """
    from prcli.train.resolve import resolve_run_config
    from prcli.train.runs import start_run

    if isinstance(env, Game):
        raise PrcliError("train needs the game's name, file or module:factory (it is written into the run's config)")
    if env is not None:
        env = str(_typed(env, "env", (str, Path), "a game name, a game file's path, overcooked:LAYOUT or module:factory"))
    given: dict[str, Any] = dict(options)
    if method is not None:
        given["method"] = _typed(method, "method", str, "a method name (baseline, sbpr or prim)")
    if lam is not None:
        given["lambda"] = _number(lam, "lam")
    if seed is not None:
        given["seed"] = _count(seed, "seed")
    steps = None if steps is None else _count(steps, "steps")
    arguments = [("env", "env", env), ("method", "method", method), ("lambda", "lam", lam), ("seed", "seed", seed),
                 ("total_steps", "steps", steps)]  # fmt: skip
    flags = {key: name for key, name, value in arguments if value is not None}  # errors name the argument
    run = resolve_run_config(env, config, steps=steps, overrides=given, flags=flags)
    run_dir = Path(out) if out is not None else Path("results/runs") / run.name
    start_run(run.config, run_dir, progress=progress)
    return load_run(run_dir)
