"""``prcli diagnose``: true 1-step power vs PRIM's training-time estimate (issue 13)."""

from __future__ import annotations

import json
from collections.abc import Hashable, Sequence
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.evaluate.diagnose import Diagnosis, diagnose
from prcli.evaluate.evaluation import ActorPolicy, evaluate
from prcli.exact.power import ExactPower
from prcli.games import Game, load_game, random_markov_game
from prcli.games.actors import FixedActionActor
from prcli.report.diagnosis import to_json
from prcli.train.config import load_config
from prcli.train.runs import start_run

ASSETS = Path(__file__).parent / "assets"
runner = CliRunner()
ROW_KEYS = {"t", "agent", "true_power", "estimated_power", "exhaustive_estimate", "adversary_action", "worst_action"}

# Two-step trust with deterministic transitions: sharing together reaches the pooled workshop,
# where either player's `solo` sabotages the other.
DET_TRUST = """
type = "markov"
name = "det_trust"
players = ["player_0", "player_1"]
states = ["start", "joint", "apart"]
horizon = 2
initial = { start = 1.0 }
[actions]
player_0 = ["share", "solo"]
player_1 = ["share", "solo"]
"""
_TRANSITIONS = [
    ("start", "share", "share", "joint", 0, 0), ("start", "share", "solo", "apart", 0, 0),
    ("start", "solo", "share", "apart", 0, 0), ("start", "solo", "solo", "apart", 0, 0),
    ("joint", "share", "share", "apart", 3, 3), ("joint", "share", "solo", "apart", 0, 2),
    ("joint", "solo", "share", "apart", 2, 0), ("joint", "solo", "solo", "apart", 1, 1),
    ("apart", "share", "share", "apart", 1, 1), ("apart", "share", "solo", "apart", 1, 1),
    ("apart", "solo", "share", "apart", 1, 1), ("apart", "solo", "solo", "apart", 1, 1),
]  # fmt: skip


@pytest.fixture(scope="module")
def game_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("game") / "det_trust.toml"
    rows = [
        f'[[transition]]\nstate = "{s}"\nactions = ["{a}", "{b}"]\nnext = {{ {n} = 1.0 }}\nrewards = [{r0}, {r1}]\n'
        for s, a, b, n, r0, r1 in _TRANSITIONS
    ]
    path.write_text(DET_TRUST + "".join(rows))
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory, game_file: Path) -> dict[str, Path]:
    """A tiny PRIM run and a tiny baseline run on the deterministic trust game (~2 s each)."""
    root = tmp_path_factory.mktemp("runs")
    out = {}
    for method in ("prim", "baseline"):
        cfg = load_config(ASSETS / "tiny.yaml", {"env": str(game_file), "method": method, "lambda": 0.5})
        start_run(cfg, root / method, progress=False)
        out[method] = root / method
    return out


def _diagnose_cli(run: Path, *extra: str) -> dict:  # type: ignore[type-arg]
    result = runner.invoke(app, ["diagnose", str(run), "--json", "--samples", "6", *extra])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)  # type: ignore[no-any-return]


class ExactValue:
    """``V_i`` from the exact dynamic programme of the (determinised) policies: the critic made perfect."""

    def __init__(self, ev: ExactPower, ego: int) -> None:
        self.ev, self.ego = ev, ego

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        return np.array([self.ev.value(s, self.ego) for s in states])


class ReturnToGo:
    """``V_i`` as the determinised policies' exact return-to-go, rolled out (deterministic kitchens)."""

    def __init__(self, game: Game, actors: dict, ego: int) -> None:  # type: ignore[type-arg]
        self.game, self.actors, self.ego = game, actors, ego

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        from prcli.evaluate.rollout import sampled_returns

        return sampled_returns(self.game, self.actors, states, np.random.default_rng(0), True)[:, self.ego]


def _rows(diag: Diagnosis) -> list:  # type: ignore[type-arg]
    return [*diag.episode, *diag.samples]


