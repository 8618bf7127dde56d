"""Sweep configs: a base training config and a grid of rows (methods) × λ × seeds, validated at load.

A sweep file (YAML, every key checked; all problems reported at once as ``dotted.key: message``)::

    name: table4_close_pot_far_pot        # default: the file's stem; default runs_dir results/runs/<name>
    base: configs/close_pot_far_pot.yaml  # training config every row starts from (optional)
    overrides: {total_steps: 3000000}     # TrainConfig keys applied to every row (optional)
    lambda: 0.25                          # the grid's λ; a row may set its own
    seeds: [0, 1, 2, 3, 4]                # a row may set its own
    runs_dir: results/runs/table4         # optional; `prcli sweep --runs-dir` wins
    export_dir: results/sweeps/table4     # optional; each finished run copied here (`--export-dir` wins)
    evaluate_stochastic: {episodes: 5, samples: 16}  # optional; each run's eval_stochastic.json, in its worker
    rows:                                 # row key = table row name = run-directory prefix
      prim_ablate_adv_norm:
        display: PRIM ablate adversary norm
        method: prim
        ablation: {no_adversary_norm: true}   # any other TrainConfig key is a per-row override

A run's config is the layers of :mod:`prcli.train.resolve` over the base (no shipped default, no kitchen
set-up: the base is explicit): base, ``overrides``, the row's keys, then the grid's method, λ and seed.

Each (row, seed) is one run directory ``<runs_dir>/<row>__lam<λ>__seed<s>``. A table row compares seeds
at one λ, so a row with several λ values is an error.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from prcli.config_files import find_config
from prcli.errors import PrcliError
from prcli.io import REPO_ROOT, read_yaml_mapping
from prcli.train.config import TrainConfig, load_config
from prcli.train.methods import METHODS, MethodName
from prcli.train.resolve import layered

REPO = REPO_ROOT
ROW_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
# Keys the grid owns: a row or the shared overrides may not set them (they would be silently replaced).
GRID_KEYS = {"lambda": "lambda", "lam": "lambda", "seed": "seeds", "method": "method"}


class RowSpec(BaseModel):
    """One table row: a method plus its TrainConfig overrides (any extra key), at one λ."""

    model_config = ConfigDict(extra="allow", populate_by_name=True)
    display: str | None = Field(None, description="Name in tables and legends (default: the row's key).")
    method: MethodName = Field(description="Training method: " + " | ".join(METHODS) + ".")
    lam: float | list[float] | None = Field(None, alias="lambda", description="This row's λ (default: the sweep's).")
    seeds: list[int] | None = Field(None, description="This row's seeds (default: the sweep's).")

    def overrides(self) -> dict[str, Any]:
        """The TrainConfig keys this row sets (everything but display, method, lambda, seeds)."""
        return dict(self.model_extra or {})


class StochasticEvalSpec(BaseModel):
    """``evaluate_stochastic``: after training, the worker writes what ``prcli eval RUN --stochastic`` would."""

    model_config = ConfigDict(extra="forbid")
    episodes: int = Field(5, ge=1, description="Sampled episodes (--episodes).")
    samples: int = Field(16, ge=2, description="Rollouts per value, even (--samples; games evaluated by rollouts).")

    @field_validator("samples")
    @classmethod
    def _even(cls, v: int) -> int:
        if v % 2:
            raise ValueError(f"must be even (the cross-fitted estimate splits the rollouts), got {v}")
        return v


class SweepSpec(BaseModel):
    """The whole sweep file (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    name: str | None = Field(None, description="Sweep name (default: the file's stem).")
    base: str | None = Field(None, description="Base training config: a path or a name in configs/.")
    overrides: dict[str, Any] = Field(default_factory=dict, description="TrainConfig keys for every row.")
    lam: float | list[float] = Field(alias="lambda", description="λ of every row that does not set its own.")
    seeds: list[int] = Field(description="Seeds of every row that does not set its own.")
    runs_dir: str | None = Field(None, description="Where the run directories go (default results/runs/<name>).")
    export_dir: str | None = Field(
        None, description="Copy each run here as it finishes, with slim models and provenance.json (default: no export)."
    )
    evaluate_stochastic: StochasticEvalSpec | None = Field(
        None,
        description="Also each run's eval_stochastic.json (`prcli eval RUN --stochastic --episodes E --samples M`), "
        "written by the run's worker after training, so the export carries it (default: none).",
    )
    rows: dict[str, Any] = Field(description="Table rows by name, in table order (each a :class:`RowSpec`).")


@dataclass(frozen=True)
class RowInfo:
    """A resolved row: what the table and the plots need to know about it."""

    name: str
    display: str
    method: str
    lam: float
    seeds: tuple[int, ...]

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "display": self.display, "method": self.method, "lambda": self.lam, "seeds": list(self.seeds)}


