"""Run directories under a results directory, grouped by game into table rows (for tables and curves).

A run's row, display name and game come from the ``sweep_row.json`` that ``prcli sweep`` writes;
without one, from the directory name ``<row>__lam<λ>__seed<s>`` and ``config.yaml``. The rows' order
is the sweep's (``sweep.json`` beside the run directories), else alphabetical.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from prcli.errors import PrcliError
from prcli.io import atomic_write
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


def _config_env(run_dir: Path) -> str | None:
    try:
        data = yaml.safe_load(RunDir(run_dir).config.read_text())
    except (OSError, yaml.YAMLError):
        return None
    return str(data["env"]) if isinstance(data, dict) and "env" in data else None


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
    env = meta.get("game") or _config_env(run_dir)
    lam = _number(final.get("lambda")) if final else None
    lam = lam if lam is not None else _number(meta.get("lambda", m["lam"] if m else None))
    seed = meta.get("seed", int(m["seed"]) if m else None)
    game = Path(str(env)).stem if env else "unknown_game"
    return RunRecord(run_dir, game, row, str(meta.get("display") or row), lam, seed, final)


def find_runs(results_dir: Path, *, finished_only: bool = True) -> list[RunRecord]:
    """Every run directory under ``results_dir`` (recursively): finished ones, or any with ``metrics.jsonl``."""
    if not results_dir.is_dir():
        raise PrcliError(f"results directory {str(results_dir)!r} does not exist")
    layout = RunDir(results_dir)  # the file names of a run directory
    markers = [layout.eval.name] if finished_only else [layout.eval.name, layout.metrics.name]
    dirs = sorted({p.parent for name in markers for p in results_dir.rglob(name) if p.is_file()})
    return [_record(d) for d in dirs]


def _row_order(records: list[RunRecord]) -> dict[str, int]:
    order: dict[str, int] = {}
    for sweep_file in sorted({r.run_dir.parent / "sweep.json" for r in records}):
        for row in (_read_json(sweep_file) or {}).get("rows", []):
            order.setdefault(str(row.get("name")), len(order))
    return order


def group_rows(records: list[RunRecord]) -> dict[str, list[RowRuns]]:
    """Records by game, then by row in table order; mixed λ or a repeated seed within a row is a ``PrcliError``."""
    order = _row_order(records)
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
#: what ``prcli export`` copies of a finished run (no models, no logs)
EXPORT_FILES = tuple(p.name for p in (_LAYOUT.config, _LAYOUT.eval, _LAYOUT.metrics, _LAYOUT.sweep_row, _LAYOUT.strategy))


def _copier(data: bytes) -> Callable[[Path], None]:
    def write(tmp: Path) -> None:
        tmp.write_bytes(data)

    return write


def export_runs(runs_dir: Path, out_dir: Path, *, force: bool = False) -> list[Path]:
    """Copy each finished run's small files (and the sweep's ``sweep.json``) from ``runs_dir`` to ``out_dir``.

    A target file that exists with different content is a ``PrcliError`` (nothing is copied) unless
    ``force``; ``sweep.json``, the sweep's index, is always updated. Returns the files written.
    """
    runs = [r.run_dir for r in find_runs(runs_dir)]
    if not runs:
        raise PrcliError(f"{runs_dir}: no finished runs (no eval.json) to export")
    pairs = [
        (run / name, out_dir / run.relative_to(runs_dir) / name)
        for run in runs
        for name in EXPORT_FILES
        if (run / name).is_file()
    ]
    conflicts = [dst for src, dst in pairs if dst.is_file() and dst.read_bytes() != src.read_bytes()]
    if conflicts and not force:
        raise PrcliError(
            f"{conflicts[0]} exists with different content ({len(conflicts)} such file(s)); "
            "nothing copied: export to another directory, or pass --force to overwrite them"
        )
    index = runs_dir / "sweep.json"
    if index.is_file():
        pairs.append((index, out_dir / "sweep.json"))
    written = []
    for src, dst in pairs:
        if dst.is_file() and dst.read_bytes() == src.read_bytes():
            continue
        written.append(atomic_write(dst, _copier(src.read_bytes())))
    return written