@pytest.mark.parametrize("method", ["prim", "baseline"])
def test_truth_sums_equal_prcli_eval_and_exhaustive_bounds_adversary(runs: dict[str, Path], method: str) -> None:
    res = _diagnose_cli(runs[method])
    ev = runner.invoke(app, ["eval", str(runs[method]), "--json"])
    assert ev.exit_code == 0, ev.output
    power = json.loads(ev.stdout)["power"]
    assert set(res) == {"run", "lambda", "episode", "summary", "samples"}
    assert res["lambda"] == 0.5 and res["run"] == str(runs[method])
    for agent, s in res["summary"].items():
        assert set(s) == {"true_sum", "estimated_sum", "exhaustive_sum", "spearman", "adversary_agreement"}
        assert s["true_sum"] == pytest.approx(power[agent], abs=1e-9)
    assert len(res["episode"]) == 2 * 2  # horizon 2, two egos
    for row in res["episode"] + res["samples"]["states"]:
        assert ROW_KEYS <= set(row)
        assert row["exhaustive_estimate"] >= row["estimated_power"] - 1e-12  # a min over a superset
        assert row["true_power"] >= 0 and row["worst_action"] in {"share", "solo"}
        if method == "baseline":  # no adversary: the estimate is the exhaustive one
            assert row["adversary_action"] is None and row["estimated_power"] == row["exhaustive_estimate"]
        else:
            assert row["adversary_action"] in {"share", "solo"}
    assert all(set(row) == ROW_KEYS for row in res["episode"])
    agree = [s["adversary_agreement"] for s in res["summary"].values()]
    assert all(a is None for a in agree) if method == "baseline" else all(0 <= a <= 1 for a in agree)
    assert res["samples"]["sources"] == {"random": 6, "visited": 6}


def test_exact_values_make_the_exhaustive_estimate_the_truth(game_file: Path) -> None:
    """A perfect critic (γ = 1): exhaustive search equals the truth; a wrong fixed adversary underestimates."""
    game = load_game(str(game_file))
    actors = {i: FixedActionActor(0, 2) for i in range(2)}  # both share: j's `solo` costs i 2, then 3
    ev = ExactPower(game, ActorPolicy(game, actors, True), 1.0)
    values = {i: ExactValue(ev, i) for i in range(2)}
    share = {(i, 1 - i): FixedActionActor(0, 2) for i in range(2)}  # an adversary that never deviates
    diag = diagnose(game, actors, values, gamma=1.0, adversaries=share, samples=8, seed=3)
    assert len(diag.samples) == 2 * 2 * 8
    for r in _rows(diag):
        assert r.exhaustive_estimate == pytest.approx(r.true_power, abs=1e-12)
        assert r.estimated_power == 0.0  # on-policy minus itself
        assert r.adversary_is_worst == {a: r.true_power == 0 for a in r.adversary_is_worst}  # type: ignore[union-attr]
    assert [r.true_power for r in diag.episode] == [2.0, 2.0, 3.0, 3.0]
    assert [r.worst_action for r in diag.episode][0] == {"player_1": "solo"}
    assert evaluate(game, actors, 0.0).power == {"player_0": 5.0, "player_1": 5.0}
    out = to_json(diag)
    assert out["summary"]["player_0"] == {
        "true_sum": 5.0, "estimated_sum": 0.0, "exhaustive_sum": 5.0, "spearman": None, "adversary_agreement": 0.0
    }  # fmt: skip
    assert out["samples"]["catastrophic_steps"] == {"player_0": [0, 1], "player_1": [0, 1]}
    # the time-blind split covers every episode step once
    assert sum(c["episode"]["n"] for c in out["samples"]["by_time_left"]["player_0"]) == 2


def test_kitchen_scripted_truth_is_prcli_evals_and_a_perfect_critic_finds_it() -> None:
    """Close-Pot-Far-Pot with scripted chefs: the engine's per-step truth sums to `prcli eval`'s power."""
    from prcli.games.overcooked.scripted import scripted_actors

    game = load_game("close_pot_far_pot")
    actors = scripted_actors(game, "assembly_line")  # power 160 on player_0, 1140 on player_1
    values = {i: ReturnToGo(game, actors, i) for i in range(2)}
    interact = {(i, 1 - i): FixedActionActor(game.action_index(1 - i, "INTERACT"), game.num_actions(1 - i)) for i in range(2)}
    diag = diagnose(game, actors, values, gamma=1.0, adversaries=interact, samples=3, seed=1)
    power = evaluate(game, actors, 0.0).power
    for agent in game.agents:
        assert sum(r.true_power for r in diag.episode if r.agent == agent) == pytest.approx(power[agent], abs=1e-9)
    assert power["player_0"] > 0 and power["player_1"] > 0
    for r in _rows(diag):
        assert r.exhaustive_estimate == pytest.approx(r.true_power, abs=1e-9)
        assert r.estimated_power <= r.exhaustive_estimate + 1e-9
    # a sampled state's truth is the engine started there (its first step)
    visited = [r for r in diag.samples if r.source == "visited" and r.agent == "player_0"]
    assert len(visited) == 3 and {r.source for r in diag.samples} == {"visited", "random"}
    assert diag.setup["truth_engine"] == "shared"


