from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.experiments.sweep import KILLED, SweepReport, _job, inspect_run, run_progress, run_sweep
from prcli.experiments.sweep_spec import load_sweep

runner = CliRunner()
ASSETS = Path(__file__).parent / "assets"
ROOT = Path(__file__).resolve().parents[1]
# One iteration of tests/assets/tiny.yaml (about a second). One torch thread per run: on a shared 2-core
# machine two threads per run were measured 35x slower (OpenMP threads spinning against other load).
TINY = {"total_steps": 512, "eval_every": 1, "threads": 1}


def write_sweep(tmp_path: Path, name: str = "sweep.yaml", **spec: Any) -> Path:
    data: dict[str, Any] = {
        "base": str(ASSETS / "tiny.yaml"),
        "overrides": dict(TINY),
        "lambda": 0.5,
        "seeds": [0, 1],
        "runs_dir": str(tmp_path / "runs"),
        "rows": {"baseline": {"display": "Task-only baseline", "method": "baseline"}, "prim": {"method": "prim"}},
    }
    data.update(spec)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_load_sweep_builds_the_grid(tmp_path: Path) -> None:
    rows = {
        "prim_ablate_adv_norm": {"display": "PRIM ablate adversary norm", "method": "prim", "ablation": {"no_adversary_norm": 1}},
        "prim_ablate_vf": {"method": "prim", "ablation": {"no_value_function": True}, "time_budget_s": 30, "seeds": [7]},
        "sbpr": {"method": "sbpr", "lambda": 0.25, "ppo": {"clip_range": 0.1}},
    }
    sweep = load_sweep(write_sweep(tmp_path, rows=rows))
    assert [r.name for r in sweep.rows] == ["prim_ablate_adv_norm", "prim_ablate_vf", "sbpr"]
    assert [r.label for r in sweep.runs] == [  # seed-major: each row's first seed before any second
        "prim_ablate_adv_norm__lam0.5__seed0",
        "prim_ablate_vf__lam0.5__seed7",
        "sbpr__lam0.25__seed0",
        "prim_ablate_adv_norm__lam0.5__seed1",
        "sbpr__lam0.25__seed1",
    ]
    norm, vf, sbpr, _, _ = sweep.runs
    assert norm.config.ablation.no_adversary_norm and norm.row.display == "PRIM ablate adversary norm"
    assert vf.config.time_budget_s == 30 and vf.config.ablation.no_value_function and vf.row.display == "prim_ablate_vf"
    assert sbpr.config.lam == 0.25 and sbpr.config.ppo.clip_range == 0.1 and sbpr.config.ppo.n_steps == 16  # base kept
    assert norm.config.total_steps == 512 and norm.run_dir == tmp_path / "runs" / norm.label


def test_threads_are_each_runs_share_and_not_part_of_its_identity(tmp_path: Path) -> None:
    sweep = load_sweep(write_sweep(tmp_path, overrides={"total_steps": 512}))
    run = sweep.runs[0]
    assert not run.explicit_threads and _job(run, 3).threads == 3 and _job(run, 3).config["threads"] == 3
    run.run_dir.mkdir(parents=True)
    (run.run_dir / "config.yaml").write_text(run.config.model_copy(update={"threads": 4}).to_yaml())
    assert inspect_run(run) == ("interrupted", "")
    explicit = load_sweep(write_sweep(tmp_path, overrides={**TINY, "threads": 2})).runs[0]
    assert explicit.explicit_threads and _job(explicit, 5).threads == 2


def _corrupt_interrupted_run(run_dir: Path, config_yaml: str) -> None:
    (run_dir / "models").mkdir(parents=True)
    (run_dir / "config.yaml").write_text(config_yaml)
    (run_dir / "models" / "state.json").write_text("{not json")


