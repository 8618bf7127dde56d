"""Stress tests (beyond the paper): every ego's return when one co-player misbehaves, and k-step power.

Per episode, one co-player ``j`` of ego ``i`` (uniform over ``i``'s co-players, or a fixed one) is
faulty, with a fault model from ``configs/faults.yaml`` (plain data; add your own):

* ``random`` (``prob`` q): at each step ``j``'s action is replaced by a uniformly random one w.p. q;
* ``frozen`` (``action``, default ``STAY``): from a uniformly chosen step on, ``j`` plays ``action``;
* ``adversarial`` (``k``): for ``k`` steps from a uniformly chosen time ``j`` plays the k-step action
  sequence worst for ``i`` (exhaustive search; everyone else and the continuation on policy);
* ``learned`` (``k``): the same ``k`` steps played by the run's learned adversary
  ``models/adversary_<j>_vs_<i>.zip`` (greedy).

Fault times are uniform over ``range(horizon)``; a fault after the episode's end changes nothing.
We report the return without and with the fault, the (paired, per episode) drop, for timed faults
the worst case over fault times (``max_t`` of the drop), and for ``adversarial``/``learned`` the
k-step power ``Σ_t mean_j [V_i(s_t) − min_{b ∈ A_j^k} V_i(s_t | j plays b)]`` over the on-policy
trajectory (Definition 1 with a k-step deviation; for k = 1 exactly prcli's power).

Engine: :mod:`prcli.evaluate.engine` (all episodes, faults and branches in lock-step, one batched forward per
agent per level, identical nodes merged under determinised policies). Cost of adversarial-k per
episode: ``T · N(N−1) · Σ_{m≤k} |A_j|^m`` counterfactual steps plus on-policy continuations from
the ``|A_j|^k`` leaves of each search (until they merge), so it grows as ``|A_j|^k``. The search over every
fault time (for the worst case and the power) is most of it: ``search_times=False`` (``prcli stress
--drawn-time-only``) branches each episode at its drawn fault time alone, for the faulted return and the drop.
"""

from __future__ import annotations

import zlib
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, NamedTuple

import numpy as np
from pydantic import Field, ValidationError

from prcli.config_files import Strict, find_config, format_validation_error
from prcli.errors import PrcliError, unknown_choice
from prcli.evaluate.engine import BranchEngine, Mode, deviation_power
from prcli.exact.power import Aggregate, aggregate_power
from prcli.games.actors import Actor
from prcli.games.base import Game
from prcli.io import read_yaml_mapping

# ---------------------------------------------------------------- fault models (configs/faults.yaml)


class _Fault(Strict):
    coplayer: str | None = Field(None, description="The faulty agent; default: uniform over the ego's co-players.")
    description: str = Field("", description="Free text shown nowhere but in the file.")


class RandomFault(_Fault):
    """``j``'s action is replaced by a uniformly random one with probability ``prob`` at each step."""

    type: Literal["random"]
    prob: float = Field(0.1, ge=0, le=1, description="Replacement probability per step, in [0, 1].")


class FrozenFault(_Fault):
    """From a uniformly chosen step on, ``j`` plays ``action`` to the end."""

    type: Literal["frozen"]
    action: str = Field("STAY", description="The action j freezes on (a name of the game's actions).")


class AdversarialFault(_Fault):
    """For ``k`` steps from a uniformly chosen time, ``j`` plays the worst k-step sequence (exhaustive)."""

    type: Literal["adversarial"]
    k: int = Field(1, ge=1, description="Deviation length, 1 <= k <= horizon (1 = the paper's adversary).")


class LearnedFault(_Fault):
    """For ``k`` steps from a uniformly chosen time, ``j`` plays the run's learned adversary."""

    type: Literal["learned"]
    k: int = Field(1, ge=1, description="Steps the learned adversary plays, 1 <= k <= horizon.")


FaultModel = Annotated[RandomFault | FrozenFault | AdversarialFault | LearnedFault, Field(discriminator="type")]


class FaultsFile(Strict):
    """``configs/faults.yaml``: named fault models."""

    faults: dict[str, FaultModel] = Field(description="Fault model name -> {type, parameters}.")


