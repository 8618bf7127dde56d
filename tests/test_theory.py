"""Theorem 2 and SBPR checked against exact evaluators, and the pure PRE finder (see docs/theory.md).

Relations asserted (U_task = V, U_power = -Σ_t γ^t E[P(s_t)], H = remaining steps, mean aggregate):

* p-adversarial game (Def. 4):  U^{p-adv}(s) = V(s) + (p / H(s)) U_power(s)   exactly, any γ ≤ 1;
  so Theorem 2's "λ = p" holds only for H = 1, and U^{p-adv} - U_{λ=p} = p (1 - 1/H) (-U_power) ≥ 0.
* SBPR's game:  W(s) = E[r + γ W(s')] - p P^W(s)  exactly (PR recursion with power against W), hence
  |mean_j W_j(s) - U_{λ=p}(s)| ≤ p² H (H - 1) / 2 · max power^W, with equality to U_{λ=p} at H = 1,
  and (2 players) gap = p² C(s0) + O(p³) with C given by `_sbpr_second_order`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from prcli.errors import PrcliError
from prcli.exact.adversarial_games import (
    SBPRGame,
    p_adversarial_value,
    reachable_states,
    remaining_steps,
    sbpr_value,
)
from prcli.exact.equilibrium import describe_policy, find_pure_pre
from prcli.exact.policies import DefaultPolicy, Policy, TabularPolicy, fixed_actions
from prcli.exact.power import ExactPower, joint_actions
from prcli.games import MarkovGame, MatrixGame, load_game, random_markov_game

EXACT = 1e-9


def _random_setup(
    seed: int, n_agents: int, n_states: int, n_actions: int, horizon: int, integer: bool = False
) -> tuple[MarkovGame, TabularPolicy]:
    rng = np.random.default_rng(seed)
    game = random_markov_game(
        rng, n_agents=n_agents, n_states=n_states, n_actions=n_actions, horizon=horizon, integer_rewards=integer
    )
    table = {}
    for t, s, i in itertools.product(range(horizon), range(n_states), range(n_agents)):
        probs = rng.dirichlet(np.ones(n_actions))
        if rng.random() < 0.2:  # some deterministic rows: supports of every size get exercised
            probs = np.eye(n_actions)[rng.integers(n_actions)]
        table[(i, (t, s))] = probs
    return game, TabularPolicy(table, DefaultPolicy(game))


setups = st.builds(
    _random_setup,
    seed=st.integers(0, 2**32 - 1),
    n_agents=st.integers(2, 3),
    n_states=st.integers(2, 3),
    n_actions=st.integers(2, 3),
    horizon=st.integers(1, 3),
    integer=st.booleans(),
)
probabilities = st.floats(0.0, 1.0)
discounts = st.sampled_from([1.0, 0.8])


def _mixed_override(policy: Policy, agent: int, probs_at: dict) -> TabularPolicy:  # type: ignore[type-arg]
    return TabularPolicy({(agent, s): p for s, p in probs_at.items()}, policy)


# --- T = 1: both adversarial games equal the regularised objective with λ = p ------------------------


@settings(max_examples=50, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_agents=st.integers(2, 3),
    n_actions=st.integers(2, 3),
    p=probabilities,
    gamma=discounts,
    ego=st.integers(0, 2),
)
def test_one_step_adversarial_games_equal_objective_with_lambda_p(
    seed: int, n_agents: int, n_actions: int, p: float, gamma: float, ego: int
) -> None:
    game, policy = _random_setup(seed, n_agents, 3, n_actions, horizon=1)
    ego = ego % n_agents
    objective = ExactPower(game, policy, gamma).objective((0, 0), ego, p)
    assert abs(p_adversarial_value(game, policy, (0, 0), ego, p, gamma) - objective) <= EXACT
    assert abs(sbpr_value(game, policy, (0, 0), ego, p, gamma) - objective) <= EXACT


@pytest.mark.parametrize("name", ["attack_defense", "larger_attack_defense", "all_equally_bad"])
@pytest.mark.parametrize("p", [0.0, 0.3, 1.0])
def test_one_step_matrix_games_equal_objective(name: str, p: float) -> None:
    game = load_game(name)
    for ego, a in itertools.product(range(2), range(game.num_actions(0))):
        policy = fixed_actions(game, {ego: a})
        objective = ExactPower(game, policy).objective(0, ego, p)
        assert abs(p_adversarial_value(game, policy, 0, ego, p) - objective) <= EXACT
        assert abs(sbpr_value(game, policy, 0, ego, p) - objective) <= EXACT


def test_attack_defense_closed_form() -> None:
    game = load_game("attack_defense")
    x = fixed_actions(game, {0: 0})  # ego plays X against an on-policy X: U = 3 - 3p
    assert p_adversarial_value(game, x, 0, 0, 0.25) == pytest.approx(3 - 3 * 0.25, abs=EXACT)
    assert sbpr_value(game, x, 0, 0, 0.25) == pytest.approx(3 - 3 * 0.25, abs=EXACT)


# --- T > 1, p-adversarial game: exactly U_task + (p / H) U_power -------------------------------------


@settings(max_examples=100, deadline=None)
@given(setup=setups, p=probabilities, gamma=discounts, ego=st.integers(0, 2), start=st.integers(0, 2))
def test_p_adversarial_value_is_task_plus_p_over_h_power(
    setup: tuple[MarkovGame, TabularPolicy], p: float, gamma: float, ego: int, start: int
) -> None:
    game, policy = setup
    ego = ego % game.num_agents
    ev = ExactPower(game, policy, gamma)
    for state in [(0, 0), (min(1, game.horizon - 1), start % len(game.states))]:
        h = remaining_steps(game, state)
        assert h == game.horizon - state[0]
        value = p_adversarial_value(game, policy, state, ego, p, gamma)
        assert abs(value - (ev.value(state, ego) + p / h * ev.power_utility(state, ego))) <= EXACT
        # the gap to Theorem 2's λ = p is p (1 - 1/H) Σ_t γ^t E[power] >= 0: the game penalises power less
        gap = value - ev.objective(state, ego, p)
        assert abs(gap - p * (1 - 1 / h) * -ev.power_utility(state, ego)) <= EXACT
        assert gap >= -EXACT


@settings(max_examples=30, deadline=None)
@given(setup=setups, p=probabilities, gamma=discounts)
def test_p_adversarial_value_matches_brute_force_adversaries(
    setup: tuple[MarkovGame, TabularPolicy], p: float, gamma: float
) -> None:
    # independent of the recursion: for each step τ and co-player j, search every deterministic
    # adversary at the time-τ states and evaluate the deviated policy with ExactPower
    game, policy = setup
    assume(game.num_actions(1) ** len(game.states) <= 27)
    ego = 0
    attacked = []
    for tau, j in itertools.product(range(game.horizon), range(1, game.num_agents)):
        states = [(tau, s) for s in range(len(game.states))] if tau else [(0, 0)]
        best = math.inf
        for actions in itertools.product(range(game.num_actions(j)), repeat=len(states)):
            onehots = {s: np.eye(game.num_actions(j))[a] for s, a in zip(states, actions, strict=True)}
            best = min(best, ExactPower(game, _mixed_override(policy, j, onehots), gamma).value((0, 0), ego))
        attacked.append(best)
    expected = (1 - p) * ExactPower(game, policy, gamma).value((0, 0), ego) + p * float(np.mean(attacked))
    assert abs(p_adversarial_value(game, policy, (0, 0), ego, p, gamma) - expected) <= EXACT


# --- T > 1, SBPR's game: the PR recursion against W itself, O(p²) from U_task + p U_power -----------


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_states=st.integers(2, 3),
    n_actions=st.integers(2, 3),
    horizon=st.integers(1, 2),
    p=probabilities,
    gamma=discounts,
)
def test_sbpr_value_matches_brute_force_adversaries(
    seed: int, n_states: int, n_actions: int, horizon: int, p: float, gamma: float
) -> None:
    # independent of the recursion: with a fixed deterministic adversary σ, SBPR's game is the original
    # game with j playing (1 - p) π_j + p σ at every step; the optimal adversary minimises over σ
    game, policy = _random_setup(seed, 2, n_states, n_actions, horizon)
    states = [s for s in reachable_states(game) if not game.is_terminal(s)]
    assume(n_actions ** len(states) <= 81)
    sbpr = SBPRGame(game, policy, 0, 1, p, gamma)

    def value_against(sigma: dict) -> float:  # type: ignore[type-arg]
        mixed = {s: (1 - p) * policy.probs(1, s) + p * np.eye(n_actions)[a] for s, a in sigma.items()}
        return ExactPower(game, _mixed_override(policy, 1, mixed), gamma).value((0, 0), 0)

    brute = min(
        value_against(dict(zip(states, acts, strict=True))) for acts in itertools.product(range(n_actions), repeat=len(states))
    )
    assert abs(sbpr.value((0, 0)) - brute) <= EXACT
    assert abs(value_against({s: sbpr.adversary_action(s) for s in states}) - brute) <= EXACT
    assert abs(sbpr_value(game, policy, (0, 0), 0, p, gamma) - brute) <= EXACT


@settings(max_examples=100, deadline=None)
@given(setup=setups, p=probabilities, gamma=discounts, ego=st.integers(0, 2))
def test_sbpr_value_is_pr_recursion_against_itself_and_near_lambda_p(
    setup: tuple[MarkovGame, TabularPolicy], p: float, gamma: float, ego: int
) -> None:
    game, policy = setup
    ego = ego % game.num_agents
    ev = ExactPower(game, policy, gamma)
    h = game.horizon
    coplayers = ev.game.coplayers(ego)
    games = [SBPRGame(game, policy, ego, j, p, gamma) for j in coplayers]
    states = reachable_states(game)
    for w, state in itertools.product(games, states):
        if game.is_terminal(state):
            continue
        # W(s) = E_π[r + γ W(s')] - p power^W(s)
        on_policy = math.fsum(pa * w.q_value(state, a) for pa, a in _joint(ev, state))
        assert abs(w.value(state) - (on_policy - p * w.power(state))) <= EXACT
    gap = sbpr_value(game, policy, (0, 0), ego, p, gamma) - ev.objective((0, 0), ego, p)
    max_power = max(w.power(s) for w in games for s in states)
    assert abs(gap) <= p**2 * h * (h - 1) / 2 * max_power + EXACT
    if h == 1:
        assert abs(gap) <= EXACT


def _joint(ev: ExactPower, state: object) -> list[tuple[float, tuple[int, ...]]]:
    return list(joint_actions(ev.dists(state)))


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_agents=st.integers(2, 3),
    n_actions=st.integers(2, 3),
    horizon=st.integers(2, 3),
    gamma=discounts,
)
def test_sbpr_gap_shrinks_like_p_squared(seed: int, n_agents: int, n_actions: int, horizon: int, gamma: float) -> None:
    game, policy = _random_setup(seed, n_agents, 3, n_actions, horizon)
    ev = ExactPower(game, policy, gamma)

    def gap(p: float) -> float:
        return sbpr_value(game, policy, (0, 0), 0, p, gamma) - ev.objective((0, 0), 0, p)

    g1, g2, g3 = gap(1e-3), gap(5e-4), gap(2.5e-4)
    if abs(g1) < 1e-13:  # e.g. no co-player ever has power: no second-order term either
        assert abs(g2) < 1e-13 and abs(g3) < 1e-13
        return
    # gap = C p² + D p³ + O(p⁴) with no linear term: gap/p² is affine in p, so halving p halves its change
    # (a linear term L would make gap/p² ≈ L/p, whose change doubles). This also holds where C ≈ 0 and the
    # cubic term leads (a case hypothesis found: gap ratio 0.1 at seed 20241633, same on the old code).
    h1, h2, h3 = g1 / 1e-3**2, g2 / 5e-4**2, g3 / 2.5e-4**2
    d1, d2 = h2 - h1, h3 - h2
    assert abs(d2 - d1 / 2) <= 0.1 * abs(d1) + 1e-6 * max(1.0, abs(h1))


def _sbpr_second_order(game: MarkovGame, policy: Policy, gamma: float) -> float:
    """C(s0) with C(s) = γ E_π[C(s')] - γ κ(s): SBPR's gap is p² C(s0) + O(p³) (2 players, docs/theory.md)."""
    ev = ExactPower(game, policy, gamma)

    def future_power(state: object, dists: list[np.ndarray]) -> float:
        return math.fsum(
            pa * o.prob * ev.power_utility(o.next_state, 0) for pa, a in joint_actions(dists) for o in game.transition(state, a)
        )

    def c(state: object) -> float:
        if game.is_terminal(state):
            return 0.0
        dists = ev.dists(state)
        attacked = list(dists)
        attacked[1] = np.eye(game.num_actions(1))[int(np.argmin(ev.deviation_values(state, 0, 1)))]
        kappa = future_power(state, dists) - future_power(state, attacked)
        cont = math.fsum(pa * o.prob * c(o.next_state) for pa, a in joint_actions(dists) for o in game.transition(state, a))
        return gamma * (cont - kappa)

    return c((0, 0))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_actions=st.integers(2, 3), horizon=st.integers(2, 3), gamma=discounts)
def test_sbpr_gap_leading_term(seed: int, n_actions: int, horizon: int, gamma: float) -> None:
    game, policy = _random_setup(seed, 2, 3, n_actions, horizon)
    p = 1e-4
    gap = sbpr_value(game, policy, (0, 0), 0, p, gamma) - ExactPower(game, policy, gamma).objective((0, 0), 0, p)
    assert abs(gap / p**2 - _sbpr_second_order(game, policy, gamma)) <= 1e-4


def test_two_step_trust_gaps_are_nonzero() -> None:
    # Theorem 2's λ = p fails for both games once T > 1 (numbers quoted in docs/theory.md)
    game = load_game("two_step_trust")
    policy = DefaultPolicy(game)
    ev = ExactPower(game, policy)
    start, p = (0, 0), 0.5
    assert ev.value(start, 0) == pytest.approx(1.175)
    assert -ev.power_utility(start, 0) == pytest.approx(0.475)
    assert p_adversarial_value(game, policy, start, 0, p) == pytest.approx(1.175 - 0.5 / 2 * 0.475)
    assert p_adversarial_value(game, policy, start, 0, p) - ev.objective(start, 0, p) == pytest.approx(0.11875)
    assert sbpr_value(game, policy, start, 0, p) - ev.objective(start, 0, p) == pytest.approx(0.0625)


# --- argument checks ---------------------------------------------------------------------------------


def test_adversarial_games_reject_bad_arguments() -> None:
    game = load_game("attack_defense")
    policy = DefaultPolicy(game)
    with pytest.raises(PrcliError, match="p must be <= 1.0, got 1.5"):
        p_adversarial_value(game, policy, 0, 0, 1.5)
    with pytest.raises(PrcliError, match="ego must be an agent index in \\[0, 1\\], got 2"):
        sbpr_value(game, policy, 0, 2, 0.1)
    with pytest.raises(PrcliError, match="gamma must be in \\[0, 1\\], got 2"):
        sbpr_value(game, policy, 0, 0, 0.1, gamma=2.0)
    with pytest.raises(PrcliError, match="coplayer must be an agent index other than ego 0"):
        SBPRGame(game, policy, 0, 0, 0.1)


def test_remaining_steps_of_generic_games() -> None:
    matrix = load_game("attack_defense")
    assert remaining_steps(matrix, 0) == 1 and remaining_steps(matrix, 1) == 0
    trust = load_game("two_step_trust")
    assert [remaining_steps(trust, (t, 0)) for t in range(3)] == [2, 1, 0]

    class Loop(MatrixGame):
        def transition(self, state, joint_action):  # type: ignore[no-untyped-def]
            return [o._replace(next_state=0) for o in super().transition(state, joint_action)]

    loop = Loop("loop", ("a", "b"), (("x",), ("x",)), np.zeros((1, 1, 2)))
    with pytest.raises(PrcliError, match="transition cycle"):
        remaining_steps(loop, 0)


# --- pure power-regularising equilibria --------------------------------------------------------------


def test_attack_defense_pre_switches_from_x_to_y() -> None:
    game = load_game("attack_defense")
    low = find_pure_pre(game, 0.0)
    assert low.found and low.definitive and low.values == pytest.approx((3.0, 3.0))
    assert describe_policy(game, low) == {"player_0": {"start": "X"}, "player_1": {"start": "X"}}
    high = find_pure_pre(game, 0.5)
    assert high.found and high.values == pytest.approx((2.0, 2.0))
    assert describe_policy(game, high) == {"player_0": {"start": "Y"}, "player_1": {"start": "Y"}}
    assert "found a pure 0.5-power-regularising equilibrium" in high.message


def test_matching_pennies_has_no_pure_pre() -> None:
    payoffs = np.array([[[1, -1], [-1, 1]], [[-1, 1], [1, -1]]], dtype=float)
    game = MatrixGame("pennies", ("a", "b"), (("H", "T"), ("H", "T")), payoffs)
    result = find_pure_pre(game, 0.0)
    assert not result.found and result.definitive and result.failed_state == 0
    assert result.policy is None and describe_policy(game, result) == {"a": {}, "b": {}}
    assert "no pure PRE exists" in result.message


def _hedge_game() -> MatrixGame:
    # player b's L or R wipes out a's payoff on A or B respectively; b plays N (its only reward)
    payoffs = np.zeros((2, 3, 2))
    payoffs[0, :, 0] = [2, 0, 2]
    payoffs[1, :, 0] = [0, 2, 2]
    payoffs[:, 2, 1] = 1
    return MatrixGame("hedge", ("a", "b"), (("A", "B"), ("L", "R", "N")), payoffs)


def test_mixed_deviation_that_beats_every_pure_one_rules_out_pure_pre() -> None:
    game = _hedge_game()
    assert find_pure_pre(game, 0.0).found
    result = find_pure_pre(game, 0.5)
    assert not result.found and result.definitive
    # independent check: at (A, N) no pure action of a improves on 2(1-λ) = 1, but a 50/50 mix gives 1.5
    for a in range(2):
        ev = ExactPower(game, fixed_actions(game, {0: a, 1: 2}))
        assert ev.objective(0, 0, 0.5) == pytest.approx(1.0)
    mixed = TabularPolicy({(0, 0): np.array([0.5, 0.5])}, fixed_actions(game, {1: 2}))
    assert ExactPower(game, mixed).objective(0, 0, 0.5) == pytest.approx(1.5)


def test_selection_rule_ambiguity_is_reported_as_not_definitive() -> None:
    # state s1 (t=1) has two pure equilibria, (A,A) = (2.5, 0) (selected: larger sum) and (B,B) = (1, 1);
    # at s0, (H,H) leads to s1: with (A,A) the start is matching-pennies-like, with (B,B) (H,H) is stable
    n = 3
    P = np.zeros((n, 2, 2, n))
    P[:, :, :, 2] = 1.0
    P[0, 0, 0] = [0, 1, 0]
    R = np.zeros((n, 2, 2, 2))
    R[0, 0, 1], R[0, 1, 0], R[0, 1, 1] = [0, 0.5], [0, 0.5], [1, 0]
    R[1, 0, 0], R[1, 1, 1] = [2.5, 0], [1, 1]
    game = MarkovGame("ambiguous", ["p0", "p1"], [["a0", "a1"]] * 2, ["s0", "s1", "s2"], P, R, np.eye(n)[0], 2)
    result = find_pure_pre(game, 0.0)
    assert not result.found and not result.definitive and result.failed_state == (0, 0)
    assert (1, 1) in result.ambiguous_states and "selection rule" in result.message


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_agents=st.integers(2, 3),
    n_actions=st.integers(2, 3),
    horizon=st.integers(1, 2),
    lam=st.sampled_from([0.0, 0.2, 0.5]),
    aggregate=st.sampled_from(["mean", "sum", "max"]),
)
def test_found_pure_pre_survives_random_mixed_deviations(
    seed: int, n_agents: int, n_actions: int, horizon: int, lam: float, aggregate: str
) -> None:
    game, _ = _random_setup(seed, n_agents, 2, n_actions, horizon)
    result = find_pure_pre(game, lam, aggregate=aggregate)  # type: ignore[arg-type]
    assume(result.found)
    assert result.policy is not None
    rng = np.random.default_rng(seed)
    ev = ExactPower(game, result.policy, aggregate=aggregate)  # type: ignore[arg-type]
    grid = [np.array([x, 1 - x]) for x in np.linspace(0, 1, 21)] if n_actions == 2 else []
    for state in (s for s in reachable_states(game) if not game.is_terminal(s)):
        for i in range(n_agents):
            base = ev.objective(state, i, lam)
            for probs in [*grid, *rng.dirichlet(np.full(n_actions, 0.5), size=15)]:
                deviated = TabularPolicy({(i, state): probs}, result.policy)
                assert ExactPower(game, deviated, aggregate=aggregate).objective(state, i, lam) <= base + 1e-9  # type: ignore[arg-type]


def test_find_pure_pre_rejects_bad_arguments() -> None:
    game = load_game("attack_defense")
    with pytest.raises(PrcliError, match="lambda must be a finite number >= 0, got -1"):
        find_pure_pre(game, -1.0)
    with pytest.raises(PrcliError, match="unknown aggregate 'median'"):
        find_pure_pre(game, 0.1, aggregate="median")  # type: ignore[arg-type]
