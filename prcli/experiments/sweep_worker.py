"""The worker side of ``prcli sweep``: one run trained, resumed or reused in a worker process (or a Ray task).

What crosses the process boundary is a :class:`Job`, plain data; what comes back is a plain dict. A run
that fails writes ``failed.json`` (message and traceback) into its directory instead of raising, and a
run being trained carries ``running.json`` (pid, host, start), which the driver (:mod:`prcli.experiments.sweep`)
reads to leave a run that another live process trains alone.
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from prcli.errors import PrcliError
from prcli.experiments.provenance import code_at_start, worker_info
from prcli.io import atomic_write_json
from prcli.train.config import TrainConfig

FAILED, RUNNING = "failed.json", "running.json"


@dataclass(frozen=True)
class Job:
    """What a worker needs for one run (plain data: it crosses a process or machine boundary)."""

    run_dir: str
    config: dict[str, Any]
    threads: int
    cwd: str
    env: dict[str, str] = field(default_factory=dict)
    stochastic_eval: tuple[int, int] | None = None  # (episodes, samples): eval_stochastic.json after training


def record_failure(run_dir: Path, message: str, tb: str = "") -> None:
    """Write ``failed.json`` (the message, and the traceback where there is one) into the run directory."""
    atomic_write_json(run_dir / FAILED, {"error": message, "traceback": tb, "time": time.strftime("%Y-%m-%dT%H:%M:%S")})


def _prepare(job: Job) -> None:
    code_at_start()  # the code this worker imported, before anything can move the checkout
    os.environ.update(job.env)
    os.environ.setdefault("OMP_NUM_THREADS", str(job.threads))  # before torch's first import in this worker
    if Path(job.cwd).is_dir() and Path.cwd() != Path(job.cwd):
        os.chdir(job.cwd)  # relative game paths in configs resolve as they did for the caller


def execute(job: Job) -> dict[str, Any]:
    """Train, resume or reuse one run in this process; a failing run is recorded, not raised.

    With ``job.stochastic_eval`` the run's ``eval_stochastic.json`` follows (unless it is there with the same
    episodes and samples). Returns ``{"status": "trained" | "resumed" | "reused" | "failed", "error": ...,
    "elapsed_s": ..., "eval_s": ..., "worker": ...}`` (``elapsed_s``: the run's training time, however long ago;
    ``eval_s``: the stochastic evaluation's, None unless this job wrote it; ``worker``:
    :func:`prcli.experiments.provenance.worker_info`).
    """
    _prepare(job)
    import torch

    from prcli.train.runs import run_or_reuse

    torch.set_num_threads(job.threads)
    run_dir = Path(job.run_dir)
    started = time.time()
    eval_s: float | None = None  # the stochastic evaluation's wall time, when this job wrote it
    atomic_write_json(run_dir / RUNNING, {"pid": os.getpid(), "host": socket.gethostname(), "started": started})
    try:
        final, how = run_or_reuse(TrainConfig.model_validate(job.config), run_dir, progress=False)
        if job.stochastic_eval is not None:
            from prcli.train.stochastic_eval import stochastic_eval_matches, write_stochastic_eval

            episodes, samples = job.stochastic_eval
            if not stochastic_eval_matches(run_dir, episodes, samples):
                t0 = time.time()
                write_stochastic_eval(run_dir, episodes=episodes, samples=samples)
                eval_s = time.time() - t0
    except Exception as e:  # noqa: BLE001 - one failing run must not stop the sweep; it is recorded in failed.json
        message = str(e) if isinstance(e, PrcliError) else f"{type(e).__name__}: {e}"
        record_failure(run_dir, message, traceback.format_exc())
        return {"status": "failed", "error": message}
    finally:
        (run_dir / RUNNING).unlink(missing_ok=True)
    (run_dir / FAILED).unlink(missing_ok=True)
    elapsed = final.get("training", {}).get("elapsed_s")
    return {"status": how, "elapsed_s": elapsed, "eval_s": eval_s, "worker": worker_info(job.threads, started)}
