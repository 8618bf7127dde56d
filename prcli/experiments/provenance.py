"""``provenance.json``: which code, machine and time produced a sweep's run.

The worker that trains a run reports its side (:func:`worker_info`: host, cores, torch threads, package
versions, the git commit of the code it imported); the sweep adds the run's own times and writes the
file into the run directory as soon as it learns the run finished, so that ``prcli export`` and
``prcli sweep --export-dir`` carry it with the run. The start time is the earliest TensorBoard event
file in ``logs/`` (its name holds the Unix time and the host, and a resumed run keeps its first
session's file); the finish time is when ``eval.json`` was written.
"""

from __future__ import annotations

import json
import os
import platform
import re
import socket
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from prcli.experiments.git import code_version
from prcli.io import REPO_ROOT
from prcli.train.rundir import RunDir

PROVENANCE_FILE = "provenance.json"
# events.out.tfevents.<unix time>.<host>.<pid>.<n> (tensorboard's EventFileWriter)
_EVENTS = re.compile(r"^events\.out\.tfevents\.(?P<time>\d+)\.(?P<host>.+)\.\d+\.\d+$")


def utc(t: float) -> str:
    """A Unix time as ``YYYY-MM-DDTHH:MM:SSZ``."""
    return datetime.fromtimestamp(t, UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def cores() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def versions() -> dict[str, str]:
    """python, torch, stable-baselines3 and prcli versions of this process."""
    import stable_baselines3
    import torch

    import prcli

    return {"python": platform.python_version(), "torch": torch.__version__,
            "stable_baselines3": stable_baselines3.__version__, "prcli": prcli.__version__}  # fmt: skip


_CODE_AT_START: dict[str, Any] | None = None


def code_at_start() -> dict[str, Any]:
    """The code this process runs: the checkout's version the first time it is asked.

    A sweep's worker asks as its first job starts, just after it imported prcli; Python does not
    re-import, so later jobs in the same process run that code even if the checkout has moved since
    (a snapshot worktree checked out at a newer commit while the sweep runs).
    """
    global _CODE_AT_START  # noqa: PLW0603 - one value per process, by design
    if _CODE_AT_START is None:
        _CODE_AT_START = code_version(REPO_ROOT)
    return _CODE_AT_START


def worker_info(threads: int, started: float) -> dict[str, Any]:
    """What the training process knows about itself (called in the worker, after training).

    ``code`` is :func:`code_at_start`; when the checkout's HEAD has moved since, ``code`` also says to
    which commit (``head_at_finish``), so a reader knows the checkout no longer shows the code that ran.
    """
    code = dict(code_at_start())
    now = code_version(REPO_ROOT)
    if now.get("commit") != code.get("commit"):
        code["head_at_finish"] = now.get("commit")
    return {
        "host": socket.gethostname(),
        "cores": cores(),
        "threads": threads,
        "versions": versions(),
        "code": code,
        "session_started": started,
        "session_finished": time.time(),
    }


def _first_events(run_dir: Path) -> tuple[float, str] | None:
    """(Unix time, host) of the run's earliest TensorBoard event file, if it has one."""
    found = [
        (float(m["time"]), m["host"])
        for p in (run_dir / "logs").glob("*/events.out.tfevents.*")
        if (m := _EVENTS.match(p.name))
    ]
    return min(found) if found else None


def _training(run_dir: Path) -> dict[str, Any]:
    try:
        return dict(json.loads(RunDir(run_dir).eval.read_text()).get("training", {}))
    except (OSError, ValueError, AttributeError):
        return {}


def run_provenance(run_dir: Path, *, sweep: str, how: str, worker: dict[str, Any] | None, threads: int | None) -> dict[str, Any]:
    """The provenance of a finished run (``how``: trained, resumed, or found finished by the sweep).

    Without ``worker`` (the run finished before this sweep saw it, e.g. a sweep killed between a run's
    end and its export) code, versions and cores are this process's, and ``recorded`` says so.
    """
    first = _first_events(run_dir)
    eval_file = RunDir(run_dir).eval
    w = worker or {}
    started = first[0] if first else w.get("session_started")
    finished = eval_file.stat().st_mtime if eval_file.is_file() else w.get("session_finished")
    training = _training(run_dir)
    return {
        "run": run_dir.name,
        "sweep": sweep,
        "how": how,
        "code": w.get("code") or code_version(REPO_ROOT),
        "started_utc": utc(started) if started is not None else None,
        "finished_utc": utc(finished) if finished is not None else None,
        "times_from": {
            "started": "the first TensorBoard event file in logs/" if first else "the sweep worker's start",
            "finished": "eval.json's modification time" if eval_file.is_file() else "the sweep worker's end",
        },
        "elapsed_s": training.get("elapsed_s"),
        "env_steps": training.get("env_steps"),
        "host": w.get("host") or (first[1] if first else None),
        "cores": w.get("cores"),
        "threads": w.get("threads", threads),
        "versions": w.get("versions") or versions(),
        "recorded": "by the worker that trained it" if worker else "when a sweep found it finished (code, versions: the sweep's)",
    }
