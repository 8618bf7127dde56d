"""Any PettingZoo ``ParallelEnv`` as a prcli :class:`~prcli.games.base.Game`: power from snapshot/restore.

``--env package.module:factory`` (or ``factory(key=value, ...)``) calls the factory and wraps the env it
returns in :class:`PettingZooGame`. Power needs counterfactual steps: from one state, every deviation of a
co-player is stepped and rolled out. A prcli state is therefore a *snapshot* of the env, and a step from a
state restores the snapshot first, so the state itself is never changed.

The contract, which :func:`load_parallel_env` checks before anything runs:

| what | how |
|---|---|
| the env | a ``pettingzoo.ParallelEnv`` (an ``AECEnv`` is refused: prcli steps every agent at once) |
| actions | ``Discrete`` for every agent (a ``Box`` is refused: power is a minimum over a co-player's actions) |
| observations | ``Box`` (any shape, as float32) or ``Discrete`` (one-hot) |
| agents | all of ``possible_agents`` after ``reset``; one that terminates or truncates leaves (no actions, zero obs, 0 reward) |
| episode end | when every agent has terminated or truncated (or left ``env.agents``), or at the horizon |
| horizon | the env's ``horizon``, ``max_cycles``, ``max_steps`` or ``max_episode_steps`` (on it or ``env.unwrapped``) |
| no horizon | none needed: episodes end where the env ends them, at most ``DEFAULT_EPISODE_CAP`` steps (``$PRCLI_EPISODE_CAP``) |
| snapshot | by default a deep copy (:func:`state_copy`); each step works on a fresh copy of the snapshot |
| own state methods | the env's ``snapshot() -> S`` and ``restore(S)`` instead: one live env, restored before each step |
| restore check | the same random actions stepped twice from one snapshot; different observations or rewards refuse the env |

Each state records whether its episode has ended, so a counterfactual branch ends where its own episode ends
(a deviation that ends the episode early earns nothing after it), whatever the on-policy episode does.

Because a snapshot carries the env's random generator, a step from a state has one outcome: counterfactual
branches from one state share its random numbers (common random numbers), and the game declares
``deterministic_transitions``. States compare by identity (``value_states`` is False): two snapshots are
never merged, even where the env could not tell them apart. Start states come from ``reset(seed=...)`` with
seeds drawn from the caller's generator; ``initial_distribution`` names the ``reset(seed=0)`` state.

The deep copy is ``copy.deepcopy``, except that gymnasium's ``EzPickle`` objects (PettingZoo's and MPE's
envs) are copied attribute by attribute: ``deepcopy`` would rebuild them from their constructor arguments,
a fresh env. An env's own ``S`` must hold everything the next step depends on, its RNG included.
"""

from __future__ import annotations

import copy
import importlib
import os
from collections.abc import Hashable, Sequence
from typing import Any, Protocol

import numpy as np
from gymnasium import spaces

from prcli.errors import PrcliError
from prcli.games.base import Game, JointAction, Outcome
from prcli.games.refs import parse_factory_ref

HORIZON_ATTRS = ("horizon", "max_cycles", "max_steps", "max_episode_steps")
#: the most steps an episode of an env without a horizon attribute may run (its ``horizon`` as prcli sees it)
DEFAULT_EPISODE_CAP = 1_000
#: the environment variable that sets the cap instead
EPISODE_CAP_VAR = "PRCLI_EPISODE_CAP"
#: optional extras that provide a module, for the install hint when it does not import
EXTRAS = {
    "mpe2": "pip install --no-deps 'mpe2>=1.1.1' (prcli brings its other requirements; --no-deps keeps overcooked's "
    "pygame rather than pygame-ce over it), then --env mpe2.simple_spread_v4:parallel_env (simple_spread_v3 on mpe2 1.1)"
}


def resolve_episode_cap(cap: int | None = None) -> int:
    """The step cap for envs without a horizon attribute: ``cap``, else ``$PRCLI_EPISODE_CAP``, else the default."""
    if cap is None:
        raw = os.environ.get(EPISODE_CAP_VAR)
        if raw is None or not raw.strip():
            return DEFAULT_EPISODE_CAP
        try:
            cap = int(raw)
        except ValueError:
            raise PrcliError(f"{EPISODE_CAP_VAR}={raw!r}: expected an integer >= 1 (steps per episode at most)") from None
        where = EPISODE_CAP_VAR
    else:
        where = "episode_cap"
    if isinstance(cap, bool) or not isinstance(cap, int) or cap < 1:
        raise PrcliError(f"{where} must be an integer >= 1 (steps per episode at most), got {cap!r}")
    return cap


