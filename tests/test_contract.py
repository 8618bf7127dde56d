"""The command × game-kind contract (issue 37, ``docs/cli.md``): every cell works, or refuses in one line, exit 2.

Each kind of game has a small instance here, and one tiny training run (module-scoped) for the commands that
read a run directory. A refusal must be one ``error:`` line on stderr, exit code 2, within seconds, with
nothing written; it names what the game lacks and the command that fits instead. ``docs/cli.md``'s table
says the same as :data:`CONTRACT` (checked below), so the docs cannot drift from what the commands do.
"""

from __future__ import annotations

import json
import re
import shutil
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from prcli.cli import app

ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "tests" / "assets"
runner = CliRunner()

#: each kind of game, as docs/cli.md names it, and its small instance
KINDS = {
    "matrix": "attack_defense",
    "coin division": "coin_division",
    "Markov": "two_step_trust",
    "prcli kitchen": str(ASSETS / "tiny_kitchen.layout"),  # close_pot_far_pot's kitchen, 12 steps
    "package layout": "overcooked:cramped_room",  # the package's file, its horizon cut to 12 here (see layouts)
    "PettingZoo env": "byo_envs:two_step",  # no horizon attribute: it ends by its terminations
}
COMMANDS = ["check", "solve", "equilibrium", "eval", "eval --stochastic", "train", "stress", "render", "diagnose", "strategy"]
NOT_KITCHEN = "is not an Overcooked kitchen"
TOO_MANY = r"has more than 10,000 reachable states .* \(--max-states\); .*`prcli eval --env"
#: (command, kind) -> None where the command works, else a pattern of its one-line refusal
CONTRACT: dict[tuple[str, str], str | None] = {(c, k): None for c in COMMANDS for k in KINDS}
CONTRACT.update({("solve", k): TOO_MANY for k in ("prcli kitchen", "package layout")})
CONTRACT.update({("equilibrium", k): TOO_MANY for k in ("prcli kitchen", "package layout")})
CONTRACT[("equilibrium", "coin division")] = r"32,256 joint actions .* \(--max-pairs\); .*`prcli solve coin_division`"
CONTRACT.update({("render", k): NOT_KITCHEN + r".*`prcli eval`" for k in ("matrix", "coin division", "Markov", "PettingZoo env")})
CONTRACT.update(
    {("strategy", k): NOT_KITCHEN + r".*`prcli eval " for k in ("matrix", "coin division", "Markov", "PettingZoo env")}
)
#: the longest a refusal may take (seconds, in-process: imports are already done)
REFUSAL_SECONDS = 15


@pytest.fixture(scope="module")
def setting(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """The test games importable and findable, the package layout 12 steps long; yields a scratch directory."""
    tmp = tmp_path_factory.mktemp("contract")
    layouts = tmp / "layouts"
    layouts.mkdir()
    import prcli.games.refs as refs

    source = refs.overcooked_layouts()["cramped_room"].read_text()
    (layouts / "cramped_room.layout").write_text(source.replace("{", '{\n    "horizon": 12,', 1))
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(ASSETS))
        mp.setenv("PRCLI_ENVS", str(ROOT / "envs"))
        mp.setattr(refs, "overcooked_layouts_dir", lambda: layouts)
        yield tmp


@pytest.fixture(scope="module")
def runs(setting: Path) -> dict[str, Path]:
    """One tiny PRIM run per kind of game (512 steps)."""
    out = {}
    for kind, game in KINDS.items():
        run = setting / "runs" / re.sub(r"\W", "_", kind)
        args = ["train", "--env", game, "--method", "prim", "--lambda", "0.1", "--steps", "512", "--no-progress"]
        result = runner.invoke(app, [*args, "--config", str(ASSETS / "tiny.yaml"), "--out", str(run)])
        assert result.exit_code == 0, (kind, result.output)
        out[kind] = run
    return out


