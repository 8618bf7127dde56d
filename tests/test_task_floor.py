"""The task floor: its multiplier's update, its training on a game whose frontier is known, and its bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from prcli.cli import app
from prcli.exact.solve import action_values
from prcli.games import load_game
from prcli.train.config import load_config
from prcli.train.runs import resume_run, start_run
from prcli.train.task_floor import TaskFloor, reference_from

ASSETS = Path(__file__).parent / "assets"
runner = CliRunner()


def test_reference_is_the_mean_of_the_last_pre_start_measures_and_lambda_is_zero_until_then() -> None:
    floor = TaskFloor(0.9, start_steps=500, phase_steps=100, window=3)
    measured = []
    for k, task in enumerate([1.0, 2.0, 3.0, 4.0, 5.0], start=1):  # iterations ending at 100 .. 500 steps
        steps = 100 * k
        if floor.wants_measure(steps):
            measured.append(task)
            floor.update(task, steps)
        else:
            floor.update(None, steps)
        assert floor.value == (0.0 if k < 5 else 0.01)
    assert measured == [3.0, 4.0, 5.0]  # only the last `window` iterations are measured
    assert floor.reference == pytest.approx(4.0)
    assert floor.target == pytest.approx(3.6)


def test_lambda_rises_above_the_floor_falls_below_and_stays_in_bounds() -> None:
    floor = TaskFloor(0.8, start_steps=0, phase_steps=1, reference=10.0)
    lams = []
    for step in range(1, 71):  # 30 iterations comfortably above the floor (task 10 > 8), then 40 below (task 4)
        floor.update(10.0 if step <= 30 else 4.0, step)
        lams.append(floor.value)
    up, down = lams[:30], lams[30:]
    assert all(b >= a for a, b in zip(up, up[1:], strict=False)) and up[-1] > 0.01
    assert up[-1] == pytest.approx(1.0)  # the upper bound is reached and held
    assert all(b <= a for a, b in zip(down, down[1:], strict=False)) and down[-1] == pytest.approx(1e-4)
    assert all(1e-4 - 1e-12 <= x <= 1.0 + 1e-12 for x in lams)
    steps = np.diff(np.log(lams))
    assert np.all(np.abs(steps) <= (2.0 + 1.0) * 0.25 + 1e-9)  # one measure moves λ by at most e^((Kp+Ki)·0.25)
    # anti-windup: after the long stretch at the lower bound, a return above the floor raises λ at once
    floor.update(10.0, 71)
    assert floor.value > 1e-4


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.0, 20.0), min_size=1, max_size=30), st.integers(0, 29))
def test_a_resumed_floor_continues_exactly(tasks: list[float], cut: int) -> None:
    cut = min(cut, len(tasks))
    whole = TaskFloor(0.9, start_steps=3, phase_steps=1)
    for k, t in enumerate(tasks, start=1):
        whole.update(t, k)
    first = TaskFloor(0.9, start_steps=3, phase_steps=1)
    for k, t in enumerate(tasks[:cut], start=1):
        first.update(t, k)
    state = json.loads(json.dumps(first.state_dict()))  # as the checkpoint's state.json holds it
    second = TaskFloor(0.9, start_steps=3, phase_steps=1)
    second.load_state_dict(state)
    for k, t in enumerate(tasks[cut:], start=cut + 1):
        second.update(t, k)
    assert second.state_dict() == whole.state_dict()
    assert math.isclose(second.value, whole.value)


def test_reference_from_run_directories(tmp_path: Path) -> None:
    (tmp_path / "eval.json").write_text(json.dumps({"task_reward": 124.0}))
    assert reference_from(str(tmp_path)) == 124.0
    for seed, task in [(0, 100.0), (1, 140.0)]:
        (tmp_path / f"baseline__seed{seed}").mkdir()
        (tmp_path / f"baseline__seed{seed}" / "eval.json").write_text(json.dumps({"task_reward": task}))
    assert reference_from(str(tmp_path / "baseline__seed*")) == 120.0  # a row's mean over its seeds
    assert reference_from(str(tmp_path / "baseline__seed{seed}"), seed=1) == 140.0
    assert reference_from("3.5") == 3.5 and reference_from(2) == 2.0 and reference_from(None) is None
    with pytest.raises(Exception, match="neither a number nor run directories with eval.json"):
        reference_from(str(tmp_path / "missing"))


@pytest.mark.parametrize(("floor", "method"), [(0.6, "prim"), (0.9, "prim"), (0.6, "sbpr")])
def test_training_with_a_floor_ends_on_the_frontier_at_or_above_it(tmp_path: Path, floor: float, method: str) -> None:
    """attack_defense: X has task 3, power 3; Y task 2, power 0. Reference 3: floor 0.6 admits Y, 0.9 only X.

    The floor's training must end at an action whose task is at least floor × 3 with the least power the
    exact frontier (``prcli solve``'s action values) allows at that task.
    """
    over = {"method": method, "task_floor": floor, "task_reference": 3.0, "total_steps": 14_336}
    if method == "prim":
        over["power_estimator"] = "exact"
    cfg = load_config(ASSETS / "tiny.yaml", over)
    out = start_run(cfg, tmp_path / "run", progress=False)
    game = load_game("attack_defense")
    for i, agent in enumerate(game.agents):
        values = {a.name: a for a in action_values(game, i)}
        chosen = values[out["greedy_actions"][agent]]
        assert chosen.task >= floor * 3.0 - 1e-9
        admissible = [a.power for a in values.values() if a.task >= floor * 3.0 - 1e-9]
        assert chosen.power <= min(admissible) + 1e-9
    assert out["task_floor"]["floor"] == floor and out["task_floor"]["reference"] == 3.0
    rows = [json.loads(line) for line in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    assert all("power/lambda" in r and r["task_floor/target"] == pytest.approx(floor * 3.0) for r in rows)
    assert list((tmp_path / "run" / "logs" / "task_floor").glob("events.out.tfevents.*"))


def test_the_floor_survives_an_interruption_exactly(tmp_path: Path) -> None:
    """A run stopped before its penalty starts and resumed keeps the floor's measures, reference and λ exactly.

    Replaying the run's logged measures through a fresh multiplier gives every logged λ and the reference:
    the pre-start history, the integral and the clock crossed the checkpoint intact.
    """
    over = {
        "method": "prim", "power_estimator": "exact", "task_floor": 0.8,
        "lambda_ramp_start": 1024, "total_steps": 3072, "time_budget_s": 1e-9,
    }  # fmt: skip
    run = tmp_path / "cut"
    start_run(load_config(ASSETS / "tiny.yaml", over), run, progress=False)  # stops after its first iteration
    assert len((run / "metrics.jsonl").read_text().splitlines()) == 1
    (run / "eval.json").unlink()
    (run / "config.yaml").write_text((run / "config.yaml").read_text().replace("time_budget_s: 1.0e-09", "time_budget_s: null"))
    final = resume_run(run, progress=False)
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2, 3, 4, 5, 6]
    replay = TaskFloor(0.8, start_steps=1024, phase_steps=512)
    for r in rows:
        assert r["power/lambda"] == pytest.approx(replay.value)
        replay.update(r.get("task_floor/task"), r["train/steps/player_0"])
        if "task_floor/reference" in r:
            assert r["task_floor/reference"] == pytest.approx(replay.reference)
    assert rows[1]["task_floor/reference"] == pytest.approx(np.mean([rows[0]["task_floor/task"], rows[1]["task_floor/task"]]))
    assert final["task_floor"]["lambda"] == pytest.approx(replay.value)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--task-floor", "0"], "outside (0, 1]"),
        (["--task-floor", "1.5"], "outside (0, 1]"),
        (["--task-floor", "-0.2"], "outside (0, 1]"),
        (["--task-floor", "most"], "is not a number"),
        (["--task-floor", "0.9", "--lambda", "0.1"], "--lambda with a task floor"),
        (["--task-floor", "0.9", "--method", "baseline"], "applies to PRIM and SBPR only"),
        (["--task-floor", "0.9"], "needs lambda_ramp_start"),
        (["--task-reference", "3"], "applies with task_floor only"),
        (["--task-floor", "0.9", "--task-reference", "no/such/run"], "neither a number nor run directories"),
    ],
)
def test_a_bad_floor_is_one_line_exit_2_and_nothing_written(tmp_path: Path, args: list[str], words: str) -> None:
    out = tmp_path / "run"
    res = runner.invoke(app, ["train", "--config", str(ASSETS / "tiny.yaml"), "--out", str(out), *args])
    assert res.exit_code == 2, res.output
    assert words in res.output
    assert len(res.output.strip().splitlines()) == 1 and "Traceback" not in res.output
    assert not out.exists()


def test_plot_curves_draws_lambda(tmp_path: Path) -> None:
    over = {"method": "prim", "power_estimator": "exact", "task_floor": 0.8, "task_reference": 3.0, "total_steps": 2048}
    cfg = load_config(ASSETS / "tiny.yaml", over)
    start_run(cfg, tmp_path / "runs" / "a", progress=False)
    fig = tmp_path / "lambda.png"
    res = runner.invoke(app, ["plot", "curves", str(tmp_path / "runs"), "--metric", "lambda", "--out", str(fig)])
    assert res.exit_code == 0, res.output
    assert fig.is_file()
    lam = np.genfromtxt(fig.with_suffix(".csv"), delimiter=",", names=True, dtype=None, encoding=None)
    assert len(np.atleast_1d(lam)) > 0
