"""``prcli diagnose`` on a run directory: its policies, critics and adversaries, into the diagnosis.

Loading is :mod:`prcli.train.rundir`'s; the diagnosis is :func:`prcli.evaluate.diagnose.diagnose`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from prcli.evaluate.diagnose import Diagnosis, diagnose
from prcli.train.rundir import load_run_actors, load_run_adversaries, load_run_values


def diagnose_run(run_dir: Path, *, samples: int = 64, seed: int = 0) -> Diagnosis:
    """:func:`diagnose` on a run directory: its policies, critics, adversaries, γ, aggregate and λ."""
    cfg, game, actors = load_run_actors(run_dir)
    values = load_run_values(run_dir, cfg, game, actors, np.random.default_rng(seed))
    adversaries = load_run_adversaries(run_dir, cfg, game, sorted(values))
    diag = diagnose(
        game,
        actors,
        values,
        gamma=cfg.ppo.gamma,
        adversaries=adversaries,
        aggregate=cfg.aggregate,
        samples=samples,
        seed=seed,
        dr_prob=cfg.dr_prob,
        run=str(run_dir),
        lam=cfg.lam,
    )
    diag.setup |= {"method": cfg.method, "value": "rollout" if cfg.ablation.no_value_function else cfg.power_value}
    return diag
