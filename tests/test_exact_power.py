"""PRIM's exact power estimator (issue 20): the branch engine's power of visited states, as a training reward."""

from __future__ import annotations

import json
from collections.abc import Hashable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tabular import TabularActor, deterministic_game

from prcli.evaluate.engine import deviation_power
from prcli.evaluate.evaluation import ActorPolicy
from prcli.exact.power import AGGREGATES, ExactPower
from prcli.games import MarkovGame, load_game
from prcli.games.actors import Actor, observe
from prcli.games.overcooked.scripted import one_shared
from prcli.train.config import load_config
from prcli.train.estimators.ground_truth import GroundTruthPowerReward as ExactPowerReward
from prcli.train.runs import start_run
from prcli.train.schedule import Schedule

ASSETS = Path(__file__).parent / "assets"


def _timed_states(game: MarkovGame) -> list[tuple[int, Hashable]]:
    """Every ``(t, state)`` reachable under some joint action sequence."""
    level = {s for p, s in game.initial_distribution() if p > 0}
    out: list[tuple[int, Hashable]] = []
    for t in range(game.horizon):
        out += [(t, s) for s in sorted(level, key=repr) if not game.is_terminal(s)]
        nxt = set()
        for s in level:
            if game.is_terminal(s):
                continue
            for a in np.ndindex(*[game.num_actions(i) for i in range(game.num_agents)]):
                nxt.update(o.next_state for o in game.transition(s, tuple(int(x) for x in a)) if o.prob > 0)
        level = nxt
    return out


def _greedy(actors: dict[int, Actor], game, states) -> np.ndarray:  # type: ignore[no-untyped-def]
    return np.stack(
        [np.asarray(actors[i].probs(states, observe(game, states, i))).argmax(axis=1) for i in range(game.num_agents)], 1
    )


@given(st.integers(0, 10_000), st.integers(2, 3), st.integers(1, 4), st.sampled_from(["mean", "max", "sum"]))
@settings(max_examples=30, deadline=None)
def test_exact_reward_equals_the_exact_dp_on_small_games(seed: int, n_agents: int, horizon: int, aggregate: str) -> None:
    """At the determinised actions: Definition 1's power of the state; at any ego action: Q(s, a) − min_b Q(s, a/b)."""
    game = deterministic_game(seed, n_agents, horizon)
    rng = np.random.default_rng(seed + 1)
    actors: dict[int, Actor] = {
        i: TabularActor({(t, s): int(rng.integers(3)) for t in range(horizon) for s in range(3)}, 3) for i in range(n_agents)
    }
    exact = ExactPower(game, ActorPolicy(game, actors, deterministic=True), gamma=1.0, aggregate=aggregate)  # type: ignore[arg-type]
    roots = _timed_states(game)
    times, states = np.array([t for t, _ in roots]), [s for _, s in roots]
    greedy = _greedy(actors, game, states)
    for ego in range(n_agents):
        hook = ExactPowerReward(0.3, game, ego, actors, rng, aggregate)  # type: ignore[arg-type]
        np.testing.assert_allclose(hook.power(times, states, greedy), [exact.aggregate_power(s, ego) for s in states], atol=1e-9)
        other = greedy.copy()
        other[:, ego] = (other[:, ego] + 1) % 3  # the ego off its policy: PRIM's instantiated action
        want = []
        for s, a in zip(states, other, strict=True):
            per_j = []
            for j in game.coplayers(ego):
                qs = [exact.q_value(s, tuple(int(x) for x in np.r_[a[:j], b, a[j + 1 :]]), ego) for b in range(3)]
                per_j.append(qs[a[j]] - min(qs))
            want.append(float(AGGREGATES[aggregate](np.array(per_j))))
        np.testing.assert_allclose(hook.power(times, states, other), want, atol=1e-9)


def _kitchen():  # type: ignore[no-untyped-def]
    game = load_game("close_pot_far_pot")
    actors: dict[int, Actor] = dict(enumerate(one_shared(game)))  # type: ignore[arg-type]
    engine, truth = deviation_power(game, actors, [game.initial_state()], np.random.default_rng(0))
    states = [node[1] for node in engine.traj[0]]
    return game, actors, states, truth[0, : len(states)]


