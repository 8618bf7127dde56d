"""``prcli atlas`` (issue 21, point 3): the numbers, the missing files, the writing rules and the command."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fake_runs import AGENTS, final_eval
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.report.atlas import build_atlas
from prcli.report.atlas_tables import to_compact_markdown, to_csv, to_markdown, to_seeds_csv

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]
LAM = 0.25
DISPLAY = {"baseline": "Task-only baseline", "sbpr": "SBPR", "prim": "PRIM"}


def make_run(
    root: Path,
    layout: str,
    method: str,
    seed: int,
    *,
    task: float,
    power: tuple[float, float],
    stochastic: tuple[float, tuple[float, float], tuple[float, float]] | None = None,
) -> Path:
    """A finished atlas run as the sweep exports it; ``stochastic`` = (task, plug-in powers, cross-fitted powers)."""
    d = root / f"{layout}.{method}__lam{LAM:g}__seed{seed}"
    d.mkdir(parents=True)
    game = f"overcooked-{layout}"
    info = {"sweep": "atlas", "row": f"{layout}.{method}", "display": f"{layout}: {DISPLAY[method]}", "method": method}
    (d / "sweep_row.json").write_text(json.dumps(info | {"lambda": LAM, "seed": seed, "game": game}))
    final = final_eval(task, power, LAM, elapsed=5.0)
    (d / "eval.json").write_text(json.dumps(final))
    if stochastic is not None:
        s_task, plugin, crossfit = stochastic
        st = {
            "episodes": 5,
            "samples": 16,
            "task_reward": {a: {"mean": s_task, "ci95": 0.0} for a in AGENTS},
            "power_plugin": {a: {"mean": p, "ci95": 1.0} for a, p in zip(AGENTS, plugin, strict=True)},
            "power_crossfit": {a: {"mean": p, "ci95": 2.0} for a, p in zip(AGENTS, crossfit, strict=True)},
        }
        (d / "eval_stochastic.json").write_text(json.dumps(final | {"deterministic": False, "stochastic": st}))
    return d


def _stats(mean: float, std: float) -> dict[str, float]:
    return {"mean": mean, "std": std, "std_runs": std, "min": mean - std, "max": mean + std}


def make_stress(path: Path, runs: list[Path], game: str, drops: dict[str, tuple[float, float]], free: float = 40.0) -> Path:
    """A `prcli stress --out` result in its real schema; ``drops``: fault name -> (player_0's, player_1's) mean drop."""
    faults = []
    for name, per_ego in drops.items():
        egos = {
            a: {
                "fault_free": _stats(free, 5.0),
                "faulted": _stats(free - d, 6.0),
                "drop": _stats(d, 3.0),
                "worst_over_times": None,
                "worst_drop": None,
                "power": None,
            }
            for a, d in zip(AGENTS, per_ego, strict=True)
        }
        faults.append({"name": name, "params": {"coplayer": None, "type": name}, "egos": egos})
    res = {
        "game": game,
        "runs": [str(r) for r in runs],
        "episodes": 4,
        "seed": 0,
        "deterministic": False,
        "engine": "shared",
        "faults": faults,
        "cost": {"nodes": 1, "forwards": 1, "transitions": 1},
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(res))
    return path


# per seed: task, det powers, stochastic (task, plug-in, cross-fitted)
GRID: dict[tuple[str, str], list[tuple[float, tuple[float, float], Any]]] = {
    ("cramped_room", "baseline"): [
        (0.0, (0.0, 0.0), (20.0, (100.0, 60.0), (80.0, 40.0))),
        (20.0, (30.0, 10.0), (40.0, (120.0, 80.0), (100.0, 60.0))),
        (0.0, (0.0, 0.0), (30.0, (110.0, 70.0), (90.0, 50.0))),
    ],
    ("cramped_room", "sbpr"): [
        (20.0, (10.0, 10.0), (30.0, (50.0, 30.0), (40.0, 20.0))),
        (0.0, (0.0, 0.0), (20.0, (40.0, 20.0), (30.0, 10.0))),
        (20.0, (20.0, 10.0), (25.0, (60.0, 40.0), (50.0, 30.0))),
    ],
}


def grid(root: Path) -> dict[tuple[str, str], list[Path]]:
    return {
        key: [make_run(root, *key, s, task=t, power=p, stochastic=st) for s, (t, p, st) in enumerate(seeds)]
        for key, seeds in GRID.items()
    }


def rows_of(csv_text: str) -> dict[str, dict[str, str]]:
    return {r["row"]: r for r in csv.DictReader(io.StringIO(csv_text))}


def expected(key: tuple[str, str]) -> dict[str, tuple[float, float]]:
    seeds = GRID[key]
    task = np.array([t for t, _, _ in seeds])
    power = np.array([sum(p) for _, p, _ in seeds])
    s_task = np.array([st[0] for _, _, st in seeds])
    plugin = np.array([sum(st[1]) for _, _, st in seeds])
    cross = np.array([sum(st[2]) for _, _, st in seeds])
    mid = (plugin + cross) / 2
    return {
        "task": (task.mean(), task.std()),
        "team_power": (power.mean(), power.std()),
        "team_pr_objective": ((2 * task - LAM * power).mean(), (2 * task - LAM * power).std()),
        "task_stochastic": (s_task.mean(), s_task.std()),
        "team_power_stochastic": (mid.mean(), mid.std()),
        "team_pr_objective_stochastic": ((2 * s_task - LAM * mid).mean(), (2 * s_task - LAM * mid).std()),
        "bracket": (cross.mean(), plugin.mean()),
    }


def test_the_csv_holds_means_and_stds_over_seeds_ratios_and_the_loss_under_faults(tmp_path: Path) -> None:
    runs = grid(tmp_path / "atlas")
    drops = {"random": (10.0, 20.0), "frozen": (30.0, 40.0), "adversarial": (0.0, 20.0)}  # mean 20
    make_stress(tmp_path / "stress" / "cramped_room__sbpr.json", runs["cramped_room", "sbpr"], "overcooked:cramped_room", drops)
    rows = rows_of(to_csv(build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")))
    assert list(rows) == ["cramped_room.baseline", "cramped_room.sbpr"]
    for key in GRID:
        row, want = rows[f"{key[0]}.{key[1]}"], expected(key)
        assert (row["layout"], row["method"], row["seeds"], row["stochastic_seeds"]) == (key[0], key[1], "3", "3")
        for col in ("task", "team_power", "team_pr_objective", "task_stochastic", "team_power_stochastic"):
            assert (float(row[f"{col}_mean"]), float(row[f"{col}_std"])) == pytest.approx(want[col]), col
        col = "team_pr_objective_stochastic"
        assert (float(row[f"{col}_mean"]), float(row[f"{col}_std"])) == pytest.approx(want[col])
        assert (float(row["team_power_crossfit_mean"]), float(row["team_power_plugin_mean"])) == pytest.approx(want["bracket"])
    base, sbpr = expected(("cramped_room", "baseline")), expected(("cramped_room", "sbpr"))
    ratio = sbpr["team_power_stochastic"][0] / base["team_power_stochastic"][0]
    assert float(rows["cramped_room.sbpr"]["power_ratio_stochastic"]) == pytest.approx(ratio)
    assert float(rows["cramped_room.sbpr"]["power_ratio"]) == pytest.approx(sbpr["team_power"][0] / base["team_power"][0])
    assert float(rows["cramped_room.baseline"]["power_ratio_stochastic"]) == 1.0
    assert float(rows["cramped_room.sbpr"]["stress_drop_mean"]) == pytest.approx(20.0)
    assert float(rows["cramped_room.sbpr"]["stress_fault_free_mean"]) == pytest.approx(40.0)
    assert (rows["cramped_room.sbpr"]["stress_runs"], rows["cramped_room.sbpr"]["stress_faults"]) == (
        "3",
        "random+frozen+adversarial",
    )
    assert rows["cramped_room.baseline"]["stress_drop_mean"] == ""
    # per fault model, the mean over the egos
    by_fault = {f: rows["cramped_room.sbpr"][f"stress_drop_{f}"] for f in drops}
    assert by_fault == {"random": "15.0", "frozen": "35.0", "adversarial": "10.0"}
    assert rows["cramped_room.baseline"]["stress_drop_frozen"] == ""
    # the PR objective's gain over the baseline at the row's λ (here the same λ: the difference of the means)
    for how, col in (("", "team_pr_objective"), ("_stochastic", "team_pr_objective_stochastic")):
        assert float(rows["cramped_room.sbpr"][f"baseline_pr_objective{how}_mean"]) == pytest.approx(base[col][0])
        assert float(rows["cramped_room.sbpr"][f"pr_objective_gain{how}"]) == pytest.approx(sbpr[col][0] - base[col][0])


def test_the_seeds_csv_holds_each_runs_numbers_and_its_means_are_the_atlas_csvs(tmp_path: Path) -> None:
    grid(tmp_path / "atlas")
    make_run(tmp_path / "atlas", "cramped_room", "prim", 0, task=10.0, power=(4.0, 0.0))  # no eval_stochastic.json
    atlas = build_atlas(tmp_path / "atlas")
    seeds = list(csv.DictReader(io.StringIO(to_seeds_csv(atlas))))
    rows_in_order = [r.table.row for r in atlas.rows]
    assert [(r["row"], r["seed"]) for r in seeds] == [
        (row, str(s)) for row in rows_in_order for s in range(3 if "prim" not in row else 1)
    ]
    (prim,) = [r for r in seeds if r["method"] == "prim"]
    for r in (r for r in seeds if r["method"] != "prim"):
        method, seed = r["method"], int(r["seed"])
        task, power, (s_task, plugin, cross) = GRID["cramped_room", method][seed]
        assert r["run"] == f"cramped_room.{method}__lam{LAM:g}__seed{seed}"
        assert float(r["task"]) == pytest.approx(task) and float(r["team_power"]) == pytest.approx(sum(power))
        assert float(r["team_pr_objective"]) == pytest.approx(2 * task - LAM * sum(power))
        mid = (sum(plugin) + sum(cross)) / 2
        assert float(r["task_stochastic"]) == pytest.approx(s_task) and float(r["team_power_stochastic"]) == pytest.approx(mid)
        assert (float(r["team_power_crossfit"]), float(r["team_power_plugin"])) == pytest.approx((sum(cross), sum(plugin)))
        assert float(r["team_pr_objective_stochastic"]) == pytest.approx(2 * s_task - LAM * mid)
    assert (float(prim["task"]), float(prim["team_power"]), float(prim["team_pr_objective"])) == pytest.approx((10.0, 4.0, 19.0))
    assert [prim[c] for c in ("task_stochastic", "team_power_stochastic", "team_pr_objective_stochastic")] == ["", "", ""]
    # the atlas's means and stds are over exactly these lines
    rows = rows_of(to_csv(atlas))
    for name, row in rows.items():
        mine = [r for r in seeds if r["row"] == name]
        for col in ("task", "team_power", "team_pr_objective", "task_stochastic", "team_power_stochastic"):
            vals = [float(r[col]) for r in mine if r[col] != ""]
            if vals:
                assert (float(row[f"{col}_mean"]), float(row[f"{col}_std"])) == pytest.approx((np.mean(vals), np.std(vals))), col


def test_the_markdown_puts_the_stochastic_columns_first_and_rounds_as_prcli_table(tmp_path: Path) -> None:
    grid(tmp_path)
    md = to_markdown(build_atlas(tmp_path))
    head = next(line for line in md.splitlines() if line.startswith("| Layout"))
    assert head.index("Task (stoch.)") < head.index("Task (det.)")
    m = expected(("cramped_room", "sbpr"))["team_power_stochastic"]
    lo, hi = expected(("cramped_room", "sbpr"))["bracket"]
    assert f"| cramped_room | SBPR | 3 | 25.0 ± 4.1 | {m[0]:.1f} ± {m[1]:.1f} | [{lo:.1f}, {hi:.1f}] |" in md
    assert "| cramped_room | Task-only baseline | 3 |" in md and "| 1 (ref.) |" in md
    assert "All 6 runs have `eval_stochastic.json` (5 episodes × 16 samples per branch)." in md
    assert "not given (`--stress DIR`)" in md


def test_missing_files_give_dashes_and_the_caption_counts_them(tmp_path: Path) -> None:
    make_run(
        tmp_path, "forced_coordination", "baseline", 0, task=0.0, power=(0.0, 0.0), stochastic=(10.0, (4.0, 2.0), (2.0, 0.0))
    )
    make_run(tmp_path, "forced_coordination", "baseline", 1, task=0.0, power=(0.0, 0.0))  # no eval_stochastic.json
    make_run(tmp_path, "forced_coordination", "sbpr", 0, task=0.0, power=(0.0, 0.0))
    make_run(tmp_path, "coordination_ring", "sbpr", 0, task=20.0, power=(5.0, 5.0), stochastic=(20.0, (9.0, 9.0), (7.0, 7.0)))
    atlas = build_atlas(tmp_path)
    assert len(atlas.lacking_stochastic) == 2
    md = to_markdown(atlas)
    hint = "(`prcli eval RUN --stochastic --samples 16 --episodes 5`, as the others)"
    assert f"2 of 4 runs lack `eval_stochastic.json` {hint}" in md
    # the baseline row's stochastic cells are over its one seed that has one
    assert "| forced_coordination | Task-only baseline | 2 (1 stoch.) | 10.0 ± 0.0 | 4.0 ± 0.0 | [2.0, 6.0] |" in md
    # no stochastic file at all: dashes; the determinised row scores nothing, so no determinised ratio
    # (the baseline also scores 0, so by the PR objective the two tie)
    sbpr = "| forced_coordination | SBPR | 1 (0 stoch.) |" + " — |" * 7
    sbpr += " 0.0 ± 0.0 | 0.0 ± 0.0 | 0.0 ± 0.0 | +0.0 | — (task 0) |"
    assert sbpr in md
    # a layout without a baseline: no ratios
    rows = rows_of(to_csv(atlas))
    assert rows["coordination_ring.sbpr"]["power_ratio"] == rows["coordination_ring.sbpr"]["power_ratio_stochastic"] == ""
    assert (
        rows["forced_coordination.sbpr"]["stochastic_seeds"] == "0"
        and rows["forced_coordination.sbpr"]["task_stochastic_mean"] == ""
    )


def test_layouts_follow_the_sweeps_order(tmp_path: Path) -> None:
    for layout in ("cramped_room", "asymmetric_advantages"):
        make_run(tmp_path, layout, "baseline", 0, task=0.0, power=(0.0, 0.0))
    rows = [{"name": f"{x}.baseline"} for x in ("cramped_room", "asymmetric_advantages")]
    (tmp_path / "sweep.json").write_text(json.dumps({"rows": rows}))
    assert [r.layout for r in build_atlas(tmp_path).rows] == ["cramped_room", "asymmetric_advantages"]


def test_stress_results_are_matched_by_the_runs_they_name(tmp_path: Path) -> None:
    runs = grid(tmp_path / "atlas")
    base, sbpr = runs["cramped_room", "baseline"], runs["cramped_room", "sbpr"]
    game = "overcooked:cramped_room"  # the game's name, as prcli stress writes it (sweep_row.json has its slug)
    make_stress(tmp_path / "stress" / "wrong_game.json", base[:1], "overcooked:forced_coordination", {"random": (1, 3)})
    with pytest.raises(PrcliError, match="a stress result on 'overcooked:forced_coordination' for row 'cramped_room.baseline'"):
        build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")
    (tmp_path / "stress" / "wrong_game.json").unlink()
    # by the run directories' names, whatever path prcli stress was given; two of three seeds
    make_stress(
        tmp_path / "stress" / "anything.json", [Path("../elsewhere") / r.name for r in base[:2]], game, {"random": (1, 3)}
    )
    make_stress(tmp_path / "stress" / "other_sweep.json", [tmp_path / "nowhere__lam0.25__seed0"], game, {"random": (1, 3)})
    atlas = build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")
    md = to_markdown(atlas)
    assert "| 2.0 (5%) (2 of 3 seeds) |" in md  # a drop of 2 in a fault-free 40
    assert "Not matched to any row: `other_sweep.json`." in md
    make_stress(tmp_path / "stress" / "mixed.json", [base[0], sbpr[0]], game, {"random": (1, 3)})
    with pytest.raises(PrcliError, match="stresses runs of several rows"):
        build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")
    make_stress(tmp_path / "stress" / "mixed.json", [base[2]], game, {"random": (1, 3)})
    with pytest.raises(PrcliError, match="both stress row 'cramped_room.baseline'"):
        build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")
    (tmp_path / "stress" / "mixed.json").write_text(json.dumps({"runs": []}))
    with pytest.raises(PrcliError, match="not a `prcli stress --out` result"):
        build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")
    with pytest.raises(PrcliError, match="no `prcli stress --out` results"):
        build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "atlas")


def test_the_command_writes_then_leaves_identical_files_and_refuses_different_ones(tmp_path: Path) -> None:
    runs = grid(tmp_path / "atlas")
    make_stress(
        tmp_path / "stress" / "cramped_room__sbpr.json",
        runs["cramped_room", "sbpr"],
        "overcooked:cramped_room",
        {"random": (1, 3)},
    )
    fig = tmp_path / "figures" / "atlas.png"
    args = ["atlas", str(tmp_path / "atlas"), "--stress", str(tmp_path / "stress"), "--figure", str(fig)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    tables = tmp_path / "atlas" / "tables"
    md, csv_path = tables / "atlas.md", tables / "atlas.csv"
    assert f"wrote {md}" in result.output and f"wrote {fig}" in result.output
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert md.read_text().strip() in result.stdout
    assert f"Regenerate with `prcli atlas {tmp_path / 'atlas'} --stress {tmp_path / 'stress'}`" in md.read_text()
    again = runner.invoke(app, args)
    assert again.exit_code == 0, again.output
    assert f"unchanged {md}" in again.output and f"unchanged {csv_path}" in again.output and f"unchanged {fig}" in again.output
    before = {p: p.read_bytes() for p in (md, csv_path, fig)}
    make_run(tmp_path / "atlas", "cramped_room", "prim", 0, task=0.0, power=(1.0, 1.0))
    refused = runner.invoke(app, args)
    assert refused.exit_code == 2 and "exists with different content" in refused.output and "--force" in refused.output
    assert {p: p.read_bytes() for p in before} == before  # nothing written
    forced = runner.invoke(app, [*args, "--force"])
    assert forced.exit_code == 0, forced.output
    assert f"wrote {md}" in forced.output and "PRIM" in md.read_text()
    out = tmp_path / "elsewhere"
    elsewhere = runner.invoke(app, ["atlas", str(tmp_path / "atlas"), "--out", str(out)])
    assert elsewhere.exit_code == 0 and sorted(p.name for p in out.iterdir()) == [
        "atlas.csv",
        "atlas.md",
        "atlas_compact.md",
        "atlas_seeds.csv",
    ]


def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    for args, message in [
        (["atlas", str(tmp_path / "empty")], "no finished runs (eval.json) under"),
        (["atlas", str(tmp_path / "missing")], "does not exist"),
    ]:
        result = runner.invoke(app, args)
        assert result.exit_code == 2 and message in result.output, result.output
        assert len(result.output.strip().splitlines()) == 1
    make_run(tmp_path / "atlas", "cramped_room", "baseline", 0, task=0.0, power=(0.0, 0.0))
    result = runner.invoke(app, ["atlas", str(tmp_path / "atlas"), "--stress", str(tmp_path / "no_stress")])
    assert result.exit_code == 2 and "stress directory" in result.output
    assert not (tmp_path / "atlas" / "tables").exists() and sorted(p.name for p in (tmp_path / "empty").iterdir()) == []


def test_the_committed_atlas_pilot_tabulates() -> None:
    """The atlas's budget pilot as committed (results/pilots/atlas_921k; cheap: it reads their JSON files)."""
    atlas_dir = ROOT / "results" / "pilots" / "atlas_921k"
    atlas = build_atlas(atlas_dir)
    row = next(r for r in atlas.rows if r.game == "overcooked-cramped_room" and r.method == "baseline")
    final = json.loads((atlas_dir / "cramped_room.baseline__lam0.25__seed0" / "eval.json").read_text())
    assert row.table.seeds == 1 and row.layout == "cramped_room" and row.name == "Task-only baseline"
    assert row.table.task.mean == final["task_reward"]
    assert row.team_pr.mean == pytest.approx(sum(final["pr_objective"].values()))
    assert [r.layout for r in atlas.rows] == ["cramped_room", "asymmetric_advantages", "coordination_ring", "forced_coordination"]
    assert "| cramped_room | Task-only baseline |" in to_markdown(atlas)


