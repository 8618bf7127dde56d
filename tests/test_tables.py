from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from fake_runs import AGENTS, final_eval
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.report.run_index import find_runs, group_rows
from prcli.report.tables import REFERENCE_FILE, build_table, load_reference, to_latex, to_markdown

runner = CliRunner()
PAPER = Path(__file__).resolve().parents[2] / "shared" / "paper" / "power_regularization_aamas23.tex"


def make_run(
    root: Path,
    row: str,
    seed: int,
    *,
    task: float,
    power: tuple[float, float],
    lam: float = 0.25,
    game: str = "close_pot_far_pot",
    display: str | None = None,
    elapsed: float = 10.0,
    meta: bool = True,
) -> Path:
    """A finished run directory as `prcli sweep` leaves it, without training anything."""
    d = root / f"{row}__lam{lam:g}__seed{seed}"
    d.mkdir(parents=True)
    final = final_eval(task, power, lam, elapsed)
    (d / "eval.json").write_text(json.dumps(final))
    if meta:
        info = {"row": row, "display": display or row, "lambda": lam, "seed": seed, "game": game}
        (d / "sweep_row.json").write_text(json.dumps(info))
    else:
        (d / "config.yaml").write_text(yaml.safe_dump({"env": game, "lambda": lam, "seed": seed}))
    return d


def three_seeds(root: Path, row: str, tasks: list[float], powers0: list[float], **kw: Any) -> None:
    for seed, (t, p) in enumerate(zip(tasks, powers0, strict=True)):
        make_run(root, row, seed, task=t, power=(p, 2 * p), elapsed=10.0 * (seed + 1), **kw)


def test_mean_and_std_over_seeds(tmp_path: Path) -> None:
    three_seeds(tmp_path, "baseline", [100.0, 104.0, 108.0], [200.0, 210.0, 250.0], display="Task-only baseline")
    three_seeds(tmp_path, "prim", [94.0, 94.0, 94.6], [80.0, 90.0, 88.0], display="PRIM")
    (tmp_path / "sweep.json").write_text(json.dumps({"rows": [{"name": "prim"}, {"name": "baseline"}]}))
    (table,) = [build_table(g, rows) for g, rows in group_rows(find_runs(tmp_path)).items()]
    assert table.game == "close_pot_far_pot" and table.agents == AGENTS
    prim, base = table.rows  # sweep.json's order
    assert (prim.row, base.row, base.display, base.seeds) == ("prim", "baseline", "Task-only baseline", 3)
    p0 = np.array([200.0, 210.0, 250.0])
    assert base.task.mean == pytest.approx(104.0) and base.task.std == pytest.approx(np.std([100, 104, 108]))
    assert base.power[0].mean == pytest.approx(p0.mean()) and base.power[1].std == pytest.approx(np.std(2 * p0))
    obj0 = np.array([100.0, 104.0, 108.0]) - 0.25 * p0
    assert base.pr_objective[0].mean == pytest.approx(obj0.mean()) and base.pr_objective[0].std == pytest.approx(obj0.std())
    assert base.elapsed_s is not None and base.elapsed_s.mean == pytest.approx(20.0)
    assert base.team_power is not None  # per seed p + 2p, so not the sum of two stds
    assert base.team_power.mean == pytest.approx(3 * p0.mean()) and base.team_power.std == pytest.approx(np.std(3 * p0))
    md = to_markdown(table)
    assert f"| {3 * p0.mean():.1f} ± {np.std(3 * p0):.1f} | 20.0 ± 8.2 | 1,000 |" in md
    assert f"| Task-only baseline | 3 | 104.0 ± {np.std([100, 104, 108]):.1f} | {p0.mean():.1f} ± {p0.std():.1f} |" in md
    assert "(λ = 0.25)" in md and "Agent 0 = player_0" in md
    assert md.index("| PRIM |") < md.index("| Task-only baseline |")