def test_sweep_trains_records_a_failing_run_and_skips_finished_ones(tmp_path: Path) -> None:
    rows = {"baseline": {"display": "Task-only baseline", "method": "baseline", "seeds": [0]}, "prim": {"method": "prim"}}
    cfg = write_sweep(tmp_path, rows=rows)
    sweep = load_sweep(cfg)
    assert [r.label for r in sweep.runs] == ["baseline__lam0.5__seed0", "prim__lam0.5__seed0", "prim__lam0.5__seed1"]
    bad = sweep.runs[2].run_dir  # an interrupted run whose checkpoint is corrupt: it fails in its worker
    _corrupt_interrupted_run(bad, sweep.runs[2].config.to_yaml())

    result = runner.invoke(app, ["sweep", str(cfg), "--workers", "2"])
    assert result.exit_code == 1, result.output
    assert "✗ prim__lam0.5__seed1" in result.output and "corrupt or incomplete checkpoint" in result.output
    assert "failed 1" in result.output and "done 2" in result.output
    failed = json.loads((bad / "failed.json").read_text())
    assert "corrupt or incomplete checkpoint" in failed["error"] and "Traceback" in failed["traceback"]
    assert not (bad / "running.json").exists()
    finished = [r.run_dir for r in sweep.runs[:2]]
    for d in finished:  # the other runs went on and finished
        final = json.loads((d / "eval.json").read_text())
        assert final["training"]["stopped"] == "completed"
        assert json.loads((d / "sweep_row.json").read_text())["game"] == "attack_defense"
        assert not (d / "failed.json").exists()
    assert json.loads((tmp_path / "runs" / "sweep.json").read_text())["rows"][0]["display"] == "Task-only baseline"

    # Re-run without the broken seed: everything is finished, so nothing trains (and no worker starts).
    stamps = {d: (d / "eval.json").stat().st_mtime_ns for d in finished}
    rows["prim"]["seeds"] = [0]
    result = runner.invoke(app, ["sweep", str(write_sweep(tmp_path, "sweep2.yaml", rows=rows))])
    assert result.exit_code == 0, result.output
    assert "skipped 2" in result.output and "failed 0" in result.output
    assert {d: (d / "eval.json").stat().st_mtime_ns for d in finished} == stamps


def test_finished_run_with_another_config_is_recorded_not_overwritten(tmp_path: Path) -> None:
    cfg = write_sweep(tmp_path, rows={"prim": {"method": "prim"}}, seeds=[0])
    run = load_sweep(cfg).runs[0]
    run.run_dir.mkdir(parents=True)
    other = run.config.model_copy(update={"ppo": run.config.ppo.model_copy(update={"clip_range": 0.3})})
    (run.run_dir / "config.yaml").write_text(other.to_yaml())
    (run.run_dir / "eval.json").write_text("{}")
    report = run_sweep(load_sweep(cfg))
    (out,) = report.outcomes
    assert out.status == "failed" and "different config (differs in ppo.clip_range)" in out.detail
    assert "different config" in json.loads((run.run_dir / "failed.json").read_text())["error"]
    assert (run.run_dir / "eval.json").read_text() == "{}"


def _run_in_thread(fn: Any) -> tuple[threading.Thread, dict[str, Any]]:
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["report"] = fn()
        except BaseException as e:  # noqa: BLE001 - surfaced by the test below
            box["error"] = e

    t = threading.Thread(target=target)
    t.start()
    return t, box


