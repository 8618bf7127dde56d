"""What the commands, the docs and the API say (issue 37, items 4-9): one story, one line per problem, standard JSON."""

from __future__ import annotations

import inspect
import json
import math
import re
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.errors import PrcliError

ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "tests" / "assets"
runner = CliRunner()


@pytest.fixture(autouse=True)
def _assets_importable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ASSETS))


def _one_line_error(result: Any, *needles: str) -> str:
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "Traceback" not in result.output, result.output
    for needle in needles:
        assert needle in lines[0], lines[0]
    return str(lines[0])


def _dry_train(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, args: list[str]) -> Any:
    """`prcli train ARGS` with training replaced by a recorder: the CLI result."""
    import prcli.train.runs as runs

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(runs, "start_run", lambda cfg, run_dir, progress=True: {"recorded": True})
    result = runner.invoke(app, ["train", *args, "--no-progress"], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    return result


# ---- item 4: the README, --help and the demo say what the REPORT says ---------------------------------


def test_the_readme_status_says_what_the_report_measured() -> None:
    readme = (ROOT / "README.md").read_text()
    status = readme[readme.index("## Status") :]
    status = status[: status.find("\n## ", 5)] if "\n## " in status[5:] else status
    assert "Not yet done" not in status and "3–23%" not in status
    report = (ROOT / "results" / "REPORT.md").read_text()
    for numbers in re.findall(r"\d+\.\d+–\d+\.\d+", status):
        assert numbers in report, numbers  # every figure the Status gives is one the REPORT gives
    assert "SBPR gained" in status and "did not lower power" in status


def test_the_demo_concludes_as_the_report_does() -> None:
    from prcli.experiments import demo

    source = inspect.getsource(demo.run_demo)
    assert "trade task reward for less of it" not in source
    assert "SBPR " in source and "gained task reward" in source and "did not lower power" in source


@pytest.mark.parametrize("command", ["check", "solve", "equilibrium", "train"])
def test_help_names_every_spelling_of_a_game(command: str) -> None:
    result = runner.invoke(app, [command, "--help"], env={"COLUMNS": "300"})
    text = " ".join(result.stdout.split())
    for spelling in ("envs/", "overcooked:LAYOUT", "module:factory", "PettingZoo"):
        assert spelling in text, (command, spelling)


# ---- item 5: the CLI takes the policies the API takes ---------------------------------------------------


def test_policy_random_and_default_on_the_command_line_match_the_api() -> None:
    import prcli.api as pr

    result = runner.invoke(app, ["eval", "--env", "byo_envs:two_step", "--policy", "a=random", "--policy", "b=1", "--json"])
    assert result.exit_code == 0, result.output
    cli = json.loads(result.stdout)
    api = pr.evaluate("byo_envs:two_step", {"a": "random", "b": "1"})
    assert cli["power"] == api.power and cli["task_reward_per_agent"] == api.task_reward_per_agent
    result = runner.invoke(app, ["eval", "--env", "attack_defense", "--policy", "player_0=default", "--json"])
    assert result.exit_code == 0, result.output
    bad = runner.invoke(app, ["eval", "--env", "attack_defense", "--policy", "player_0=Q"])
    _one_line_error(bad, "unknown action for player_0 'Q'", "'random' (uniform)")


def test_a_repeated_policy_for_one_agent_is_refused() -> None:
    args = ["eval", "--env", "attack_defense", "--policy", "player_0=X", "--policy", "0=Y"]
    _one_line_error(runner.invoke(app, args), "--policy gives player_0 twice", "'player_0=X'", "'0=Y'")


# ---- item 6: scripted strategies only where they can play -------------------------------------------------


def test_scripted_strategies_refuse_a_kitchen_where_the_chefs_meet(tmp_path: Path) -> None:
    out = tmp_path / "render"
    result = runner.invoke(app, ["render", "--env", "overcooked:cramped_room", "--scripted", "assembly_line", "--out", str(out)])
    _one_line_error(result, "never share a cell", "'overcooked:cramped_room'")
    assert not out.exists()
    ok = runner.invoke(app, ["eval", "--env", "close_pot_far_pot", "--scripted", "both_private", "--json"])
    assert ok.exit_code == 0 and json.loads(ok.stdout)["task_reward"] == 160.0


# ---- item 7: JSON as the standard has it ------------------------------------------------------------------


def test_json_output_has_null_where_python_would_write_nan(monkeypatch: pytest.MonkeyPatch) -> None:
    from prcli.cli.common import dumps_json

    assert dumps_json({"x": math.nan, "y": [math.inf, 1.5], "z": (-math.inf,)}) == '{"x": null, "y": [null, 1.5], "z": [null]}'
    import prcli.evaluate.stochastic as stochastic

    real = stochastic.ground_truth

    def with_nan(*args: Any, **kwargs: Any) -> dict[str, Any]:
        res = real(*args, **kwargs)
        res["power"] = {a: math.nan for a in res["power"]}  # e.g. a mean over no samples
        return res

    monkeypatch.setattr(stochastic, "ground_truth", with_nan)
    result = runner.invoke(app, ["eval", "--env", "attack_defense", "--json"])
    assert result.exit_code == 0, result.output
    parsed = json.loads(result.stdout, parse_constant=lambda c: pytest.fail(f"{c} is not JSON"))
    assert parsed["power"] == {"player_0": None, "player_1": None}


# ---- item 8: the API's type errors are prcli's errors -------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda pr, g: pr.load(42), "env must be a game name"),
        (lambda pr, g: pr.evaluate(g, ["X", "X"]), "policies must be a mapping from agent"),
        (lambda pr, g: pr.evaluate(g, lam="0.5"), "lam must be a number, got str '0.5'"),
        (lambda pr, g: pr.train("attack_defense", lam="0.5"), "lam must be a number, got str '0.5'"),
        (lambda pr, g: pr.train("attack_defense", steps="4000"), "steps must be an int, got str '4000'"),
        (lambda pr, g: pr.evaluate(g, episodes=1.5), "episodes must be an int"),
        (lambda pr, g: pr.load_run(3), "run_dir must be a run directory's path"),
    ],
)
def test_the_apis_type_errors_are_one_clear_prcli_error(call: Any, message: str, tmp_path: Path) -> None:
    import prcli.api as pr

    with pytest.raises(PrcliError, match=re.escape(message)):
        call(pr, pr.load("attack_defense"))
    assert list(tmp_path.iterdir()) == []


