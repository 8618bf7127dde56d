"""``prcli sweep --export-dir DIR [--git-commit]``: runs exported as they finish, committed, and skipped on a fresh clone."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError
from prcli.experiments.git import GitTarget, code_version
from prcli.experiments.sweep_spec import load_sweep
from prcli.train.model_files import OPTIMIZER_ENTRY, is_slim
from prcli.train.run_actors import load_run_actors

runner = CliRunner()
ASSETS = Path(__file__).parent / "assets"
ROOT = Path(__file__).resolve().parents[1]
TINY = {"total_steps": 512, "eval_every": 1, "threads": 1}  # one iteration of tests/assets/tiny.yaml
ROWS = {"baseline": {"method": "baseline"}, "prim": {"method": "prim"}}
LABELS = ["baseline__lam0.5__seed0", "prim__lam0.5__seed0"]
PROVENANCE_KEYS = {"run", "sweep", "how", "code", "started_utc", "finished_utc", "elapsed_s", "host", "cores", "threads"}


def git(repo: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True, check=True).stdout


def git_env(mp: pytest.MonkeyPatch, root: Path) -> None:
    """No user or system git config, and no repository above ``root`` (tmp may sit inside one)."""
    mp.setenv("GIT_CONFIG_GLOBAL", "/dev/null")
    mp.setenv("GIT_CONFIG_NOSYSTEM", "1")
    mp.setenv("GIT_CEILING_DIRECTORIES", str(root.parent))


def make_repo(repo: Path) -> Path:
    repo.mkdir(parents=True)
    git(repo, "init", "-q")
    git(repo, "config", "user.name", "Test")
    git(repo, "config", "user.email", "test@example.com")
    (repo / "README.md").write_text("repo\n")
    git(repo, "add", "README.md")
    git(repo, "commit", "-q", "-m", "init")
    return repo


def write_sweep(root: Path, name: str = "tiny", **spec: Any) -> Path:
    data: dict[str, Any] = {
        "name": "tiny",
        "base": str(ASSETS / "tiny.yaml"),
        "overrides": dict(TINY),
        "lambda": 0.5,
        "seeds": [0],
        "runs_dir": str(root / "runs"),
        "rows": ROWS,
    }
    data.update(spec)
    path = root / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def files(d: Path) -> dict[str, bytes]:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    """One tiny sweep (2 runs) exported and committed into a git repository with other work in progress."""
    root = tmp_path_factory.mktemp("swept")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PRCLI_ENVS", str(ROOT / "envs"))
        git_env(mp, root)
        repo = make_repo(root / "repo")
        (repo / "notes.txt").write_text("staged, not the sweep's\n")
        git(repo, "add", "notes.txt")
        (repo / "README.md").write_text("edited, not staged\n")
        cfg = write_sweep(root)
        export = repo / "results" / "sweeps" / "tiny"
        result = runner.invoke(app, ["sweep", str(cfg), "--export-dir", str(export), "--git-commit", "--workers", "1"])
        yield {"root": root, "repo": repo, "cfg": cfg, "export": export, "result": result}


@pytest.fixture
def clone(swept: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """A private copy of the swept state (runs directory and repository), to change."""
    git_env(monkeypatch, tmp_path)
    shutil.copytree(swept["root"], tmp_path, dirs_exist_ok=True)
    return {"root": tmp_path, "repo": tmp_path / "repo", "export": tmp_path / "repo" / "results" / "sweeps" / "tiny"}


def test_each_run_is_exported_with_provenance_and_slim_models_and_committed_alone(swept: dict[str, Any]) -> None:
    result, repo, export, root = swept["result"], swept["repo"], swept["export"], swept["root"]
    assert result.exit_code == 0, result.output
    assert "done 2" in result.output and "committed" in result.output
    assert sorted(p.name for p in export.iterdir()) == [*LABELS, "sweep.json"]
    for label in LABELS:
        got = files(export / label)
        assert {"config.yaml", "metrics.jsonl", "eval.json", "sweep_row.json", "provenance.json"} <= set(got)
        assert "models/state.json" not in got and not any(k.startswith("logs/") for k in got)
        run = root / "runs" / label
        for name in ("config.yaml", "metrics.jsonl", "eval.json", "sweep_row.json", "provenance.json"):
            assert got[name] == (run / name).read_bytes()
        zips = [k for k in got if k.endswith(".zip")]
        assert len(zips) == (2 if label.startswith("baseline") else 4)  # the chefs, and PRIM's two adversaries
        for z in zips:
            assert is_slim(export / label / z) and not is_slim(run / z)
            assert len(got[z]) < 0.6 * (run / z).stat().st_size
        prov = json.loads(got["provenance.json"])
        assert PROVENANCE_KEYS <= set(prov) and prov["run"] == label and prov["how"] == "trained"
        assert prov["code"]["commit"] == git(ROOT, "rev-parse", "HEAD").strip() and isinstance(prov["code"]["dirty"], bool)
        assert prov["code"]["checkout"] in ("primary", "linked worktree") and "repo" not in prov["code"]
        assert prov["started_utc"] <= prov["finished_utc"] and prov["started_utc"].endswith("Z")
        assert prov["threads"] == 1 and prov["cores"] >= 1
        assert set(prov["versions"]) == {"python", "torch", "stable_baselines3", "prcli"}
        assert prov["elapsed_s"] == json.loads(got["eval.json"])["training"]["elapsed_s"]
    # one commit per run, touching that run's directory and sweep.json only
    log = git(repo, "log", "--format=%s", "-3").splitlines()
    for subject, label in zip(log, reversed(LABELS), strict=False):
        assert subject.startswith(f"sweep tiny: {label} finished (512 steps/agent, ") and subject.endswith(" s)")
    assert log[2] == "init"
    for i, label in enumerate(reversed(LABELS)):
        touched = git(repo, "show", "--name-only", "--format=", f"HEAD~{i}").split()
        ours = [t for t in touched if t.startswith(f"results/sweeps/tiny/{label}/") or t == "results/sweeps/tiny/sweep.json"]
        assert touched and ours == touched
    assert git(repo, "diff", "--cached", "--name-only").split() == ["notes.txt"]  # still staged, not committed
    assert git(repo, "diff", "--name-only").split() == ["README.md"]  # still unstaged
    assert git(repo, "status", "--porcelain", "--", "results").strip() == ""


def test_a_second_sweep_and_a_fresh_clone_train_nothing(swept: dict[str, Any], clone: dict[str, Any]) -> None:
    cfg = write_sweep(clone["root"])
    head, runs = git(clone["repo"], "rev-parse", "HEAD"), clone["root"] / "runs"
    stamps = {p: p.stat().st_mtime_ns for p in runs.rglob("eval.json")}
    args = ["sweep", str(cfg), "--export-dir", str(clone["export"]), "--git-commit"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "committed 2" in result.output and "done 0" in result.output
    assert {p: p.stat().st_mtime_ns for p in runs.rglob("eval.json")} == stamps
    assert git(clone["repo"], "rev-parse", "HEAD") == head

    shutil.rmtree(runs)  # a fresh clone: no results/runs
    dry = runner.invoke(app, [*args, "--dry-run"])
    assert dry.exit_code == 0 and dry.output.count(": committed") == 2, dry.output
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "committed 2" in result.output and "done 0" in result.output
    assert not list(runs.rglob("config.yaml")) and git(clone["repo"], "rev-parse", "HEAD") == head


def test_a_partly_committed_sweep_trains_only_the_rest(clone: dict[str, Any]) -> None:
    shutil.rmtree(clone["root"] / "runs")  # a fresh clone
    cfg = write_sweep(clone["root"], rows={"baseline": {"method": "baseline", "seeds": [0, 1]}}, export_dir=str(clone["export"]))
    result = runner.invoke(app, ["sweep", str(cfg), "--git-commit"])  # the export directory from the sweep file
    assert result.exit_code == 0, result.output
    assert "committed 1" in result.output and "done 1" in result.output and "✓ baseline__lam0.5__seed1: trained" in result.output
    assert sorted(p.name for p in (clone["root"] / "runs").iterdir()) == ["baseline__lam0.5__seed1", "sweep.json"]
    assert (clone["export"] / "baseline__lam0.5__seed1" / "models" / "agent_player_0.zip").is_file()
    subject = git(clone["repo"], "log", "-1", "--format=%s")
    assert subject.startswith("sweep tiny: baseline__lam0.5__seed1 finished (512 steps/agent")
    assert json.loads((clone["export"] / "sweep.json").read_text())["rows"] == [
        {"name": "baseline", "display": "baseline", "method": "baseline", "lambda": 0.5, "seeds": [0, 1]}
    ]


def test_an_exported_run_with_another_config_is_a_conflict_nothing_written(clone: dict[str, Any]) -> None:
    shutil.rmtree(clone["root"] / "runs")
    before = files(clone["export"])
    cfg = write_sweep(clone["root"], overrides={**TINY, "threads": 2, "ppo": {"clip_range": 0.3}})  # threads may differ
    result = runner.invoke(app, ["sweep", str(cfg), "--export-dir", str(clone["export"])])
    assert result.exit_code == 2, result.output
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.output
    assert "baseline__lam0.5__seed0:" in result.stderr and "differs in ppo.clip_range)" in result.stderr
    assert "threads" not in result.stderr and "1 more run(s) conflict too" in result.stderr
    assert not (clone["root"] / "runs").exists() and files(clone["export"]) == before


def test_git_commit_outside_a_git_work_tree_exit_2_nothing_trained(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    git_env(monkeypatch, tmp_path)
    cfg = write_sweep(tmp_path)
    result = runner.invoke(app, ["sweep", str(cfg), "--export-dir", str(tmp_path / "out"), "--git-commit"])
    assert result.exit_code == 2, result.output
    assert "not inside a git work tree" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "runs").exists() and not (tmp_path / "out").exists()
    result = runner.invoke(app, ["sweep", str(cfg), "--git-commit"])
    assert result.exit_code == 2 and "give --export-dir DIR" in result.stderr
    make_repo(tmp_path / "repo")
    (tmp_path / "repo" / ".gitignore").write_text("runs/\n")
    result = runner.invoke(app, ["sweep", str(cfg), "--export-dir", str(tmp_path / "repo" / "runs" / "x"), "--git-commit"])
    assert result.exit_code == 2 and "is ignored by git" in result.stderr
    result = runner.invoke(app, ["sweep", str(cfg), "--export-dir", str(tmp_path / "runs" / "x")])
    assert result.exit_code == 2 and "must not contain each other" in result.stderr
    assert not (tmp_path / "runs").exists()


def test_a_run_finished_but_not_exported_is_exported_and_a_failed_commit_is_a_warning(clone: dict[str, Any]) -> None:
    """The sweep was killed between a run's end and its export; then the commit fails (a hook), then it works."""
    repo = make_repo(clone["root"] / "repo2")
    hook = repo / ".git" / "hooks" / "pre-commit"
    hook.write_text("#!/bin/sh\necho 'hook says no' >&2\nexit 1\n")
    hook.chmod(0o755)
    export = repo / "sweeps" / "tiny"
    args = ["sweep", str(write_sweep(clone["root"])), "--export-dir", str(export), "--git-commit"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "skipped 2" in result.output and result.output.count("warning") >= 2 and "hook says no" in result.output
    for label in LABELS:  # exported from the finished runs (nothing trained), not committed
        assert files(export / label)["eval.json"] == (clone["root"] / "runs" / label / "eval.json").read_bytes()
    assert git(repo, "log", "--format=%s").splitlines() == ["init"]
    hook.unlink()
    (export / LABELS[0] / "eval_deterministic.json").write_text("{}")  # `prcli eval` on the export: not the sweep's
    result = runner.invoke(app, args)  # committed runs whose commit failed before are committed now
    assert result.exit_code == 0, result.output
    assert "committed 2" in result.output and "warning" not in result.output
    subjects = git(repo, "log", "--format=%s", "-2").splitlines()
    assert [s.split(" catch-up commit of its export (finished earlier: ")[0] for s in subjects] == [
        f"sweep tiny: {label}" for label in reversed(LABELS)
    ]
    assert git(repo, "status", "--porcelain").strip() == f"?? sweeps/tiny/{LABELS[0]}/eval_deterministic.json"


def test_commit_waits_for_another_committer(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    git_env(monkeypatch, tmp_path)
    repo = make_repo(tmp_path / "repo")
    (repo / "a").mkdir()
    (repo / "a" / "f.json").write_text("{}\n")
    lock = repo / ".git" / "index.lock"
    lock.write_text("")
    threading.Timer(0.3, lock.unlink).start()
    target = GitTarget.containing(repo / "a")
    t0 = time.monotonic()
    assert target.commit([repo / "a"], "add a", retries=20, sleep_s=0.05)
    assert time.monotonic() - t0 >= 0.25 and git(repo, "log", "-1", "--format=%s").strip() == "add a"
    (repo / "a" / "f.json").write_text("[]\n")
    lock.write_text("")
    with pytest.raises(PrcliError, match="index.lock"):
        target.commit([repo / "a"], "never", retries=1, sleep_s=0.01)
    lock.unlink()
    assert target.commit([repo / "README.md"], "nothing changed") == ""


def test_slim_models_act_and_judge_exactly_as_the_full_ones(swept: dict[str, Any]) -> None:
    import torch

    for label in LABELS:
        _, game, full = load_run_actors(swept["root"] / "runs" / label)
        _, _, slim = load_run_actors(swept["export"] / label)
        rng = np.random.default_rng(0)
        for i in full:
            obs = rng.normal(size=(32, *game.observation_shape(i))).astype(np.float32)
            assert np.array_equal(full[i].probs([None] * 32, obs), slim[i].probs([None] * 32, obs))
            with torch.no_grad():
                values = [a.model.policy.predict_values(torch.as_tensor(obs)) for a in (full[i], slim[i])]  # type: ignore[attr-defined]
            assert torch.equal(*values)


def test_commands_read_an_exported_run(clone: dict[str, Any]) -> None:
    export = clone["export"]
    run = export / "prim__lam0.5__seed0"
    result = runner.invoke(app, ["eval", str(run), "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["task_reward"] == json.loads((run / "eval.json").read_text())["task_reward"]
    result = runner.invoke(app, ["diagnose", str(run), "--samples", "8", "--json"])
    assert result.exit_code == 0, result.output
    stress = ["stress", str(run), "--fault", "random", "--episodes", "4", "--out", str(clone["root"] / "s.json")]
    result = runner.invoke(app, stress)
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["table", str(export), "--format", "md"])
    assert result.exit_code == 0, result.output
    assert "| baseline | 1 |" in result.output and (export / "tables" / "attack_defense.md").is_file()
    # `prcli export --models` writes what the sweep exported, byte for byte
    out = clone["root"] / "again"
    assert runner.invoke(app, ["export", str(clone["root"] / "runs"), str(out), "--models"]).exit_code == 0
    for label in LABELS:
        assert files(out / label) == {k: v for k, v in files(export / label).items() if not k.startswith("eval_")}
    # an exported run cannot be resumed: one line, not a traceback
    (run / "eval.json").unlink()
    result = runner.invoke(app, ["train", "--resume", str(run)])
    assert result.exit_code == 2 and "without its optimizer state (slim)" in result.stderr and "Traceback" not in result.output
    assert OPTIMIZER_ENTRY == "policy.optimizer.pth"


def test_export_dir_option_wins_over_the_sweep_file(tmp_path: Path) -> None:
    cfg = write_sweep(tmp_path, export_dir="results/sweeps/from_file")
    assert load_sweep(cfg).export_dir == (Path.cwd() / "results/sweeps/from_file").resolve()
    assert load_sweep(cfg, export_dir=tmp_path / "cli").export_dir == tmp_path / "cli"
    assert load_sweep(write_sweep(tmp_path, "plain")).export_dir is None


def test_export_models_copies_task_value_nets_leaves_the_resume_state_and_writes_eval_last(clone: dict[str, Any]) -> None:
    from prcli.report.run_index import _run_files, export_runs

    run = clone["root"] / "runs" / LABELS[1]
    (run / "models" / "task_value_player_0.pt").write_bytes(b"weights only")
    assert (run / "models" / "state.json").is_file()
    out = clone["root"] / "out"
    export_runs(clone["root"] / "runs", out, models=True, runs=[run])
    got = files(out / LABELS[1])
    assert got["models/task_value_player_0.pt"] == b"weights only" and "models/state.json" not in got
    assert [dst.name for _, dst in _run_files(run, out, models=True)][-1] == "eval.json"
    assert sorted(p.name for p in out.iterdir()) == [LABELS[1], "sweep.json"]
    (run / "eval.json").unlink()
    with pytest.raises(PrcliError, match="not a finished run"):
        export_runs(clone["root"] / "runs", out, models=True, runs=[run])


def test_code_version_names_the_commit_and_checkout_kind_but_no_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    git_env(monkeypatch, tmp_path)
    repo = make_repo(tmp_path / "repo")
    head = git(repo, "rev-parse", "HEAD").strip()
    assert code_version(repo) == {"commit": head, "dirty": False, "checkout": "primary"}
    git(repo, "worktree", "add", "-q", "--detach", str(tmp_path / "snap"), "HEAD")
    assert code_version(tmp_path / "snap") == {"commit": head, "dirty": False, "checkout": "linked worktree"}
    (repo / "README.md").write_text("edited\n")
    (repo / "results").mkdir()
    assert code_version(repo)["dirty"] is True and code_version(tmp_path / "snap")["dirty"] is False
    assert code_version(tmp_path / "not_git") == {"commit": None, "dirty": None, "checkout": None}


def test_provenance_names_the_code_the_worker_imported_even_if_the_checkout_moves(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from prcli.experiments import provenance

    git_env(monkeypatch, tmp_path)
    repo = make_repo(tmp_path / "repo")
    first = git(repo, "rev-parse", "HEAD").strip()
    monkeypatch.setattr(provenance, "REPO_ROOT", repo)
    monkeypatch.setattr(provenance, "_CODE_AT_START", None)
    assert provenance.code_at_start()["commit"] == first
    assert "head_at_finish" not in provenance.worker_info(1, 0.0)["code"]
    (repo / "README.md").write_text("moved on\n")
    git(repo, "commit", "-q", "-am", "later")  # the snapshot checked out at a newer commit mid-sweep
    code = provenance.worker_info(1, 0.0)["code"]
    assert code["commit"] == first and code["head_at_finish"] == git(repo, "rev-parse", "HEAD").strip()


def test_evaluate_stochastic_writes_what_prcli_eval_does_and_the_export_carries_it(clone: dict[str, Any]) -> None:
    """A finished run without its stochastic evaluation gets one from its worker; a second sweep leaves it be."""
    shutil.rmtree(clone["export"])  # finished runs, not exported
    cfg = write_sweep(clone["root"], evaluate_stochastic={"episodes": 2, "samples": 4})
    args = ["sweep", str(cfg), "--export-dir", str(clone["export"]), "--git-commit"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    for label in LABELS:  # the log says what this sweep did: the evaluation, with its own time
        assert re.search(rf"✓ {label}: trained earlier in [0-9.]+ s, stochastic evaluation in [0-9.]+ s", result.output)
    for label in LABELS:
        run, exported = clone["root"] / "runs" / label, clone["export"] / label / "eval_stochastic.json"
        written = (run / "eval_stochastic.json").read_bytes()
        assert exported.read_bytes() == written and json.loads(written)["deterministic"] is False
        assert json.loads(written)["episodes"] == 2  # exact on this enumerable game: samples do not apply
        again = runner.invoke(app, ["eval", str(run), "--stochastic", "--episodes", "2"])
        assert again.exit_code == 0, again.output
        assert (run / "eval_stochastic.json").read_bytes() == written  # what `prcli eval` writes, byte for byte
        assert f"results/sweeps/tiny/{label}/eval_stochastic.json" in git(clone["repo"], "ls-files")
    stamps = {p: p.stat().st_mtime_ns for p in (clone["root"] / "runs").rglob("eval_stochastic.json")}
    result = runner.invoke(app, args)
    assert result.exit_code == 0 and "committed 2" in result.output, result.output
    assert {p: p.stat().st_mtime_ns for p in (clone["root"] / "runs").rglob("eval_stochastic.json")} == stamps


def test_stochastic_eval_matches_reads_episodes_and_samples(tmp_path: Path) -> None:
    from prcli.train.stochastic_eval import stochastic_eval_matches

    path = tmp_path / "eval_stochastic.json"
    assert not stochastic_eval_matches(tmp_path, 5, 16)  # none yet
    path.write_text(json.dumps({"episodes": 5, "evaluator": "rollout", "stochastic": {"samples": 16}}))
    assert stochastic_eval_matches(tmp_path, 5, 16)
    assert not stochastic_eval_matches(tmp_path, 5, 8) and not stochastic_eval_matches(tmp_path, 2, 16)
    path.write_text(json.dumps({"episodes": 5, "evaluator": "exact"}))
    assert stochastic_eval_matches(tmp_path, 5, 16)  # an enumerable game's exact truth: samples do not apply
    path.write_text("{not json")
    assert not stochastic_eval_matches(tmp_path, 5, 16)