def test_exact_reward_equals_the_tables_ground_truth_on_a_kitchen_episode() -> None:
    """On the on-policy states of a kitchen episode, the power ``prcli eval``'s engine gives at every step."""
    game, actors, states, truth = _kitchen()
    assert truth.sum() > 1000  # one_shared concentrates power on the exposed chef (REPORT: 1,180)
    times, joint = np.arange(len(states)), _greedy(actors, game, states)
    for ego in range(2):
        hook = ExactPowerReward(0.25, game, ego, actors, np.random.default_rng(1))
        np.testing.assert_allclose(hook.power(times, states, joint), truth[:, ego], atol=1e-9, rtol=0)
        order = np.r_[np.arange(len(states))[::-1], 0, 1, 2]  # any order, repeated roots: the same values
        np.testing.assert_allclose(
            hook.power(times[order], [states[k] for k in order], joint[order]), truth[order, ego], atol=1e-9
        )


class _Env:
    def __init__(self, t: np.ndarray) -> None:
        self.t, self.last_power = t, None


def _feed(hook: ExactPowerReward, game, states, joint) -> None:  # type: ignore[no-untyped-def]
    for t, (s, a) in enumerate(zip(states, joint, strict=True)):  # one env
        out = hook.intrinsic(_Env(np.array([t])), [s], a[None], [s], np.zeros((1, 2)))  # type: ignore[arg-type]
        assert out.tolist() == [0.0]


def test_exact_power_reward_settles_minus_lambda_power_and_is_unbiased_when_subsampled() -> None:
    game, actors, states, truth = _kitchen()
    states, truth, joint = states[:40], truth[:40, 1], _greedy(actors, game, states[:40])
    hook = ExactPowerReward(0.25, game, 1, actors, np.random.default_rng(0))
    _feed(hook, game, states, joint)
    rewards, power = hook.settle()
    assert rewards.shape == power.shape == (40, 1)
    np.testing.assert_allclose(power[:, 0], truth, atol=1e-9)
    np.testing.assert_allclose(rewards, -0.25 * power, atol=1e-12)
    assert hook.settle()[0].shape == (0, 0)  # settled once
    # a fraction of the steps, each carrying power / fraction: the mean over many draws is the truth
    sub = ExactPowerReward(0.25, game, 1, actors, np.random.default_rng(1), fraction=0.25)
    draws = []
    for _ in range(100):
        _feed(sub, game, states, joint)
        draws.append(sub.settle()[1][:, 0])
    d = np.array(draws)
    assert set(np.unique(d * 0.25)) <= set(np.unique(np.r_[0.0, truth]))
    assert d.sum(axis=1).mean() == pytest.approx(truth.sum(), rel=0.15)


def test_lambda_ramp_rises_linearly_to_lambda() -> None:
    game = load_game("close_pot_far_pot")
    actors: dict[int, Actor] = dict(enumerate(one_shared(game)))  # type: ignore[arg-type]
    hook = ExactPowerReward(0.5, game, 1, actors, np.random.default_rng(0), schedule=Schedule(ramp=4))
    s = game.initial_state()
    weights = []
    for _ in range(6):
        weights.append(hook.ramp.weight())
        hook.intrinsic(_Env(np.array([0, 0])), [s, s], np.zeros((2, 2), int), [s, s], np.zeros((2, 2)))  # type: ignore[arg-type]
    assert weights == [0.0, 0.25, 0.5, 0.5, 0.5, 0.5] and hook.steps == 12


def test_lambda_ramp_start_holds_the_penalty_off_then_ramps() -> None:
    from prcli.train.ego_context import LambdaRamp

    ramp = LambdaRamp(0.4, Schedule(start=6, ramp=4))
    got = []
    for steps in range(0, 14, 2):
        ramp.steps = steps
        got.append((ramp.started(), round(ramp.weight(), 12)))
    assert got == [(False, 0.0), (False, 0.0), (False, 0.0), (True, 0.0), (True, 0.2), (True, 0.4), (True, 0.4)]
    step = LambdaRamp(0.4, Schedule(start=6))  # no ramp: a step from 0 to λ at the start
    step.steps = 5
    assert step.weight() == 0.0
    step.steps = 6
    assert step.weight() == 0.4