class EnvState:
    """One state of a wrapped env: its snapshot, every agent's observation, the step count and whether it ended.

    Opaque and immutable; equal only to itself (a snapshot cannot be compared by value in general).
    """

    __slots__ = ("done", "obs", "snap", "t")

    def __init__(self, snap: Any, obs: tuple[np.ndarray, ...], t: int, done: bool) -> None:
        self.snap, self.obs, self.t, self.done = snap, obs, t, done

    def __repr__(self) -> str:
        return f"EnvState(t={self.t}, done={self.done})"


class Snapshots(Protocol):
    """How states are kept and stepped: ``stepper`` gives an env in ``snap``'s state, ``take`` keeps the one stepped."""

    def stepper(self, snap: Any) -> Any: ...

    def take(self, env: Any) -> Any: ...


class DeepCopySnapshots:
    """The default: a snapshot is a private deep copy; each step works on a fresh copy, which becomes the next snapshot."""

    def stepper(self, snap: Any) -> Any:
        return state_copy(snap)

    def take(self, env: Any) -> Any:
        return env  # a fresh copy that was just stepped: nobody else holds it


class OwnSnapshots:
    """The env's own ``snapshot()``/``restore(S)``: one live env, restored before every step."""

    def __init__(self, env: Any) -> None:
        self.env = env

    def stepper(self, snap: Any) -> Any:
        self.env.restore(snap)
        return self.env

    def take(self, env: Any) -> Any:
        return env.snapshot()


