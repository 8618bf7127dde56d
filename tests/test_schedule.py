"""``Schedule`` reproduces every ramp the trainer had before it, exactly (``==``, not approximately).

Each reference below is the old formula, written out as it was in its class (``LambdaRamp``, ``PenaltyRamp``,
``ShapingReward``, ``EntropySchedule``, ``TrainConfig.dr_prob_at``); the schedules are built from the config's
flat keys, as the trainer builds them.
"""

from __future__ import annotations

from functools import cache
from types import SimpleNamespace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prcli.games import Game, load_game
from prcli.train.callbacks import EntropySchedule
from prcli.train.config import TrainConfig
from prcli.train.ego_context import LambdaRamp
from prcli.train.schedule import Schedule
from prcli.train.shaping import PenaltyRamp, ShapingReward

steps_ = st.integers(0, 10**7)
small = st.integers(0, 10**6)
level = st.floats(0.0, 100.0, allow_nan=False, allow_infinity=False)
prob = st.floats(0.0, 1.0, allow_nan=False)
rate = st.floats(1e-8, 1.0, allow_nan=False)


@cache
def _cfg() -> TrainConfig:
    return TrainConfig.model_validate({"env": "explosion"})


def _with(**update: object) -> TrainConfig:
    return _cfg().model_copy(update=update)


@cache
def _game(name: str) -> Game:
    return load_game(name)


# the old formulas


def old_lambda_weight(lam: float, ramp_steps: int, start_steps: int, steps: int) -> float:
    if steps < start_steps:
        return 0.0
    if ramp_steps <= 0:
        return lam
    return lam * min(1.0, (steps - start_steps) / ramp_steps)


def old_penalty_weight(ramp_steps: int, start: int, steps: int) -> float:
    if steps < start:
        return 0.0
    if ramp_steps == 0:
        return 1.0
    return min(1.0, (steps - start) / ramp_steps)


def old_shaping_weight(weight: float, anneal_steps: int, steps: int) -> float:
    return weight * max(0.0, 1.0 - steps / max(1, anneal_steps))


def old_linear(start: float, final: float, total: int, num_timesteps: int) -> float:
    frac = min(1.0, num_timesteps / max(1, total))
    return start + (final - start) * frac


def old_dr_prob(dr_prob: float, dr_prob_final: float | None, iterations: int, iteration: int) -> float:
    if dr_prob_final is None or iterations <= 1:
        return dr_prob
    frac = min(1.0, iteration / (iterations - 1))
    return dr_prob + (dr_prob_final - dr_prob) * frac


# each ramp through its schedule


@settings(max_examples=400, deadline=None)
@given(lam=level, ramp=small, start=small, steps=steps_)
def test_lambda_ramp_is_the_old_formula(lam: float, ramp: int, start: int, steps: int) -> None:
    ramp_hook = LambdaRamp(lam, _with(lambda_ramp_steps=ramp, lambda_ramp_start=start).lambda_schedule)
    ramp_hook.steps = steps
    assert ramp_hook.weight() == old_lambda_weight(lam, ramp, start, steps)
    assert ramp_hook.started() == (steps >= start)


@settings(max_examples=200, deadline=None)
@given(floor_lam=level, ramp=small, start=small, steps=steps_)
def test_lambda_ramp_ramps_a_task_floors_lambda(floor_lam: float, ramp: int, start: int, steps: int) -> None:
    """With a source, the schedule gives the factor and the source the level (read at every step)."""
    source = SimpleNamespace(value=floor_lam)
    ramp_hook = LambdaRamp(0.25, Schedule(start=start, ramp=ramp), source)
    ramp_hook.steps = steps
    assert ramp_hook.weight() == old_lambda_weight(floor_lam, ramp, start, steps)
    source.value = floor_lam / 2
    assert ramp_hook.weight() == old_lambda_weight(floor_lam / 2, ramp, start, steps)


def test_lambda_ramp_defaults_to_lambda_throughout() -> None:
    ramp_hook = LambdaRamp(0.4)
    assert ramp_hook.started() and ramp_hook.weight() == 0.4
    assert _cfg().lambda_schedule == Schedule()


@settings(max_examples=300, deadline=None)
@given(ramp=small, start=small, steps=steps_)
def test_penalty_ramp_is_the_old_formula(ramp: int, start: int, steps: int) -> None:
    schedule = _with(penalty_ramp_steps=ramp, penalty_ramp_start=start).penalty_schedule
    if ramp == 0 and start == 0:
        assert schedule is None  # the trainer adds no penalty ramp
        return
    assert schedule is not None
    hook = PenaltyRamp(_game("explosion"), schedule)
    hook.steps = steps
    assert hook.current_weight() == old_penalty_weight(ramp, start, steps)