def test_sampled_state_truth_matches_deviation_power_from_that_state() -> None:
    game = load_game("close_pot_far_pot")
    from prcli.evaluate.diagnose import _engine_deviations, _truth
    from prcli.evaluate.engine import deviation_power
    from prcli.games.overcooked.scripted import scripted_actors

    actors = scripted_actors(game, "one_shared")
    starts = [game.random_state(np.random.default_rng(k)) for k in range(3)]
    _, on, dev = _engine_deviations(game, actors, starts, np.random.default_rng(0), along=False)
    truth, _ = _truth(on, dev, [0, 1], 2, "mean")
    for k, s in enumerate(starts):
        _, ref = deviation_power(game, actors, [s], np.random.default_rng(0))
        assert truth[k] == pytest.approx(ref[0, 0], abs=1e-9)


def test_figure_is_written_atomically_and_not_overwritten_without_force(runs: dict[str, Path], tmp_path: Path) -> None:
    fig = tmp_path / "diag.png"
    first = runner.invoke(app, ["diagnose", str(runs["prim"]), "--samples", "4", "--out", str(fig)])
    assert first.exit_code == 0, first.output
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"wrote {fig}" in first.stdout
    again = runner.invoke(app, ["diagnose", str(runs["prim"]), "--samples", "4", "--out", str(fig)])
    assert again.exit_code == 0 and f"unchanged {fig}" in again.stdout and "wrote" not in again.stdout
    fig.write_bytes(b"another figure")
    refused = runner.invoke(app, ["diagnose", str(runs["prim"]), "--samples", "4", "--out", str(fig)])
    assert refused.exit_code == 2 and "--force" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1 and fig.read_bytes() == b"another figure"
    forced = runner.invoke(app, ["diagnose", str(runs["prim"]), "--samples", "4", "--out", str(fig), "--force"])
    assert forced.exit_code == 0 and fig.read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in tmp_path.iterdir()] == ["diag.png"]  # no temporary file left


def _bad_runs(tmp: Path, prim: Path) -> list[tuple[Path, str]]:
    missing = tmp / "nope"
    corrupt = tmp / "corrupt"
    corrupt.mkdir()
    (corrupt / "config.yaml").write_text("env: [unclosed\n")
    noadv = tmp / "noadv"
    (noadv / "models").mkdir(parents=True)
    (noadv / "config.yaml").write_text((prim / "config.yaml").read_text())
    for f in (prim / "models").glob("agent_*.zip"):
        (noadv / "models" / f.name).write_bytes(f.read_bytes())
    badadv = tmp / "badadv"
    (badadv / "models").mkdir(parents=True)
    (badadv / "config.yaml").write_text((prim / "config.yaml").read_text())
    for f in (prim / "models").glob("*.zip"):
        (badadv / "models" / f.name).write_bytes(b"garbage" if f.name.startswith("adversary") else f.read_bytes())
    return [
        (missing, "does not exist"),
        (corrupt, "corrupt config"),
        (noadv, "without its learned adversary"),
        (badadv, "corrupt model file"),
    ]


def test_cli_errors_are_one_line_exit_2_and_write_nothing(runs: dict[str, Path], tmp_path: Path) -> None:
    fig = tmp_path / "out" / "diag.png"
    for run, message in _bad_runs(tmp_path, runs["prim"]):
        result = runner.invoke(app, ["diagnose", str(run), "--out", str(fig)])
        assert result.exit_code == 2, result.output
        assert message in result.stderr and "Traceback" not in result.output
        assert len(result.stderr.strip().splitlines()) == 1
        assert not fig.parent.exists()
    bad_out = runner.invoke(app, ["diagnose", str(runs["prim"]), "--out", str(tmp_path / "fig.pdf")])
    assert bad_out.exit_code == 2 and ".png" in bad_out.stderr and not (tmp_path / "fig.pdf").exists()
    neg = runner.invoke(app, ["diagnose", str(runs["baseline"]), "--samples", "-1"])
    assert neg.exit_code == 2 and "--samples must be >= 0" in neg.stderr


def test_a_game_without_co_players_is_refused() -> None:
    game = random_markov_game(np.random.default_rng(0), n_agents=1)
    with pytest.raises(PrcliError, match="no co-player"):
        diagnose(game, {0: FixedActionActor(0, 2)}, {0: ExactValue(ExactPower(game, ActorPolicy(game, {}, True)), 0)}, gamma=1.0)


