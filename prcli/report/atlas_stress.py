"""The atlas's loss-under-faults cells: each ``prcli stress --out`` result matched to the atlas row whose runs it stressed."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from prcli.errors import PrcliError
from prcli.games.refs import env_slug
from prcli.report.run_index import RowRuns, saved_config
from prcli.report.stress_tables import load_results


@dataclass(frozen=True)
class StressCell:
    """One row's ``prcli stress --out`` result, pooled over the runs it stressed."""

    path: Path
    drop: float  # mean over fault models and egos of the drop's mean (fault-free − faulted return)
    fault_free: float  # mean over egos of the fault-free return's mean
    faults: tuple[str, ...]
    runs: int  # how many of the row's runs (seeds) it stressed
    deterministic: bool  # stressed the determinised policies (`prcli stress` without --stochastic)
    episodes: int
    by_fault: tuple[tuple[str, float], ...] = ()  # per fault model, the mean over egos of the drop's mean


def _game_names(groups: list[RowRuns]) -> dict[str, set[str]]:
    """Per game slug, the game names (``Game.name``) its runs' ``config.yaml`` envs load as: what ``prcli stress`` writes."""
    from prcli.games.loader import load_game  # only where a stress result's name is not the row's slug

    names: dict[str, set[str]] = {}
    cache: dict[str, str] = {}
    for g in groups:
        for r in g.runs:
            env = str((saved_config(r.run_dir) or {}).get("env", ""))
            if env and env not in cache:
                try:
                    cache[env] = load_game(env).name
                except PrcliError as e:
                    raise PrcliError(f"{r.run_dir}: its game {env!r} does not load ({e})") from None
            if env:
                names.setdefault(g.game, set()).add(cache[env])
    return names


def stress_cells(stress_dir: Path, groups: list[RowRuns]) -> tuple[dict[tuple[str, str], StressCell], tuple[Path, ...]]:
    """Each ``prcli stress --out`` file under ``stress_dir`` matched to the row whose run directories it names."""
    if not stress_dir.is_dir():
        raise PrcliError(f"stress directory {str(stress_dir)!r} does not exist")
    paths = sorted(stress_dir.glob("*.json"))
    if not paths:
        raise PrcliError(f"no `prcli stress --out` results (*.json) in {stress_dir}")
    row_of = {r.run_dir.name: (g.game, g.row) for g in groups for r in g.runs}
    cells: dict[tuple[str, str], StressCell] = {}
    unmatched = []
    game_names: dict[str, set[str]] | None = None
    for path in paths:
        ((_, res),) = load_results([path])  # the schema check of `prcli stress-table`
        names = [Path(str(run)).name for run in res.get("runs", [])]
        keys = sorted({row_of[n] for n in names if n in row_of})
        if not keys:
            unmatched.append(path)
            continue
        if len(keys) > 1:
            rows = ", ".join(f"{row!r}" for _, row in keys)
            raise PrcliError(f"{path}: stresses runs of several rows ({rows}); give `prcli stress` one row's seeds per file")
        key = keys[0]
        if key in cells:
            raise PrcliError(f"{cells[key].path} and {path} both stress row {key[1]!r}: keep one of them in {stress_dir}")
        # prcli stress writes the game's name (overcooked:NAME; a TOML game's `name`), sweep_row.json its env's slug:
        # the slug settles the usual case, else the name the row's runs' env loads as
        if env_slug(str(res["game"])) != key[0]:
            game_names = game_names if game_names is not None else _game_names(groups)
            if str(res["game"]) not in game_names.get(key[0], set()):
                raise PrcliError(f"{path}: a stress result on {res['game']!r} for row {key[1]!r} of {key[0]!r}")
        try:
            faulted = res["faults"]
            drops = [e["drop"]["mean"] for f in faulted for e in f["egos"].values()]
            by_fault = tuple((str(f["name"]), float(np.mean([e["drop"]["mean"] for e in f["egos"].values()]))) for f in faulted)
            free = [e["fault_free"]["mean"] for e in faulted[0]["egos"].values()]
            faults = tuple(str(f["name"]) for f in faulted)
            how = bool(res["deterministic"]), int(res["episodes"])
        except (KeyError, TypeError, IndexError, ValueError) as e:
            raise PrcliError(f"{path}: not a `prcli stress --out` result (lacks {e})") from None
        matched = sum(1 for n in names if row_of.get(n) == key)
        cells[key] = StressCell(path, float(np.mean(drops)), float(np.mean(free)), faults, matched, *how, by_fault)
    return cells, tuple(unmatched)