@dataclass(frozen=True)
class RunSpec:
    """One run of the grid.

    Args:
        explicit_threads: the configs set ``threads`` themselves; otherwise the backend gives the run its
            share of the cores (``threads`` is then not part of the run's identity when reusing it).
    """

    row: RowInfo
    seed: int
    run_dir: Path
    config: TrainConfig
    explicit_threads: bool

    @property
    def label(self) -> str:
        """``<row>__lam<λ>__seed<s>``, the run directory's name."""
        return self.run_dir.name

    @property
    def game(self) -> str:
        """The game's name (file stem of the config's ``env``; ``overcooked:NAME`` and ``module:factory`` made file-name safe)."""
        from prcli.games.refs import env_slug

        return env_slug(self.config.env)

    def row_json(self, sweep: str) -> dict[str, Any]:
        """What ``sweep_row.json`` in the run directory says (read by ``prcli table`` and ``plot curves``)."""
        return {"sweep": sweep, "row": self.row.name, "display": self.row.display, "method": self.row.method,
                "lambda": self.row.lam, "seed": self.seed, "game": self.game}  # fmt: skip


@dataclass(frozen=True)
class Sweep:
    """A loaded, validated sweep: its rows in table order and every run of the grid."""

    name: str
    source: Path
    runs_dir: Path
    rows: tuple[RowInfo, ...]
    runs: tuple[RunSpec, ...]
    export_dir: Path | None = None
    stochastic_eval: tuple[int, int] | None = None  # (episodes, samples) of evaluate_stochastic

    def exported(self, run: RunSpec) -> Path | None:
        """Where ``run``'s export goes (``<export_dir>/<run label>``), None without an export directory."""
        return self.export_dir / run.label if self.export_dir is not None else None

    def to_json(self) -> dict[str, Any]:
        """``sweep.json`` in the runs directory: the row order and display names for the table."""
        return {"name": self.name, "config": str(self.source), "rows": [r.to_json() for r in self.rows]}


def config_diff(saved: TrainConfig, wanted: TrainConfig) -> list[str]:
    """Dotted keys whose values differ (``threads`` is a resource, not part of a run's identity)."""

    def flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in d.items():
            out |= flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v}
        return out

    a, b = flat(saved.model_dump(by_alias=True)), flat(wanted.model_dump(by_alias=True))
    return [k for k in sorted(a.keys() | b.keys()) if k != "threads" and a.get(k) != b.get(k)]


def run_dir_name(row: str, lam: float, seed: int) -> str:
    """``<row>__lam<λ>__seed<s>``."""
    return f"{row}__lam{lam:g}__seed{seed}"


def _errors(e: ValidationError, prefix: str) -> list[str]:
    """``prefix.dotted.loc: message`` per pydantic error (the shape of ``config.format_validation_error``)."""
    out = []
    for err in e.errors():
        loc = ".".join([prefix, *map(str, err["loc"])] if prefix else map(str, err["loc"])) or "config"
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"].removeprefix("Value error, ")
        out.append(f"{loc}: {msg}")
    return out


def _resolve_base(base: str, source: Path) -> Path:
    for cand in [Path(base), source.parent / base, REPO / base]:
        if cand.is_file():
            return cand
    try:
        return find_config(base)
    except PrcliError:
        raise PrcliError(
            f"{source}: base: config {base!r} not found (looked in the working directory, {source.parent} and configs/)"
        ) from None


def _grid_key_problems(keys: dict[str, Any], where: str) -> list[str]:
    return [
        f"{where}.{k}: set by the grid; use the {'row' if v == 'method' else 'sweep or row'} key {v!r} instead"
        for k, v in GRID_KEYS.items()
        if k in keys
    ]


def _row_lambda(name: str, row: RowSpec, spec: SweepSpec) -> tuple[float | None, list[str]]:
    given = row.lam if row.lam is not None else spec.lam
    values = sorted(set(given if isinstance(given, list) else [given]))
    where = f"rows.{name}.lambda" if row.lam is not None else f"rows.{name}.lambda (inherited from the sweep's lambda)"
    if not values:
        return None, [f"{where}: empty; give one λ"]
    if len(values) > 1:
        return None, [f"{where}: mixed λ {values} within one row; a table row compares seeds at one λ: give each λ its own row"]
    if not math.isfinite(values[0]):
        return None, [f"{where}: must be a finite number >= 0, got {values[0]}"]
    return values[0], []


def _parse_rows(raw: dict[str, Any], problems: list[str]) -> dict[str, RowSpec]:
    """Each row on its own, so that problems in several rows are all reported."""
    rows = raw.get("rows")
    out = {}
    for name, row in (rows if isinstance(rows, dict) else {}).items():
        try:
            out[str(name)] = RowSpec.model_validate({} if row is None else row)
        except ValidationError as e:
            problems += _errors(e, f"rows.{name}")
    return out


def _check_shape(spec: SweepSpec, rows: dict[str, RowSpec]) -> list[str]:
    problems = []
    if not spec.rows:
        problems.append("rows: the grid is empty; give at least one row (e.g. `prim: {method: prim}`)")
    if not spec.seeds:
        problems.append("seeds: the grid is empty; give at least one seed")
    for key, seeds in [("seeds", spec.seeds)] + [(f"rows.{n}.seeds", r.seeds or []) for n, r in rows.items()]:
        dup = sorted({s for s in seeds if seeds.count(s) > 1})
        if dup:
            problems.append(f"{key}: duplicate seeds {dup}")
    for name, row in rows.items():
        if row.seeds is not None and not row.seeds:
            problems.append(f"rows.{name}.seeds: empty; give at least one seed or drop the key")
        if not ROW_NAME.match(name) or "__" in name:
            problems.append(f"rows.{name}: a row name is letters, digits, '_', '-', '.' without '__' (it names run directories)")
    return problems


