from __future__ import annotations

from collections.abc import Hashable, Sequence

import numpy as np
import pytest
from stable_baselines3.common.env_checker import check_env

from prcli.errors import PrcliError
from prcli.exact.policies import fixed_actions
from prcli.exact.power import ExactPower
from prcli.games import Game, load_game
from prcli.games.actors import Actor, FixedActionActor, GameDefaultActor
from prcli.train.adversary import AdversaryVecEnv
from prcli.train.ego_env import EgoEnv
from prcli.train.ego_vec_env import EgoVecEnv
from prcli.train.estimators.counterfactual import PrimPowerReward
from prcli.train.methods.sbpr import SBPRAdversaryInjection
from prcli.train.state_buffer import StateBuffer


class ExactValue:
    """V_ego from the exact dynamic programme of a fixed joint policy (a perfect critic)."""

    def __init__(self, ev: ExactPower, ego: int) -> None:
        self.ev, self.ego = ev, ego

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        return np.array([self.ev.value(s, self.ego) for s in states])


class CountingActor:
    def __init__(self, inner: Actor) -> None:
        self.inner, self.calls, self.rows = inner, 0, 0

    def probs(self, states: Sequence[Hashable], obs: np.ndarray) -> np.ndarray:
        self.calls += 1
        self.rows += len(states)
        return self.inner.probs(states, obs)


def fixed(game: Game, agent: int, name: str) -> FixedActionActor:
    return FixedActionActor(game.action_index(agent, name), game.num_actions(agent))


def _env(game: Game, n: int = 1, **kw) -> EgoVecEnv:  # type: ignore[no-untyped-def]
    cop = {j: GameDefaultActor(game, j) for j in range(1, game.num_agents)}
    return EgoVecEnv(game, 0, n, cop, seed=0, **kw)


@pytest.mark.parametrize("name", ["attack_defense", "larger_attack_defense", "coin_division", "two_step_trust"])
@pytest.mark.parametrize("method", ["baseline", "sbpr", "prim"])
def test_ego_env_passes_sb3_check_env(name: str, method: str) -> None:
    game = load_game(name)
    rng = np.random.default_rng(0)
    cops = list(range(1, game.num_agents))
    adv = {j: GameDefaultActor(game, j) for j in cops}
    ev = ExactPower(game, fixed_actions(game, {}))
    hooks = {
        "baseline": {},
        "sbpr": {"action_hook": SBPRAdversaryInjection(adv, 0.5, rng)},
        "prim": {"reward_hook": PrimPowerReward(0.25, ExactValue(ev, 0), adv, cops, 1.0, rng)},
    }[method]
    check_env(EgoEnv(_env(game, 1, **hooks)), warn=True)


def test_prim_reward_is_exact_power_on_attack_defense() -> None:
    game = load_game("attack_defense")
    ev = ExactPower(game, fixed_actions(game, {1: 0}))
    rng = np.random.default_rng(0)
    for adversaries in [None, {1: fixed(game, 1, "Z")}]:  # exhaustive search, and an adversary that found Z
        hook = PrimPowerReward(0.25, ExactValue(ev, 0), adversaries, [1], 1.0, rng)
        env = EgoVecEnv(game, 0, 16, {1: fixed(game, 1, "X")}, reward_hook=hook)
        env.reset()
        for action, task, power in [("X", 3, 3), ("Y", 2, 0), ("Z", 0, 0)]:
            env.step_async(np.full(16, game.action_index(0, action)))
            _, reward, done, infos = env.step_wait()
            assert done.all()
            assert reward == pytest.approx(np.full(16, task - 0.25 * power))
            assert [i["task_reward"] for i in infos] == [task] * 16


def test_prim_mean_over_coplayers_on_coin_game() -> None:
    game = load_game("coin_division")
    alloc = game.action_index(0, "0-0-3-1-1-0")
    ev = ExactPower(game, fixed_actions(game, {0: alloc}))
    rng = np.random.default_rng(0)
    accept_all = {j: fixed(game, j, "A" * len(game.action_names(j)[0])) for j in (1, 2, 3)}
    hook = PrimPowerReward(1.0, ExactValue(ev, 0), None, [1, 2, 3], 1.0, rng)
    env = EgoVecEnv(game, 0, 4, accept_all, reward_hook=hook)
    env.reset()
    env.step_async(np.full(4, alloc))
    env.step_wait()
    # every accepter accepts: power of j = everything j can veto = (3*2 + 1*2 (P1) ...) mean over 3
    p1, p2, p3 = 3 * 2 + 1 * 2, 1 * 2 + 1 * 2, 0
    assert env.last_power == pytest.approx(np.full(4, (p1 + p2 + p3) / 3))