def test_exact_power_before_the_ramp_start_computes_nothing_and_after_it_the_truth() -> None:
    """Steps before ``ramp_start`` are not valued (power 0, reward 0); the later ones get the engine's power."""
    game, actors, states, truth = _kitchen()
    states, truth, joint = states[:20], truth[:20, 1], _greedy(actors, game, states[:20])
    hook = ExactPowerReward(0.25, game, 1, actors, np.random.default_rng(0), schedule=Schedule(start=8))
    calls: list[int] = []
    engine_power = hook.power
    hook.power = lambda t, s, a: (calls.append(len(s)), engine_power(t, s, a))[1]  # type: ignore[method-assign]
    _feed(hook, game, states, joint)
    rewards, power = hook.settle()
    assert calls == [12]  # only the 12 steps from the start on reach the engine
    np.testing.assert_allclose(power[:8, 0], 0.0)
    np.testing.assert_allclose(power[8:, 0], truth[8:], atol=1e-9)
    np.testing.assert_allclose(rewards, -0.25 * power, atol=1e-12)
    hook.steps = 0  # a rollout wholly before the start: no engine call at all
    _feed(hook, game, states[:8], joint[:8])
    assert hook.settle()[1].tolist() == [[0.0]] * 8 and calls == [12]


@pytest.mark.parametrize("method", ["baseline", "prim"])
def test_the_estimator_option_leaves_the_default_runs_byte_identical(tmp_path: Path, method: str) -> None:
    """metrics.jsonl and eval.json of 2 kitchen iterations as main 3927ad8 wrote them (timings aside)."""
    run = tmp_path / "run"
    start_run(load_config(ASSETS / "kitchen_2it.yaml", {"method": method}), run, progress=False)
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    rows = [{k: v for k, v in r.items() if not k.startswith("time/")} for r in rows]
    golden = ASSETS / "golden_kitchen"
    assert json.dumps(rows, indent=1, sort_keys=True) + "\n" == (golden / f"{method}_metrics.json").read_text()
    ev, want = json.loads((run / "eval.json").read_text()), json.loads((golden / f"{method}_eval.json").read_text())
    ev["training"].pop("elapsed_s"), want["training"].pop("elapsed_s")
    assert ev == want


