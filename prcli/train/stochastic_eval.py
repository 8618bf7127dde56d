"""A run's stochastic evaluation, ``eval_stochastic.json``: whether it was made with given settings, and writing it.

The file is ``prcli eval RUN --stochastic``'s; a sweep with ``evaluate_stochastic`` has each
worker write it after training, and skips a run whose file already matches.
"""

from __future__ import annotations

from pathlib import Path

from prcli.train.run_actors import load_run_actors
from prcli.train.rundir import RunDir


def stochastic_eval_matches(run_dir: Path, episodes: int, samples: int) -> bool:
    """Whether the run's ``eval_stochastic.json`` exists and was made with these episodes and samples."""
    import json

    try:
        res = json.loads(RunDir(run_dir).eval_variant(None, True).read_text())
    except (OSError, ValueError):
        return False
    if res.get("episodes") != episodes:
        return False
    if res.get("evaluator") == "exact":  # an enumerable game: samples do not apply
        return True
    return (res.get("stochastic") or {}).get("samples", 1) == samples


def write_stochastic_eval(run_dir: Path, *, episodes: int, samples: int) -> Path:
    """``prcli eval RUN --stochastic --episodes E --samples M``'s file, ``eval_stochastic.json``, written into the run.

    ``samples`` applies to games evaluated by rollouts; an enumerable game's stochastic truth is exact and
    takes ``samples`` 1.
    """
    from prcli.evaluate.stochastic import ground_truth
    from prcli.io import atomic_write_json

    cfg, game, actors = load_run_actors(run_dir)
    res = ground_truth(
        game, actors, cfg.lam, stochastic=True, episodes=episodes, samples=samples if not game.enumerable else 1,
        aggregate=cfg.aggregate,
    )  # fmt: skip
    path = RunDir(run_dir).eval_variant(None, True)
    atomic_write_json(path, res)
    return path
