"""The task floor: λ set during training by a Lagrange multiplier, so the team keeps a share of its task return.

The paper's objective ``U_task − λ·U_power`` has one knob, and the λ that lowers power without stopping the
cooking is found only by a search (a window of about 2× in the kitchens). The task floor asks instead what a
user wants: keep ``U_task ≥ floor × reference`` and lower the power as far as that allows. That is a
constrained problem, ``min U_power  s.t.  U_task ≥ target``, whose Lagrangian ``U_task − λ'·U_power``
(λ' = 1/multiplier of the task constraint, up to scale) is PRIM's (or SBPR's) objective at λ'. So the
trainer keeps training that objective and moves λ between iterations by a PI update on ``log λ`` from
the constraint's slack, as PPO-Lagrangian and the PID Lagrangian of Stooke, Achiam and Abbeel (2020) move
their multipliers (here the multiplier rises while the constraint holds, since it weights the objective,
not the constraint):

    gap_k   = clip((task_k − floor · reference) / reference, ±0.25)   (relative slack; > 0: room to lower power)
    I_k     = clip(I_{k−1} + gap_k, I_min, I_max)                (anti-windup: λ's bounds bound I)
    log λ_k = clip(log λ_0 + K_p · gap_k + K_i · I_k, log λ_min, log λ_max)

* **log space**: λ's useful values span two decades (0.0025–0.25 in the kitchens); a multiplicative step
  moves it by the same factor wherever it is, so one pair of gains fits every game.
* **relative slack**: the gap is a share of the reference, so the gains do not depend on the reward's scale.
* **one measure, one bounded step**: the gap is clipped to ±``max_gap`` (0.25), so one noisy measure (a
  determinised team that misses a soup once) moves λ by at most a factor ``exp((K_p + K_i)·0.25) ≈ 2``.
* **bounded**: ``λ ∈ [λ_min, λ_max]`` (1e-4 and 1 by default; SBPR's λ is a probability) and the integral is
  clipped to what those bounds can use, so a long stretch at a bound does not wind it up.
* **the measure**: the team's task return under its current policies, ``min(determinised, sampled)``: a
  floor kept only by the stochastic policies could hide a determinised team that has stopped cooking (the
  tables report the determinised one), and one kept only by the greedy team could hide a sampled collapse.
  It is measured from the game's start states with a generator of its own, so fixed-λ runs draw nothing more.
* **the reference**: the same measure averaged over the last ``window`` iterations before the penalty
  starts (``lambda_ramp_start``: the team learns the task with λ = 0 first), or a number, or a finished
  run's ``eval.json`` task reward.
"""

from __future__ import annotations

import glob
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from prcli.errors import PrcliError
from prcli.games.actors import Actor
from prcli.games.base import Game


def reference_from(value: float | str | None, seed: int | None = None) -> float | None:
    """A given task reference: a number, or run directories whose ``eval.json`` task rewards are averaged.

    A directory may hold ``{seed}`` (this run's seed) or a glob pattern (``.../baseline__lam0.25__seed*``: the
    mean over every matching run, e.g. a baseline row's seeds, as the tables' means are).
    """
    if value is None or isinstance(value, (int, float)):
        return None if value is None else float(value)
    try:
        return float(value)
    except ValueError:
        pass
    pattern = value.replace("{seed}", str(seed)) if seed is not None else value
    runs = sorted(Path(p) for p in glob.glob(pattern)) if glob.has_magic(pattern) else [Path(pattern)]
    if not runs or not all((run / "eval.json").is_file() for run in runs):
        raise PrcliError(f"task_reference: {value!r} is neither a number nor run directories with eval.json")
    tasks = []
    for run in runs:
        path = run / "eval.json"
        try:
            task = json.loads(path.read_text())["task_reward"]
        except (ValueError, KeyError, TypeError) as e:
            raise PrcliError(f"task_reference: {path} has no task_reward ({type(e).__name__})") from None
        if not isinstance(task, (int, float)) or not math.isfinite(task):
            raise PrcliError(f"task_reference: {path}'s task_reward is {task!r}, not a finite number")
        tasks.append(float(task))
    return float(np.mean(tasks))