def test_cli_writes_md_tex_csv_with_paper_reference(tmp_path: Path) -> None:
    runs, out = tmp_path / "runs", tmp_path / "tables"
    three_seeds(runs, "baseline", [100.0, 104.0, 108.0], [200.0, 210.0, 250.0], display="Task-only baseline")
    three_seeds(runs, "my_variant", [90.0, 91.0, 92.0], [10.0, 11.0, 12.0], display="A & B_variant")
    result = runner.invoke(app, ["table", str(runs), "--out", str(out), "--reference", "paper"])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == ["close_pot_far_pot.csv", "close_pot_far_pot.md", "close_pot_far_pot.tex"]
    md = (out / "close_pot_far_pot.md").read_text()
    assert "Paper reference: Li & Dennis (AAMAS 2023), Table 4 (λ = 0.25)" in md
    assert "| Task-only baseline | 5 | 104.9 ± 0.2 | 217.1 ± 47.9 | 203.8 ± 26.1 | 50.6 ± 12.1 | 53.9 ± 6.6 |" in md
    assert "| A & B_variant | — | — |" in md  # a row the paper does not have
    tex = (out / "close_pot_far_pot.tex").read_text()
    assert r"\toprule" in tex and r"104.0 $\pm$ 3.3" in tex and r"A \& B\_variant" in tex and r"\textit{Paper, Table 4" in tex
    rows = list(csv.DictReader(io.StringIO((out / "close_pot_far_pot.csv").read_text())))
    expected = [("prcli", "baseline"), ("prcli", "my_variant"), ("paper Table 4", "baseline")]
    assert [(r["source"], r["row"]) for r in rows] == expected
    assert float(rows[0]["task_reward_std"]) == pytest.approx(np.std([100, 104, 108]))
    assert float(rows[0]["power_player_1_mean"]) == pytest.approx(2 * np.mean([200, 210, 250]))
    assert float(rows[2]["pr_objective_player_1_mean"]) == 53.9 and rows[2]["seeds"] == "5"
    assert float(rows[0]["team_power_mean"]) == pytest.approx(3 * np.mean([200, 210, 250])) and rows[2]["team_power_mean"] == ""
    assert "wrote" in result.output and not list(out.glob(".*"))  # no temporary files left