class PettingZooGame(Game):
    """A PettingZoo ``ParallelEnv`` behind the :class:`Game` contract (see the module docstring for the contract).

    Args:
        env: the env; this game owns it from now on (it is reset and stepped here).
        name: what to call it (the ``--env`` spelling that built it).
        horizon: joint steps per episode at most; None reads it from the env (``HORIZON_ATTRS``), and an env
            without one runs until it ends its episodes, at most ``episode_cap`` steps.
        episode_cap: that cap (None: ``$PRCLI_EPISODE_CAP``, else ``DEFAULT_EPISODE_CAP``).

    Raises:
        PrcliError: one line naming what the adapter cannot serve (module docstring).
    """

    deterministic_transitions = True  # a snapshot carries the env's RNG: one outcome per step
    value_states = False

    def __init__(self, env: Any, name: str, *, horizon: int | None = None, episode_cap: int | None = None) -> None:
        self.name = name
        check_parallel(env, name)
        self.env = env
        self.agents = tuple(env.possible_agents)
        self._act = [env.action_space(a) for a in self.agents]
        self._obs_spaces = [env.observation_space(a) for a in self.agents]
        problems = _action_problems(dict(zip(self.agents, self._act, strict=True)))
        problems += [p for a, s in zip(self.agents, self._obs_spaces, strict=True) if (p := _obs_problem(a, s))]
        if problems:
            raise PrcliError(f"env {name!r}: " + "; ".join(problems))
        self._obs_shapes = [_obs_shape(s) for s in self._obs_spaces]
        found = horizon if horizon is not None else find_horizon(env)
        #: where the horizon came from: the env's attribute, or the cap (episodes end where the env ends them)
        self.capped = found is None
        self.horizon = resolve_episode_cap(episode_cap) if found is None else int(found)
        own = callable(getattr(env, "snapshot", None)) and callable(getattr(env, "restore", None))
        self.snapshots: Snapshots = OwnSnapshots(env) if own else DeepCopySnapshots()
        self.snapshot_method = "the env's own snapshot()/restore()" if own else "a deep copy"
        self._start: EnvState | None = None
        check_restores(self)

    # ---- the Game contract --------------------------------------------------------------
    def action_names(self, agent: int) -> tuple[str, ...]:
        return tuple(str(k) for k in range(int(self._act[agent].n)))  # type: ignore[attr-defined]

    def observation_shape(self, agent: int) -> tuple[int, ...]:
        return self._obs_shapes[agent]

    def observation(self, state: Hashable, agent: int) -> np.ndarray:
        return _as_state(state).obs[agent].copy()

    def observation_batch(self, states: Sequence[Hashable], agent: int) -> np.ndarray:
        return np.stack([_as_state(s).obs[agent] for s in states])

    def is_terminal(self, state: Hashable) -> bool:
        return _as_state(state).done

    def initial_distribution(self) -> Sequence[tuple[float, Hashable]]:
        """The ``reset(seed=0)`` state (the env's start may be random: :meth:`sample_initial` draws it)."""
        if self._start is None:
            self._start = self.reset(0)
        return [(1.0, self._start)]

    def sample_initial(self, rng: np.random.Generator) -> Hashable:
        """A start state from ``reset`` with a seed drawn from ``rng``."""
        return self.reset(int(rng.integers(2**31 - 1)))

    def transition(self, state: Hashable, joint_action: JointAction) -> Sequence[Outcome]:
        nxt, rewards = self.step(_as_state(state), joint_action)
        return (Outcome(1.0, nxt, rewards),)

    def state_label(self, state: Hashable) -> str:
        return repr(state)

    def describe(self) -> str:
        actions = " × ".join(str(self.num_actions(i)) for i in range(self.num_agents))
        return (
            f"{self.name}: PettingZoo env, agents {', '.join(self.agents)} ({actions} actions), {self._horizon_words()}, "
            f"counterfactual steps from {self.snapshot_method} of the env"
        )

    def _horizon_words(self) -> str:
        if self.capped:
            return (
                f"no horizon attribute: episodes end when every agent has terminated or truncated, at most "
                f"{self.horizon:,} steps (${EPISODE_CAP_VAR})"
            )
        return f"horizon {self.horizon}"

    # ---- snapshots --------------------------------------------------------------------------
    def reset(self, seed: int) -> EnvState:
        """The state ``env.reset(seed=seed)`` leads to."""
        env = self.env if isinstance(self.snapshots, OwnSnapshots) else state_copy(self.env)
        obs, _ = env.reset(seed=seed)
        missing = [a for a in self.agents if a not in env.agents]
        if missing:
            raise PrcliError(f"env {self.name!r}: agents {missing} are absent after reset (prcli needs every possible agent)")
        return EnvState(self.snapshots.take(env), self._observe(obs), 0, False)

    def step(self, state: EnvState, joint_action: JointAction) -> tuple[EnvState, tuple[float, ...]]:
        """One joint step from ``state`` (restored first; ``state`` itself is never changed)."""
        env = self.snapshots.stepper(state.snap)
        live = set(env.agents)  # an agent that has left gets no action (and earns 0 from now on)
        actions = {
            a: self._action(i, int(b)) for i, (a, b) in enumerate(zip(self.agents, joint_action, strict=True)) if a in live
        }
        obs, rew, term, trunc, _ = env.step(actions)
        t = state.t + 1
        ended = not env.agents or all(bool(term.get(a)) or bool(trunc.get(a)) for a in live)
        done = ended or t >= self.horizon
        rewards = tuple(float(rew.get(a, 0.0)) if a in live else 0.0 for a in self.agents)
        return EnvState(self.snapshots.take(env), self._observe(obs), t, bool(done)), rewards

    def _action(self, agent: int, index: int) -> Any:
        space = self._act[agent]
        return int(space.start) + index  # type: ignore[attr-defined]

    def _observe(self, obs: dict[str, Any]) -> tuple[np.ndarray, ...]:
        out = []
        for i, a in enumerate(self.agents):
            space, shape = self._obs_spaces[i], self._obs_shapes[i]
            if a not in obs:  # an agent gone at the episode's end: a zero observation (never acted on)
                out.append(np.zeros(shape, np.float32))
            elif isinstance(space, spaces.Discrete):
                out.append(np.eye(int(space.n), dtype=np.float32)[int(obs[a]) - int(space.start)])
            else:
                out.append(np.asarray(obs[a], dtype=np.float32).reshape(shape))
        return tuple(out)