class TaskFloor:
    """The multiplier λ of a task floor: ``value`` is the λ the next iteration trains with (0 before the start).

    Args:
        floor: the share of the reference to keep, in (0, 1].
        start_steps: the ego's env steps before the penalty starts (the reference phase).
        phase_steps: env steps per agent per iteration (to know which iterations are the last ``window``).
        reference: a given reference (then nothing is measured before the start).
    """

    def __init__(
        self,
        floor: float,
        start_steps: int,
        phase_steps: int,
        reference: float | None = None,
        *,
        lam0: float = 0.01,
        lam_min: float = 1e-4,
        lam_max: float = 1.0,
        kp: float = 2.0,
        ki: float = 1.0,
        window: int = 5,
        max_gap: float = 0.25,
    ) -> None:
        if not 0 < floor <= 1:
            raise ValueError(f"floor must be in (0, 1], got {floor}")
        if not 0 < lam_min <= lam0 <= lam_max:
            raise ValueError(f"need 0 < lam_min <= lam0 <= lam_max, got {lam_min}, {lam0}, {lam_max}")
        self.floor, self.start_steps, self.phase_steps = floor, start_steps, phase_steps
        self.lam0, self.lam_min, self.lam_max, self.kp, self.ki, self.window = lam0, lam_min, lam_max, kp, ki, window
        self.max_gap = max_gap
        self.given_reference = reference
        self.reference: float | None = reference
        self.history: list[float] = []  # the measure in the last `window` pre-start iterations
        self.integral = 0.0
        self.lam = lam0  # the multiplier once the penalty has started
        self.started = start_steps <= 0

    @property
    def value(self) -> float:
        """λ for the coming steps: 0 before the penalty starts, the multiplier after."""
        return self.lam if self.started else 0.0

    @property
    def target(self) -> float | None:
        return None if self.reference is None else self.floor * self.reference

    def wants_measure(self, steps: int) -> bool:
        """Whether the iteration that ended at ``steps`` env steps needs the task measured."""
        if self.started or steps >= self.start_steps:
            return True
        return self.given_reference is None and steps > self.start_steps - self.window * self.phase_steps

    def update(self, task: float | None, steps: int) -> dict[str, float]:
        """Take the measure of the iteration that ended at ``steps``; set λ for the next one; the row's metrics."""
        lam_used = self.value
        if not self.started:
            if task is not None and self.given_reference is None:
                self.history = (self.history + [task])[-self.window :]
            if steps < self.start_steps:
                return self._metrics(lam_used, task)
            self.started = True  # the next iteration is the first with the penalty
            if self.reference is None:
                self.reference = float(np.mean(self.history)) if self.history else (task or 0.0)
            return self._metrics(lam_used, task)
        assert self.reference is not None and task is not None
        gap = (task - self.floor * self.reference) / max(abs(self.reference), 1e-8)
        gap = min(max(gap, -self.max_gap), self.max_gap)  # one noisy measure moves log λ by at most (K_p + K_i)·max_gap
        log0, lo, hi = math.log(self.lam0), math.log(self.lam_min), math.log(self.lam_max)
        # anti-windup: the integral can only go as far as λ's bounds make useful
        self.integral = min(max(self.integral + gap, (lo - log0) / self.ki - 1.0), (hi - log0) / self.ki + 1.0)
        self.lam = math.exp(min(max(log0 + self.kp * gap + self.ki * self.integral, lo), hi))
        out = self._metrics(lam_used, task)
        out["task_floor/gap"] = gap
        return out

    def _metrics(self, lam_used: float, task: float | None) -> dict[str, float]:
        out = {"power/lambda": lam_used, "task_floor/floor": self.floor}
        if task is not None:
            out["task_floor/task"] = task
        if self.reference is not None:
            out["task_floor/reference"] = self.reference
            out["task_floor/target"] = self.floor * self.reference
        return out

    def summary(self) -> dict[str, Any]:
        """What ``eval.json`` records: the floor, the reference, the target and the final λ."""
        return {
            "floor": self.floor,
            "reference": self.reference,
            "target": self.target,
            "lambda": self.value,
            "reference_from": "given" if self.given_reference is not None else "pre-penalty phase",
        }

    def state_dict(self) -> dict[str, Any]:
        return {
            "reference": self.reference,
            "history": list(self.history),
            "integral": self.integral,
            "lam": self.lam,
            "started": self.started,
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.reference = state["reference"]
        self.history = list(state["history"])
        self.integral = float(state["integral"])
        self.lam = float(state["lam"])
        self.started = bool(state["started"])


class FloorTraining:
    """A run's task floor in training: the multiplier, its measure's own generator and its TensorBoard log.

    ``value`` is the λ source the methods' hooks read (:class:`prcli.train.ego_context.LambdaRamp`).
    """

    def __init__(self, floor: TaskFloor, game: Game, actors: Mapping[int, Actor], seed: int) -> None:
        self.floor, self.game, self.actors = floor, game, actors
        self.rng = np.random.default_rng([seed, 7919])  # its own: fixed-λ runs draw nothing more
        self.logger: Any = None

    @property
    def value(self) -> float:
        return self.floor.value

    def open_log(self, folder: Path, steps: int) -> None:
        """λ, the reference and the target per iteration in TensorBoard (``logs/task_floor/``), cut back to ``steps``."""
        from stable_baselines3.common.logger import Logger, TensorBoardOutputFormat

        from prcli.train.logs import merge_event_files

        folder.mkdir(parents=True, exist_ok=True)
        merge_event_files(folder, steps)
        self.logger = Logger(str(folder), [TensorBoardOutputFormat(str(folder))])

    def close_log(self, folder: Path) -> None:
        from prcli.train.logs import merge_event_files

        if self.logger is not None:
            self.logger.close()
            self.logger = None
        merge_event_files(folder)

    def update(self, steps: int) -> dict[str, float]:
        """Measure the team's task (when the floor needs it), set λ for the next iteration; the row's metrics."""
        task = team_task(self.game, self.actors, self.rng) if self.floor.wants_measure(steps) else None
        metrics = self.floor.update(task, steps)
        if self.logger is not None:
            for key, value in metrics.items():
                self.logger.record(key, value)
            self.logger.dump(steps)
        return metrics

    def state_dict(self) -> dict[str, Any]:
        """The multiplier's state and the measure's generator: a resumed run continues exactly."""
        return {**self.floor.state_dict(), "rng": self.rng.bit_generator.state}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        self.floor.load_state_dict(state)
        if "rng" in state:  # (checkpoints of the first floor runs have none)
            self.rng.bit_generator.state = state["rng"]

    def summary(self) -> dict[str, Any]:
        return self.floor.summary()


def team_task(game: Game, actors: Mapping[int, Actor], rng: np.random.Generator, episodes: int = 16) -> float:
    """The floor's measure: ``min(determinised, mean of sampled)`` team task return from the start states."""
    from prcli.evaluate.rollout import sampled_returns

    det = sampled_returns(game, actors, [game.sample_initial(rng)], rng, deterministic=True)
    sampled = sampled_returns(game, actors, [game.sample_initial(rng) for _ in range(episodes)], rng, deterministic=False)
    return float(min(det.mean(), sampled.mean()))