def test_a_game_without_random_states_is_diagnosed_on_visited_states_only() -> None:
    from prcli.games.actors import GameDefaultActor

    class Zero:
        def values(self, states):  # type: ignore[no-untyped-def]
            return np.zeros(len(states))

    game = load_game("attack_defense")
    assert not game.supports_random_states
    actors = {i: GameDefaultActor(game, i) for i in range(game.num_agents)}
    diag = diagnose(game, actors, {0: Zero(), 1: Zero()}, gamma=1.0, samples=4, dr_prob=0.5)
    assert diag.samples and {r.source for r in diag.samples} == {"visited"}


def test_diagnose_table_rebuilds_the_reports_pilot_rows_from_committed_runs(tmp_path: Path) -> None:
    root = Path(__file__).resolve().parents[1] / "results" / "pilots"
    prim, base = root / "diagnosis_242k" / "cpfp_prim_seed0", root / "diagnosis_242k" / "cpfp_baseline_seed0"
    out = runner.invoke(app, ["diagnose-table", str(prim), str(base)])
    assert out.exit_code == 0, out.output
    rows = [r for r in out.stdout.splitlines() if r.startswith("| `")]
    assert len(rows) == 4 and "| 2940 |" in rows[0] and "| 0.11 |" in rows[0]  # 326 / 2940 of the onion chef
    assert rows[2].split("|")[9].strip() == "—"  # a baseline has no training estimate
    conv = runner.invoke(app, ["diagnose-table", "--convergence", str(root / "budget" / "baseline__lam0.25__seed0")])
    assert conv.exit_code == 0 and "| 0 / 0 |" in conv.stdout  # the collapsed baseline
    bad = runner.invoke(app, ["diagnose-table", str(tmp_path)])
    assert bad.exit_code == 2 and "diagnose.json" in bad.stderr


def test_diagnose_table_estimate_compares_prims_training_estimate_with_the_truth(tmp_path: Path) -> None:
    import shutil

    sweep = Path(__file__).resolve().parents[1] / "results" / "sweeps" / "table4_close_pot_far_pot_1200k"
    prim = sweep / "prim__lam0.25__seed1"
    out = runner.invoke(app, ["diagnose-table", "--estimate", str(prim)])
    assert out.exit_code == 0, out.output
    rows = {r.split("|")[2].strip(): r.split("|") for r in out.stdout.splitlines() if r.startswith("| `")}
    metrics = [json.loads(line) for line in (prim / "metrics.jsonl").read_text().splitlines()][-4:]
    stoch = json.loads((prim / "eval_stochastic.json").read_text())["stochastic"]
    est = sum(m["power/estimate/player_1"] for m in metrics) / 4 * 105  # the kitchen's horizon
    mid = (stoch["power_crossfit"]["player_1"]["mean"] + stoch["power_plugin"]["player_1"]["mean"]) / 2
    assert rows["player_1"][3].strip() == f"{est:.0f}" and rows["player_1"][4].strip() == "4100"  # eval.json
    assert rows["player_1"][6].strip() == f"{est / mid:.2f}" == "0.15"  # the REPORT's blind tomato chef
    baseline = runner.invoke(app, ["diagnose-table", "--estimate", str(sweep / "baseline__lam0.25__seed0")])
    assert baseline.exit_code == 2 and "PRIM runs only" in baseline.stderr
    bare = tmp_path / "prim_without_stochastic"
    shutil.copytree(prim, bare, ignore=shutil.ignore_patterns("models", "eval_stochastic.json"))
    missing = runner.invoke(app, ["diagnose-table", "--estimate", str(bare)])
    assert missing.exit_code == 2 and "eval_stochastic.json" in missing.stderr and "Traceback" not in missing.output
    (bare / "eval_stochastic.json").write_bytes((prim / "eval_stochastic.json").read_bytes())
    logged = [json.loads(line) for line in (bare / "metrics.jsonl").read_text().splitlines()]
    stripped = [{k: v for k, v in m.items() if "estimate" not in k} for m in logged]
    (bare / "metrics.jsonl").write_text("".join(json.dumps(m) + "\n" for m in stripped))
    no_estimate = runner.invoke(app, ["diagnose-table", "--estimate", str(bare)])
    assert no_estimate.exit_code == 2 and "lacks power/estimate/player_0" in no_estimate.stderr
    both = runner.invoke(app, ["diagnose-table", "--estimate", "--critic", str(prim)])
    assert both.exit_code == 2 and "at most one" in both.stderr


# ---------------------------------------------------------------- the critic against Monte Carlo returns


class ScaledValue:
    def __init__(self, inner: ExactValue, scale: float) -> None:
        self.inner, self.scale = inner, scale

    def values(self, states: Sequence[Hashable]) -> np.ndarray:
        return self.scale * self.inner.values(states)