def _build_rows(
    spec: SweepSpec, row_specs: dict[str, RowSpec], base_data: dict[str, Any], runs_dir: Path, problems: list[str]
) -> tuple[list[RowInfo], list[RunSpec]]:
    rows, runs = [], []
    for name, row in row_specs.items():
        extra = row.overrides()
        bad = _grid_key_problems(extra, f"rows.{name}")
        lam, lam_problems = _row_lambda(name, row, spec)
        problems += bad + lam_problems
        if bad or lam is None:
            continue
        data = layered(base_data, spec.overrides, extra)
        info = RowInfo(name, row.display or name, row.method, lam, tuple(row.seeds if row.seeds is not None else spec.seeds))
        rows.append(info)
        for seed in info.seeds:
            try:
                cfg = TrainConfig.model_validate(layered(data, {"method": row.method, "lambda": lam, "seed": seed}))
            except ValidationError as e:
                problems += _errors(e, f"rows.{name}")
                break
            runs.append(RunSpec(info, seed, runs_dir / run_dir_name(name, lam, seed), cfg, "threads" in data))
    # Seed-major: every row's first seed runs before any row's second, so a sweep stopped early (or
    # cut by a session's end) leaves a comparable table rather than whole rows missing.
    runs.sort(key=lambda r: r.row.seeds.index(r.seed))
    return rows, runs


def _check_games(runs: list[RunSpec]) -> list[str]:
    """Load each game once and check each run's config against it (``TrainConfig.problems_with``)."""
    from prcli.games import load_game

    problems: list[str] = []
    games: dict[str, Any] = {}
    for run in runs:
        cfg, where = run.config, f"rows.{run.row.name}"
        if cfg.env not in games:
            try:
                games[cfg.env] = load_game(cfg.env)
            except PrcliError as e:
                problems.append(f"{where}.env: {e}")
                games[cfg.env] = None
        game = games[cfg.env]
        if game is None:
            continue
        problems += [f"{where}.{p}" for p in cfg.problems_with(game)]
    return list(dict.fromkeys(problems))


def load_sweep(
    path: Path, *, runs_dir: Path | None = None, export_dir: Path | None = None, check_games: bool = True
) -> Sweep:
    """Load and validate a sweep file; every problem is reported at once in one ``PrcliError``.

    Args:
        path: the sweep file (YAML).
        runs_dir: overrides the file's ``runs_dir`` (default ``results/runs/<name>``); made absolute.
        export_dir: overrides the file's ``export_dir`` (default none); made absolute. Relative paths
            (both) are taken from the working directory, the repository root when run from there.
        check_games: also load each game and resolve agent and action names (off only in tests of the
            shipped configs whose games need optional packages).
    """
    path = Path(path)
    raw = read_yaml_mapping(path, "sweep config")
    problems: list[str] = []
    spec: SweepSpec | None = None
    try:
        spec = SweepSpec.model_validate(raw)
    except ValidationError as e:
        problems += _errors(e, "")
    row_specs = _parse_rows(raw, problems)
    if spec is None:
        raise PrcliError(f"{path}: " + "; ".join(problems))
    problems += _check_shape(spec, row_specs) + _grid_key_problems(spec.overrides, "overrides")
    base_data: dict[str, Any] = {}
    if spec.base is not None:
        base_path = _resolve_base(spec.base, path)
        load_config(base_path)  # the base file's own problems, reported with its path
        base_data = read_yaml_mapping(base_path, "base config")
    try:
        TrainConfig.model_validate(layered(base_data, spec.overrides))
        shared_ok = True
    except ValidationError as e:
        problems += _errors(e, "overrides")
        shared_ok = False  # every row would repeat the same problems
    name = spec.name or path.stem
    if not ROW_NAME.match(name):
        problems.append(f"name: {name!r} names a directory: use letters, digits, '_', '-' or '.'")
    root = Path(runs_dir if runs_dir is not None else spec.runs_dir or Path("results/runs") / name).resolve()
    export = export_dir if export_dir is not None else spec.export_dir
    export_root = Path(export).resolve() if export is not None else None
    if export_root is not None and (export_root == root or root in export_root.parents or export_root in root.parents):
        problems.append(f"export_dir: {export_root} and the runs directory {root} must not contain each other")
    rows, runs = _build_rows(spec, row_specs, base_data, root, problems) if shared_ok else ([], [])
    if not problems and check_games:
        problems += _check_games(runs)
    if problems:
        raise PrcliError(f"{path}: " + "; ".join(problems))
    ev = spec.evaluate_stochastic
    stochastic_eval = (ev.episodes, ev.samples) if ev is not None else None
    return Sweep(name, path, root, tuple(rows), tuple(runs), export_root, stochastic_eval)