def _args(command: str, kind: str, runs: dict[str, Path], scratch: Path) -> list[str]:
    game, run = KINDS[kind], str(runs[kind])
    return {
        "check": ["check", game],
        "solve": ["solve", game, "--lambda", "0.2", "--json"],
        "equilibrium": ["equilibrium", game, "--lambda", "0.2", "--json"],
        "eval": ["eval", run, "--json"],
        "eval --stochastic": ["eval", run, "--stochastic", "--json"],
        "train": [
            "train",
            "--env",
            game,
            "--method",
            "sbpr",
            "--lambda",
            "0.1",
            "--steps",
            "512",
            "--no-progress",
            "--config",
            str(ASSETS / "tiny.yaml"),
            "--out",
            str(scratch / "train"),
        ],  # fmt: skip
        "stress": ["stress", run, "--fault", "random", "--episodes", "2", "--drawn-time-only", "--json"],
        "render": ["render", run, "--out", str(scratch / "render")],
        "diagnose": ["diagnose", run, "--samples", "2", "--json"],
        "strategy": ["strategy", run, "--json"],
    }[command]


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_on_every_kind_of_game_works_or_refuses_in_one_line(
    command: str, kind: str, runs: dict[str, Path], setting: Path
) -> None:
    scratch = setting / "cells" / re.sub(r"\W", "_", f"{command}_{kind}")
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    before = {p: p.stat().st_mtime_ns for p in runs[kind].rglob("*") if p.is_file()}
    start = time.perf_counter()
    result = runner.invoke(app, _args(command, kind, runs, scratch))
    took = time.perf_counter() - start
    refusal = CONTRACT[(command, kind)]
    if refusal is None:
        assert result.exit_code == 0, (command, kind, result.output)
        if "--json" in _args(command, kind, runs, scratch):
            for line in result.stdout.strip().splitlines()[-1:]:
                json.loads(line, parse_constant=lambda c: pytest.fail(f"{command} on {kind}: {c} is not JSON"))
        return
    assert result.exit_code == 2, (command, kind, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "Traceback" not in result.output, result.output
    assert re.search(refusal, lines[0]), lines[0]
    assert took < REFUSAL_SECONDS, f"{command} on {kind} took {took:.1f} s to refuse"
    assert list(scratch.iterdir()) == []  # nothing written
    assert {p: p.stat().st_mtime_ns for p in runs[kind].rglob("*") if p.is_file()} == before


def test_the_docs_table_is_the_contract() -> None:
    text = (ROOT / "docs" / "cli.md").read_text()
    table = text[text.index("| command |") :].split("\n\n")[0].splitlines()
    header = [c.strip() for c in table[0].strip("|").split("|")]
    assert header == ["command", *KINDS]
    documented = {}
    for row in table[2:]:
        cells = [c.strip() for c in row.strip("|").split("|")]
        command = cells[0].strip("`").removeprefix("prcli ")
        for kind, cell in zip(KINDS, cells[1:], strict=True):
            documented[(command, kind)] = cell == "works"
    assert documented == {cell: refusal is None for cell, refusal in CONTRACT.items()}


@pytest.mark.parametrize("command", ["solve", "equilibrium"])
def test_solvers_refuse_a_pettingzoo_env_past_the_limit_without_stepping_it_through(command: str, setting: Path) -> None:
    start = time.perf_counter()
    result = runner.invoke(app, [command, "byo_envs:corridor", "--lambda", "0.2"])  # 9 joint actions, 6 steps
    assert result.exit_code == 2 and result.stderr.count("\n") == 1
    assert re.search(r"has at least [\d,]+ reachable states", result.stderr) and time.perf_counter() - start < 5
    result = runner.invoke(app, [command, "byo_envs:corridor(horizon=2)", "--lambda", "0.2", "--json"])
    assert result.exit_code == 0, result.output  # 1 + 9 + 81 states


def test_the_limits_are_options(setting: Path) -> None:
    result = runner.invoke(app, ["solve", "two_step_trust", "--lambda", "0.2", "--max-states", "3"])
    assert result.exit_code == 2 and "more than 3 reachable states" in result.stderr
    result = runner.invoke(app, ["equilibrium", "two_step_trust", "--lambda", "0.2", "--max-pairs", "5"])
    assert result.exit_code == 2 and "(state, joint action) pairs" in result.stderr and "--max-pairs" in result.stderr
    result = runner.invoke(app, ["solve", "two_step_trust", "--lambda", "0.2", "--max-states", "0"])
    assert result.exit_code == 2 and "--max-states must be >= 1" in result.stderr


def test_a_deep_game_is_solved_without_recursion(setting: Path) -> None:
    """A chain 3,000 steps long: the old recursive evaluator hit Python's recursion limit."""
    from prcli.exact.solve import solve
    from prcli.games.markov import MarkovGame

    horizon = 3_000
    spec = {
        "type": "markov",
        "players": ["p", "q"],
        "states": ["s"],
        "horizon": horizon,
        "initial": {"s": 1.0},
        "actions": {"p": ["a", "b"], "q": ["c"]},
        "transition": [{"state": "s", "actions": [a, "c"], "next": {"s": 1.0}, "rewards": [1.0, 1.0]} for a in ("a", "b")],
    }
    game = MarkovGame.from_spec("chain", spec)
    sol = solve(game, [0.0])
    assert {a.name: a.task for a in sol.actions} == {"a": float(horizon), "b": float(horizon)}
