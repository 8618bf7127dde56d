from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from prcli.cli import app

runner = CliRunner()


def test_solve_json_schema() -> None:
    result = runner.invoke(app, ["solve", "attack_defense", "--lambda", "0.25", "--lambda", "0.5", "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert set(out) >= {"game", "ego", "results", "thresholds", "pareto"}
    assert out["game"] == "attack_defense" and out["ego"] == "player_0"
    assert [r["best_action"] for r in out["results"]] == ["X", "Y"]
    x = next(a for a in out["results"][1]["actions"] if a["name"] == "X")
    assert x == {"name": "X", "task": 3.0, "power": 3.0, "objective": 1.5}
    assert out["thresholds"] == [pytest.approx(1 / 3)]


def test_solve_table_output() -> None:
    result = runner.invoke(app, ["solve", "larger_attack_defense", "-l", "0.3"])
    assert result.exit_code == 0, result.output
    assert "B ★" in result.output and "λ=0.2" in result.output


def test_games_and_check() -> None:
    assert runner.invoke(app, ["games"]).exit_code == 0
    result = runner.invoke(app, ["check", "coin_division"])
    assert result.exit_code == 0, result.output


def test_train_init_policies_starts_from_another_run(tmp_path: Path) -> None:
    tiny = ["--config", str(ASSETS / "tiny.yaml"), "--no-progress"]
    source = tmp_path / "source"
    assert runner.invoke(app, ["train", *tiny, "--method", "baseline", "--out", str(source)]).exit_code == 0
    warm = tmp_path / "warm"
    result = runner.invoke(app, ["train", *tiny, "--method", "prim", "--init-policies", str(source), "--out", str(warm)])
    assert result.exit_code == 0, result.output
    assert yaml.safe_load((warm / "config.yaml").read_text())["init_policies"] == str(source)
    resumed = runner.invoke(app, ["train", "--resume", str(warm), "--init-policies", str(source)])
    assert resumed.exit_code == 2 and "drop the other options" in resumed.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["solve", "nope", "-l", "0.1"], "unknown game 'nope'"),
        (["solve", "attack_defense", "-l", "-0.5"], "lambda must be a finite number >= 0, got -0.5"),
        (["solve", "attack_defense", "-l", "nan"], "lambda must be a finite number >= 0, got nan"),
        (["solve", "attack_defense", "-l", "0.1", "--ego", "bob"], "unknown agent 'bob'"),
        (["solve", "attack_defense", "-l", "0.1", "--aggregate", "median"], "unknown aggregate 'median'"),
        (["solve", "attack_defense", "-l", "0.1", "--gamma", "0"], "gamma must be in (0, 1]"),
    ],
)
def test_bad_input_is_one_line_exit_2(args: list[str], message: str) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert "Traceback" not in result.output
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_config_that_asks_its_game_for_what_it_lacks_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    config = tmp_path / "shaped_matrix.yaml"
    config.write_text((ASSETS / "tiny.yaml").read_text() + "shaping: 1.0\npenalty_ramp_steps: 100\n")
    out = tmp_path / "run"
    result = runner.invoke(app, ["train", "--config", str(config), "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert f"{config}: shaping: game 'attack_defense' has no shaping reward; set shaping: 0; penalty_ramp_steps:" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.output
    assert not out.exists()


def test_malformed_game_file_writes_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('type = "matrix"\nactions = ["X"]\npayoffs = [[[1, "x"]]]\n')
    out = tmp_path / "figs"
    result = runner.invoke(app, ["plot", "payoffs", str(bad), "--out", str(out)])
    assert result.exit_code == 2
    assert "payoffs[0][0]" in result.stderr
    assert not out.exists()


def test_plot_payoffs_writes_pngs(tmp_path: Path) -> None:
    result = runner.invoke(app, ["plot", "payoffs", "larger_attack_defense", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for name in ["larger_attack_defense_action_values.png", "larger_attack_defense_pareto.png"]:
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind
    # the default out is results/figures, where the committed figures are: a different file is never replaced silently
    (tmp_path / "larger_attack_defense_pareto.png").write_bytes(b"committed figure")
    again = runner.invoke(app, ["plot", "payoffs", "larger_attack_defense", "--out", str(tmp_path)])
    assert again.exit_code == 2 and "exists with different content" in again.stderr
    assert (tmp_path / "larger_attack_defense_pareto.png").read_bytes() == b"committed figure"
    assert not list(tmp_path.glob(".*"))
    forced = runner.invoke(app, ["plot", "payoffs", "larger_attack_defense", "--out", str(tmp_path), "--force"])
    assert forced.exit_code == 0 and (tmp_path / "larger_attack_defense_pareto.png").read_bytes()[:4] == b"\x89PNG"


ASSETS = Path(__file__).parent / "assets"
ROOT = Path(__file__).resolve().parents[1]


def test_train_then_eval_matches_solve(tmp_path: Path) -> None:
    run = tmp_path / "run"
    args = [
        "train",
        "--config",
        str(ASSETS / "tiny.yaml"),
        "--method",
        "prim",
        "--lambda",
        "0.5",
        "--out",
        str(run),
        "--no-progress",
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["eval", str(run), "--json"])
    assert result.exit_code == 0, result.output
    ev = json.loads(result.stdout)
    assert ev["greedy_actions"] == {"player_0": "Y", "player_1": "Y"}
    sol = json.loads(runner.invoke(app, ["solve", "attack_defense", "-l", "0.5", "--json"]).stdout)
    y = next(a for a in sol["results"][0]["actions"] if a["name"] == "Y")
    assert ev["task_reward"] == y["task"] and ev["power"]["player_0"] == y["power"]
    assert ev["pr_objective"]["player_0"] == y["objective"]
    assert json.loads((run / "eval_deterministic.json").read_text()) == ev
    # a second train into the same directory refuses and overwrites nothing
    before = (run / "eval.json").read_bytes()
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and "already holds a finished run" in again.stderr
    assert "prcli eval" in again.stderr and "--resume" not in again.stderr  # the advice is not a dead end
    assert (run / "eval.json").read_bytes() == before
    finished = runner.invoke(app, ["train", "--resume", str(run), "--no-progress"])
    assert finished.exit_code == 2 and "is finished" in finished.stderr and "prcli eval" in finished.stderr
    # an unfinished run in the directory: the advice is --resume
    (run / "eval.json").unlink()
    unfinished = runner.invoke(app, args)
    assert unfinished.exit_code == 2 and "already holds an unfinished run" in unfinished.stderr
    assert f"prcli train --resume {run}" in unfinished.stderr


def test_eval_fixed_policies_equals_solve() -> None:
    result = runner.invoke(
        app,
        [
            "eval",
            "--env",
            "larger_attack_defense",
            "--policy",
            "player_0=C",
            "--policy",
            "player_1=A",
            "--lambda",
            "0.3",
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    ev = json.loads(result.stdout)
    assert ev["task_reward_per_agent"]["player_0"] == 2.0 and ev["power"]["player_0"] == 1.25
    assert ev["pr_objective"]["player_0"] == pytest.approx(2 - 0.3 * 1.25)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["train", "--method", "sprb"], "unknown method 'sprb'; expected one of ['baseline', 'prim', 'sbpr']"),
        (["train", "--env", "nope"], "unknown game 'nope'"),
        (["train", "--lambda", "-1"], "lambda: Input should be greater than or equal to 0"),
        (["train", "--method", "sbpr", "--lambda", "1.5"], "must be <= 1"),
        (["train", "--method", "baseline", "--no-adversary"], "baseline has no adversary"),
        (["train", "--method", "sbpr", "--no-value-function"], "applies to PRIM only"),
        (["train", "--config", "missing.yaml"], "config file 'missing.yaml' does not exist"),
        (["train", "--resume", "no/such/run"], "run directory 'no/such/run' does not exist"),
        (["train", "--env", "attack_defense", "--init-policies", "no/such/run"], "is not a run directory with models/"),
        (["eval", "no/such/run"], "run directory 'no/such/run' does not exist"),
        (["eval", "--env", "attack_defense", "--policy", "player_0=Q"], "unknown action for player_0 'Q'"),
        (["eval", "--env", "attack_defense", "--policy", "player_0"], "--policy expects AGENT=ACTION"),
    ],
)
def test_train_eval_bad_input(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str], message: str) -> None:
    monkeypatch.chdir(tmp_path)  # nothing may be written under the working directory
    result = runner.invoke(app, [*args, "--no-progress"] if args[0] == "train" else args)
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_eval_corrupt_run_dir(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yaml").write_text("env: attack_defense\nbogus: 1\n")
    result = runner.invoke(app, ["eval", str(run)])
    assert result.exit_code == 2 and "bogus: unknown key" in result.stderr
    (run / "config.yaml").write_text("env: attack_defense\n")
    result = runner.invoke(app, ["eval", str(run)])
    assert result.exit_code == 2 and "no saved model for player_0" in result.stderr
    (run / "models").mkdir()
    (run / "models" / "agent_player_0.zip").write_bytes(b"garbage")
    result = runner.invoke(app, ["eval", str(run)])
    assert result.exit_code == 2 and "corrupt model file" in result.stderr


def test_eval_keeps_the_games_own_stochastic_coplayers() -> None:
    """Determinising applies to policies, not to the coin game's 90%-accepters (prcli solve's model)."""
    result = runner.invoke(app, ["eval", "--env", "coin_division", "--policy", "P0=0-0-0-0-0-5", "--lambda", "0.1", "--json"])
    assert result.exit_code == 0, result.output
    ev = json.loads(result.stdout)
    sol = json.loads(runner.invoke(app, ["solve", "coin_division", "-l", "0.1", "--ego", "P0", "--json"]).stdout)
    ref = next(a for a in sol["results"][0]["actions"] if a["name"] == "0-0-0-0-0-5")
    assert ev["task_reward_per_agent"]["P0"] == pytest.approx(ref["task"])
    assert ev["power"]["P0"] == pytest.approx(ref["power"])


def _dry_train(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, args: list[str]) -> tuple[Any, Any]:
    """Run `prcli train ARGS` with training replaced by a recorder: (CLI result, (config, run dir))."""
    import prcli.train.runs as runs

    seen: list[Any] = []

    def record(cfg: Any, run_dir: Path, progress: bool = True) -> dict[str, Any]:
        seen.append((cfg, run_dir))
        return {"recorded": True}

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(runs, "start_run", record)
    result = runner.invoke(app, ["train", *args, "--no-progress"], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    return result, seen[0]


def test_train_default_job_is_the_flagship_kitchen(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The design card's `prcli train --method prim --lambda 0.25`: Close-Pot-Far-Pot with its shipped config, said first."""
    from prcli.train.config import load_config

    result, (cfg, run_dir) = _dry_train(monkeypatch, tmp_path, ["--method", "prim", "--lambda", "0.25"])
    first = result.stdout.splitlines()[0]
    assert "flagship kitchen" in first and "close_pot_far_pot prim λ=0.25" in first
    assert "configs/close_pot_far_pot.yaml" in first and "241,920 env steps per agent (18 iterations)" in first
    assert "min on one core" in first
    assert cfg == load_config(ROOT / "configs" / "close_pot_far_pot.yaml", {"method": "prim", "lambda": 0.25})
    assert run_dir == Path("results/runs/close_pot_far_pot__prim__lam0.25__seed0")


@pytest.mark.parametrize(
    ("args", "name"),
    [
        (["--env", "larger_attack_defense"], "larger_attack_defense__prim__lam0.25__seed0"),  # its shipped config
        (["--config", str(ASSETS / "tiny.yaml")], "attack_defense__prim__tiny__lam0.25__seed0"),
        (["--env", "attack_defense"], "attack_defense__prim__defaults__lam0.25__seed0"),  # no configs/attack_defense.yaml
    ],
)
def test_train_run_name_says_what_ran(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str], name: str) -> None:
    result, (_, run_dir) = _dry_train(monkeypatch, tmp_path, args)
    assert run_dir == Path("results/runs") / name
    assert ("built-in defaults" in result.stdout) == ("defaults" in name)


def test_train_says_when_steps_round_up(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    result, (cfg, _) = _dry_train(monkeypatch, tmp_path, ["--env", "close_pot_far_pot", "--steps", "30000"])
    assert "30,000 steps round up to 40,320 per agent: 3 whole iterations of 13,440" in result.stdout
    quiet, _ = _dry_train(monkeypatch, tmp_path, ["--env", "close_pot_far_pot", "--steps", "26880"])
    assert "round up" not in quiet.stdout


def test_train_help_shows_defaults() -> None:
    result = runner.invoke(app, ["train", "--help"], env={"COLUMNS": "200"})
    text = " ".join(result.stdout.split())
    for fragment in [
        "Default: the config's env",
        "close_pot_far_pot",
        "Default: the config's (0.25",
        "Default: the config's (0)",
        "rounded up to whole iterations",
    ]:
        assert fragment in text, fragment


def test_output_is_independent_of_terminal_width(tmp_path: Path) -> None:
    """At 80 columns: game names in full, JSON on one line, Markdown rows unbroken."""
    from prcli.games import list_games

    result = runner.invoke(app, ["games"], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    for name in list_games():
        assert f" {name} " in result.stdout, name
    assert "…" not in result.stdout
    result = runner.invoke(app, ["solve", "coin_division", "--ego", "P0", "-l", "0.5", "--json"], env={"COLUMNS": "80"})
    assert result.exit_code == 0 and len(result.stdout.strip().splitlines()) == 1
    json.loads(result.stdout)
    sys_path = tmp_path / "runs" / f"{'a_very_long_row_name_' * 4}__lam0.25__seed0"
    sys_path.mkdir(parents=True)
    final = {"task_reward": 1.0, "power": {"player_0": 2.0, "player_1": 2.0}, "lambda": 0.25}
    final |= {"pr_objective": {"player_0": 0.5, "player_1": 0.5}, "task_reward_per_agent": {"player_0": 1.0, "player_1": 1.0}}
    (sys_path / "eval.json").write_text(json.dumps(final))
    (sys_path / "config.yaml").write_text("env: close_pot_far_pot\n")
    result = runner.invoke(app, ["table", str(tmp_path / "runs"), "--format", "md"], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    table = (tmp_path / "runs" / "tables" / "close_pot_far_pot.md").read_text()
    assert max(len(line) for line in table.splitlines()) > 80
    assert table.strip() in result.stdout


def test_help_paragraphs_wrap_to_the_terminal_not_to_the_source() -> None:
    """Every command's description: one line per paragraph, so an 80-column --help has no ragged breaks."""
    import typer.main

    def commands(group: Any, prefix: str = "") -> list[tuple[str, Any]]:
        out = []
        for name, cmd in group.commands.items():
            out += commands(cmd, f"{prefix}{name} ") if hasattr(cmd, "commands") else [(prefix + name, cmd)]
        return out

    found = commands(typer.main.get_command(app))
    assert len(found) > 15
    for name, cmd in found:
        assert cmd.help, name
        assert all("\n" not in p for p in cmd.help.split("\n\n")), name
    result = runner.invoke(app, ["sweep", "--help"], env={"COLUMNS": "80"})
    lines = result.stdout.splitlines()
    assert max(len(line.rstrip()) for line in lines) <= 80
    # the paragraph fills its lines: no line of it stops short of the width while the next goes on
    para = lines[lines.index(next(x for x in lines if "A failing run" in x)) :][:3]
    assert all(len(x.rstrip()) > 60 for x in para[:2]), para


# ---- a new user's second hour (issue 22) ------------------------------------------------------------
def _interrupt_after(monkeypatch: pytest.MonkeyPatch, iteration: int, *, sigterm: bool = False) -> None:
    """Ctrl-C (or SIGTERM) just after ``iteration`` is checkpointed and logged."""
    import os
    import signal

    from prcli.train.trainer import AlternatingTrainer

    log = AlternatingTrainer._log_metrics

    def log_then_stop(self: AlternatingTrainer, row: dict[str, Any]) -> None:
        log(self, row)
        if row["iteration"] == iteration:
            if sigterm:
                os.kill(os.getpid(), signal.SIGTERM)
            raise KeyboardInterrupt

    monkeypatch.setattr(AlternatingTrainer, "_log_metrics", log_then_stop)


@pytest.mark.parametrize(("sigterm", "code"), [(False, 130), (True, 143)])
def test_interrupted_train_says_where_it_stopped_and_how_to_resume(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, sigterm: bool, code: int
) -> None:
    run = tmp_path / "run"
    args = ["train", "--config", str(ASSETS / "tiny.yaml"), "--steps", "1024", "--out", str(run), "--no-progress"]
    with monkeypatch.context() as m:
        _interrupt_after(m, 1, sigterm=sigterm)
        result = runner.invoke(app, args)
    assert result.exit_code == code, result.output
    expected = "interrupted in iteration 2/2 (the checkpoint after iteration 1 is kept); "
    expected += f"continue with `prcli train --resume {run}`"
    assert expected in " ".join(result.stderr.split()) and "Traceback" not in result.output
    resumed = runner.invoke(app, ["train", "--resume", str(run), "--no-progress"])
    assert resumed.exit_code == 0, resumed.output
    assert (run / "eval.json").is_file()


def test_interrupted_before_the_first_checkpoint_leaves_nothing_to_trip_over(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from prcli.train.trainer import AlternatingTrainer

    def stop(self: AlternatingTrainer) -> None:
        raise KeyboardInterrupt

    monkeypatch.chdir(tmp_path)
    args = ["train", "--config", str(ASSETS / "tiny.yaml"), "--steps", "512", "--no-progress"]
    with monkeypatch.context() as m:
        m.setattr(AlternatingTrainer, "save_checkpoint", stop)
        result = runner.invoke(app, args)
    assert result.exit_code == 130 and "before the first checkpoint: nothing was kept" in result.stderr
    assert not any((tmp_path / "results" / "runs").iterdir())  # the same command starts afresh, not "unfinished run"
    assert runner.invoke(app, args).exit_code == 0


@pytest.mark.parametrize(("sigterm", "code"), [(False, 130), (True, 143)])
def test_interrupted_sweep_names_the_command_that_continues_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, sigterm: bool, code: int
) -> None:
    import os
    import signal

    import prcli.experiments.sweep as sweep_mod

    spec = tmp_path / "grid.yaml"
    spec.write_text(f"base: {ASSETS / 'tiny.yaml'}\nlambda: 0.5\nseeds: [0]\nrows:\n  prim:\n    method: prim\n")

    def interrupted(*args: Any, **kwargs: Any) -> None:
        if sigterm:
            os.kill(os.getpid(), signal.SIGTERM)
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_mod, "run_sweep", interrupted)
    result = runner.invoke(app, ["sweep", str(spec), "--runs-dir", str(tmp_path / "runs"), "--seeds", "0"])
    assert result.exit_code == code, result.output
    text = " ".join(result.output.split())
    assert f"continue with `prcli sweep {spec} --runs-dir {tmp_path / 'runs'} --seeds 0`" in text
    assert "stopped at their last checkpoint" in text and "Traceback" not in result.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--lambda", "-0.25"], "error: --lambda: Input should be greater than or equal to 0"),
        (["--steps", "0"], "error: --steps: Input should be greater than or equal to 1"),
        (["--method", "sbpr", "--lambda", "1.5"], "error: --lambda: SBPR injects with probability p = λ, which must be <= 1"),
    ],
)
def test_a_bad_option_value_is_blamed_on_the_option_not_the_config(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str], message: str
) -> None:
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["train", *args, "--no-progress"])
    assert result.exit_code == 2 and message in " ".join(result.stderr.split())
    assert "configs/" not in result.stderr and list(tmp_path.iterdir()) == []


def test_a_bad_value_in_the_config_file_is_still_the_files(tmp_path: Path) -> None:
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("env: attack_defense\nlambda: -1\n")
    result = runner.invoke(app, ["train", "--config", str(cfg), "--steps", "0", "--no-progress"])
    assert result.exit_code == 2
    message = " ".join(result.stderr.split())
    assert f"{cfg}: lambda: Input should be greater than or equal to 0; --steps: Input should be" in message


def test_the_default_run_directory_accounts_for_steps(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A quick --steps run is another job: it neither collides with the full run nor announces before a refusal."""
    _, (_, quick) = _dry_train(monkeypatch, tmp_path, ["--method", "prim", "--steps", "20000"])
    assert quick == Path("results/runs/close_pot_far_pot__prim__lam0.25__seed0__steps26880")
    _, (_, same) = _dry_train(monkeypatch, tmp_path, ["--method", "prim", "--steps", "241000"])  # rounds up to the budget
    assert same == Path("results/runs/close_pot_far_pot__prim__lam0.25__seed0")
    (tmp_path / same).mkdir(parents=True)  # an interrupted full run of the same method and seed
    (tmp_path / same / "config.yaml").write_text("env: close_pot_far_pot\n")
    _, (_, again) = _dry_train(monkeypatch, tmp_path, ["--method", "prim", "--steps", "20000"])
    assert again == quick
    (tmp_path / quick).mkdir(parents=True)
    (tmp_path / quick / "config.yaml").write_text("env: close_pot_far_pot\n")
    refused = runner.invoke(app, ["train", "--method", "prim", "--steps", "20000", "--no-progress"])
    assert refused.exit_code == 2 and "already holds an unfinished run" in refused.stderr
    assert refused.stdout == ""  # no "training ... roughly N min" before the refusal


def test_the_design_cards_command_says_it_is_the_quick_set_up(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    result, _ = _dry_train(monkeypatch, tmp_path, ["--method", "prim", "--lambda", "0.25"])
    notes = [" ".join(line.split()) for line in result.stdout.splitlines() if "quick set-up" in line]
    assert len(notes) == 1 and notes[0].startswith("note: ") and "configs/close_pot_far_pot.yaml is the quick set-up" in notes[0]
    assert "not the procedure of Table 4" in notes[0] and "configs/table4_close_pot_far_pot.yaml reproduces Table 4" in notes[0]
    assert (ROOT / "configs" / "table4_close_pot_far_pot.yaml").is_file()
    other, _ = _dry_train(monkeypatch, tmp_path, ["--config", str(ASSETS / "tiny.yaml")])
    assert "quick set-up" not in other.stdout


def test_run_time_estimates_come_from_one_place(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The README's figures for the default job and the demo are the ones the commands say."""
    from prcli.cli.training import describe_run_time, run_time_estimate
    from prcli.experiments.demo import DEMO_DURATION
    from prcli.train.config import load_config

    cfg = load_config(ROOT / "configs" / "close_pot_far_pot.yaml", {"method": "prim"})
    said = describe_run_time(run_time_estimate(cfg))
    assert said.startswith(", roughly ") and said.endswith(" min on one core")
    result, _ = _dry_train(monkeypatch, tmp_path, ["--method", "prim"])
    assert result.stdout.splitlines()[0].endswith(said)
    readme = (ROOT / "README.md").read_text()
    assert f"(241,920 steps per chef, {said.removeprefix(', ')})" in readme
    first_screen = readme.split("\n---\n")[0]
    assert f"{DEMO_DURATION} after the install" in first_screen
    demo_help = " ".join(runner.invoke(app, ["demo", "--help"], env={"COLUMNS": "200"}).stdout.split())
    assert DEMO_DURATION in demo_help and "few minutes" not in demo_help
    train_help = " ".join(runner.invoke(app, ["train", "--help"], env={"COLUMNS": "200"}).stdout.split())
    assert "~10 min" not in train_help and "min per run" not in train_help


def test_counts_are_singular_for_one(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    result, _ = _dry_train(monkeypatch, tmp_path, ["--config", str(ASSETS / "tiny.yaml"), "--steps", "500"])
    assert "(1 iteration)" in result.stdout and "1 whole iteration of 512" in result.stdout
    assert "1 iterations" not in result.stdout


def test_no_option_help_is_cut_at_80_columns() -> None:
    import typer.main

    def commands(group: Any, prefix: str = "") -> list[list[str]]:
        out = []
        for name, cmd in group.commands.items():
            out += commands(cmd, f"{prefix}{name} ") if hasattr(cmd, "commands") else [[*prefix.split(), name]]
        return out

    for args in commands(typer.main.get_command(app)):
        result = runner.invoke(app, [*args, "--help"], env={"COLUMNS": "80"})
        assert result.exit_code == 0 and "…" not in result.stdout, (args, result.stdout)


def test_eval_says_which_agents_play_the_games_default_policy() -> None:
    result = runner.invoke(app, ["eval", "--env", "attack_defense", "--policy", "player_0=X", "--json"])
    assert result.exit_code == 0, result.output
    note = " ".join(result.stderr.split())
    assert "note: player_1 plays the game's default policy" in note and "player_0" not in note
    json.loads(result.stdout)  # stdout stays one JSON object
    both = runner.invoke(app, ["eval", "--env", "attack_defense", "--policy", "player_0=X", "--policy", "player_1=Y"])
    assert both.exit_code == 0 and "default policy" not in both.stderr


def test_eval_of_an_unfinished_run_warns_and_writes_nothing_into_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    run = tmp_path / "run"
    with monkeypatch.context() as m:
        _interrupt_after(m, 1)
        args = ["train", "--config", str(ASSETS / "tiny.yaml"), "--steps", "1024", "--out", str(run), "--no-progress"]
        assert runner.invoke(app, args).exit_code == 130
    before = sorted(p.name for p in run.iterdir())
    result = runner.invoke(app, ["eval", str(run), "--json"])
    assert result.exit_code == 0, result.output
    warning = " ".join(result.stderr.split())
    assert f"warning: {run} is unfinished (no eval.json): evaluating its last checkpoint (iteration 1/2)" in warning
    assert f"`prcli train --resume {run}`" in warning and "nothing is written" in warning
    assert sorted(p.name for p in run.iterdir()) == before  # no eval_deterministic.json left to go stale
    assert json.loads(result.stdout)["task_reward"] is not None


def test_table_without_a_directory_says_what_is_under_results_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    run = Path("results/runs/close_pot_far_pot__prim__lam0.25__seed0")
    run.mkdir(parents=True)
    (run / "config.yaml").write_text("env: close_pot_far_pot\n")
    result = runner.invoke(app, ["table"])
    assert result.exit_code == 2
    message = " ".join(result.stderr.split())
    assert "no finished runs (eval.json) under results/runs/: 1 unfinished run there" in message
    assert f"`prcli train --resume {run}`" in message and "`prcli table DIR`" in message