def _check_states(game: Game) -> tuple[list[Hashable], list[int]]:
    from prcli.evaluate.diagnose import state_time

    s0 = game.sample_initial(np.random.default_rng(0))
    return [s0], [state_time(s0)]


@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_critic_check_of_a_perfect_and_a_shrunk_critic(game_file: Path, scale: float) -> None:
    """Deterministic policies, so one rollout is exact: a perfect critic (γ = 1) sees every value difference
    and its power is the Monte Carlo one; a critic at half scale sees half of each difference."""
    from prcli.evaluate.critic_check import critic_check

    game = load_game(str(game_file))
    actors = {i: FixedActionActor(0, 2) for i in range(2)}  # both share
    ev = ExactPower(game, ActorPolicy(game, actors, True), 1.0)
    values = {i: ScaledValue(ExactValue(ev, i), scale) for i in range(2)}
    states, times = _check_states(game)
    res = critic_check(game, actors, values, states, times, gamma=1.0, rollouts=1).to_json()
    assert set(res["agents"]) == {"player_0", "player_1"}
    for agent in res["agents"].values():
        # from start, j's solo leads to `apart` (worth 1) instead of `joint` (worth 3): a drop of 2
        assert agent["drop_seen"] == pytest.approx(scale) and agent["drop_seen_all"] == pytest.approx(scale)
        assert agent["level_ratio"] == pytest.approx(scale)
        assert agent["power"]["mc_undiscounted"] == pytest.approx(2.0)
        assert agent["power"]["mc_discounted"] == pytest.approx(2.0)  # γ = 1
        assert agent["power"]["critic_exhaustive"] == pytest.approx(2.0 * scale)
        assert agent["pick_share"] == pytest.approx(1.0) and agent["discount_share"] == pytest.approx(1.0)
        assert agent["levels"]["on_policy"]["mc_discounted"] == pytest.approx(3.0)
        assert agent["levels"]["worst_deviation"]["mc_discounted"] == pytest.approx(1.0)


def test_critic_check_discounting(game_file: Path) -> None:
    """With γ < 1 the discounted Monte Carlo power is the undiscounted one with later rewards weighted by γ."""
    from prcli.evaluate.critic_check import critic_check

    game = load_game(str(game_file))
    actors = {i: FixedActionActor(0, 2) for i in range(2)}
    ev = ExactPower(game, ActorPolicy(game, actors, True), 1.0)
    values = {i: ExactValue(ev, i) for i in range(2)}
    states, times = _check_states(game)
    res = critic_check(game, actors, values, states, times, gamma=0.5, rollouts=1).to_json()
    for agent in res["agents"].values():
        assert agent["power"]["mc_undiscounted"] == pytest.approx(2.0)
        assert agent["power"]["mc_discounted"] == pytest.approx(0.5 * 2.0)  # the one remaining step, weighted by γ
        assert agent["discount_share"] == pytest.approx(0.5)


def test_diagnose_cli_critic_rollouts(runs: dict[str, Path]) -> None:
    res = _diagnose_cli(runs["prim"], "--critic-rollouts", "2")
    assert set(res) == {"run", "lambda", "episode", "summary", "samples", "critic"}
    crit = res["critic"]
    assert crit["setup"]["rollouts"] == 2 and crit["value"] == "critic"
    assert set(crit["agents"]) == {"player_0", "player_1"}
    for agent in crit["agents"].values():
        assert agent["states"] > 0 and agent["power"]["mc_undiscounted"] >= 0
    bad = runner.invoke(app, ["diagnose", str(runs["prim"]), "--critic-rollouts", "-1"])
    assert bad.exit_code == 2 and "--critic-rollouts" in bad.output


def test_diagnose_table_critic(runs: dict[str, Path], tmp_path: Path) -> None:
    import shutil

    run = tmp_path / "prim"
    shutil.copytree(runs["prim"], run)
    plain = runner.invoke(app, ["diagnose-table", "--critic", str(run)])
    assert plain.exit_code == 2 and "--critic-rollouts" in plain.output  # no critic section yet
    (run / "diagnose.json").write_text(json.dumps(_diagnose_cli(run, "--critic-rollouts", "2")))
    table = runner.invoke(app, ["diagnose-table", "--critic", str(run)])
    assert table.exit_code == 0, table.output
    lines = [ln for ln in table.stdout.splitlines() if ln.startswith("| `prim`")]
    assert len(lines) == 2 and all(ln.count("|") == 12 for ln in lines)
    both = runner.invoke(app, ["diagnose-table", "--critic", "--convergence", str(run)])
    assert both.exit_code == 2
