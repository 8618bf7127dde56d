from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.report.run_index import find_runs, group_rows
from prcli.report.training_plots import row_curves, run_points

runner = CliRunner()
AGENTS = ("player_0", "player_1")


def make_curve_run(
    root: Path,
    row: str,
    seed: int,
    values: list[float],
    *,
    game: str = "close_pot_far_pot",
    lam: float = 0.25,
    final: tuple[int, float] | None = None,
) -> Path:
    """A run with an evaluation every 1000 steps (agent 1's objective is agent 0's minus 1)."""
    d = root / f"{row}__lam{lam:g}__seed{seed}"
    d.mkdir(parents=True)
    lines = []
    for k, v in enumerate(values):
        row_json = {"iteration": 2 * k + 1, **{f"train/steps/{a}": 500 * (2 * k + 1) for a in AGENTS}}
        lines.append(json.dumps(row_json))  # an iteration without evaluation
        ev = {"pr_objective": {"player_0": v, "player_1": v - 1}, "lambda": lam}
        lines.append(json.dumps({"iteration": 2 * k + 2, **{f"train/steps/{a}": 1000 * (k + 1) for a in AGENTS}, "eval": ev}))
    (d / "metrics.jsonl").write_text("\n".join(lines) + "\n")
    (d / "sweep_row.json").write_text(json.dumps({"row": row, "display": row.upper(), "lambda": lam, "seed": seed, "game": game}))
    if final is not None:
        steps, v = final
        training = {"env_steps": dict.fromkeys(AGENTS, steps), "elapsed_s": 1.0, "stopped": "time_budget"}
        out = {"task_reward": v, "power": dict.fromkeys(AGENTS, 0.0), "lambda": lam, "training": training}
        (d / "eval.json").write_text(json.dumps(out | {"pr_objective": {"player_0": v, "player_1": v - 1}}))
    return d


def test_run_points_reads_eval_rows_and_the_final_eval(tmp_path: Path) -> None:
    d = make_curve_run(tmp_path, "prim_ablate_vf", 0, [1.0, 2.0], final=(2500, 5.0))
    with open(d / "metrics.jsonl", "a") as f:
        f.write('{"iteration": 5, "eval": {"pr_obj')  # cut by a killed worker
    (record,) = find_runs(tmp_path, finished_only=False)
    pts = run_points(record)
    assert pts["player_0"] == [(1000, 1.0), (2000, 2.0), (2500, 5.0)]
    assert pts["player_1"] == [(1000, 0.0), (2000, 1.0), (2500, 4.0)]


def test_row_curves_mean_and_std_over_seeds(tmp_path: Path) -> None:
    make_curve_run(tmp_path, "prim", 0, [1.0, 2.0, 3.0])
    make_curve_run(tmp_path, "prim", 1, [3.0, 4.0, 9.0])
    make_curve_run(tmp_path, "prim", 2, [2.0, 6.0])  # stopped early: its last step has 2 seeds
    (group,) = group_rows(find_runs(tmp_path, finished_only=False))["close_pot_far_pot"]
    c = row_curves(group)["player_0"]
    assert c.steps.tolist() == [1000, 2000, 3000] and c.seeds == 3
    assert c.mean.tolist() == pytest.approx([2.0, 4.0, 6.0])
    assert c.std.tolist() == pytest.approx([np.std([1, 3, 2]), np.std([2, 4, 6]), np.std([3, 9])])


def test_the_curves_title_says_seed_for_one(tmp_path: Path) -> None:
    from prcli.report.training_plots import curves_title

    make_curve_run(tmp_path / "one", "prim", 0, [1.0, 2.0])
    (one,) = group_rows(find_runs(tmp_path / "one", finished_only=False))["close_pot_far_pot"]
    assert curves_title("close_pot_far_pot", [one]).endswith("mean ± std over 1 seed")
    make_curve_run(tmp_path / "two", "prim", 0, [1.0, 2.0])
    make_curve_run(tmp_path / "two", "prim", 1, [1.0, 2.0])
    (two,) = group_rows(find_runs(tmp_path / "two", finished_only=False))["close_pot_far_pot"]
    assert curves_title("close_pot_far_pot", [one, two]).endswith("over 1/2 seeds")


