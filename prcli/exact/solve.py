"""``prcli solve``: each pure ego action's task value, power and regularised objective, exactly.

For the ego's pure action ``a`` at the start state(s), with every other decision following the
game file's on-policy behaviour: ``task(a) = U_task``, ``power(a) = -U_power`` (Σ_t of aggregate
1-step adversarial power along the unrolled policy) and ``objective(a, λ) = task(a) - λ power(a)``.
Objectives are linear in λ, so the best action is piecewise constant; we return its breakpoints.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from prcli.errors import check_lambda
from prcli.exact.policies import DefaultPolicy, OverridePolicy, Policy
from prcli.exact.power import Aggregate, ExactPower
from prcli.exact.state_space import DEFAULT_MAX_STATES, StateSpace, bounded_state_space
from prcli.games.base import Game

TOL = 1e-9
#: deeper than this, values are computed leaves first (each evaluator call then recurses one step only)
RECURSION_SAFE_DEPTH = 50


@dataclass(frozen=True)
class ActionValue:
    """Task value and power of one pure ego action."""

    name: str
    task: float
    power: float

    def objective(self, lam: float) -> float:
        """``task - λ·power``."""
        return self.task - lam * self.power


@dataclass
class Solution:
    """Everything ``prcli solve`` reports for one game and ego."""

    game: str
    ego: str
    lambdas: list[float]
    lambda_max: float
    actions: list[ActionValue]
    switches: list[tuple[float, str, str]] = field(default_factory=list)
    pareto: list[str] = field(default_factory=list)

    def best(self, lam: float) -> ActionValue:
        """The best action at ``λ``: highest objective, ties to lower power, then file order."""
        return max(self.actions, key=lambda a: (round(a.objective(lam), 9), -round(a.power, 9)))

    def to_json(self) -> dict[str, Any]:
        """The JSON object of ``prcli solve --json``."""
        r = lambda x: round(x, 10) + 0.0  # noqa: E731 - hide float noise from enumeration; no -0.0
        return {
            "game": self.game,
            "ego": self.ego,
            "results": [
                {
                    "lambda": lam,
                    "best_action": self.best(lam).name,
                    "actions": [
                        {"name": a.name, "task": r(a.task), "power": r(a.power), "objective": r(a.objective(lam))}
                        for a in self.actions
                    ],
                }
                for lam in self.lambdas
            ],
            "lambda_max": self.lambda_max,
            "thresholds": [r(lam) for lam, _, _ in self.switches],
            "switches": [{"lambda": r(lam), "from": a, "to": b} for lam, a, b in self.switches],
            "pareto": self.pareto,
        }


def action_values(
    game: Game,
    ego: int,
    *,
    policy: Policy | None = None,
    gamma: float = 1.0,
    aggregate: Aggregate = "mean",
    space: StateSpace | None = None,
) -> list[ActionValue]:
    """Task value and power of each of ``ego``'s pure actions at the start state(s).

    ``space``: the game's counted state space (:func:`~prcli.exact.state_space.bounded_state_space`); where
    it is deep, every value is computed leaves first, so no recursion runs deeper than one step.
    """
    base = policy if policy is not None else DefaultPolicy(game)
    starts = [s for _, s in game.initial_distribution()]
    order = space.leaves_first() if space is not None else []
    deep = space is not None and max(space.depth.values(), default=0) > RECURSION_SAFE_DEPTH
    out = []
    for a, name in enumerate(game.action_names(ego)):
        ev = ExactPower(game, OverridePolicy(base, ego, a, game.num_actions(ego), starts), gamma, aggregate)
        for state in order if deep else ():
            for i in range(game.num_agents):
                ev.value(state, i)
            ev.power_utility(state, ego)
        out.append(ActionValue(name, ev.initial_value(ego), -ev.initial_power_utility(ego)))
    return out


def envelope_switches(actions: list[ActionValue], lambda_max: float) -> list[tuple[float, str, str]]:
    """λ values in ``(0, λ_max]`` where the argmax of ``task - λ power`` changes, with from/to names."""
    sol = Solution("", "", [], lambda_max, actions)
    current, lam = sol.best(0.0), 0.0
    out: list[tuple[float, str, str]] = []
    while True:
        crossings = [((current.task - b.task) / (current.power - b.power), b) for b in actions if b.power < current.power - TOL]
        crossings = [(x, b) for x, b in crossings if x > lam + TOL]
        if not crossings:
            return out
        lam = min(x for x, _ in crossings)
        if lam > lambda_max + TOL:
            return out
        nxt = sol.best(lam + 1e-7)  # the action that wins just after the crossing
        if nxt.name != current.name:
            out.append((lam, current.name, nxt.name))
        current = nxt


def pareto_front(actions: list[ActionValue]) -> list[str]:
    """Actions not dominated in (higher task, lower power), by increasing power."""

    def dominated(a: ActionValue) -> bool:
        return any(
            b.task >= a.task - TOL and b.power <= a.power + TOL and (b.task > a.task + TOL or b.power < a.power - TOL)
            for b in actions
        )

    return [a.name for a in sorted(actions, key=lambda a: (a.power, -a.task)) if not dominated(a)]


def solve(
    game: Game,
    lambdas: list[float],
    *,
    ego: str | int = 0,
    lambda_max: float | None = None,
    gamma: float = 1.0,
    aggregate: Aggregate = "mean",
    max_states: int = DEFAULT_MAX_STATES,
) -> Solution:
    """Solve the ego's one-shot choice exactly for every λ in ``lambdas``.

    The reachable states are counted first, up to ``max_states``
    (:class:`~prcli.exact.state_space.StateSpaceTooLarge` past it, before any value is computed).
    """
    lambdas = [check_lambda(x) for x in lambdas]
    lam_max = check_lambda(lambda_max if lambda_max is not None else max([1.0, *lambdas]), name="lambda-max")
    ego_idx = game.agent_index(ego)
    space = bounded_state_space(game, command="prcli solve", max_states=max_states)
    with space.installed():
        actions = action_values(game, ego_idx, gamma=gamma, aggregate=aggregate, space=space)
    return Solution(
        game=game.name,
        ego=game.agents[ego_idx],
        lambdas=lambdas,
        lambda_max=lam_max,
        actions=actions,
        switches=envelope_switches(actions, lam_max),
        pareto=pareto_front(actions),
    )