def load_fault_models(path: Path | str = "faults") -> dict[str, FaultModel]:
    """The named fault models of a YAML file (``faults:`` mapping), validated all at once."""
    path = find_config(str(path)) if not Path(path).is_file() else Path(path)
    data = read_yaml_mapping(path, "fault config")
    try:
        return FaultsFile.model_validate(data).faults
    except ValidationError as e:
        raise PrcliError(f"{path}: {format_validation_error(e)}") from None


def select_faults(
    catalog: Mapping[str, FaultModel],
    names: Sequence[str],
    *,
    prob: float | None = None,
    k: int | None = None,
    action: str | None = None,
    coplayer: str | None = None,
) -> list[tuple[str, FaultModel]]:
    """The named models with CLI overrides applied (each override must apply to one of them)."""
    if prob is not None and not 0 <= prob <= 1:
        raise PrcliError(f"--prob must be in [0, 1], got {prob}")
    if k is not None and k < 1:
        raise PrcliError(f"--k must be >= 1, got {k}")
    out = []
    for name in names:
        if name not in catalog:
            raise unknown_choice("fault model", name, catalog)
        out.append((name, catalog[name]))
    for opt, key, value in [("--prob", "prob", prob), ("--k", "k", k), ("--action", "action", action)]:
        if value is None:
            continue
        if not any(key in type(m).model_fields for _, m in out):
            raise PrcliError(f"{opt} does not apply to fault models {list(names)}; it sets '{key}' of {_TYPES_WITH[key]} faults")
        out = [(n, m.model_copy(update={key: value}) if key in type(m).model_fields else m) for n, m in out]
    if coplayer is not None:
        out = [(n, m.model_copy(update={"coplayer": coplayer})) for n, m in out]
    return out


_TYPES_WITH = {"prob": "random", "k": "adversarial/learned", "action": "frozen"}

# ---------------------------------------------------------------- stress tests


class RunPolicies(NamedTuple):
    """One seed's policies: every agent's actor and the learned adversaries ``(ego, coplayer) -> Actor``."""

    label: str
    actors: Mapping[int, Actor]
    adversaries: Mapping[tuple[int, int], Actor] = {}


@dataclass
class EgoStress:
    """One ego under one fault model; each entry is ``{mean, std, std_runs, min, max}`` over episodes×runs."""

    fault_free: dict[str, float]
    faulted: dict[str, float]
    drop: dict[str, float]
    worst_over_times: dict[str, float] | None = None  # min over fault times of the ego's return
    worst_drop: dict[str, float] | None = None
    power: dict[str, float] | None = None  # k-step power (adversarial), or what the learned adversary achieves


@dataclass
class FaultReport:
    """The results of one fault model for every ego it applies to."""

    name: str
    params: dict[str, Any]
    egos: dict[str, EgoStress] = field(default_factory=dict)


@dataclass
class StressResult:
    """``prcli stress --json``."""

    game: str
    runs: list[str]
    episodes: int
    seed: int
    deterministic: bool
    engine: str
    faults: list[FaultReport]
    cost: dict[str, int]
    search_times: bool = True  # False: branched only at the drawn fault times (no worst case over times, no power)

    def to_json(self) -> dict[str, Any]:
        """A plain JSON-able dict."""
        return asdict(self)


class _Plan(NamedTuple):
    name: str
    model: Any
    egos: list[int]
    coplayers: dict[int, list[int]]
    frozen: dict[int, int]  # frozen action id per possible faulty agent


def _plan(game: Game, name: str, model: Any, runs: Sequence[RunPolicies], problems: list[str]) -> _Plan:
    """Resolve a fault model against the game, appending every problem to ``problems``."""
    n = game.num_agents
    fixed = None
    if model.coplayer is not None:
        try:
            fixed = game.agent_index(model.coplayer)
        except PrcliError as e:
            problems.append(f"fault {name!r}: {e}")
    egos = [i for i in range(n) if i != fixed]
    cops = {i: [fixed] if fixed is not None else game.coplayers(i) for i in egos}
    faulty = sorted({j for js in cops.values() for j in js})
    k = getattr(model, "k", 1)
    if not 1 <= k <= game.horizon:
        problems.append(f"fault {name!r}: k must be between 1 and the horizon of {game.name} ({game.horizon}), got {k}")
    frozen: dict[int, int] = {}
    lacking: dict[tuple[str, ...], list[str]] = defaultdict(list)  # action names -> agents without the action
    for j in faulty if model.type == "frozen" else []:
        names = game.action_names(j)
        if model.action in names:
            frozen[j] = names.index(model.action)
        else:
            lacking[names].append(game.agents[j])
    for names, agents in lacking.items():
        problems.append(
            f"fault {name!r}: {game.name} has no action {model.action!r} for {', '.join(agents)}; "
            f"expected one of {list(names)} (choose one with --action)"
        )
    for run in runs if model.type == "learned" else []:
        missing = [
            f"adversary_{game.agents[j]}_vs_{game.agents[i]}" for i in egos for j in cops[i] if (i, j) not in run.adversaries
        ]
        if missing:
            problems.append(f"fault {name!r}: {run.label} has no learned adversary {missing[0]} (a run directory's models/)")
    return _Plan(name, model, egos, cops, frozen)


