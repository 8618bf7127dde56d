"""``prcli diagnose`` on a run directory: its policies, critics and adversaries, into the diagnosis.

The run's policies are loaded by :mod:`prcli.train.run_actors`, its PRIM estimate by
:mod:`prcli.train.run_estimators`; the diagnosis is :func:`prcli.evaluate.diagnose.diagnose`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from prcli.evaluate.critic_check import critic_check
from prcli.evaluate.diagnose import Diagnosis, diagnose, training_states
from prcli.train.run_actors import load_run_actors
from prcli.train.run_estimators import load_run_adversaries, load_run_power_estimators, load_run_values


def diagnose_run(run_dir: Path, *, samples: int = 64, seed: int = 0, critic_rollouts: int = 0) -> Diagnosis:
    """:func:`diagnose` on a run directory: its policies, critics, adversaries, γ, aggregate and λ.

    ``critic_rollouts > 0`` adds :func:`prcli.evaluate.critic_check.critic_check` on ``samples`` states
    visited by the stochastic policies (drawn with ``seed + 1``), with that many rollouts per next state.
    """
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
        estimators=load_run_power_estimators(run_dir, cfg, game, actors, sorted(values)),
    )
    diag.setup |= {
        "method": cfg.method,
        "value": "rollout" if cfg.ablation.no_value_function else cfg.power_value,
        "power_estimator": cfg.power_estimator,
    }
    if critic_rollouts:
        drawn = [d for d in training_states(game, actors, max(samples, 1), np.random.default_rng(seed + 1)) if d[0] == "visited"]
        check = critic_check(
            game,
            actors,
            values,
            [s for _, s, _ in drawn],
            [t for _, _, t in drawn],
            gamma=cfg.ppo.gamma,
            rollouts=critic_rollouts,
            seed=seed,
        )
        diag.critic = check.to_json() | {"value": diag.setup["value"]}
    return diag