def state_copy(env: Any) -> Any:
    """``copy.deepcopy(env)``, except that objects which pickle by their constructor arguments are copied attribute by attribute.

    gymnasium's ``EzPickle`` (PettingZoo's and MPE's envs use it) makes ``deepcopy`` build a *new* env from the
    constructor arguments, which throws the state away. Such objects get a copy of each attribute instead; an
    attribute that cannot be copied at all (a pygame window or font: rendering, not state) is shared. The
    restore check (:func:`check_restores`) catches a state that this still misses.
    """
    from gymnasium.utils.ezpickle import EzPickle

    memo: dict[int, Any] = {}
    pending = []
    for obj in _reachable(env):
        if isinstance(obj, EzPickle):
            new = object.__new__(type(obj))
            memo[id(obj)] = new
            pending.append((obj, new))
    for old, new in pending:
        for key, value in vars(old).items():
            try:
                new.__dict__[key] = copy.deepcopy(value, memo)
            except (TypeError, copy.Error, AttributeError):
                new.__dict__[key] = value  # cannot be copied (an OS or GPU resource): shared, as it holds no game state
    return copy.deepcopy(env, memo)


def _reachable(root: Any, limit: int = 100_000) -> list[Any]:
    """Objects reachable from ``root`` through attributes and containers (not into arrays, types or modules)."""
    seen: set[int] = set()
    out: list[Any] = []
    stack = [root]
    leaf = (str, bytes, int, float, bool, complex, type(None), np.ndarray, np.generic, type)
    while stack and len(seen) < limit:
        obj = stack.pop()
        if id(obj) in seen or isinstance(obj, leaf) or callable(obj) and not hasattr(obj, "__dict__"):
            continue
        seen.add(id(obj))
        out.append(obj)
        if isinstance(obj, dict):
            stack.extend(obj.values())
        elif isinstance(obj, list | tuple | set | frozenset):
            stack.extend(obj)
        elif hasattr(obj, "__dict__") and not isinstance(obj, type(np)):
            stack.extend(vars(obj).values())
    return out


def _as_state(state: Hashable) -> EnvState:
    if not isinstance(state, EnvState):
        raise TypeError(f"not a state of a PettingZoo env: {state!r}")
    return state


def check_parallel(env: object, name: str) -> None:
    """``PrcliError`` unless ``env`` is a PettingZoo ``ParallelEnv`` (an AEC env is named as such)."""
    from pettingzoo import AECEnv, ParallelEnv

    if isinstance(env, ParallelEnv):
        return
    if isinstance(env, AECEnv):
        raise PrcliError(
            f"env {name!r}: the factory returns an AEC env ({type(env).__name__}, agents act in turn); prcli steps every "
            "agent at once: use the module's parallel_env, or pettingzoo.utils.conversions.aec_to_parallel"
        )
    raise PrcliError(f"env {name!r}: the factory returns a {type(env).__name__}, not a pettingzoo.ParallelEnv")


def _action_problems(act: dict[str, Any]) -> list[str]:
    """One clause for every agent without ``Discrete`` actions together, the explanation said once."""
    bad = {a: s for a, s in act.items() if not isinstance(s, spaces.Discrete)}
    if not bad:
        return []
    kinds = {"continuous" if isinstance(s, spaces.Box) else "non-discrete" for s in bad.values()}
    spaces_seen = sorted({str(s) for s in bad.values()})
    who = f"{next(iter(bad))} has" if len(bad) == 1 else f"{', '.join(bad)} have"
    return [
        f"{who} {' and '.join(sorted(kinds))} actions ({', '.join(spaces_seen)}); power is a minimum over a co-player's "
        "actions, so prcli needs Discrete action spaces (e.g. continuous_actions=False)"
    ]


def _obs_problem(agent: str, space: Any) -> str | None:
    if isinstance(space, spaces.Box | spaces.Discrete):
        return None
    return f"{agent} observes a {type(space).__name__} space; prcli takes Box or Discrete observations"


def _obs_shape(space: Any) -> tuple[int, ...]:
    if isinstance(space, spaces.Discrete):
        return (int(space.n),)
    return tuple(int(d) for d in space.shape)