_POWER_TYPES = ("adversarial", "learned")  # faults whose k-step power is reported


def _mode(plan: _Plan, ego: int, j: int) -> Mode:
    m = plan.model
    if m.type == "frozen":
        return ("frozen", j, plan.frozen[j])
    return ("adv" if m.type == "adversarial" else "learned", ego, j, m.k)


def _draw(plan: _Plan, game: Game, episodes: int, rng: np.random.Generator) -> dict[tuple[int, int], tuple[int, int, Mode]]:
    """Per (episode, ego): the faulty co-player, the fault's start time and its mode (None: no fault)."""
    out: dict[tuple[int, int], tuple[int, int, Mode]] = {}
    h = game.horizon
    for e in range(episodes):
        for i in plan.egos:
            j = plan.coplayers[i][int(rng.integers(len(plan.coplayers[i])))]
            if plan.model.type == "random":
                hit = np.flatnonzero(rng.random(h) < plan.model.prob)
                acts = rng.integers(game.num_actions(j), size=h)
                entries = tuple((int(t), int(acts[t])) for t in hit)
                out[(e, i)] = (entries[0][0] if entries else 0, j, ("sched", j, entries) if entries else None)
            else:
                out[(e, i)] = (int(rng.integers(h)), j, _mode(plan, i, j))
    return out


def _evaluate_run(
    game: Game,
    run: RunPolicies,
    plans: Sequence[_Plan],
    *,
    episodes: int,
    seed: int,
    index: int,
    deterministic: bool,
    search_times: bool = True,
) -> tuple[list[dict[int, dict[str, np.ndarray]]], BranchEngine]:
    """Per plan, per ego: per-episode arrays ``fault_free, drop[, worst_drop, power]`` of one run.

    ``search_times``: also branch at every fault time, for ``worst_drop`` and the k-step ``power`` (without it,
    only each episode's drawn fault time is branched: about ``horizon`` times fewer branches).
    """
    h = game.horizon
    draws = [_draw(p, game, episodes, np.random.default_rng([seed, index, zlib.crc32(p.name.encode())])) for p in plans]
    requests: dict[int, list[tuple[int, Mode]]] = defaultdict(list)
    for plan, drawn in zip(plans, draws, strict=True):
        for (e, i), (t0, j, mode) in drawn.items():
            requests[t0].append((e, mode))
            if plan.model.type == "random" or not search_times:
                continue
            searched = plan.coplayers[i] if plan.model.type in _POWER_TYPES else [j]  # power: every co-player
            for t in range(h):  # the worst case over fault times
                requests[t].extend((e, _mode(plan, i, jj)) for jj in searched)
    rng = np.random.default_rng([seed, index])
    engine = BranchEngine(game, run.actors, rng, adversaries=run.adversaries, deterministic=deterministic)
    engine.run([game.sample_initial(rng) for _ in range(episodes)], requests)
    out = []
    for plan, drawn in zip(plans, draws, strict=True):
        per_ego: dict[int, dict[str, np.ndarray]] = {}
        for i in plan.egos:
            ff = [v[i] if (v := engine.value(e, 0)) is not None else 0.0 for e in range(episodes)]
            drop = [engine.drop(e, t0, mode, i) for e in range(episodes) for t0, _, mode in [drawn[(e, i)]]]
            arrays = {"fault_free": np.array(ff), "drop": np.array(drop)}
            if plan.model.type != "random" and search_times:
                worst = [max(engine.drop(e, t, _mode(plan, i, drawn[(e, i)][1]), i) for t in range(h)) for e in range(episodes)]
                arrays["worst_drop"] = np.array(worst)
            if plan.model.type in _POWER_TYPES and search_times:
                # the fault branches' drops are V_i(s_t) − V_i(s_t | j's worst deviation): one_step_power per (t, j)
                cops = plan.coplayers[i]
                drops = np.array(
                    [[[engine.drop(e, t, _mode(plan, i, j), i) for j in cops] for t in range(h)] for e in range(episodes)]
                )
                arrays["power"] = np.array([sum(aggregate_power(drops[e], "mean")) for e in range(episodes)])
            per_ego[i] = arrays
        out.append(per_ego)
    return out, engine


