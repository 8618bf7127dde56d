"""Find and parse game files by name or path: TOML games and Overcooked ``.layout`` kitchens.

The reader is chosen by the file's suffix. A ``.layout`` file is the ``overcooked`` package's format,
a Python dict literal with a ``"grid"`` string (prcli reads it with ``ast.literal_eval``, never ``eval``);
its game type defaults to ``overcooked``.
"""

from __future__ import annotations

import ast
import os
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, cast

from prcli.errors import GameFileError, PrcliError
from prcli.games import refs
from prcli.games.base import Game, check_kitchen_engine
from prcli.games.coins import CoinDivisionGame
from prcli.games.markov import MarkovGame
from prcli.games.matrix import MatrixGame
from prcli.io import REPO_ROOT


def _overcooked_from_spec(name: str, spec: Mapping[str, Any]) -> Game:
    """Imported on demand: the simulator pulls in opencv (and with it libGL)."""
    try:
        from prcli.games.overcooked import OvercookedGame
    except ImportError as e:
        raise PrcliError(f"Overcooked kitchens need the 'overcooked' package: pip install 'overcooked>=0.2.1' ({e})") from e
    return OvercookedGame.from_spec(name, spec)


GAME_TYPES: dict[str, Callable[[str, Mapping[str, Any]], Game]] = {
    "matrix": MatrixGame.from_spec,
    "coin_division": CoinDivisionGame.from_spec,
    "markov": MarkovGame.from_spec,
    "overcooked": _overcooked_from_spec,
}
GAME_SUFFIXES = (".toml", ".layout")


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise GameFileError(f"{path}: not valid TOML: {e}") from e


def _read_layout(path: Path) -> dict[str, Any]:
    try:
        spec = ast.literal_eval(path.read_text())
    except (SyntaxError, ValueError, TypeError, MemoryError, RecursionError, UnicodeDecodeError) as e:
        why = str(e).split(": <ast.")[0]  # "malformed node or string on line 12" without the node's address
        if why != str(e):
            why += " (an expression such as float('inf'); prcli reads literals only, never evaluates code)"
        raise GameFileError(f"{path}: not a valid layout (a Python dict literal with a 'grid' string): {why}") from e
    if not isinstance(spec, dict) or not all(isinstance(k, str) for k in spec):
        raise GameFileError(f"{path}: a layout must be a dict literal with string keys, got {type(spec).__name__}")
    return {"type": "overcooked", **spec}


READERS: dict[str, Callable[[Path], dict[str, Any]]] = {".toml": _read_toml, ".layout": _read_layout}


def find_envs_dir() -> Path:
    """The game directory: ``$PRCLI_ENVS``, else ``./envs``, else the ``envs/`` beside the package."""
    if env := os.environ.get("PRCLI_ENVS"):
        return Path(env)
    cwd = Path.cwd() / "envs"
    if cwd.is_dir() and any(p.suffix in GAME_SUFFIXES for p in cwd.iterdir()):
        return cwd
    return REPO_ROOT / "envs"


def list_games() -> dict[str, Path]:
    """Every game file in the game directory, by name (file stem)."""
    root = find_envs_dir()
    return {p.stem: p for p in sorted(root.iterdir()) if p.suffix in GAME_SUFFIXES} if root.is_dir() else {}


def _unknown_game(game: str, known: Mapping[str, Path]) -> PrcliError:
    """The unknown-game error: the close names in envs/, and every other spelling (a dotted name: module:factory)."""
    import difflib

    close = difflib.get_close_matches(game, list(known), n=3, cutoff=0.6)
    mean = f"did you mean {' or '.join(map(repr, close))}? " if close else ""
    dotted = "." in game and Path(game).suffix not in GAME_SUFFIXES and " " not in game
    factory = (
        f"for a PettingZoo env name its factory after a colon, module:factory (e.g. {game}:parallel_env); " if dotted else ""
    )
    return PrcliError(
        f"unknown game {game!r}; {mean}{factory}expected one of {sorted(known)} (envs/), a game file's path, "
        "overcooked:LAYOUT or module:factory"
    )


def use_kitchen_engine(game: Game, engine: str) -> Game:
    """Make a kitchen step with ``engine`` (``fast`` or ``simulator``); other games have one way to step.

    Raises:
        PrcliError: for an engine name not in ``KITCHEN_ENGINES`` (for any game).
    """
    check_kitchen_engine(engine)
    if game.is_kitchen:  # the simulator is imported on demand (see above); a kitchen has loaded it already
        from prcli.games.overcooked import OvercookedGame

        cast(OvercookedGame, game).use_engine(engine)
    return game


def load_game(game: str | Path, *, kitchen_engine: str | None = None, time_feature: bool = False) -> Game:
    """Load a game by name in ``envs/`` or by path to a game file.

    ``kitchen_engine``: how a kitchen steps (:func:`use_kitchen_engine`); None keeps the kitchen's default (``fast``).
    ``time_feature``: add the time left to the observations (games that declare ``supports_time_feature``).
    Also ``overcooked:LAYOUT`` (a layout the ``overcooked`` package ships) and ``module:factory`` (a PettingZoo
    ``ParallelEnv``, :mod:`prcli.games.from_pettingzoo`); :mod:`prcli.games.refs` lists the spellings.
    """
    path = Path(game)
    if isinstance(game, str) and refs.is_factory_ref(game):
        if time_feature:
            raise PrcliError(f"time_feature: game {game!r} has no time-left observation feature (the kitchens do)")
        from prcli.games.from_pettingzoo import load_parallel_env

        return load_parallel_env(game)
    if isinstance(game, str) and refs.is_overcooked_ref(game):
        path = refs.overcooked_layout_path(game)
    elif path.suffix not in GAME_SUFFIXES or not path.exists():
        known = list_games()
        if str(game) not in known:
            if path.suffix in GAME_SUFFIXES:
                raise PrcliError(f"game file {str(game)!r} does not exist")
            raise _unknown_game(str(game), known)
        path = known[str(game)]
    spec = READERS[path.suffix](path)
    kind = spec.get("type")
    if kind not in GAME_TYPES:
        raise GameFileError(f"{path}: unknown game type {kind!r}; expected one of {sorted(GAME_TYPES)}")
    name = str(spec.get("name", path.stem))
    if isinstance(game, str) and refs.is_overcooked_ref(game):
        name = game  # the spelling that loads it, so a run's env and its game's name agree
    try:
        out = GAME_TYPES[kind](name, spec)
    except GameFileError as e:
        raise GameFileError(f"{path}: {e}") from e
    if time_feature:
        if not out.supports_time_feature:
            raise PrcliError(f"time_feature: game {out.name!r} has no time-left observation feature (the kitchens do)")
        out.use_time_feature()
    return out if kitchen_engine is None else use_kitchen_engine(out, kitchen_engine)