def find_horizon(env: Any) -> int | None:
    """The episode length the env declares (``HORIZON_ATTRS`` on it, then on ``env.unwrapped``), or None."""
    for obj in (env, getattr(env, "unwrapped", None)):
        for attr in HORIZON_ATTRS:
            try:
                value = getattr(obj, attr, None)
            except Exception:  # noqa: BLE001 - a wrapper's __getattr__ may raise anything for an unknown name
                value = None
            if isinstance(value, int) and not isinstance(value, bool) and value >= 1:
                return value
    return None


def check_restores(game: PettingZooGame, steps: int = 3, seed: int = 0) -> None:
    """Step the same random actions twice from one snapshot; ``PrcliError`` if the two disagree (or cannot be copied)."""
    try:
        start = game.reset(seed)
    except PrcliError:
        raise
    except Exception as e:  # noqa: BLE001 - a deepcopy failure, whatever the env holds
        raise PrcliError(
            f"env {game.name!r}: cannot be snapshotted with {game.snapshot_method} ({type(e).__name__}: {e}); give it "
            "snapshot() and restore(snapshot) methods (docs/methods.md, 'Bring your own env')"
        ) from None
    rng = np.random.default_rng(seed)
    joints = [tuple(int(rng.integers(game.num_actions(i))) for i in range(game.num_agents)) for _ in range(steps)]
    runs = []
    for _ in range(2):
        s, trace = start, []
        for joint in joints:
            if s.done:
                break
            try:
                s, rewards = game.step(s, joint)
            except Exception as e:  # noqa: BLE001 - a copy that does not step is a snapshot that does not restore
                raise PrcliError(
                    f"env {game.name!r}: a step from a snapshot failed ({type(e).__name__}: {e}); the snapshot does not restore"
                ) from None
            trace.append((rewards, tuple(o.tobytes() for o in s.obs)))
        runs.append(trace)
    if runs[0] != runs[1]:
        raise PrcliError(
            f"env {game.name!r}: its snapshot does not restore: the same actions from one snapshot gave different "
            f"observations or rewards (state outside what {game.snapshot_method} keeps, e.g. a global RNG); give it "
            "snapshot() and restore(snapshot) methods that keep everything a step depends on"
        )


def _import_hint(module: str) -> str:
    """What to do about a module that does not import: a close name in its package, or what installs the package."""
    import difflib
    import pkgutil
    from importlib.metadata import PackageNotFoundError, version

    parent, _, leaf = module.rpartition(".")
    root = module.split(".")[0]
    if parent:
        try:
            package = importlib.import_module(parent)
        except Exception:  # noqa: BLE001 - the parent does not import either: fall through to the install hint
            package = None
        if package is not None:
            names = [m.name for m in pkgutil.iter_modules(getattr(package, "__path__", []))]
            close = difflib.get_close_matches(leaf, names, n=3, cutoff=0.6)
            try:
                installed = f"{root} {version(root)} is installed"
            except PackageNotFoundError:
                installed = f"{parent} imports"
            if close:
                return f"; {installed}, which has {', '.join(f'{parent}.{c}' for c in close)}: did you mean one of those?"
            return f"; {installed}, but has no module {leaf!r}"
    return f"; {EXTRAS[root]}" if root in EXTRAS else ""


def load_parallel_env(ref: str, *, episode_cap: int | None = None) -> PettingZooGame:
    """Build ``module:factory[(kwargs)]`` and wrap it (``PrcliError``, one line, for anything the adapter cannot serve)."""
    factory_ref = parse_factory_ref(ref)
    try:
        module = importlib.import_module(factory_ref.module)
    except ImportError as e:
        hint = _import_hint(factory_ref.module)
        raise PrcliError(f"env {ref!r}: module {factory_ref.module!r} does not import ({type(e).__name__}: {e}){hint}") from None
    factory = getattr(module, factory_ref.factory, None)
    if not callable(factory):
        raise PrcliError(f"env {ref!r}: module {factory_ref.module!r} has no callable {factory_ref.factory!r}")
    try:
        env = factory(**factory_ref.kwargs)
    except Exception as e:  # noqa: BLE001 - the user's factory: its failure is one line, not a traceback
        raise PrcliError(f"env {ref!r}: {factory_ref.factory}(...) raised {type(e).__name__}: {e}") from None
    return PettingZooGame(env, ref, episode_cap=episode_cap)