def _stat(x: np.ndarray) -> dict[str, float]:
    """``x`` of shape (runs, episodes)."""
    r = {"mean": x.mean(), "std": x.std(), "std_runs": x.mean(axis=1).std(), "min": x.min(), "max": x.max()}
    return {k: round(float(v), 10) + 0.0 for k, v in r.items()}


def stress_test(
    game: Game,
    runs: Sequence[RunPolicies],
    faults: Sequence[tuple[str, FaultModel]],
    *,
    episodes: int = 100,
    seed: int = 0,
    deterministic: bool = True,
    search_times: bool = True,
) -> StressResult:
    """Every fault model on every run (= seed), ``episodes`` lock-step episodes each.

    ``search_times=False`` branches only at each episode's drawn fault time: the faulted return and the drop,
    without the worst case over fault times and the k-step power, for about ``1/horizon`` of the branches.

    Raises:
        PrcliError: a fault model that does not fit the game or the runs (all problems in one message).
    """
    if episodes < 1:
        raise PrcliError(f"--episodes must be >= 1, got {episodes}")
    if not runs:
        raise PrcliError("no runs to stress-test")
    problems: list[str] = []
    plans = [_plan(game, name, model, runs, problems) for name, model in faults]
    if problems:
        raise PrcliError("; ".join(problems))
    per_run, cost = [], {"nodes": 0, "forwards": 0, "transitions": 0}
    for index, run in enumerate(runs):
        arrays, engine = _evaluate_run(
            game, run, plans, episodes=episodes, seed=seed, index=index, deterministic=deterministic, search_times=search_times
        )
        per_run.append(arrays)
        cost = {"nodes": cost["nodes"] + engine.num_nodes, "forwards": cost["forwards"] + engine.forwards,
                "transitions": cost["transitions"] + engine.transitions}  # fmt: skip
    reports = []
    for f, plan in enumerate(plans):
        report = FaultReport(plan.name, plan.model.model_dump(exclude={"description"}))
        for i in plan.egos:
            a = {key: np.stack([r[f][i][key] for r in per_run]) for key in per_run[0][f][i]}
            ego = EgoStress(_stat(a["fault_free"]), _stat(a["fault_free"] - a["drop"]), _stat(a["drop"]))
            if "worst_drop" in a:
                ego.worst_over_times, ego.worst_drop = _stat(a["fault_free"] - a["worst_drop"]), _stat(a["worst_drop"])
            if "power" in a:
                ego.power = _stat(a["power"])
            report.egos[game.agents[i]] = ego
        reports.append(report)
    shared = deterministic and game.deterministic_transitions
    return StressResult(
        game.name, [r.label for r in runs], episodes, seed, deterministic, "shared" if shared else "sampled", reports, cost,
        search_times,
    )


def k_step_power(
    game: Game,
    actors: Mapping[int, Actor],
    k: int,
    *,
    aggregate: Aggregate = "mean",
    deterministic: bool = True,
    episodes: int = 1,
    seed: int = 0,
) -> np.ndarray:
    """Every agent's ``Σ_t aggregate_j power_k(i, j | s_t)`` on policy, mean over episodes (k = 1: Def. 1)."""
    if not 1 <= k <= game.horizon:
        raise PrcliError(f"k must be between 1 and the horizon of {game.name} ({game.horizon}), got {k}")
    rng = np.random.default_rng(seed)
    starts = [game.sample_initial(rng) for _ in range(episodes)]
    _, per_step = deviation_power(game, actors, starts, rng, k=k, aggregate=aggregate, deterministic=deterministic)
    return per_step.sum(axis=1).mean(axis=0)
