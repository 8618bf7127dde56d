"""One resolution of a run's config (issue 36 item 4): ``prcli train`` and ``prcli.api.train`` write the same config.yaml.

Both call :func:`prcli.train.resolve.resolve_run_config`; here training is replaced by what ``start_run`` writes
first (``config.yaml``, the resolved config), so every shipped config is checked in seconds, and one tiny run
really trains through both.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import prcli.api as pr
from prcli.cli import app
from prcli.errors import PrcliError
from prcli.games import load_game
from prcli.io import REPO_ROOT
from prcli.train.rundir import RunDir

ASSETS = Path(__file__).parent / "assets"
runner = CliRunner()


def _training_configs() -> list[Path]:
    """Every config in configs/ that is a training config (not a sweep, grid or fault list), and the tests' tiny ones."""
    from prcli.train.config import load_config

    shipped = []
    for path in sorted((REPO_ROOT / "configs").glob("*.yaml")):
        try:
            load_config(path)
        except PrcliError:
            continue  # a sweep, the validation grid or the fault list
        shipped.append(path)
    return [*shipped, ASSETS / "tiny.yaml", ASSETS / "kitchen_2it.yaml"]


CONFIGS = _training_configs()


def test_the_shipped_configs_are_all_here() -> None:
    base = {"close_pot_far_pot", "explosion", "coin_division", "larger_attack_defense", "simple_spread_short"}
    assert base <= {p.stem for p in CONFIGS}


def _needs_game(config: Path) -> None:
    """Skip a config whose game needs an optional package that is not installed (simple_spread_short: mpe2)."""
    from prcli.train.config import load_config

    try:
        load_game(load_config(config).env)
    except PrcliError as e:
        pytest.skip(f"{config.name}: {e}")


def _record(monkeypatch: pytest.MonkeyPatch) -> list[Path]:
    """Replace training by what ``start_run`` writes before it trains (``config.yaml``); the run directories seen."""
    import prcli.train.runs as runs

    seen: list[Path] = []

    def start_run(cfg: Any, run_dir: Path, progress: bool = True) -> dict[str, Any]:
        runs.refuse_existing_run(run_dir)
        run_dir.mkdir(parents=True)
        RunDir(run_dir).config.write_text(cfg.to_yaml())
        seen.append(run_dir)
        return {}

    monkeypatch.setattr(runs, "start_run", start_run)
    monkeypatch.setattr(pr, "load_run", lambda run_dir: None)
    return seen


def _both(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str], kwargs: dict[str, Any]) -> tuple[Path, Path]:
    """``prcli train ARGS`` and ``pr.train(**KWARGS)``, each in its own working directory: their run directories."""
    seen = _record(monkeypatch)
    for where in ("cli", "api"):
        (tmp_path / where).mkdir()
    monkeypatch.chdir(tmp_path / "cli")
    result = runner.invoke(app, ["train", *args, "--no-progress"])
    assert result.exit_code == 0, result.output
    monkeypatch.chdir(tmp_path / "api")
    pr.train(**kwargs)
    cli, api = seen
    return cli, api


