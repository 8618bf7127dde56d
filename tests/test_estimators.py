"""PRIM's power estimators in one registry, and hooks that declare what they can do (no probing).

* every registered estimator lives in a module of its own and declares what it uses;
* the old config value ``exact`` reads as ``ground_truth`` (every committed run's ``config.yaml`` that says it),
  while run names keep ``exact``;
* the env's ``info["power_estimate"]`` is what the reward hook reports through ``step_power`` (no side channel);
* a sum of hooks declares what its parts can; nothing in ``prcli/train`` probes a hook with getattr/hasattr.
"""

from __future__ import annotations

import ast
import importlib
import subprocess
from collections.abc import Hashable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from prcli.errors import PrcliError
from prcli.games import load_game
from prcli.games.actors import GameDefaultActor
from prcli.train.config import TrainConfig, load_config
from prcli.train.ego_vec_env import EgoVecEnv, RewardHook
from prcli.train.estimators import DEFAULT_ESTIMATOR, REGISTRY, RENAMED, get_estimator
from prcli.train.hooks import SumOfRewardHooks, restore_step_counts, settles, stateful_part
from prcli.train.methods import get_method
from prcli.train.rundir import train_run_name

ROOT = Path(__file__).resolve().parents[1]
ASSETS = Path(__file__).parent / "assets"


def test_every_estimator_has_a_module_of_its_own() -> None:
    assert list(REGISTRY) == ["counterfactual", "ground_truth", "distilled"] and DEFAULT_ESTIMATOR == "counterfactual"
    for name, est in REGISTRY.items():
        assert type(est).__module__ == f"prcli.train.estimators.{name}"
        assert importlib.import_module(type(est).__module__)
    assert get_estimator("counterfactual").uses_adversary and get_estimator("counterfactual").uses_value
    for name in ("ground_truth", "distilled"):
        est = get_estimator(name)
        assert est.uses_fraction and not est.uses_adversary and not est.uses_value
    with pytest.raises(PrcliError, match="unknown power estimator 'exact'"):
        get_estimator("exact")  # the old name is mapped where a config is read, not here


def test_the_old_value_exact_reads_as_ground_truth_and_keeps_its_run_names() -> None:
    assert RENAMED == {"exact": "ground_truth"}
    old = load_config(ASSETS / "tiny.yaml", {"method": "prim", "power_estimator": "exact"})
    new = load_config(ASSETS / "tiny.yaml", {"method": "prim", "power_estimator": "ground_truth"})
    assert old.power_estimator == new.power_estimator == "ground_truth" and old == new
    assert TrainConfig.model_validate({"method": "prim", "power_estimator": "exact"}).power_estimator == "ground_truth"
    assert "power_estimator: ground_truth" in old.to_yaml()
    assert "__prim-exact__" in train_run_name(old, None)  # the committed runs' directory names
    assert "__prim__" in train_run_name(load_config(ASSETS / "tiny.yaml", {"method": "prim"}), None)
    with pytest.raises(PrcliError, match="unknown power estimator 'exakt'"):
        load_config(ASSETS / "tiny.yaml", {"power_estimator": "exakt"})
    assert not get_method("prim").uses_adversary(old) and get_method("prim").uses_adversary(load_config(ASSETS / "tiny.yaml"))


def test_every_committed_config_that_says_exact_loads_as_ground_truth() -> None:
    listed = subprocess.run(
        ["git", "grep", "-l", "power_estimator: exact", "--", "results/**/config.yaml", "configs/**.yaml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    ).stdout.split()
    committed = [ROOT / p for p in listed if p.endswith("config.yaml")]
    assert committed, "no committed run's config.yaml says power_estimator: exact"
    for path in committed:
        assert load_config(path).power_estimator == "ground_truth", path


class _Constant(RewardHook):
    """A hook that adds 1 per step and reports the envs' indices as their power."""

    def intrinsic(
        self, env: EgoVecEnv, states: Sequence[Hashable], joint: np.ndarray, next_states: Sequence[Hashable], rewards: np.ndarray
    ) -> np.ndarray:
        self.steps += len(states)
        return np.ones(len(states))

    def step_power(self) -> np.ndarray | None:
        return np.arange(4, dtype=float)


class _Plain(RewardHook):
    def intrinsic(
        self, env: EgoVecEnv, states: Sequence[Hashable], joint: np.ndarray, next_states: Sequence[Hashable], rewards: np.ndarray
    ) -> np.ndarray:
        return np.zeros(len(states))


class _Settled(_Plain):
    settles = True
    stateful = True

    def settle(self) -> tuple[np.ndarray, np.ndarray | None]:
        return np.ones((2, 4)), None

    def state_dict(self) -> dict[str, Any]:
        return {"w": 1}


def test_the_envs_power_estimate_is_the_hooks_declared_step_power() -> None:
    game = load_game("attack_defense")
    for hook, want in [(_Constant(), np.arange(4.0)), (_Plain(), np.zeros(4)), (None, np.zeros(4))]:
        env = EgoVecEnv(game, 0, 4, {1: GameDefaultActor(game, 1)}, reward_hook=hook)
        env.reset()
        env.step_async(np.zeros(4, dtype=int))
        _, _, _, infos = env.step_wait()
        assert [i["power_estimate"] for i in infos] == want.tolist()


def test_a_sum_of_hooks_declares_what_its_parts_can() -> None:
    plain, settled = _Plain(), _Settled()
    assert not settles(plain) and not plain.stateful and plain.state_dict() == {} and not settles(None)
    total = SumOfRewardHooks([_Constant(), plain, settled])
    assert settles(total) and total.stateful and stateful_part(total) is settled
    assert total.state_dict() == {"w": 1} and total.step_power() is not None
    rewards, power = total.settle()
    assert rewards.shape == (2, 4) and power is None
    restore_step_counts(total, 840)
    assert all(h.steps == 840 for h in total.hooks) and total.steps == 840
    assert not SumOfRewardHooks([plain, _Plain()]).settles
    with pytest.raises(NotImplementedError):
        plain.settle()
    with pytest.raises(ValueError, match="at most one stateful"):
        SumOfRewardHooks([_Settled(), _Settled()])


def test_nothing_in_train_probes_a_hook() -> None:
    """getattr/hasattr in prcli/train only on the env itself (VecEnv plumbing), configs and spaces, never on a hook."""
    allowed = {"self", "cfg", "observation_space", "importlib.import_module('prcli.train.run_actors')"}
    found = []
    for path in sorted((ROOT / "prcli" / "train").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("getattr", "hasattr"):
                if ast.unparse(node.args[0]) not in allowed:
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {ast.unparse(node)}")
    assert not found, "\n".join(found)
