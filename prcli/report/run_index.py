"""Run directories under a results directory, grouped by game into table rows (for tables and curves).

A run's row, display name and game come from the ``sweep_row.json`` that ``prcli sweep`` writes;
without one, from the directory name ``<row>__lam<λ>__seed<s>`` and ``config.yaml``. The rows' order
is the sweep's (``sweep.json`` beside the run directories), else alphabetical.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from prcli.errors import PrcliError
from prcli.games.refs import env_slug
from prcli.io import atomic_write
from prcli.train.model_files import slim_zip_bytes
from prcli.train.rundir import RunDir

RUN_DIR = re.compile(r"^(?P<row>.+)__lam(?P<lam>[^_]+)__seed(?P<seed>-?\d+)$")


@dataclass(frozen=True)
class RunRecord:
    """One run directory; ``final`` is its ``eval.json`` (None while unfinished)."""

    run_dir: Path
    game: str
    row: str
    display: str
    lam: float | None
    seed: int | None
    final: dict[str, Any] | None
    budget: dict[str, Any] | None = None
    stochastic: dict[str, Any] | None = None  # eval_stochastic.json's bracketing estimate (prcli eval --stochastic --samples M)
    provenance: dict[str, Any] | None = None  # provenance.json: commit, host and times (a sweep's exported run)
    method: str | None = None  # sweep_row.json's method, else config.yaml's (None: neither says)


@dataclass(frozen=True)
class RowRuns:
    """The runs (seeds) of one table row."""

    game: str
    row: str
    display: str
    lam: float | None
    runs: tuple[RunRecord, ...]


def _read_json(path: Path) -> dict[str, Any] | None:
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise PrcliError(f"{path}: corrupt JSON ({e}); move the run away or rerun it") from None
    if not isinstance(data, dict):
        raise PrcliError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


#: config keys that set how much a run trains: a table row never mixes runs that differ in one
BUDGET_KEYS = ("total_steps", "agent_phase_steps", "adversary_phase_steps", "n_envs", "time_budget_s")


def saved_config(run_dir: Path) -> dict[str, Any] | None:
    """The run's ``config.yaml`` as a mapping (None where it is missing or unreadable)."""
    try:
        data = yaml.safe_load(RunDir(run_dir).config.read_text())
    except (OSError, yaml.YAMLError):
        return None
    return data if isinstance(data, dict) else None


def _number(x: Any) -> float | None:
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def _record(run_dir: Path) -> RunRecord:
    final = _read_json(RunDir(run_dir).eval)
    meta = _read_json(RunDir(run_dir).sweep_row) or {}
    m = RUN_DIR.match(run_dir.name)
    row = str(meta.get("row") or (m["row"] if m else run_dir.name))
    config = saved_config(run_dir)
    env = (config or {}).get("env")
    lam = _number(final.get("lambda")) if final else None
    lam = lam if lam is not None else _number(meta.get("lambda", m["lam"] if m else None))
    seed = meta.get("seed", int(m["seed"]) if m else None)
    # sweep_row.json's game is already the env's slug (a dotted one, mpe2.simple_spread_v3-parallel_env, kept whole)
    game = str(meta["game"]) if meta.get("game") else env_slug(str(env)) if env else "unknown_game"
    budget = {k: config.get(k) for k in BUDGET_KEYS} if config is not None else None
    stochastic = (_read_json(RunDir(run_dir).eval_variant(None, True)) or {}).get("stochastic")
    provenance = _read_json(RunDir(run_dir).provenance)
    method = meta.get("method") or (config or {}).get("method")
    display = str(meta.get("display") or row)
    return RunRecord(
        run_dir, game, row, display, lam, seed, final, budget, stochastic, provenance, str(method) if method else None
    )


def find_runs(results_dir: Path, *, finished_only: bool = True) -> list[RunRecord]:
    """Every run directory under ``results_dir`` (recursively): finished ones, or any with ``metrics.jsonl``."""
    if not results_dir.is_dir():
        raise PrcliError(f"results directory {str(results_dir)!r} does not exist")
    layout = RunDir(results_dir)  # the file names of a run directory
    markers = [layout.eval.name] if finished_only else [layout.eval.name, layout.metrics.name]
    dirs = sorted({p.parent for name in markers for p in results_dir.rglob(name) if p.is_file()})
    return [_record(d) for d in dirs]