def test_killed_worker_leaves_a_resumable_run_reported_as_failed(tmp_path: Path) -> None:
    overrides = {"total_steps": 256 * 8, "agent_phase_steps": 256, "eval_every": 100, "threads": 1}
    cfg = write_sweep(tmp_path, overrides=overrides, rows={"baseline": {"method": "baseline"}}, seeds=[0])
    run_dir = load_sweep(cfg).runs[0].run_dir
    thread, box = _run_in_thread(lambda: run_sweep(load_sweep(cfg), workers=1))
    deadline = time.monotonic() + 90
    while not (run_dir / "models" / "state.json").exists():  # the first checkpoint
        assert time.monotonic() < deadline and thread.is_alive(), box
        time.sleep(0.02)
    os.kill(json.loads((run_dir / "running.json").read_text())["pid"], signal.SIGKILL)
    thread.join(90)
    report: SweepReport = box["report"]
    (out,) = report.outcomes
    assert out.status == "failed" and out.detail == KILLED
    assert json.loads((run_dir / "failed.json").read_text())["error"] == KILLED
    assert not (run_dir / "eval.json").exists() and not (run_dir / "running.json").exists()
    assert 1 <= json.loads((run_dir / "models" / "state.json").read_text())["iteration"] < 8

    (out,) = run_sweep(load_sweep(cfg), workers=1).outcomes
    assert out.status == "resumed", out.detail
    assert json.loads((run_dir / "eval.json").read_text())["training"]["iterations"] == 8
    assert not (run_dir / "failed.json").exists()
    iterations = [json.loads(line)["iteration"] for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    assert iterations == list(range(1, 9))


def test_ray_backend_on_a_local_instance(tmp_path: Path) -> None:
    """The sweep starts a local Ray instance itself (ray.init(num_cpus=...)); CI installs the extra and requires it."""
    if os.environ.get("PRCLI_REQUIRE_RAY"):
        import ray  # noqa: F401 - CI (.ci/run) installs the ray extra: a missing Ray is a failure, not a skip
    else:
        pytest.importorskip("ray")
    cfg = write_sweep(tmp_path, rows={"prim": {"method": "prim"}}, seeds=[3])
    export = tmp_path / "export"
    result = runner.invoke(app, ["sweep", str(cfg), "--backend", "ray", "--workers", "1", "--export-dir", str(export)])
    assert result.exit_code == 0, result.output
    assert "done 1" in result.output
    final = json.loads((tmp_path / "runs" / "prim__lam0.5__seed3" / "eval.json").read_text())
    assert final["lambda"] == 0.5 and final["training"]["iterations"] == 1
    # exported by this process as the Ray task finished, with what the Ray worker reported about itself
    prov = json.loads((export / "prim__lam0.5__seed3" / "provenance.json").read_text())
    assert prov["recorded"] == "by the worker that trained it" and prov["threads"] == 1
    assert (export / "prim__lam0.5__seed3" / "models" / "agent_player_0.zip").is_file() and (export / "sweep.json").is_file()


def test_ray_missing_names_the_install_command(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now raises ImportError
    result = runner.invoke(app, ["sweep", str(write_sweep(tmp_path)), "--backend", "ray"])
    assert result.exit_code == 2
    assert 'pip install -e ".[ray]"' in result.stderr
    assert not (tmp_path / "runs").exists()


def test_shipped_table_configs_load() -> None:
    from prcli.report.tables import REFERENCE_FILE

    reference = yaml.safe_load(REFERENCE_FILE.read_text())
    t4 = load_sweep(ROOT / "configs" / "table4_close_pot_far_pot.yaml", check_games=False)
    t5 = load_sweep(ROOT / "configs" / "table5_explosion.yaml", check_games=False)
    for sweep, game, lam in [(t4, "close_pot_far_pot", 0.25), (t5, "explosion", 0.0001)]:
        assert {r.lam for r in sweep.rows} == {lam} and all(set(r.seeds) >= {0, 1, 2} for r in sweep.rows)
        assert [r.name for r in sweep.rows] == list(reference[game]["rows"])
        assert {run.game for run in sweep.runs} == {game} and sweep.runs[0].config.shaping > 0
    for sweep in (t4, t5):  # the converged-budget procedure of issue 13, exported as each run finishes
        cfg = sweep.runs[0].config
        assert cfg.total_steps >= 1_000_000 and cfg.dr_prob > 0 and cfg.ppo.target_kl is not None
        assert sweep.export_dir is not None and sweep.export_dir.name.endswith("_1200k")
    for earlier in ("table4_close_pot_far_pot_242k", "table5_explosion_242k"):  # the committed earlier attempt
        old = load_sweep(ROOT / "configs" / "earlier" / f"{earlier}.yaml", check_games=False)
        assert old.name == earlier.rsplit("_", 1)[0] and old.runs[0].config.total_steps == 241_920
    vf = next(r for r in t4.runs if r.row.name == "prim_ablate_vf")
    assert vf.config.ablation.no_value_function and vf.config.time_budget_s is not None
    sbpr, oracle = (next(r for r in t5.runs if r.row.name == n) for n in ("sbpr", "sbpr_interact_oracle"))
    assert sbpr.config.ppo.clip_range == 0.1 and sbpr.config.ppo.max_grad_norm == 0.1
    assert oracle.config.ablation.fixed_adversary_action == "INTERACT"


BAD_SPECS: list[tuple[dict[str, Any], list[str]]] = [
    ({"bogus": 1}, ["bogus: unknown key"]),
    (
        {"rows": {"prim": {"method": "prim", "ablation": {"no_adversary_nrm": True}}, "x": {"method": "sprb"}}},
        ["rows.prim.ablation.no_adversary_nrm: unknown key", "rows.x.method: unknown method 'sprb'; expected one of"],
    ),
    ({"rows": {"prim": {"method": "prim", "ppo": {"clip_range": -1}}}}, ["rows.prim.ppo.clip_range: Input should be greater"]),
    ({"rows": {}}, ["rows: the grid is empty"]),
    ({"seeds": []}, ["seeds: the grid is empty"]),
    ({"rows": {"prim": {"method": "prim", "lambda": [0.1, 0.25]}}}, ["rows.prim.lambda: mixed λ [0.1, 0.25] within one row"]),
    ({"lambda": [0.1, 0.25]}, ["rows.baseline.lambda (inherited from the sweep's lambda): mixed λ"]),
    ({"rows": {"prim": {"method": "prim", "seed": 3}}}, ["rows.prim.seed: set by the grid; use the sweep or row key 'seeds'"]),
    ({"overrides": {"lambda": 0.3}}, ["overrides.lambda: set by the grid"]),
    ({"overrides": {"total_stepz": 5}}, ["overrides.total_stepz: unknown key"]),
    ({"rows": {"a__b": {"method": "prim"}}}, ["rows.a__b: a row name is letters"]),
    ({"rows": {"prim": {"method": "prim", "env": "nope"}}}, ["rows.prim.env: unknown game 'nope'"]),
    (
        {"rows": {"sbpr": {"method": "sbpr", "ablation": {"fixed_adversary_action": "INTERACT"}}}},
        ["rows.sbpr.ablation.fixed_adversary_action: unknown action for player_0 'INTERACT'"],
    ),
    ({"rows": {"b": {"method": "baseline", "ablation": {"no_adversary": True}}}}, ["rows.b: ablation: the task-only baseline"]),
    (  # what a config asks of its game is checked before any run starts (TrainConfig.problems_with)
        {"rows": {"b": {"method": "baseline", "shaping": 1.0, "penalty_ramp_steps": 100}}},
        [
            "rows.b.shaping: game 'attack_defense' has no shaping reward; set shaping: 0",
            "rows.b.penalty_ramp_steps: game 'attack_defense' has no explosion penalty to ramp",
        ],
    ),
    ({"rows": {"b": {"method": "baseline", "learners": ["bob"]}}}, ["rows.b.learners: unknown agent 'bob'"]),
    ({"base": "no_such_config"}, ["base: config 'no_such_config' not found"]),
    ({"evaluate_stochastic": {"samples": 3}}, ["evaluate_stochastic.samples: must be even"]),
    ({"evaluate_stochastic": {"episode": 2}}, ["evaluate_stochastic.episode: unknown key"]),
]


@pytest.mark.parametrize(("spec", "messages"), BAD_SPECS)
def test_bad_sweep_config_is_one_line_exit_2(tmp_path: Path, spec: dict[str, Any], messages: list[str]) -> None:
    result = runner.invoke(app, ["sweep", str(write_sweep(tmp_path, **spec))])
    assert result.exit_code == 2, result.output
    for message in messages:
        assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.output
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--backend", "slurm"], "unknown backend 'slurm'; expected one of ['local', 'ray']"),
        (["--address", "ray://x:10001"], "--address is the Ray cluster's address: use it with --backend ray"),
        (["--workers", "0"], "--workers must be >= 1, got 0"),
    ],
)
def test_bad_sweep_options_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    result = runner.invoke(app, ["sweep", str(write_sweep(tmp_path)), *args])
    assert result.exit_code == 2, result.output
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_missing_or_malformed_sweep_file_exit_2(tmp_path: Path) -> None:
    result = runner.invoke(app, ["sweep", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2 and "does not exist" in result.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("rows: [\n")
    result = runner.invoke(app, ["sweep", str(bad)])
    assert result.exit_code == 2 and "not valid YAML" in result.stderr
    with pytest.raises(PrcliError, match="expected a mapping"):
        bad.write_text("- 1\n")
        load_sweep(bad)


def test_dry_run_lists_runs_and_trains_nothing(tmp_path: Path) -> None:
    result = runner.invoke(app, ["sweep", str(write_sweep(tmp_path)), "--dry-run"])
    assert result.exit_code == 0, result.output
    assert result.output.count(": new") == 4 and not (tmp_path / "runs").exists()


def test_dry_run_says_how_far_each_run_has_got(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, evaluate_stochastic={"episodes": 2, "samples": 4})
    sweep = load_sweep(path)
    stopped, trained = sweep.runs[0], sweep.runs[1]
    for run in (stopped, trained):
        (run.run_dir / "models").mkdir(parents=True)
        (run.run_dir / "config.yaml").write_text(run.config.to_yaml())
    (stopped.run_dir / "models" / "state.json").write_text(json.dumps({"iteration": 3, "iterations": 8}))
    (trained.run_dir / "eval.json").write_text("{}")
    assert run_progress(stopped, sweep.stochastic_eval) == "checkpoint at iteration 3 of 8"
    assert run_progress(trained, sweep.stochastic_eval) == "trained; its stochastic evaluation is still to do"
    assert run_progress(trained, None) == "" and run_progress(sweep.runs[2], None) == ""  # nothing left; new
    result = runner.invoke(app, ["sweep", str(path), "--dry-run"])
    assert result.exit_code == 0, result.output
    assert f"{stopped.run_dir}: interrupted (checkpoint at iteration 3 of 8)" in result.output
    assert f"{trained.run_dir}: finished (trained; its stochastic evaluation is still to do)" in result.output
    assert result.output.count(": new\n") == 2


def test_rows_option_trains_only_those_rows_and_keeps_the_index(tmp_path: Path) -> None:
    path = write_sweep(tmp_path)
    listed = runner.invoke(app, ["sweep", str(path), "--rows", "prim", "--dry-run"])
    assert listed.exit_code == 0, listed.output
    assert listed.output.count(": new") == 2 and "baseline__" not in listed.output
    result = runner.invoke(app, ["sweep", str(path), "--rows", "prim", "--workers", "1"])
    assert result.exit_code == 0, result.output
    assert result.output.count("▶ prim__lam0.5__seed") == 2  # a line as each run starts (a background sweep's log)
    runs = tmp_path / "runs"
    assert sorted(p.name for p in runs.iterdir() if p.is_dir()) == ["prim__lam0.5__seed0", "prim__lam0.5__seed1"]
    index = json.loads((runs / "sweep.json").read_text())
    assert [r["name"] for r in index["rows"]] == ["baseline", "prim"]  # the whole grid, for the table's row order
    bad = runner.invoke(app, ["sweep", str(path), "--rows", "prim,nope"])
    assert bad.exit_code == 2 and "unknown row(s) 'nope'" in bad.output and "baseline, prim" in bad.output


def test_seeds_option_selects_seeds_and_rejects_ones_not_in_the_grid(tmp_path: Path) -> None:
    path = write_sweep(tmp_path)
    listed = runner.invoke(app, ["sweep", str(path), "--seeds", "1", "--dry-run"])
    assert listed.exit_code == 0, listed.output
    labels = [Path(line.split(": ")[0]).name for line in listed.output.splitlines()]
    assert labels == ["baseline__lam0.5__seed1", "prim__lam0.5__seed1"] and listed.output.count(": new") == 2
    both = runner.invoke(app, ["sweep", str(path), "--rows", "prim", "--seeds", "1", "--dry-run"])
    assert both.output.count(": new") == 1 and "prim__lam0.5__seed1" in both.output
    for bad_arg, message in (("1,7", "seed(s) 7 not in the grid"), ("one", "not a comma-separated list")):
        bad = runner.invoke(app, ["sweep", str(path), "--seeds", bad_arg])
        assert bad.exit_code == 2 and message in bad.output and "Traceback" not in bad.output
    assert not (tmp_path / "runs").exists()


def test_a_run_that_another_live_process_trains_is_not_started_twice(tmp_path: Path) -> None:
    import socket
    import subprocess

    cfg = write_sweep(tmp_path, rows={"baseline": {"method": "baseline"}}, seeds=[0])
    run_dir = load_sweep(cfg).runs[0].run_dir
    run_dir.mkdir(parents=True)
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    while b"sleep" not in Path(f"/proc/{other.pid}/cmdline").read_bytes():  # until it runs its own program
        time.sleep(0.01)
    try:
        (run_dir / "running.json").write_text(json.dumps({"pid": other.pid, "host": socket.gethostname(), "started": 0}))
        state, message = inspect_run(load_sweep(cfg).runs[0])
        assert state == "busy" and f"process {other.pid} on this host" in message
        (out,) = run_sweep(load_sweep(cfg), workers=1).outcomes
        assert out.status == "failed" and "not started twice" in out.detail
        assert sorted(p.name for p in run_dir.iterdir()) == ["running.json"]  # nothing written into it
    finally:
        other.kill()
        other.wait()
    assert inspect_run(load_sweep(cfg).runs[0])[0] == "new"  # a dead pid's running.json is a leftover


def _assert_gone(pid: int, timeout_s: float = 30) -> None:
    """The process ``pid`` has exited within ``timeout_s`` (a sweep's worker after the sweep stopped)."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        assert time.monotonic() < deadline, f"worker {pid} outlived the sweep"
        time.sleep(0.1)


def test_sigterm_stops_the_sweep_and_its_workers_leaving_a_resumable_run(tmp_path: Path) -> None:
    import subprocess

    overrides = {"total_steps": 256 * 40, "agent_phase_steps": 256, "eval_every": 100, "threads": 1}
    cfg = write_sweep(tmp_path, overrides=overrides, rows={"baseline": {"method": "baseline"}}, seeds=[0])
    run_dir = load_sweep(cfg).runs[0].run_dir
    main = "import sys; from prcli.cli import main; sys.argv = ['prcli', *sys.argv[1:]]; main()"
    sweep = subprocess.Popen([sys.executable, "-c", main, "sweep", str(cfg), "--workers", "1"], cwd=ROOT)
    try:
        deadline = time.monotonic() + 120
        while not (run_dir / "models" / "state.json").exists():  # training is under way
            assert time.monotonic() < deadline and sweep.poll() is None
            time.sleep(0.05)
        worker = json.loads((run_dir / "running.json").read_text())["pid"]
        assert worker != sweep.pid
        sweep.send_signal(signal.SIGTERM)
        assert sweep.wait(60) != 0
    finally:
        sweep.kill()
    _assert_gone(worker)  # an orphan would go on writing into run_dir
    assert inspect_run(load_sweep(cfg).runs[0])[0] == "interrupted" and not (run_dir / "eval.json").exists()


def test_sigint_to_the_sweep_alone_stops_a_reused_worker_too(tmp_path: Path) -> None:
    """``kill -INT <sweep pid>`` (not the process group) while a second run trains in the first run's worker.

    (A sweep started with ``&`` from a non-interactive shell ignores SIGINT, as every such job does; the README
    says to stop one with SIGTERM, which ``test_sigterm_stops_the_sweep_and_its_workers...`` covers.)
    """
    import subprocess

    overrides = {"total_steps": 256 * 4, "agent_phase_steps": 256, "eval_every": 100, "threads": 1}
    rows = {
        "baseline": {"method": "baseline", "seeds": [0]},
        "long": {"method": "baseline", "seeds": [1], "total_steps": 256 * 400},  # long enough to be interrupted
    }
    cfg = write_sweep(tmp_path, overrides=overrides, rows=rows)
    first, second = (r.run_dir for r in load_sweep(cfg).runs)
    main = "import sys; from prcli.cli import main; sys.argv = ['prcli', *sys.argv[1:]]; main()"

    def default_sigint() -> None:  # as from a terminal: a test run in the background inherits an ignored SIGINT
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    args = [sys.executable, "-c", main, "sweep", str(cfg), "--workers", "1"]
    sweep = subprocess.Popen(args, cwd=ROOT, preexec_fn=default_sigint)  # noqa: PLW1509 - no threads to race here
    try:
        deadline = time.monotonic() + 120
        while not (second / "models" / "state.json").exists():  # the first run done, the second under way
            assert time.monotonic() < deadline and sweep.poll() is None
            time.sleep(0.05)
        assert (first / "eval.json").exists()
        worker = json.loads((second / "running.json").read_text())["pid"]
        sweep.send_signal(signal.SIGINT)
        assert sweep.wait(60) != 0
    finally:
        sweep.kill()
    _assert_gone(worker)  # the reused worker too
    assert inspect_run(load_sweep(cfg).runs[1])[0] == "interrupted"