def test_one_format_and_dir_name_fallback(tmp_path: Path) -> None:
    make_run(tmp_path / "r", "sbpr", 0, task=3.0, power=(1.0, 1.0), lam=0.5, game="attack_defense", meta=False)
    make_run(tmp_path / "r", "sbpr", 1, task=2.0, power=(0.0, 0.0), lam=0.5, game="attack_defense", meta=False)
    (tmp_path / "r" / "unfinished__lam0.5__seed0").mkdir()  # no eval.json: not in the table
    args = ["table", str(tmp_path / "r"), "--format", "tex", "--out", str(tmp_path / "t"), "--decimals", "2"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert [p.name for p in (tmp_path / "t").iterdir()] == ["attack_defense.tex"]
    assert r"sbpr & 2 & 2.50 $\pm$ 0.50 & 0.50 $\pm$ 0.50" in (tmp_path / "t" / "attack_defense.tex").read_text()


def test_a_runs_game_is_its_envs_slug_whether_or_not_a_sweep_made_it(tmp_path: Path) -> None:
    """`overcooked:NAME` and `module:factory` envs name their table as `prcli sweep`'s sweep_row.json does (a dot kept)."""
    for seed, env in enumerate(["overcooked:cramped_room", "mpe2.simple_spread_v3:parallel_env"]):
        make_run(tmp_path / "train", f"row{seed}", 0, task=1.0, power=(1.0, 1.0), game=env, meta=False)
    make_run(tmp_path / "sweep", "baseline", 0, task=1.0, power=(1.0, 1.0), game="mpe2.simple_spread_v3-parallel_env")
    assert sorted(r.game for r in find_runs(tmp_path)) == [
        "mpe2.simple_spread_v3-parallel_env",
        "mpe2.simple_spread_v3-parallel_env",
        "overcooked-cramped_room",
    ]


def _bad(tmp_path: Path, case: str) -> list[str]:
    runs = tmp_path / "runs"
    runs.mkdir()
    if case == "mixed":
        make_run(runs, "prim", 0, task=1.0, power=(1.0, 1.0), lam=0.25)
        make_run(runs, "prim", 1, task=1.0, power=(1.0, 1.0), lam=0.5)
    elif case == "running_only":
        (runs / "prim__lam0.25__seed0").mkdir()
        (runs / "prim__lam0.25__seed0" / "metrics.jsonl").write_text("")
    elif case == "corrupt":
        make_run(runs, "prim", 0, task=1.0, power=(1.0, 1.0))
        (runs / "prim__lam0.25__seed0" / "eval.json").write_text("{trunc")
    elif case in ("no_reference", "format", "reference"):
        make_run(runs, "prim", 0, task=1.0, power=(1.0, 1.0), game="attack_defense")
    args = {
        "no_reference": ["--reference", "paper"],
        "format": ["--format", "xlsx"],
        "reference": ["--reference", "arxiv"],
    }.get(case, [])
    return ["table", str(runs if case != "missing" else tmp_path / "nope"), "--out", str(tmp_path / "out"), *args]


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("mixed", "row 'prim' of close_pot_far_pot mixes λ [0.25, 0.5]"),
        ("empty", "no finished runs (eval.json) under"),
        ("running_only", "no finished runs (eval.json) under"),
        ("missing", "does not exist"),
        ("corrupt", "corrupt JSON"),
        ("no_reference", "no paper reference for game 'attack_defense'"),
        ("format", "unknown format 'xlsx'; expected one of ['csv', 'md', 'tex']"),
        ("reference", "unknown reference 'arxiv'; expected one of ['none', 'paper']"),
    ],
)
def test_bad_table_input_is_one_line_exit_2(tmp_path: Path, case: str, message: str) -> None:
    result = runner.invoke(app, _bad(tmp_path, case))
    assert result.exit_code == 2, result.output
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_default_results_dirs_are_sweeps_and_train_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["table"])
    assert result.exit_code == 2 and "no sweeps or runs under results/runs/" in result.stderr
    make_run(tmp_path / "results" / "runs" / "s", "prim", 0, task=1.0, power=(2.0, 2.0))
    (tmp_path / "results" / "runs" / "s" / "sweep.json").write_text(json.dumps({"rows": [{"name": "prim"}]}))
    # a run of `prcli train` (results/runs/<env>__<method>__lam<λ>__seed<s>, config.yaml, no sweep files)
    make_run(
        tmp_path / "results" / "runs", "attack_defense__sbpr", 0, task=3.0, power=(1.0, 1.0), game="attack_defense", meta=False
    )
    result = runner.invoke(app, ["table", "--format", "md"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "results" / "runs" / "tables" / "close_pot_far_pot.md").is_file()
    assert "attack_defense__sbpr" in (tmp_path / "results" / "runs" / "tables" / "attack_defense.md").read_text()
    assert not (tmp_path / "results" / "tables").exists()


def test_table_never_clobbers_committed_tables(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """`prcli table results/runs` over smoke runs, in a clone: the committed Table 4 stays byte-identical."""
    import shutil

    repo = Path(__file__).resolve().parents[1]
    shutil.copytree(repo / "results" / "tables", tmp_path / "results" / "tables")
    committed = {p.name: p.read_bytes() for p in (tmp_path / "results" / "tables").iterdir() if p.is_file()}
    monkeypatch.chdir(tmp_path)
    make_run(tmp_path / "results" / "runs", "close_pot_far_pot__prim", 0, task=1.0, power=(2.0, 2.0), meta=False)
    result = runner.invoke(app, ["table", "results/runs"])
    assert result.exit_code == 0, result.output
    assert {p.name: p.read_bytes() for p in (tmp_path / "results" / "tables").iterdir() if p.is_file()} == committed
    assert (tmp_path / "results" / "runs" / "tables" / "close_pot_far_pot.md").is_file()  # next to the input
    # an explicit --out onto the committed tables refuses (nothing written), --force replaces
    result = runner.invoke(app, ["table", "results/runs", "--out", "results/tables"])
    assert result.exit_code == 2 and "exists with different content" in result.stderr and "--force" in result.stderr
    assert {p.name: p.read_bytes() for p in (tmp_path / "results" / "tables").iterdir() if p.is_file()} == committed
    assert runner.invoke(app, ["table", "results/runs", "--out", "results/tables", "--force"]).exit_code == 0
    assert (tmp_path / "results" / "tables" / "close_pot_far_pot.md").read_bytes() != committed["close_pot_far_pot.md"]
    # the same content again is not a conflict
    assert runner.invoke(app, ["table", "results/runs", "--out", "results/tables"]).exit_code == 0


@pytest.mark.parametrize(
    ("sweep", "game", "tables"),
    [
        # results/tables/ holds the current tables (1.2M steps per chef) ...
        ("table4_close_pot_far_pot_1200k", "close_pot_far_pot", "results/tables"),
        ("table5_explosion_1200k", "explosion", "results/tables"),
        # ... and results/tables/earlier_242k/ the earlier attempt's (issue 22, 10)
        ("table4_close_pot_far_pot", "close_pot_far_pot", "results/tables/earlier_242k"),
        ("table5_explosion", "explosion", "results/tables/earlier_242k"),
    ],
)
def test_committed_tables_regenerate_byte_identical(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, sweep: str, game: str, tables: str
) -> None:
    """results/README.md's regeneration command reproduces Tables 4 and 5 exactly, so it needs no --force."""
    import sys

    repo = Path(__file__).resolve().parents[1]
    args = ["table", str(repo / "results/sweeps" / sweep), "--reference", "paper"]
    monkeypatch.setattr(sys, "argv", ["prcli", "table", f"results/sweeps/{sweep}", "--reference", "paper"])
    result = runner.invoke(app, [*args, "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for fmt in ("md", "tex", "csv"):
        assert (tmp_path / f"{game}.{fmt}").read_bytes() == (repo / tables / f"{game}.{fmt}").read_bytes(), fmt
    steps = {"results/tables": "1,209,600", "results/tables/earlier_242k": "241,920"}[tables]
    assert f"| {steps} |" in (repo / tables / f"{game}.md").read_text()  # the budget says which attempt it is


def test_repeated_seed_in_a_row_is_an_error(tmp_path: Path) -> None:
    make_run(tmp_path / "a", "prim", 0, task=1.0, power=(1.0, 1.0))
    make_run(tmp_path / "b", "prim", 0, task=1.0, power=(1.0, 1.0))
    with pytest.raises(PrcliError, match="several runs with seed 0"):
        group_rows(find_runs(tmp_path))


def test_latex_and_markdown_handle_per_row_lambda(tmp_path: Path) -> None:
    make_run(tmp_path, "a", 0, task=1.0, power=(1.0, 1.0), lam=0.1)
    make_run(tmp_path, "b", 0, task=1.0, power=(1.0, 1.0), lam=0.2)
    (table,) = [build_table(g, rows) for g, rows in group_rows(find_runs(tmp_path)).items()]
    assert "λ per row: a 0.1, b 0.2" in to_markdown(table) and "| a | 1 | 0.1 | 1.0 ± 0.0 |" in to_markdown(table)
    assert r"\textit{$\lambda$} & \textit{Task reward}" in to_latex(table) and r"a & 1 & 0.1 & 1.0" in to_latex(table)


def _paper_rows(tex: str, label: str) -> list[list[tuple[float, float]]]:
    body = tex[tex.index(f"\\label{{{label}}}") :]
    body = body[body.index(r"\midrule") : body.index(r"\bottomrule")]
    rows = []
    for line in body.split(r"\\"):
        pairs = re.findall(r"([\d.]+) \$\\pm\$ ([\d.]+)", line)
        if pairs:
            rows.append([(float(m), float(s)) for m, s in pairs])
    return rows


@pytest.mark.skipif(not PAPER.is_file(), reason="the paper's source is not beside the repository")
@pytest.mark.parametrize(("game", "label"), [("close_pot_far_pot", "tab:results"), ("explosion", "tab:results_explosion")])
def test_reference_file_matches_the_paper(game: str, label: str) -> None:
    ref = load_reference(game, REFERENCE_FILE)
    typed = [[r.task_reward, *r.power, *r.pr_objective] for r in ref.rows.values()]
    assert typed == _paper_rows(PAPER.read_text(), label)


def test_export_copies_finished_runs_and_never_overwrites_silently(tmp_path: Path) -> None:
    runs, out = tmp_path / "runs", tmp_path / "sweeps"
    three_seeds(runs, "prim", [90, 100, 110], [80, 90, 100])
    (runs / "prim__lam0.25__seed0" / "models").mkdir()
    (runs / "prim__lam0.25__seed0" / "models" / "agent.zip").write_bytes(b"big")
    (runs / "unfinished__lam0.25__seed0").mkdir()
    (runs / "unfinished__lam0.25__seed0" / "metrics.jsonl").write_text("{}\n")
    (runs / "sweep.json").write_text(json.dumps({"rows": [{"name": "prim"}]}))
    res = runner.invoke(app, ["export", str(runs), str(out)])
    assert res.exit_code == 0, res.output
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == [
        *(f"prim__lam0.25__seed{s}/{f}" for s in range(3) for f in ("eval.json", "sweep_row.json")),
        "sweep.json",
    ]
    assert runner.invoke(app, ["table", str(out), "--format", "csv", "--out", str(tmp_path / "t")]).exit_code == 0
    # a changed result in the source: refused, nothing copied; --force overwrites
    (runs / "prim__lam0.25__seed1" / "eval.json").write_text(json.dumps({"task_reward": 1}))
    (runs / "prim__lam0.25__seed2" / "strategy.json").write_text("{}")
    res = runner.invoke(app, ["export", str(runs), str(out)])
    assert res.exit_code == 2 and "exists with different content" in res.output and "Traceback" not in res.output
    assert not (out / "prim__lam0.25__seed2" / "strategy.json").exists()
    assert json.loads((out / "prim__lam0.25__seed1" / "eval.json").read_text())["task_reward"] == 100
    assert runner.invoke(app, ["export", str(runs), str(out), "--force"]).exit_code == 0
    assert json.loads((out / "prim__lam0.25__seed1" / "eval.json").read_text()) == {"task_reward": 1}
    res = runner.invoke(app, ["export", str(tmp_path / "runs" / "unfinished__lam0.25__seed0"), str(out)])
    assert res.exit_code == 2 and "no finished runs" in res.output


def test_a_row_with_mixed_training_budgets_is_refused(tmp_path: Path) -> None:
    for seed, steps in enumerate([1000, 1000, 2000]):
        d = make_run(tmp_path, "prim", seed, task=1.0, power=(1.0, 1.0))
        (d / "config.yaml").write_text(yaml.safe_dump({"env": "close_pot_far_pot", "total_steps": steps, "n_envs": 8}))
    make_run(tmp_path, "baseline", 0, task=1.0, power=(1.0, 1.0))  # no saved config: nothing to compare
    res = runner.invoke(app, ["table", str(tmp_path), "--out", str(tmp_path / "t")])
    assert res.exit_code == 2, res.output
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.output
    assert "row 'prim' of close_pot_far_pot mixes training budgets: total_steps 1000 (seed 0, 1) vs 2000 (seed 2)" in res.stderr
    assert "n_envs" not in res.stderr and not (tmp_path / "t").exists()
    (tmp_path / "prim__lam0.25__seed2" / "config.yaml").write_text(yaml.safe_dump({"total_steps": 1000, "n_envs": 16}))
    res = runner.invoke(app, ["table", str(tmp_path), "--out", str(tmp_path / "t")])
    assert res.exit_code == 2 and "n_envs 8 (seed 0, 1) vs 16 (seed 2)" in res.stderr and "total_steps" not in res.stderr
    (tmp_path / "prim__lam0.25__seed2" / "config.yaml").write_text(yaml.safe_dump({"total_steps": 1000, "n_envs": 8}))
    assert runner.invoke(app, ["table", str(tmp_path), "--out", str(tmp_path / "t")]).exit_code == 0


def _stochastic(lo: tuple[float, float], hi: tuple[float, float], task: float) -> dict[str, Any]:
    def per(vals: tuple[float, float], ci: float = 5.0) -> dict[str, Any]:
        return {a: {"mean": v, "ci95": ci} for a, v in zip(AGENTS, vals, strict=True)}

    return {"stochastic": {"episodes": 5, "samples": 16, "task_reward": per((task, task)),
                           "power_plugin": per(hi), "power_crossfit": per(lo)}}  # fmt: skip


def test_stochastic_ground_truth_section(tmp_path: Path) -> None:
    """Rows whose runs have eval_stochastic.json get the stochastic bracket, averaged over those seeds only."""
    runs = tmp_path / "runs"
    three_seeds(runs, "prim", [100, 120, 140], [10, 20, 30])
    three_seeds(runs, "baseline", [140, 140, 140], [50, 60, 70])
    (runs / "prim__lam0.25__seed0" / "eval_stochastic.json").write_text(json.dumps(_stochastic((4, 8), (6, 10), 90)))
    (runs / "prim__lam0.25__seed2" / "eval_stochastic.json").write_text(json.dumps(_stochastic((8, 12), (10, 20), 130)))
    result = runner.invoke(app, ["table", str(runs), "--format", "md", "--out", str(tmp_path / "t")])
    assert result.exit_code == 0, result.output
    md = (tmp_path / "t" / "close_pot_far_pot.md").read_text()
    section = md.split("stochastic policies (Definition 1 in expectation)")[1]
    prim = next(line for line in section.splitlines() if line.startswith("| prim"))
    assert prim.split(" | ")[1:5] == ["2 of 3", "110.0 ± 20.0", "6–8 ± 5", "10–15 ± 5"]
    assert "| 16 × 5 |" in prim and "| baseline" not in section
    (runs / "baseline__lam0.25__seed1" / "eval_stochastic.json").write_text(json.dumps({"stochastic": {"episodes": 5}}))
    bad = runner.invoke(app, ["table", str(runs), "--format", "md", "--out", str(tmp_path / "t2")])
    assert bad.exit_code == 2 and "eval_stochastic.json lacks" in bad.output
    assert not (tmp_path / "t2").exists()


def test_table_says_when_and_on_which_commits_the_runs_were_measured(tmp_path: Path) -> None:
    for seed, (sha, start, end, how) in enumerate(
        [
            ("a" * 40, "2026-12-15T19:00:00Z", "2026-12-15T19:10:00Z", "trained"),
            ("b" * 40, "2026-12-16T08:00:00Z", "2026-12-16T08:30:00Z", "resumed"),
        ]
    ):
        d = make_run(tmp_path, "prim", seed, task=1.0, power=(1.0, 1.0))
        prov = {"how": how, "code": {"commit": sha, "dirty": seed == 1}, "started_utc": start, "finished_utc": end, "host": "vm"}
        (d / "provenance.json").write_text(json.dumps({**prov, "threads": 1}))
    make_run(tmp_path, "baseline", 0, task=1.0, power=(1.0, 1.0))  # no provenance.json
    (table,) = [build_table(g, rows) for g, rows in group_rows(find_runs(tmp_path)).items()]
    expected = (
        "Measured (2 of 3 runs have `provenance.json`): from 2026-12-15 19:00:00 to 2026-12-16 08:30:00 UTC, "
        "on commits aaaaaaa (1), bbbbbbb (1), host vm, torch threads 1 "
        "(1 from a checkout with uncommitted code; 1 resumed after an interruption)."
    )
    assert table.measured == expected and expected in to_markdown(table)
    (tmp_path / "prim__lam0.25__seed1" / "provenance.json").unlink()
    (tmp_path / "prim__lam0.25__seed0" / "provenance.json").unlink()
    (table,) = [build_table(g, rows) for g, rows in group_rows(find_runs(tmp_path)).items()]
    assert table.measured is None and "Measured" not in to_markdown(table)
