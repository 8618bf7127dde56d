"""``prcli sweep --export-dir DIR [--git-commit]``: each run copied out of ``runs_dir`` as soon as it finishes.

``DIR/<run>/`` gets what ``prcli export --models`` copies (:func:`prcli.report.run_index.export_runs`:
config, metrics, eval, sweep row, strategy, ``provenance.json`` and the final models, slim) and
``DIR/sweep.json`` the sweep's index. With ``--git-commit`` each export is committed on its own (that
run's directory and ``sweep.json`` only) in the git work tree that contains ``DIR``.

A run whose export holds ``eval.json`` and ``config.yaml`` is *committed*: the sweep skips it whatever
``runs_dir`` holds, so a fresh clone (no ``results/runs``) trains only what is missing. Its saved config
must be the wanted one (``threads`` aside); any other is a conflict, found before anything is written.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from prcli.errors import PrcliError
from prcli.experiments.git import GitTarget, git
from prcli.experiments.sweep_spec import RunSpec, Sweep, config_diff
from prcli.report.run_index import EXPORT_FILES, export_runs
from prcli.train.config import load_config
from prcli.train.rundir import RunDir

ExportState = Literal["committed", "absent", "conflict"]


@dataclass(frozen=True)
class Exported:
    """One run's export: where it went, the commit made (short hash, "" if none) and a warning if committing failed."""

    path: Path
    commit: str = ""
    warning: str = ""

    @property
    def note(self) -> str:
        return f"exported to {self.path}" + (f", committed {self.commit}" if self.commit else "")


def _steps(final: dict[str, Any]) -> str:
    steps = (final.get("training") or {}).get("env_steps") or {}
    values = sorted({int(v) for v in steps.values()}) if isinstance(steps, dict) else []
    return "/".join(f"{v:,}" for v in values) + " steps/agent" if values else "steps unknown"


def commit_message(sweep: str, run_dir: Path, *, catch_up: bool = False) -> str:
    """``sweep <name>: <run> finished (<steps> steps/agent, <minutes> min)``, from the run's ``eval.json``.

    ``catch_up``: a committed run whose export had files git had not committed (a commit that failed, or
    a file written into the export later); the subject says so instead of "finished".
    """
    try:
        final = json.loads(RunDir(run_dir).eval.read_text())
    except (OSError, ValueError):
        final = {}
    elapsed = (final.get("training") or {}).get("elapsed_s")
    took = "" if not isinstance(elapsed, int | float) else f", {elapsed / 60:.1f} min" if elapsed >= 60 else f", {elapsed:.1f} s"
    if catch_up:
        return f"sweep {sweep}: {run_dir.name} catch-up commit of its export (finished earlier: {_steps(final)}{took})"
    return f"sweep {sweep}: {run_dir.name} finished ({_steps(final)}{took})"


class SweepExporter:
    """Exports (and commits) the runs of one sweep into ``sweep.export_dir``.

    Building one checks ``--git-commit``'s repository up front (``PrcliError`` if ``DIR`` is in none).
    """

    def __init__(self, sweep: Sweep, *, git_commit: bool = False) -> None:
        if sweep.export_dir is None:
            raise PrcliError("--git-commit commits each exported run: give --export-dir DIR (or export_dir in the sweep file)")
        self.sweep, self.root = sweep, sweep.export_dir
        self.git = GitTarget.containing(self.root) if git_commit else None

    def target(self, run: RunSpec) -> Path:
        return self.root / run.label

    def inspect(self, run: RunSpec) -> tuple[ExportState, str]:
        """Whether ``run`` is committed in the export directory, and for a conflict the message."""
        d = RunDir(self.target(run))
        if not d.is_finished:
            return "absent", ""  # nothing, or an export cut short (eval.json is written last): exported again
        if not d.is_run:
            return "conflict", f"{d.path} has eval.json but no config.yaml; move it away or choose another --export-dir"
        try:
            saved = load_config(d.config)
        except PrcliError as e:
            return "conflict", f"{d.path}: unreadable exported config ({e})"
        diff = config_diff(saved, run.config)
        if diff:
            return "conflict", (
                f"{run.label}: {self.root} holds this run with a different config (differs in {', '.join(diff[:6])}); "
                "move it away or choose another --export-dir"
            )
        return "committed", ""

    def plan(self) -> dict[str, ExportState]:
        """Every run's export state by label; ``PrcliError`` naming the first conflict (and how many more)."""
        states, conflicts = {}, []
        for run in self.sweep.runs:
            states[run.label], message = self.inspect(run)
            if message:
                conflicts.append(message)
        if conflicts:
            more = f" ({len(conflicts) - 1} more run(s) conflict too)" if len(conflicts) > 1 else ""
            raise PrcliError(conflicts[0] + more + "; nothing trained")
        return states

    def export(self, run: RunSpec) -> Exported:
        """Copy a finished run (slim models) and the sweep's index; commit them with ``--git-commit``.

        ``PrcliError`` if a file in the export differs from the run's (nothing is copied then). A failed
        commit is not an error: the export stays on disk, and the warning says why.
        """
        export_runs(self.sweep.runs_dir, self.root, models=True, runs=[run.run_dir])
        return self.commit(run)

    def _exported_paths(self, run: RunSpec) -> list[Path]:
        """The export's files (not what later commands add there, e.g. ``prcli eval``'s) and ``sweep.json``."""
        d = RunDir(self.target(run))
        paths = [d.path / n for n in EXPORT_FILES] + [d.models, self.root / "sweep.json"]
        return [p for p in paths if p.exists()]

    def commit(self, run: RunSpec, *, catch_up: bool = False) -> Exported:
        """Commit ``run``'s export and ``sweep.json`` (with ``--git-commit``; a no-op when nothing changed).

        ``catch_up``: the run was committed before and only files left uncommitted are being committed now.
        """
        path = self.target(run)
        if self.git is None:
            return Exported(path)
        message = commit_message(self.sweep.name, path, catch_up=catch_up)
        try:
            return Exported(path, self.git.commit(self._exported_paths(run), message))
        except PrcliError as e:
            return Exported(path, warning=f"{e} (the export stays in {path})")

    def uncommitted(self) -> set[str]:
        """Labels of runs whose export has changes git has not committed (``--git-commit`` only)."""
        if self.git is None or not self.root.is_dir():
            return set()
        rel = self.root.resolve().relative_to(self.git.top.resolve())
        out = git(self.git.top, "status", "--porcelain", "-z", "--no-renames", "--untracked-files=all", "--", str(rel)).stdout
        exported = {*EXPORT_FILES, RunDir(Path(".")).models.name}
        labels = set()
        for entry in filter(None, out.split("\0")):
            parts = Path(entry[3:]).relative_to(rel).parts
            if len(parts) > 1 and parts[1] in exported:
                labels.add(parts[0])
        return labels