def test_prim_with_exact_power_learns_the_power_regularised_action(tmp_path: Path) -> None:
    """Attack-Defense at λ = 0.5: exact power moves PRIM to `prcli solve`'s best action Y, with no adversary trained."""
    cfg = load_config(ASSETS / "tiny.yaml", {"method": "prim", "lambda": 0.5, "power_estimator": "exact"})
    assert not cfg.uses_adversary
    out = start_run(cfg, tmp_path / "run", progress=False)
    assert out["greedy_actions"] == {"player_0": "Y", "player_1": "Y"}
    rows = [json.loads(line) for line in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    assert rows[0]["power/estimate/player_0"] > 0  # the settled power, logged
    assert not list((tmp_path / "run" / "models").glob("adversary_*"))


@pytest.mark.parametrize(
    ("over", "match"),
    [
        ({"method": "baseline", "power_estimator": "exact"}, "power_estimator: applies to PRIM only"),
        ({"method": "sbpr", "power_estimator": "exact"}, "power_estimator: applies to PRIM only"),
        ({"method": "prim", "power_estimator": "exact", "ablation": {"no_adversary": True}}, "ablations and power_value"),
        ({"method": "prim", "exact_power_fraction": 0.5}, "exact_power_fraction: applies to power_estimator: ground_truth"),
        ({"method": "prim", "power_estimator": "exact", "exact_power_fraction": 0}, "exact_power_fraction"),
        ({"method": "baseline", "lambda_ramp_steps": 100}, "lambda_ramp_steps: applies to PRIM and SBPR only"),
        ({"method": "baseline", "lambda_ramp_start": 100}, "lambda_ramp_start: applies to PRIM and SBPR only"),
        ({"method": "prim", "power_estimator": "oracle"}, "power_estimator"),
    ],
)
def test_bad_estimator_options_name_the_problem(over: dict, match: str) -> None:  # type: ignore[type-arg]
    from prcli.errors import PrcliError

    with pytest.raises(PrcliError, match=match):
        load_config(ASSETS / "tiny.yaml", over)


def test_distilled_labels_are_the_branch_engines_and_the_net_learns_them() -> None:
    """The distilled estimator's labels are exact (the branch engine's) and its network fits them."""
    from prcli.train.estimators.distilled import DistilledPowerReward
    from prcli.train.power_net import PowerNet

    game, actors, states, truth = _kitchen()
    joint = _greedy(actors, game, states)
    net = PowerNet(game, 1, [64, 64], seed=0)
    hook = DistilledPowerReward(0.25, game, 1, actors, np.random.default_rng(0), fraction=0.5, net=net)
    _feed(hook, game, states, joint)
    rewards, power = hook.settle()
    labelled = np.random.default_rng(0).random(len(states)) < 0.5  # the hook's first draw: which steps get labels
    assert len(net.y) == labelled.sum() and 0.3 * len(states) < len(net.y) < 0.7 * len(states)
    # every label is the ground truth of its step, and a labelled step's power is its label
    np.testing.assert_allclose(net.y, truth[labelled, 1], atol=1e-5)  # float32 replay
    np.testing.assert_allclose(power[labelled, 0], truth[labelled, 1], atol=1e-9)
    assert (power >= 0).all()
    np.testing.assert_allclose(rewards, -0.25 * power, atol=1e-12)
    # with every step labelled, repeated fitting drives the predictions to the exact power
    full = PowerNet(game, 1, [64, 64], seed=0, epochs=1, batch=32)
    for _ in range(300):
        full.add_and_fit([], joint[:0], np.zeros(0)) if full.y.size else full.add_and_fit(states, joint, truth[:, 1])
    pred = full.predict(states, joint)
    assert np.corrcoef(pred, truth[:, 1])[0, 1] > 0.95


def test_distilled_net_and_ramp_clocks_survive_a_resume(tmp_path: Path) -> None:
    import torch

    from prcli.train.hooks import stateful_part
    from prcli.train.trainer import AlternatingTrainer

    cfg = load_config(
        ASSETS / "kitchen_2it.yaml",
        {"method": "prim", "power_estimator": "distilled", "exact_power_fraction": 0.2, "lambda_ramp_steps": 2000},
    )
    second_cfg = cfg
    run2 = tmp_path / "run2"
    t = AlternatingTrainer(second_cfg, run2, progress=False)
    t.train()  # 2 iterations, checkpointed after each
    part = stateful_part(t.hooks[0][1])
    assert part is not None and len(part.net.y) > 0  # type: ignore[attr-defined]
    resumed = AlternatingTrainer(second_cfg, run2, progress=False)
    resumed.load_checkpoint()
    got = stateful_part(resumed.hooks[0][1])
    for a, b in zip(part.net.net.state_dict().values(), got.net.net.state_dict().values(), strict=True):  # type: ignore[attr-defined]
        assert torch.equal(a, b)
    np.testing.assert_array_equal(part.net.y, got.net.y)  # type: ignore[attr-defined]
    np.testing.assert_array_equal(part.net.x, got.net.x)  # type: ignore[attr-defined]  # features recomputed on load
    assert (run2 / "models" / "reward_replay_player_0.pt").is_file()
    steps = int(resumed.agents[0].num_timesteps)
    assert steps == 840 and all(h.steps == steps for h in resumed.hooks[0][1].hooks)  # type: ignore[union-attr]
    assert got.ramp.weight() == pytest.approx(0.25 * 840 / 2000)  # type: ignore[attr-defined]


def test_diagnose_reads_the_runs_own_estimator(tmp_path: Path) -> None:
    """`prcli diagnose` on an exact-power run: its estimate is its own (the truth); a distilled run's is its net's."""
    from prcli.experiments.diagnose import diagnose_run
    from prcli.report.run_index import export_runs

    exact_run = tmp_path / "runs" / "exact"
    start_run(load_config(ASSETS / "kitchen_2it.yaml", {"method": "prim", "power_estimator": "exact"}), exact_run, progress=False)
    diag = diagnose_run(exact_run, samples=6)
    rows = diag.episode + diag.samples
    assert diag.setup["own_estimator"] and diag.setup["power_estimator"] == "ground_truth"
    np.testing.assert_allclose([r.estimated_power for r in rows], [r.true_power for r in rows], atol=1e-9)
    dist_run = tmp_path / "runs" / "distilled"
    cfg = load_config(
        ASSETS / "kitchen_2it.yaml", {"method": "prim", "power_estimator": "distilled", "exact_power_fraction": 0.5}
    )
    start_run(cfg, dist_run, progress=False)
    export_runs(tmp_path / "runs", tmp_path / "out", models=True, runs=[dist_run])
    exported = sorted(p.name for p in (tmp_path / "out" / "distilled" / "models").iterdir())
    assert "reward_state_player_0.pt" in exported and not any(n.startswith("reward_replay") for n in exported)
    d2 = diagnose_run(tmp_path / "out" / "distilled", samples=0)
    assert d2.setup["own_estimator"] and all(r.estimated_power >= 0 for r in d2.episode)