def _same_config(cli: Path, api: Path) -> None:
    assert cli.name == api.name  # the same run directory name, under results/runs/
    assert RunDir(cli).config.read_text() == RunDir(api).config.read_text()


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_cli_and_api_write_the_same_config_for_every_shipped_config(
    config: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _needs_game(config)
    _same_config(*_both(tmp_path, monkeypatch, ["--config", str(config)], {"config": config}))


@pytest.mark.parametrize("config", CONFIGS, ids=lambda p: p.stem)
def test_cli_and_api_agree_on_the_options_over_every_shipped_config(
    config: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _needs_game(config)
    args = ["--config", str(config), "--method", "sbpr", "--lambda", "0.5", "--seed", "3", "--steps", "999"]
    kwargs = {"config": config, "method": "sbpr", "lam": 0.5, "seed": 3, "steps": 999}
    cli, api = _both(tmp_path, monkeypatch, args, kwargs)
    _same_config(cli, api)
    assert "method: sbpr" in RunDir(cli).config.read_text() and "__lam0.5__seed3__steps" in cli.name


@pytest.mark.parametrize(
    ("args", "kwargs"),
    [
        pytest.param([], {}, id="flagship"),  # neither a game nor a config: close_pot_far_pot, its shipped config
        pytest.param(["--env", "explosion"], {"env": "explosion"}, id="explosion"),  # its config's λ, not 0.25
        pytest.param(["--env", "coin_division", "--seed", "2"], {"env": "coin_division", "seed": 2}, id="coin_division"),
        pytest.param(
            ["--env", "larger_attack_defense", "--steps", "20000"],
            {"env": "larger_attack_defense", "steps": 20_000},
            id="the-configs-own-budget",
        ),
        pytest.param(
            ["--env", str(ASSETS / "tiny_kitchen.layout")], {"env": str(ASSETS / "tiny_kitchen.layout")}, id="kitchen-set-up"
        ),
        pytest.param(["--env", "attack_defense"], {"env": "attack_defense"}, id="built-in-defaults"),
        pytest.param(
            [
                "--config",
                str(ASSETS / "tiny.yaml"),
                "--no-adversary-norm",
                "--no-value-function",
                "--power-estimator",
                "counterfactual",
            ],
            {
                "config": ASSETS / "tiny.yaml",
                "ablation": {"no_adversary_norm": True, "no_value_function": True},
                "power_estimator": "counterfactual",
            },
            id="ablations",
        ),
        pytest.param(
            ["--config", str(ASSETS / "tiny.yaml"), "--method", "sbpr", "--no-adversary"],
            {"config": ASSETS / "tiny.yaml", "method": "sbpr", "ablation": {"no_adversary": True}},
            id="no-adversary",
        ),
        pytest.param(
            [
                "--config",
                str(REPO_ROOT / "configs" / "larger_attack_defense.yaml"),
                "--task-floor",
                "0.9",
                "--task-reference",
                "2.5",
            ],
            {"config": REPO_ROOT / "configs" / "larger_attack_defense.yaml", "task_floor": 0.9, "task_reference": "2.5"},
            id="task-floor",
        ),
    ],
)
def test_cli_and_api_agree_on_each_way_of_giving_the_game_and_options(
    args: list[str], kwargs: dict[str, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _same_config(*_both(tmp_path, monkeypatch, args, kwargs))


def test_the_api_takes_the_configs_lambda_method_and_seed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from prcli.train.config import find_config, load_config

    cli, api = _both(tmp_path, monkeypatch, ["--env", "explosion"], {"env": "explosion"})
    shipped = load_config(find_config("explosion"))
    saved = load_config(RunDir(api).config)
    assert (saved.lam, saved.method, saved.seed) == (shipped.lam, shipped.method, shipped.seed) and saved.lam != 0.25


def test_the_api_refuses_lambda_with_a_task_floor_as_the_cli_does(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _record(monkeypatch)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(PrcliError, match=r"^lam with a task floor: the floor sets λ during training; drop lam"):
        pr.train("larger_attack_defense", lam=0.1, task_floor=0.9)
    with pytest.raises(PrcliError, match=r"unknown method 'sprb'"):
        pr.train("larger_attack_defense", method="sprb")
    assert list(tmp_path.iterdir()) == []


def test_a_real_tiny_run_writes_the_same_config_through_both(tmp_path: Path) -> None:
    """No recorder: one iteration of the tiny config trained by ``prcli train`` and by ``pr.train``."""
    config = ASSETS / "tiny.yaml"
    cli, api = tmp_path / "cli", tmp_path / "api"
    args = ["train", "--config", str(config), "--method", "prim", "--lambda", "0.5", "--seed", "1", "--steps", "512"]
    result = runner.invoke(app, [*args, "--out", str(cli), "--no-progress"])
    assert result.exit_code == 0, result.output
    run = pr.train(config=config, method="prim", lam=0.5, seed=1, steps=512, out=api)
    assert run.config.lam == 0.5 and (api / "models").is_dir()
    assert RunDir(cli).config.read_text() == RunDir(api).config.read_text()