def row_order(records: list[RunRecord]) -> dict[str, int]:
    """Each row's position in its sweep's ``sweep.json`` (the sweeps beside the records' run directories)."""
    order: dict[str, int] = {}
    for sweep_file in sorted({r.run_dir.parent / "sweep.json" for r in records}):
        for row in (_read_json(sweep_file) or {}).get("rows", []):
            order.setdefault(str(row.get("name")), len(order))
    return order


def _check_budgets(game: str, row: str, runs: list[RunRecord]) -> None:
    """``PrcliError`` naming the row and the budgets found when its runs trained for different budgets."""
    known = [r for r in runs if r.budget is not None]
    mixed = []
    for key in BUDGET_KEYS:
        by_value: dict[str, list[str]] = {}
        for r in known:
            by_value.setdefault(str((r.budget or {}).get(key)), []).append(str(r.seed if r.seed is not None else r.run_dir.name))
        if len(by_value) > 1:
            mixed.append(f"{key} " + " vs ".join(f"{v} (seed {', '.join(s)})" for v, s in by_value.items()))
    if mixed:
        raise PrcliError(
            f"row {row!r} of {game} mixes training budgets: {'; '.join(mixed)}; a table row compares seeds at one "
            "budget: pass one budget's results directory, or give each budget its own row"
        )


def group_rows(records: list[RunRecord], *, one_budget: bool = False) -> dict[str, list[RowRuns]]:
    """Records by game, then by row in table order.

    Mixed λ or a repeated seed within a row is a ``PrcliError``; so are mixed training budgets
    (:data:`BUDGET_KEYS` of the saved configs) with ``one_budget`` (tables: a row's mean over seeds).
    """
    order = row_order(records)
    by_key: dict[tuple[str, str], list[RunRecord]] = {}
    for r in records:
        by_key.setdefault((r.game, r.row), []).append(r)
    out: dict[str, list[RowRuns]] = {}
    for (game, row), runs in sorted(by_key.items(), key=lambda kv: (kv[0][0], order.get(kv[0][1], len(order)), kv[0][1])):
        lams = sorted({round(r.lam, 12) for r in runs if r.lam is not None and math.isfinite(r.lam)})
        if len(lams) > 1:
            dirs = ", ".join(str(r.run_dir) for r in runs[:3])
            raise PrcliError(
                f"row {row!r} of {game} mixes λ {lams} (e.g. {dirs}); a table row compares seeds at one λ: "
                "give each λ its own row or results directory"
            )
        if one_budget:
            _check_budgets(game, row, runs)
        seeds = [r.seed for r in runs if r.seed is not None]
        dup = sorted({s for s in seeds if seeds.count(s) > 1})
        if dup:
            raise PrcliError(f"row {row!r} of {game} has several runs with seed {dup[0]}: pass one sweep's results directory")
        out.setdefault(game, []).append(RowRuns(game, row, runs[0].display, lams[0] if lams else None, tuple(runs)))
    return out


def default_results_dirs(root: Path = Path("results/runs")) -> list[Path]:
    """The sweeps' runs directories under ``root`` (with a ``sweep.json``) and the runs of ``prcli train`` there."""
    sweeps = sorted(p.parent for p in root.glob("*/sweep.json")) if root.is_dir() else []
    runs = sorted(p.parent for p in root.glob("*/config.yaml")) if root.is_dir() else []
    dirs = sweeps + [r for r in runs if r not in sweeps]
    if not dirs:
        raise PrcliError(
            f"no sweeps or runs under {root}/; run `prcli train ...` or `prcli sweep CONFIG` first, or pass RESULTS_DIR"
        )
    return dirs