def test_plot_curves_cli_writes_a_png(tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    rng = np.random.default_rng(0)
    for row, level in [("baseline", 50.0), ("sbpr", 65.0), ("prim", 73.0)]:
        for seed in range(3):
            make_curve_run(runs, row, seed, list(level * (1 - np.exp(-np.arange(1, 9) / 3)) + rng.normal(0, 3, 8)))
    out = tmp_path / "fig" / "curves.png"
    result = runner.invoke(app, ["plot", "curves", str(runs), "--rows", "baseline,prim", "--rows", "sbpr", "--out", str(out)])
    assert result.exit_code == 0, result.output
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert not list(out.parent.glob(".*"))  # no temporary files left


def test_the_training_task_return_curve_and_the_csv_beside_every_figure(tmp_path: Path) -> None:
    """``--metric task_return`` reads every iteration's train/task_return; the CSV holds the figure's means and stds."""
    import csv

    runs = tmp_path / "runs"
    for seed, returns in enumerate([[1.0, 4.0, 10.0], [3.0, 8.0]]):  # seed 1 stopped an iteration early
        d = make_curve_run(runs, "sbpr", seed, [0.0])
        lines = [
            {"iteration": k + 1, **{f"train/steps/{a}": 100 * (k + 1) for a in AGENTS}}
            | {"train/task_return/player_0": r, "train/task_return/player_1": 2 * r}
            for k, r in enumerate(returns)
        ]
        (d / "metrics.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    out = tmp_path / "fig" / "task.png"
    result = runner.invoke(app, ["plot", "curves", str(runs), "--metric", "task_return", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:4] == b"\x89PNG"
    rows = list(csv.DictReader(out.with_suffix(".csv").open()))
    p1 = [(int(r["env_steps"]), float(r["mean"]), float(r["std"]), int(r["seeds_with_value"])) for r in rows[3:]]
    assert {r["agent"] for r in rows[:3]} == {"player_0"} and {r["agent"] for r in rows[3:]} == {"player_1"}
    assert p1 == [(100, 4.0, 2.0, 2), (200, 12.0, 4.0, 2), (300, 20.0, 0.0, 1)]
    assert {r["seeds"] for r in rows} == {"2"} and {r["row"] for r in rows} == {"sbpr"}
    # the PR objective's figure (the default) has its CSV too; an unknown metric is one line, exit 2, nothing written
    make_curve_run(tmp_path / "evaluated", "prim", 0, [1.0, 2.0])
    result = runner.invoke(app, ["plot", "curves", str(tmp_path / "evaluated"), "--out", str(tmp_path / "pr.png")])
    assert result.exit_code == 0, result.output
    want = ["prim,PRIM,player_0,1000,1.0,0.0,1,1", "prim,PRIM,player_0,2000,2.0,0.0,1,1"]
    assert (tmp_path / "pr.csv").read_text().splitlines()[1:3] == want
    bad = runner.invoke(app, ["plot", "curves", str(runs), "--metric", "power", "--out", str(tmp_path / "x.png")])
    want_error = "unknown metric 'power'; expected one of ['lambda', 'pr_objective', 'task_return']"
    assert bad.exit_code == 2 and want_error in bad.stderr
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "x.csv").exists()


def test_the_seeds_csv_holds_each_runs_values_and_the_figures_means_are_over_them(tmp_path: Path) -> None:
    """``<stem>_seeds.csv``: one line per run × agent × step count; grouped, its values give the ``.csv``'s mean and std."""
    import csv

    runs = tmp_path / "runs"
    make_curve_run(runs, "prim", 0, [1.0, 2.0, 3.0], final=(3500, 7.0))
    make_curve_run(runs, "prim", 1, [3.0, 6.0])  # stopped early
    make_curve_run(runs, "sbpr", 0, [5.0])
    out = tmp_path / "fig" / "pr.png"
    result = runner.invoke(app, ["plot", "curves", str(runs), "--rows", "sbpr,prim", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert f"wrote {tmp_path / 'fig' / 'pr_seeds.csv'}" in " ".join(result.output.split())
    seeds = list(csv.DictReader((tmp_path / "fig" / "pr_seeds.csv").open()))
    assert list(seeds[0]) == ["row", "display", "seed", "run", "agent", "env_steps", "value"]
    assert [r["row"] for r in seeds] == ["sbpr"] * 2 + ["prim"] * 12  # the figure's row order
    prim_p0 = [r for r in seeds if r["row"] == "prim" and r["agent"] == "player_0"]
    p0 = [(r["seed"], r["run"], int(r["env_steps"]), float(r["value"])) for r in prim_p0]
    assert p0 == [
        ("0", "prim__lam0.25__seed0", 1000, 1.0),
        ("0", "prim__lam0.25__seed0", 2000, 2.0),
        ("0", "prim__lam0.25__seed0", 3000, 3.0),
        ("0", "prim__lam0.25__seed0", 3500, 7.0),  # the final evaluation, as the figure draws it
        ("1", "prim__lam0.25__seed1", 1000, 3.0),
        ("1", "prim__lam0.25__seed1", 2000, 6.0),
    ]
    by_key: dict[tuple[str, str, int], list[float]] = {}
    for r in seeds:
        by_key.setdefault((r["row"], r["agent"], int(r["env_steps"])), []).append(float(r["value"]))
    means = list(csv.DictReader(out.with_suffix(".csv").open()))
    assert len(means) == len(by_key)
    for m in means:
        values = by_key[(m["row"], m["agent"], int(m["env_steps"]))]
        assert (float(m["mean"]), float(m["std"]), int(m["seeds_with_value"])) == pytest.approx(
            (np.mean(values), np.std(values), len(values))
        )
    # a seeds CSV with other content is not replaced without --force, and then nothing is written
    (tmp_path / "fig" / "pr_seeds.csv").write_text("edited\n")
    png = out.read_bytes()
    again = runner.invoke(app, ["plot", "curves", str(runs), "--rows", "sbpr,prim", "--out", str(out)])
    assert again.exit_code == 2 and "pr_seeds.csv exists with different content;" in " ".join(again.stderr.split())
    assert out.read_bytes() == png and (tmp_path / "fig" / "pr_seeds.csv").read_text() == "edited\n"


def test_plot_curves_reads_several_directories_and_counts_a_run_named_twice_once(tmp_path: Path) -> None:
    make_curve_run(tmp_path / "a", "prim", 0, [1.0, 2.0])
    make_curve_run(tmp_path / "b", "prim", 1, [3.0, 6.0])
    out = tmp_path / "both.png"
    args = ["plot", "curves", str(tmp_path / "a"), str(tmp_path / "b"), str(tmp_path / "a"), "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    first = out.with_suffix(".csv").read_text().splitlines()[1]
    assert first == "prim,PRIM,player_0,1000,2.0,1.0,2,2"  # mean and std of 1 and 3, over both seeds
    make_curve_run(tmp_path / "c", "prim", 1, [0.0])  # seed 1 again, from another directory
    again = runner.invoke(app, ["plot", "curves", str(tmp_path / "b"), str(tmp_path / "c"), "--out", str(tmp_path / "x.png")])
    assert again.exit_code == 2 and "several runs with seed 1" in again.stderr


def test_plot_curves_default_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    make_curve_run(tmp_path / "runs", "prim", 0, [1.0, 2.0])
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["plot", "curves", "runs", "--rows", "prim"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "results" / "figures" / "close_pot_far_pot_curves_prim.png").is_file()
    assert (tmp_path / "results" / "figures" / "close_pot_far_pot_curves_prim.csv").is_file()


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("unknown_row", "unknown row 'sbpr'; expected one of ['prim']"),
        ("two_games", "holds runs of several games ['close_pot_far_pot', 'explosion']"),
        ("mixed_lambda", "row 'prim' of close_pot_far_pot mixes λ [0.25, 0.5]"),
        ("no_evals", "no evaluations in the runs of close_pot_far_pot"),
        ("empty", "no runs (metrics.jsonl or eval.json) under"),
        ("missing", "does not exist"),
    ],
)
def test_bad_plot_input_is_one_line_exit_2(tmp_path: Path, case: str, message: str) -> None:
    runs = tmp_path / "runs"
    runs.mkdir()
    if case in ("unknown_row", "two_games", "mixed_lambda"):
        make_curve_run(runs, "prim", 0, [1.0])
    if case == "two_games":
        make_curve_run(runs, "sbpr", 0, [1.0], game="explosion")
    if case == "mixed_lambda":
        make_curve_run(runs, "prim", 1, [1.0], lam=0.5)
    if case == "no_evals":
        make_curve_run(runs, "prim", 0, [])
    args = ["plot", "curves", str(runs if case != "missing" else tmp_path / "nope"), "--out", str(tmp_path / "o.png")]
    result = runner.invoke(app, args + (["--rows", "sbpr"] if case == "unknown_row" else []))
    assert result.exit_code == 2, result.output
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o.png").exists()


def test_probe_points_and_the_adversary_plot(tmp_path: Path) -> None:
    from prcli.report.training_plots import probe_points

    key = "adversary/probe/shared_pot_sabotage/player_1_vs_player_0"
    for seed, ps in enumerate([[0.2, 0.6, 0.9], [0.4, 0.8, 1.0]]):
        d = make_curve_run(tmp_path, "prim", seed, [1.0, 2.0, 3.0])
        rows = [json.dumps({"iteration": k + 1, "train/steps/player_0": 1000 * (k + 1), key: p}) for k, p in enumerate(ps)]
        (d / "metrics.jsonl").write_text("\n".join(rows) + "\n")
    (record, _) = find_runs(tmp_path, finished_only=False)
    assert probe_points(record, "shared_pot_sabotage") == {"player_1_vs_player_0": [(1000, 0.2), (2000, 0.6), (3000, 0.9)]}
    out = tmp_path / "fig4c.png"
    result = runner.invoke(app, ["plot", "adversary", str(tmp_path), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 0
    bad = runner.invoke(app, ["plot", "adversary", str(tmp_path), "--probe", "nope", "--out", str(tmp_path / "x.png")])
    assert bad.exit_code == 2 and "no adversary/probe/nope values" in bad.stderr and not (tmp_path / "x.png").exists()
