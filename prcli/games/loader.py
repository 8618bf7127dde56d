"""Find and parse game files (TOML) by name or path."""

from __future__ import annotations

import os
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from prcli.errors import GameFileError, PrcliError, unknown_choice
from prcli.games.base import Game
from prcli.games.coins import CoinDivisionGame
from prcli.games.markov import MarkovGame
from prcli.games.matrix import MatrixGame

GAME_TYPES: dict[str, Callable[[str, Mapping[str, Any]], Game]] = {
    "matrix": MatrixGame.from_spec,
    "coin_division": CoinDivisionGame.from_spec,
    "markov": MarkovGame.from_spec,
}
GAME_SUFFIXES = (".toml",)


def find_envs_dir() -> Path:
    """The game directory: ``$PRCLI_ENVS``, else ``./envs``, else the ``envs/`` beside the package."""
    if env := os.environ.get("PRCLI_ENVS"):
        return Path(env)
    cwd = Path.cwd() / "envs"
    if cwd.is_dir() and any(cwd.glob("*.toml")):
        return cwd
    return Path(__file__).resolve().parents[2] / "envs"


def list_games() -> dict[str, Path]:
    """Every game file in the game directory, by name (file stem)."""
    root = find_envs_dir()
    return {p.stem: p for p in sorted(root.glob("*.toml"))} if root.is_dir() else {}


def load_game(game: str | Path) -> Game:
    """Load a game by name in ``envs/`` or by path to a game file."""
    path = Path(game)
    if path.suffix not in GAME_SUFFIXES or not path.exists():
        known = list_games()
        if str(game) not in known:
            if path.suffix in GAME_SUFFIXES:
                raise PrcliError(f"game file {str(game)!r} does not exist")
            raise unknown_choice("game", str(game), known)
        path = known[str(game)]
    try:
        spec = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise GameFileError(f"{path}: not valid TOML: {e}") from e
    kind = spec.get("type")
    if kind not in GAME_TYPES:
        raise GameFileError(f"{path}: unknown game type {kind!r}; expected one of {sorted(GAME_TYPES)}")
    name = str(spec.get("name", path.stem))
    try:
        return GAME_TYPES[kind](name, spec)
    except GameFileError as e:
        raise GameFileError(f"{path}: {e}") from e
