"""The task-value net's TD(λ) targets (``power_value: task``, ``task_value_lambda``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prcli.train.task_value import lambda_returns


def test_lambda_one_is_the_monte_carlo_return_and_zero_is_td0() -> None:
    r = np.array([[1.0], [2.0], [3.0]])
    v = np.array([[10.0], [20.0], [99.0]])  # V(s_1), V(s_2), V(s_3); s_3 is terminal
    term = np.array([[False], [False], [True]])
    done = term.copy()
    g = 0.5
    mc = lambda_returns(r, v, term, done, g, 1.0)[:, 0]
    assert mc == pytest.approx([1 + g * 2 + g * g * 3, 2 + g * 3, 3])
    td0 = lambda_returns(r, v, term, done, g, 0.0)[:, 0]
    assert td0 == pytest.approx([1 + g * 10, 2 + g * 20, 3])


def test_truncation_and_rollout_end_bootstrap() -> None:
    r = np.array([[1.0, 1.0], [1.0, 1.0]])
    v = np.array([[4.0, 4.0], [8.0, 8.0]])
    term = np.array([[False, False], [False, False]])
    done = np.array([[True, False], [False, False]])  # env 0 truncated after step 0
    out = lambda_returns(r, v, term, done, 1.0, 1.0)
    assert out[0, 0] == pytest.approx(1 + 4)  # truncated: bootstrap from V(s_1), not from the next episode
    assert out[1, :] == pytest.approx([1 + 8, 1 + 8])  # the rollout's last step bootstraps
    assert out[0, 1] == pytest.approx(1 + 1 + 8)


@settings(max_examples=50, deadline=None)
@given(st.integers(1, 12), st.floats(0, 1), st.floats(0.1, 1), st.integers(0, 2**31 - 1))
def test_lambda_return_recursion(steps: int, lam: float, gamma: float, seed: int) -> None:
    """Against the forward-view definition: G^λ = (1−λ) Σ λ^{n−1} G^(n) + λ^{N−1} G^(N) within an un-ended rollout."""
    rng = np.random.default_rng(seed)
    r, v = rng.normal(size=(steps, 1)), rng.normal(size=(steps, 1))
    no = np.zeros((steps, 1), dtype=bool)
    got = lambda_returns(r, v, no, no, gamma, lam)[:, 0]
    for t in range(steps):
        horizon = steps - t

        def n_step(n: int, t: int = t) -> float:
            return float(sum(gamma**k * r[t + k, 0] for k in range(n)) + gamma**n * v[t + n - 1, 0])

        want = sum((1 - lam) * lam ** (n - 1) * n_step(n) for n in range(1, horizon)) + lam ** (horizon - 1) * n_step(horizon)
        assert got[t] == pytest.approx(want, rel=1e-9, abs=1e-9)
