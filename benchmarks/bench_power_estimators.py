"""Wall time per env step of PRIM's power estimators, side by side (issue 20).

Run: ``python benchmarks/bench_power_estimators.py [--run DIR] [--repeats 3] [--rollouts 2]``

Each variant trains ``--rollouts`` PPO rollouts per chef (16 envs × 105 steps each, the tables' set-up)
plus the adversary phase scaled to the same share of an iteration, with the trainer and config of
``configs/table4_close_pot_far_pot.yaml`` (1.2M-step procedure), in two regimes:

* ``trained``: the chefs (and, for the paper's estimator, the adversaries) loaded from ``--run``, a committed
  1.2M PRIM run: the cost at the tables' budget, where determinised and sampled paths meet often;
* ``fresh``: freshly initialised networks: the cost early in training, the exact estimator's worst case.

Variants: ``counterfactual`` (the paper's PRIM: critic + learned adversary, adversaries trained),
``exhaustive`` (critic, every co-player action), ``exact`` with fractions 1, 0.25 and 0.1, and
``distilled`` with label fraction 0.05. Variants are interleaved within each repeat and the table
reports the median seconds per 1,000 env steps and the ratio of medians to ``counterfactual`` in the
same regime (the issue's budget: at most 2x).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("PRCLI_ENVS", str(ROOT / "envs"))
sys.path.insert(0, str(ROOT))

from prcli.train.callbacks import SettleRewards  # noqa: E402
from prcli.train.config import load_config  # noqa: E402
from prcli.train.hooks import settles  # noqa: E402
from prcli.train.model_files import load_ppo  # noqa: E402
from prcli.train.rundir import RunDir  # noqa: E402
from prcli.train.trainer import AlternatingTrainer  # noqa: E402

VARIANTS: dict[str, dict] = {  # type: ignore[type-arg]
    "counterfactual": {},
    "exhaustive": {"ablation": {"no_adversary": True}},
    "exact f=1": {"power_estimator": "ground_truth"},
    "exact f=0.25": {"power_estimator": "ground_truth", "exact_power_fraction": 0.25},
    "exact f=0.1": {"power_estimator": "ground_truth", "exact_power_fraction": 0.1},
    "distilled f=0.05": {"power_estimator": "distilled", "exact_power_fraction": 0.05},
}


def _trainer(over: dict, rollouts: int, run: Path | None, out: Path) -> AlternatingTrainer:  # type: ignore[type-arg]
    base = {"method": "prim", "threads": 1, "dr_prob": 0.1, "eval_every": 10_000, "ppo": {"target_kl": 0.02}}
    steps = 16 * 105 * rollouts
    base |= {"total_steps": 100 * steps, "agent_phase_steps": steps, "adversary_phase_steps": 4096 * steps // 13_440}
    cfg = load_config(ROOT / "configs/close_pot_far_pot.yaml", {**base, **over})
    trainer = AlternatingTrainer(cfg, out, progress=False)
    if run is not None:
        layout = RunDir(run)
        for name, model in trainer._models().items():
            path = layout.model(name)
            if path.is_file():
                model.policy.load_state_dict(load_ppo(path).policy.state_dict())
        trainer.iteration = 60  # DR and schedules as late in training (dr_prob set above)
    return trainer


def one_iteration(over: dict, rollouts: int, run: Path | None) -> float:  # type: ignore[type-arg]
    """Seconds per 1,000 env steps (per chef) of one alternation iteration."""
    with tempfile.TemporaryDirectory() as tmp:
        trainer = _trainer(over, rollouts, run, Path(tmp) / "run")
        trainer.open_logs()
        cfg = trainer.cfg
        t0 = time.perf_counter()
        # the trainer's own loop, minus checkpoints and evaluations
        for i in trainer.learners:
            cbs = [SettleRewards(trainer.hooks[i][1], trainer.stats[i])] if settles(trainer.hooks[i][1]) else []
            trainer.agents[i].learn(cfg.phase_steps, reset_num_timesteps=False, callback=[*cbs, trainer.stats[i]])
        if cfg.uses_adversary and cfg.adversary_phase_steps > 0:
            trainer._train_adversaries({})
        return (time.perf_counter() - t0) / (cfg.phase_steps / 1000)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", type=Path, default=ROOT / "results/sweeps/table4_close_pot_far_pot_1200k/prim__lam0.25__seed0")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rollouts", type=int, default=2)
    ap.add_argument("--variants", default=",".join(VARIANTS))
    args = ap.parse_args()
    torch.set_num_threads(1)
    names = args.variants.split(",")
    for regime, run in (("trained", args.run), ("fresh", None)):
        times: dict[str, list[float]] = {n: [] for n in names}
        for r in range(args.repeats):
            for n in names:
                times[n].append(one_iteration(VARIANTS[n], args.rollouts, run))
                print(
                    f"  {regime} repeat {r + 1}/{args.repeats} {n}: {times[n][-1]:.3f} s / 1k steps", file=sys.stderr, flush=True
                )
        ref = statistics.median(times["counterfactual"]) if "counterfactual" in times else float("nan")
        print(
            f"\n{regime} ({'policies of ' + str(run.relative_to(ROOT)) if run else 'fresh networks'}; median of {args.repeats})"
        )
        print(f"{'variant':<20} {'s / 1k env steps':>18} {'× counterfactual':>18}")
        for n in names:
            med = statistics.median(times[n])
            print(f"{n:<20} {med:>18.3f} {med / ref:>18.2f}")


if __name__ == "__main__":
    main()
