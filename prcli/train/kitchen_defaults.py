"""The training set-up of a kitchen that has no config of its own: Close-Pot-Far-Pot's, scaled to its horizon.

A ``.layout`` (one of the ``overcooked`` package's, ``overcooked:NAME``, or any other file) without a
``configs/<game>.yaml`` trains with ``configs/close_pot_far_pot.yaml`` (network, shaping, PPO, DR, adversaries)
rather than the matrix-game defaults. What is counted in episodes keeps its count of episodes: with horizon
``T`` instead of the base kitchen's 105, a PPO rollout is one episode of ``T`` steps per env, a minibatch four
episodes' worth, an iteration the same 8 updates, the run the same 18 iterations, and the shaping anneals over
the whole run. Everything else (learning rates, entropy schedule, network, adversary PPO) is the base's.
"""

from __future__ import annotations

from typing import Any

from prcli.config_files import find_config
from prcli.games import load_game
from prcli.io import read_yaml_mapping

#: the kitchen whose shipped config is the set-up of every kitchen without one
BASE_KITCHEN = "close_pot_far_pot"
#: the keys counted in env steps (per env or per agent), scaled by T / T_base
STEP_KEYS = (
    "total_steps",
    "agent_phase_steps",
    "shaping_anneal_steps",
    "penalty_ramp_steps",
    "penalty_ramp_start",
    "lambda_ramp_steps",
    "lambda_ramp_start",
)
PPO_STEP_KEYS = ("n_steps", "batch_size")


def kitchen_defaults(env: str) -> dict[str, Any] | None:
    """The config data for ``env`` if it is a kitchen without ``configs/<game>.yaml``, else None.

    ``env`` is loaded (so an unknown game raises ``PrcliError`` here, as anywhere). The result has ``env``
    set, and takes overrides on top like a config file (``merge_mappings``).
    """
    from prcli.train.config import default_config_for

    if default_config_for(env) is not None:
        return None
    game = load_game(env)
    if not game.is_kitchen:
        return None
    return scaled_kitchen_config(env, game.horizon)


def scaled_kitchen_config(env: str, horizon: int) -> dict[str, Any]:
    """``configs/close_pot_far_pot.yaml`` with ``env`` and every episode-counted quantity scaled to ``horizon``."""
    data = read_yaml_mapping(find_config(BASE_KITCHEN), "config file")
    base_horizon = load_game(str(data.get("env", BASE_KITCHEN))).horizon

    def scale(value: int) -> int:
        return max(1, round(value * horizon / base_horizon))

    out = {k: v for k, v in data.items() if k != "env"}
    for key in STEP_KEYS:
        if isinstance(out.get(key), int) and out[key] > 0:
            out[key] = scale(out[key])
    ppo = dict(out.get("ppo", {}))
    for key in PPO_STEP_KEYS:
        if isinstance(ppo.get(key), int):
            ppo[key] = scale(ppo[key])
    out["ppo"] = ppo
    return {"env": env, **out}


def describe_source(env: str, horizon: int) -> str:
    """How ``prcli train`` names this set-up on its first line."""
    return (
        f"the kitchen set-up of configs/{BASE_KITCHEN}.yaml scaled to horizon {horizon} "
        f"(no configs/<game>.yaml for {env})"
    )