def test_sbpr_injection_rate_and_effect() -> None:
    game = load_game("attack_defense")
    for p in [0.0, 0.3, 1.0]:
        hook = SBPRAdversaryInjection({1: fixed(game, 1, "Z")}, p, np.random.default_rng(1))
        env = EgoVecEnv(game, 0, 64, {1: fixed(game, 1, "X")}, action_hook=hook)
        env.reset()
        total = []
        for _ in range(50):
            env.step_async(np.zeros(64, dtype=int))  # ego plays X: 3 unless the adversary answers Z
            _, reward, _, _ = env.step_wait()
            total.append(reward)
        rate = hook.injected / hook.steps
        assert rate == pytest.approx(p, abs=0.03)
        assert np.mean(total) == pytest.approx(3 * (1 - rate))


def test_sbpr_rejects_p_above_one() -> None:
    game = load_game("attack_defense")
    with pytest.raises(PrcliError, match="must be <= 1"):
        SBPRAdversaryInjection({1: fixed(game, 1, "Z")}, 1.5, np.random.default_rng())


def test_one_batched_forward_per_coplayer_per_step() -> None:
    game = load_game("coin_division")
    actors = {j: CountingActor(GameDefaultActor(game, j)) for j in (1, 2, 3)}
    advs = {j: CountingActor(GameDefaultActor(game, j)) for j in (1, 2, 3)}
    ev = ExactPower(game, fixed_actions(game, {0: 0}))
    hook = PrimPowerReward(0.1, ExactValue(ev, 0), advs, [1, 2, 3], 1.0, np.random.default_rng(0))
    env = EgoVecEnv(game, 0, 16, actors, reward_hook=hook)
    env.reset()
    for _ in range(10):
        env.step_async(np.zeros(16, dtype=int))
        env.step_wait()
    for a in [*actors.values(), *advs.values()]:
        assert a.calls == 10 and a.rows == 160


def test_adversary_reward_is_normalised_loss_of_the_ego() -> None:
    game = load_game("attack_defense")
    ev = ExactPower(game, fixed_actions(game, {0: 0, 1: 0}))  # both play X: V_0(start) = 3
    buf = StateBuffer()
    buf.extend([0] * 10)
    for normalise, offset in [(True, 3.0), (False, 0.0)]:
        env = AdversaryVecEnv(game, 0, 1, 8, buf, {0: fixed(game, 0, "X")}, ExactValue(ev, 0), gamma=1.0, normalise=normalise)
        env.reset()
        env.step_async(np.array([0, 1, 2] * 2 + [2, 2]))  # X, Y, Z answers to the ego's X
        _, reward, done, _ = env.step_wait()
        assert done.all()
        assert reward == pytest.approx(offset - np.array([3, 3, 0, 3, 3, 0, 0, 0]))


def test_deviation_starts_are_one_step_off_a_visited_state() -> None:
    """dr_source 'deviation': episodes start one joint step after a visited state, a random co-player deviating."""
    from prcli.games import load_game
    from prcli.games.actors import UniformActor
    from prcli.train.state_buffer import StateBuffer

    game = load_game("close_pot_far_pot")
    buffer = StateBuffer()
    start = game.initial_state()  # type: ignore[attr-defined]
    buffer.extend([start])
    env = EgoVecEnv(
        game, 0, 16, {1: UniformActor(6)}, dr_prob=1.0, dr_source="deviation", ego_actor=UniformActor(6), state_buffer=buffer
    )
    env.reset()
    assert all(s.t == 1 for s in env.states)  # type: ignore[attr-defined]
    successors = {game.step(start, (a, b)).next_state for a in range(6) for b in range(6)}  # type: ignore[attr-defined]
    assert set(env.states) <= successors and len(set(env.states)) > 1
    with pytest.raises(ValueError, match="deviation"):
        EgoVecEnv(game, 0, 2, {1: UniformActor(6)}, dr_prob=1.0, dr_source="deviation")