def test_the_table_and_the_figure_give_no_power_ratio_for_a_team_that_never_scores(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from prcli.report.atlas_plot import _panel

    for s in range(2):
        fc_base = (200.0, (9.0, 8.0), (7.0, 6.0))
        make_run(tmp_path, "forced_coordination", "baseline", s, task=200.0, power=(3.0, 4.0), stochastic=fc_base)
        make_run(tmp_path, "forced_coordination", "sbpr", s, task=0.0, power=(0.0, 0.0), stochastic=(0.0, (0.0, 0.0), (0.0, 0.0)))
        make_run(tmp_path, "cramped_room", "baseline", s, task=20.0, power=(3.0, 1.0), stochastic=(20.0, (4.0, 4.0), (2.0, 2.0)))
        make_run(tmp_path, "cramped_room", "sbpr", s, task=20.0, power=(1.0, 0.0), stochastic=(20.0, (2.0, 2.0), (1.0, 1.0)))
        # a greedy team that deadlocks at 0 has no determinised ratio, but its sampling policies score and have one
        cr_base = (20.0, (4.0, 4.0), (2.0, 2.0))
        make_run(tmp_path, "coordination_ring", "baseline", s, task=20.0, power=(3.0, 1.0), stochastic=cr_base)
        make_run(tmp_path, "coordination_ring", "sbpr", s, task=0.0, power=(0.0, 0.0), stochastic=(10.0, (1.0, 1.0), (1.0, 1.0)))
    a = build_atlas(tmp_path)
    colour = {"Task-only baseline": "C0", "SBPR": "C1"}
    titles = {}
    for game in ("forced_coordination", "cramped_room", "coordination_ring"):
        fig, ax = plt.subplots()
        _panel(ax, [r for r in a.rows if r.game.endswith(game)], colour)
        titles[game] = ax.get_title()
        plt.close(fig)
    assert titles["forced_coordination"] == "forced_coordination\nSBPR: task 0"
    assert titles["cramped_room"] == "cramped_room\nSBPR: power ×0.50 stoch., ×0.25 det."
    assert titles["coordination_ring"] == "coordination_ring\nSBPR: power ×0.33 stoch."
    # the table shares the rule: no ratio either way (its power 0 is trivial), and the CSV leaves them empty
    md, rows = to_markdown(a), rows_of(to_csv(a))
    assert "| forced_coordination | SBPR | 2 | 0.0 ± 0.0 | 0.0 ± 0.0 | [0.0, 0.0] | 0.0 ± 0.0 | -396.2 | — (task 0) | — |" in md
    compact = to_compact_markdown(a)
    idle = "| forced_coordination, SBPR | 2 | 0 ± 0 / 0 ± 0 | 0 ± 0 [0, 0] | 0 ± 0 | 0 ± 0 / 0 ± 0 |"
    idle += " -396 / -398 | — (task 0) | — |"
    assert idle in compact
    sbpr = "| cramped_room, SBPR | 2 | 20 ± 0 / 20 ± 0 | 3 ± 0 [2, 4] | 1 ± 0 | 39 ± 0 / 40 ± 0 | +1 / +1 | 0.50 / 0.25 | — |"
    assert sbpr in compact
    assert "| cramped_room, Task-only baseline | 2 |" in compact and "| ref. |" in compact
    (line,) = [x for x in md.splitlines() if x.startswith("| forced_coordination | SBPR |")]
    assert line.endswith("| 0.0 ± 0.0 | 0.0 ± 0.0 | 0.0 ± 0.0 | -398.2 | — (task 0) |")
    assert rows["forced_coordination.sbpr"]["power_ratio"] == rows["forced_coordination.sbpr"]["power_ratio_stochastic"] == ""
    assert float(rows["cramped_room.sbpr"]["power_ratio"]) == pytest.approx(0.25)
    assert float(rows["cramped_room.sbpr"]["power_ratio_stochastic"]) == pytest.approx(0.5)
    assert rows["coordination_ring.sbpr"]["power_ratio"] == ""
    assert float(rows["coordination_ring.sbpr"]["power_ratio_stochastic"]) == pytest.approx(1 / 3)


def test_a_stress_result_names_the_game_as_its_runs_load_it_even_where_that_is_not_the_file_stem(tmp_path: Path) -> None:
    """A TOML game whose `name` differs from its file's stem: prcli stress writes the name, sweep_row.json the stem."""
    text = (ROOT / "envs" / "attack_defense.toml").read_text()
    game_file = tmp_path / "my_game.toml"
    game_file.write_text(text.replace('name = "attack_defense"', 'name = "Attack and defence"', 1))
    run = tmp_path / "atlas" / "my_game.baseline__lam0.25__seed0"
    run.mkdir(parents=True)
    info = {"sweep": "atlas", "row": "my_game.baseline", "display": "Task-only baseline", "method": "baseline"}
    (run / "sweep_row.json").write_text(json.dumps(info | {"lambda": LAM, "seed": 0, "game": "my_game"}))
    (run / "config.yaml").write_text(f"env: {game_file}\nmethod: baseline\n")
    (run / "eval.json").write_text(json.dumps(final_eval(1.0, (0.5, 0.5), LAM, elapsed=1.0)))
    make_stress(tmp_path / "stress" / "mine.json", [run], "Attack and defence", {"random": (1, 3)})
    atlas = build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")
    assert atlas.rows[0].stress is not None and atlas.rows[0].stress.drop == pytest.approx(2.0)
    make_stress(tmp_path / "stress" / "mine.json", [run], "coin_division", {"random": (1, 3)})
    with pytest.raises(PrcliError, match="a stress result on 'coin_division' for row 'my_game.baseline'"):
        build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")


def test_a_second_row_of_one_method_at_another_lambda_is_its_own_row_colour_and_objective(tmp_path: Path) -> None:
    """forced_coordination's SBPR at λ = 0.1 beside SBPR at 0.25: its own λ, PR objective, ratio and colour."""
    from prcli.report.atlas_plot import _colours, plot_atlas

    make_run(tmp_path, "forced_coordination", "baseline", 0, task=200.0, power=(30.0, 10.0))
    make_run(tmp_path, "forced_coordination", "sbpr", 0, task=0.0, power=(0.0, 0.0))
    d = tmp_path / "forced_coordination.sbpr_p0.1__lam0.1__seed0"
    d.mkdir()
    info = {"sweep": "atlas", "row": "forced_coordination.sbpr_p0.1", "display": "forced_coordination: SBPR (λ = 0.1)"}
    info |= {"method": "sbpr", "lambda": 0.1, "seed": 0, "game": "overcooked-forced_coordination"}
    (d / "sweep_row.json").write_text(json.dumps(info))
    (d / "eval.json").write_text(json.dumps(final_eval(100.0, (5.0, 5.0), 0.1, elapsed=5.0)))
    a = build_atlas(tmp_path)
    rows = {r.name: r for r in a.rows}
    assert set(rows) == {"Task-only baseline", "SBPR", "SBPR (λ = 0.1)"}
    low = rows["SBPR (λ = 0.1)"]
    assert low.table.lam == 0.1 and low.team_pr.mean == pytest.approx(2 * 100.0 - 0.1 * 10.0)
    assert low.power_ratio == pytest.approx(10.0 / 40.0) and rows["SBPR"].power_ratio is None  # that one never scores
    # each row's PR objective against the baseline's re-scored at the row's λ: 2·200 − λ·40
    assert low.baseline_pr is not None and low.baseline_pr.mean == pytest.approx(400.0 - 0.1 * 40.0)
    assert low.pr_gain == pytest.approx(199.0 - 396.0) and rows["SBPR"].pr_gain == pytest.approx(0.0 - 390.0)
    assert rows["Task-only baseline"].pr_gain == pytest.approx(0.0)
    colours = _colours(a)
    assert colours["SBPR"] == "tab:orange" and colours["SBPR (λ = 0.1)"] not in {"tab:orange", "tab:blue"}
    md = to_markdown(a)
    assert "(λ = 0.1, λ = 0.25)" in md and "A row's PR objective is at its own λ" in md
    assert plot_atlas(a, tmp_path / "atlas.png").read_bytes()[:4] == b"\x89PNG"


def test_the_figures_stress_panel_draws_each_rows_share_lost_and_says_task_0_for_an_idle_team(tmp_path: Path) -> None:
    """One bar per stressed row at its layout: height 100·drop/fault-free; an idle row has no bar but "task 0"."""
    import matplotlib.pyplot as plt

    from prcli.report.atlas_plot import _stress_panel, plot_atlas, stress_bars

    game = "overcooked:cramped_room"
    base = [make_run(tmp_path / "atlas", "cramped_room", "baseline", s, task=40.0, power=(3.0, 1.0)) for s in range(2)]
    sbpr = [make_run(tmp_path / "atlas", "cramped_room", "sbpr", s, task=40.0, power=(1.0, 1.0)) for s in range(2)]
    idle = [make_run(tmp_path / "atlas", "forced_coordination", "sbpr", s, task=0.0, power=(0.0, 0.0)) for s in range(2)]
    make_run(tmp_path / "atlas", "forced_coordination", "baseline", 0, task=40.0, power=(3.0, 1.0))  # not stressed
    make_stress(tmp_path / "stress" / "b.json", base, game, {"random": (8.0, 12.0), "frozen": (20.0, 20.0)})  # drop 15
    make_stress(tmp_path / "stress" / "s.json", sbpr, game, {"random": (2.0, 4.0)})  # drop 3
    make_stress(tmp_path / "stress" / "i.json", idle, "overcooked:forced_coordination", {"random": (0.0, 0.0)}, free=0.0)
    a = build_atlas(tmp_path / "atlas", stress_dir=tmp_path / "stress")
    bars = stress_bars(a)
    assert [(k, r.layout, r.name) for k, r, _ in bars] == [
        (0, "cramped_room", "Task-only baseline"),
        (0, "cramped_room", "SBPR"),
        (1, "forced_coordination", "SBPR"),
    ]
    fig, ax = plt.subplots()
    _stress_panel(ax, a, {"Task-only baseline": "C0", "SBPR": "C1"})
    heights = [p.get_height() for p in ax.patches]
    assert heights == pytest.approx([100 * 15 / 40, 100 * 3 / 40])  # the idle row draws no bar
    texts = [x.get_text() for x in ax.texts]
    assert texts == ["15", "3", "task 0"]
    assert [x.get_text() for x in ax.get_xticklabels()] == ["cramped_room", "forced_coordination"]
    plt.close(fig)
    assert plot_atlas(a, tmp_path / "atlas.png").read_bytes()[:4] == b"\x89PNG"  # 2 layouts + the stress panel