@settings(max_examples=300, deadline=None)
@given(weight=st.floats(0.0, 10.0, allow_nan=False), anneal=st.integers(1, 10**6), steps=steps_)
def test_shaping_anneal_is_the_old_formula(weight: float, anneal: int, steps: int) -> None:
    schedule = _with(shaping=weight, shaping_anneal_steps=anneal).shaping_schedule
    if weight == 0:
        assert schedule is None
        return
    assert schedule is not None
    hook = ShapingReward(_game("close_pot_far_pot"), weight, schedule)
    hook.steps = steps
    assert hook.current_weight() == old_shaping_weight(weight, anneal, steps)


def _ppo(**update: object) -> object:
    return _cfg().ppo.model_copy(update=update)


@settings(max_examples=300, deadline=None)
@given(
    ent=level, ent_final=st.none() | level, lr=rate, lr_final=st.none() | rate,
    total=st.integers(1, 10**6), phase=st.integers(1, 10**5), n=steps_,
)
def test_entropy_and_learning_rate_schedules_are_the_old_formulas(
    ent: float, ent_final: float | None, lr: float, lr_final: float | None, total: int, phase: int, n: int
) -> None:
    cfg = _with(
        total_steps=total, agent_phase_steps=phase,
        ppo=_ppo(ent_coef=ent, ent_coef_final=ent_final, learning_rate=lr, learning_rate_final=lr_final),
    )
    callback = EntropySchedule(cfg.ent_coef_schedule, cfg.learning_rate_schedule)
    model = SimpleNamespace(num_timesteps=n, ent_coef="untouched", lr_schedule="untouched")
    callback.model = model  # type: ignore[assignment]
    callback._on_rollout_start()
    run_steps = cfg.iterations * cfg.phase_steps
    if ent_final is None:
        assert model.ent_coef == "untouched"
    else:
        assert model.ent_coef == old_linear(ent, ent_final, run_steps, n)
    if lr_final is None:
        assert model.lr_schedule == "untouched"
    else:
        assert model.lr_schedule(1.0) == old_linear(lr, lr_final, run_steps, n)  # type: ignore[operator]


@settings(max_examples=300, deadline=None)
@given(dr=prob, dr_final=st.none() | prob, total=st.integers(1, 200), iteration=st.integers(0, 300))
def test_dr_probability_is_the_old_formula(dr: float, dr_final: float | None, total: int, iteration: int) -> None:
    cfg = _with(total_steps=total, agent_phase_steps=1, dr_prob=dr, dr_prob_final=dr_final)
    assert cfg.iterations == total
    assert cfg.dr_prob_at(iteration) == old_dr_prob(dr, dr_final, cfg.iterations, iteration)
    schedule = cfg.dr_schedule
    assert (schedule is None) == (dr_final is None)
    if schedule is not None:
        assert schedule.value(iteration) == old_dr_prob(dr, dr_final, cfg.iterations, iteration)


def test_dr_probability_with_one_iteration_is_dr_prob() -> None:
    cfg = _with(total_steps=5, agent_phase_steps=10, dr_prob=0.3, dr_prob_final=0.9)
    assert cfg.iterations == 1
    assert cfg.dr_schedule == Schedule.constant(0.3)
    assert [cfg.dr_prob_at(k) for k in range(3)] == [0.3, 0.3, 0.3]


# the type itself


@given(start=small, ramp=st.integers(1, 10**6), a=level, b=level, steps=steps_)
def test_cosine_keeps_the_ends_and_stays_between_them(start: int, ramp: int, a: float, b: float, steps: int) -> None:
    cos = Schedule(start=start, ramp=ramp, initial=a, final=b, shape="cosine")
    # a + (b - a) * 1 is b up to rounding, as in the linear schedules the trainer had
    assert cos.value(start) == a and cos.value(start + ramp) == pytest.approx(b, abs=1e-12 * max(a, b, 1.0))
    assert min(a, b) - 1e-9 <= cos.value(steps) <= max(a, b) + 1e-9
    assert 0.0 <= cos.progress(steps) <= 1.0


def test_schedule_is_immutable_and_checked() -> None:
    s = Schedule(start=2, ramp=4, initial=1.0, final=3.0)
    assert [s.value(t) for t in range(0, 8, 2)] == [1.0, 1.0, 2.0, 3.0]
    with pytest.raises(AttributeError):
        s.start = 3  # type: ignore[misc]
    for bad in ({"ramp": -1}, {"start": -1}, {"shape": "exp"}):
        with pytest.raises(ValueError):
            Schedule(**bad)  # type: ignore[arg-type]