# ---- item 9: the smaller ones -------------------------------------------------------------------------------


def test_a_dotted_name_without_its_factory_is_told_about_module_factory() -> None:
    line = _one_line_error(runner.invoke(app, ["check", "mpe2.simple_spread_v3"]), "module:factory")
    assert "mpe2.simple_spread_v3:parallel_env" in line
    line = _one_line_error(runner.invoke(app, ["check", "attack_defence"]), "did you mean 'attack_defense'")


def test_a_misspelled_layout_gets_a_did_you_mean_and_only_the_layouts_that_load() -> None:
    line = _one_line_error(runner.invoke(app, ["check", "overcooked:cramped_rom"]), "did you mean 'overcooked:cramped_room'")
    assert "44 of the package's 49 layouts" in line


def test_the_continuous_action_refusal_explains_once() -> None:
    line = _one_line_error(runner.invoke(app, ["check", "byo_envs:continuous_env"]), "a, b have continuous actions")
    assert line.count("power is a minimum") == 1 and len(line) < 300


def test_the_rounding_note_does_not_contradict_itself(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    result = _dry_train(monkeypatch, tmp_path, ["--env", "overcooked:cramped_room", "--steps", "20000"])
    text = " ".join(result.stdout.split())
    note = text[text.index("note: 20,000 steps") :]
    assert "1 whole iteration of 25,600 (the budget, as it is below agent_phase_steps 51,200" in note
    assert "400 × 16 envs = 6,400 steps" in note
    first = result.stdout.splitlines()[0]
    assert "roughly" in first or "under a minute" in first  # a layout is timed at close_pot_far_pot's rate


def test_a_pettingzoo_env_says_why_it_has_no_time_estimate(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(ASSETS))
    result = _dry_train(monkeypatch, tmp_path, ["--env", "byo_envs:two_step", "--steps", "512"])
    assert "no time estimate (a PettingZoo env's steps" in " ".join(result.stdout.split())


def test_eval_stochastic_has_its_own_table(tmp_path: Path) -> None:
    args = ["eval", "--env", "attack_defense", "--policy", "player_0=X"]
    det = runner.invoke(app, args, env={"COLUMNS": "200"})
    sto = runner.invoke(app, [*args, "--stochastic"], env={"COLUMNS": "200"})
    assert det.exit_code == 0 and sto.exit_code == 0, sto.output
    assert "greedy first action" in det.stdout and "determinised policies" in det.stdout
    assert "greedy first action" not in sto.stdout and "stochastic (sampled) policies" in sto.stdout


def test_the_default_policy_note_fits_the_game() -> None:
    pz = runner.invoke(app, ["eval", "--env", "byo_envs:two_step", "--policy", "a=1"])
    assert pz.exit_code == 0 and "uniform random" in pz.stderr and "game file" not in pz.stderr
    small = runner.invoke(app, ["eval", "--env", "attack_defense", "--policy", "player_0=X"])
    assert small.exit_code == 0 and "its on_policy in the game file" in small.stderr


def test_the_api_example_writes_only_where_git_ignores() -> None:
    readme = (ROOT / "README.md").read_text()
    import prcli.api

    for text in (readme, prcli.api.__doc__ or ""):
        outs = re.findall(r'out="([^"]+)"', text)
        assert outs and all(o.startswith("results/runs/") for o in outs), outs
    assert "results/runs/" in (ROOT / ".gitignore").read_text().splitlines()


def test_a_usage_error_is_one_line_exit_2() -> None:
    _one_line_error(runner.invoke(app, ["train", "--no-such-option"]), "No such option: --no-such-option", "--help")
    _one_line_error(runner.invoke(app, ["solve", "attack_defense", "--lambda", "x"]), "Invalid value for '--lambda'")
    _one_line_error(runner.invoke(app, ["solve"]), "Missing argument")
