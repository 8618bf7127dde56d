"""``prcli validate``: train PRIM and SBPR on the small games and check them against ``prcli solve``.

Each run is an ordinary run directory (so an interrupted validation resumes and finished runs are
reused); the report is a markdown table plus the same rows as JSON.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from prcli.config_files import format_validation_error
from prcli.errors import PrcliError
from prcli.evaluate.evaluation import evaluate
from prcli.exact.solve import TOL, solve
from prcli.games import load_game
from prcli.io import atomic_write_json, atomic_write_text, read_yaml_mapping
from prcli.train.config import load_config
from prcli.train.methods import METHODS, MethodName
from prcli.train.run_actors import load_run_actors
from prcli.train.rundir import run_name
from prcli.train.runs import run_or_reuse


class GameSpec(BaseModel):
    """One game of the validation grid."""

    model_config = ConfigDict(extra="forbid")
    config: Path = Field(description="Training config (YAML) of the game.")
    lambdas: list[float] = Field(min_length=1, description="λ values to validate.")
    criterion: Literal["action", "objective"] = Field(
        "action", description="action: greedy action == solve's best; objective: optimal objective (ties count)."
    )


class ValidationSpec(BaseModel):
    """The grid: methods × games × λ × seeds."""

    model_config = ConfigDict(extra="forbid")
    methods: list[MethodName] = Field(default_factory=lambda: ["prim", "sbpr"])
    seeds: list[int] = Field(default_factory=lambda: [0, 1, 2], min_length=1)
    games: list[GameSpec] = Field(min_length=1)


def load_spec(path: Path) -> ValidationSpec:
    """Load and validate a validation spec, reporting every bad key at once."""
    try:
        return ValidationSpec.model_validate(read_yaml_mapping(path, "validation spec"))
    except ValidationError as e:
        raise PrcliError(f"{path}: {format_validation_error(e)}") from None


def _run(cfg_path: Path, method: str, lam: float, seed: int, runs_dir: Path) -> tuple[dict[str, Any], float, Path]:
    cfg = load_config(cfg_path, {"method": method, "lambda": lam, "seed": seed})
    run_dir = runs_dir / run_name(cfg)
    timing = run_dir / "timing.json"
    t0 = time.perf_counter()
    final, how = run_or_reuse(cfg, run_dir)
    if how != "reused" or not timing.exists():
        atomic_write_json(timing, {"wall_s": time.perf_counter() - t0})
    # re-evaluate the saved policies with the current evaluator, so a report never mixes versions
    _, game, actors = load_run_actors(run_dir)
    final = evaluate(game, actors, cfg.lam, aggregate=cfg.aggregate).to_json()
    return final, json.loads(timing.read_text())["wall_s"], run_dir


def validate(spec: ValidationSpec, runs_dir: Path, *, log: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Train every run of the grid (reusing finished ones) and compare it with the exact solution."""
    rows = []
    for game_spec in spec.games:
        base = load_config(game_spec.config)
        game = load_game(base.env)
        learners = range(game.num_agents) if base.learners is None else [game.agent_index(n) for n in base.learners]
        for lam in game_spec.lambdas:
            sols = {i: solve(game, [lam], ego=i) for i in learners}
            for method in spec.methods:
                for seed in spec.seeds:
                    final, wall, run_dir = _run(game_spec.config, method, lam, seed, runs_dir)
                    row = _compare(game, sols, final, lam, game_spec.criterion)
                    row |= {
                        "game": game.name,
                        "method": method,
                        "lambda": lam,
                        "seed": seed,
                        "wall_s": round(wall, 1),
                        "run_dir": str(run_dir),
                    }
                    rows.append(row)
                    log(
                        f"{game.name} {method} λ={lam:g} seed={seed}: {'ok' if row['match'] else 'MISMATCH'} "
                        f"({row['learned']} vs {row['best']}, {wall:.0f}s)"
                    )
    return rows


def _compare(game: Any, sols: dict[int, Any], final: dict[str, Any], lam: float, criterion: str) -> dict[str, Any]:
    learned, best, match, eval_ok = [], [], True, True
    for i, sol in sols.items():
        agent = game.agents[i]
        name = final["greedy_actions"][agent]
        ref = {a.name: a for a in sol.actions}[name]
        opt = sol.best(lam)
        ok = name == opt.name if criterion == "action" else ref.objective(lam) >= opt.objective(lam) - 1e-6
        match &= ok
        # prcli eval's ground truth for the learned action must equal solve's exact values
        eval_ok &= abs(final["power"][agent] - ref.power) < 1e-6 + TOL
        eval_ok &= abs(final["task_reward_per_agent"][agent] - ref.task) < 1e-6 + TOL
        learned.append(f"{agent}:{name}")
        best.append(f"{agent}:{opt.name}")
    first = next(iter(sols))
    return {
        "learned": " ".join(learned),
        "best": " ".join(best),
        "objective_learned": round(final["pr_objective"][game.agents[first]], 4),
        "objective_best": round(sols[first].best(lam).objective(lam), 4),
        "match": bool(match),
        "eval_equals_solve": bool(eval_ok),
    }


def to_markdown(rows: list[dict[str, Any]], command: str) -> str:
    """The committed report: a summary per game × method, then every run."""
    lines = [
        "# Small-game validation: learned greedy actions vs `prcli solve`",
        "",
        f"Regenerate with `{command}` (runs land in `results/runs/small_games/`; finished runs are reused).",
        "",
        "Criterion: *action* — every learner's greedy action is `prcli solve`'s best action; *objective* — the",
        "learned action reaches the optimal regularised objective (ties count as equal). `eval = solve`: the",
        "ground-truth `prcli eval` of the trained policies equals `prcli solve`'s task value and power for the",
        "learned actions. Wall times are on the 2-core development machine, one run at a time.",
        "",
        "| game | method | runs | matched | eval = solve | median wall s |",
        "|---|---|---|---|---|---|",
    ]
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["game"], r["method"]), []).append(r)
    for (game, method), rs in groups.items():
        walls = sorted(r["wall_s"] for r in rs)
        lines.append(
            f"| {game} | {method} | {len(rs)} | {sum(r['match'] for r in rs)}/{len(rs)} | "
            f"{sum(r['eval_equals_solve'] for r in rs)}/{len(rs)} | {walls[len(walls) // 2]:.1f} |"
        )
    lines += [
        "",
        "| game | method | λ | seed | learned | solve's best | objective (learned / best) | match | wall s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['game']} | {r['method']} | {r['lambda']:g} | {r['seed']} | {r['learned']} | {r['best']} | "
            f"{r['objective_learned']:g} / {r['objective_best']:g} | {'✓' if r['match'] else '✗'} | {r['wall_s']:.1f} |"
        )
    return "\n".join(lines) + "\n"


def write_report(rows: list[dict[str, Any]], out: Path, command: str) -> list[Path]:
    """Write ``out`` (markdown) and its ``.json`` twin atomically."""
    return [atomic_write_text(out, to_markdown(rows, command)), atomic_write_json(out.with_suffix(".json"), rows)]


__all__ = ["METHODS", "GameSpec", "ValidationSpec", "load_spec", "to_markdown", "validate", "write_report"]
