"""Games behind one resettable-simulator interface, loaded from data files in ``envs/``."""

from __future__ import annotations

from prcli.games.base import Game, JointAction, Outcome
from prcli.games.coins import CoinDivisionGame
from prcli.games.loader import GAME_TYPES, find_envs_dir, list_games, load_game
from prcli.games.markov import MarkovGame, random_markov_game
from prcli.games.matrix import MatrixGame

__all__ = [
    "GAME_TYPES",
    "CoinDivisionGame",
    "Game",
    "JointAction",
    "MarkovGame",
    "MatrixGame",
    "Outcome",
    "find_envs_dir",
    "list_games",
    "load_game",
    "random_markov_game",
]