# What ``prcli export`` copies of a finished run: everything ``prcli table``/``plot`` read, no models.
_LAYOUT = RunDir(Path("."))
#: what ``prcli export`` copies of a finished run besides its models (no logs); eval.json goes last
EXPORT_FILES = tuple(
    p.name
    for p in (
        _LAYOUT.config,
        _LAYOUT.metrics,
        _LAYOUT.sweep_row,
        _LAYOUT.strategy,
        _LAYOUT.provenance,
        _LAYOUT.eval_variant(None, True),  # eval_stochastic.json (prcli eval --stochastic; a sweep's evaluate_stochastic)
        _LAYOUT.eval,
    )
)
#: files of ``models/`` an export leaves out (the trainer's resume state and a power net's label replay; the
#: loaders never read them)
_NOT_EXPORTED_MODELS = {_LAYOUT.state().name}
_NOT_EXPORTED_PREFIXES = (_LAYOUT.reward_replay("").name.removesuffix(".pt"),)

Source = Callable[[], bytes]


def _file(path: Path) -> Source:
    return path.read_bytes


def _slim(path: Path) -> Source:
    return lambda: slim_zip_bytes(path)


def _copier(data: bytes) -> Callable[[Path], None]:
    def write(tmp: Path) -> None:
        tmp.write_bytes(data)

    return write


def _run_files(run: Path, dst: Path, models: bool) -> list[tuple[Source, Path]]:
    """What one run exports, ``eval.json`` (what makes a run count as finished) last."""
    layout = RunDir(run)
    if not layout.is_finished:
        raise PrcliError(f"{run}: not a finished run (no eval.json) to export")
    small = [(_file(run / n), dst / n) for n in EXPORT_FILES[:-1] if (run / n).is_file()]
    final = (_file(layout.eval), dst / layout.eval.name)
    if not models:
        return [*small, final]
    if not layout.models.is_dir():
        raise PrcliError(f"{run}: no models/ to export (the run's checkpoint is gone); export without --models")
    nets: list[tuple[Source, Path]] = []
    for p in sorted(layout.models.iterdir()):
        if p.is_file() and p.name not in _NOT_EXPORTED_MODELS and not p.name.startswith(_NOT_EXPORTED_PREFIXES):
            nets.append((_slim(p) if p.suffix == ".zip" else _file(p), dst / layout.models.name / p.name))
    return [*small, *nets, final]


def export_runs(
    runs_dir: Path, out_dir: Path, *, force: bool = False, models: bool = False, runs: Sequence[Path] | None = None
) -> list[Path]:
    """Copy each finished run's small files (and the sweep's ``sweep.json``) from ``runs_dir`` to ``out_dir``.

    Args:
        runs_dir: the runs (a sweep's runs directory); run directories are copied to the same relative paths.
        out_dir: where the copies go.
        force: overwrite target files whose content differs.
        models: also copy the final models (``models/``): SB3 zips slim, without their optimizer state
            (:func:`prcli.train.model_files.slim_zip_bytes`); task-value nets as they are (weights only).
        runs: export only these run directories (each a finished run under ``runs_dir``); default all.

    A target file that exists with different content is a ``PrcliError`` (nothing is copied) unless
    ``force``; ``sweep.json``, the sweep's index, is always updated. Every file is written atomically,
    each run's ``eval.json`` after its other files. Returns the files written.
    """
    chosen = [r.run_dir for r in find_runs(runs_dir)] if runs is None else list(runs)
    if not chosen:
        raise PrcliError(f"{runs_dir}: no finished runs (no eval.json) to export")
    pairs = [pair for run in chosen for pair in _run_files(run, out_dir / run.relative_to(runs_dir), models)]
    conflicts = [dst for src, dst in pairs if dst.is_file() and dst.read_bytes() != src()]
    if conflicts and not force:
        raise PrcliError(
            f"{conflicts[0]} exists with different content ({len(conflicts)} such file(s)); "
            "nothing copied: export to another directory, or pass --force to overwrite them"
        )
    index = runs_dir / "sweep.json"
    if index.is_file():
        pairs.append((_file(index), out_dir / "sweep.json"))
    written = []
    for src, dst in pairs:
        data = src()
        if dst.is_file() and dst.read_bytes() == data:
            continue
        written.append(atomic_write(dst, _copier(data)))
    return written
