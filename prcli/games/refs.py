"""How a game is named wherever ``--env`` (or a config's ``env``) is accepted, and the slug a run directory uses.

| spelling | what it loads |
|---|---|
| ``attack_defense`` | a game file in ``envs/`` by stem |
| ``path/to/game.toml``, ``my_kitchen.layout`` | a game file by path |
| ``overcooked:cramped_room`` | a layout the ``overcooked`` package ships (``overcooked/data/layouts/cramped_room.layout``) |
| ``package.module:factory`` | a PettingZoo ``ParallelEnv`` built by calling ``factory()`` (:mod:`prcli.games.from_pettingzoo`) |
| ``package.module:factory(N=2, max_cycles=10)`` | the same, with keyword arguments (Python literals only, never evaluated) |

``overcooked:`` is reserved for the package's layouts; every other ``prefix:name`` is a factory.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import Any, NamedTuple

from prcli.errors import PrcliError

OVERCOOKED_PREFIX = "overcooked:"
_FACTORY = re.compile(r"^(?P<module>[A-Za-z_][\w.]*):(?P<attr>[A-Za-z_]\w*)(?:\((?P<args>.*)\))?$", re.DOTALL)


class FactoryRef(NamedTuple):
    """``module:factory(kwargs)``: an env built by calling ``module.factory(**kwargs)``."""

    module: str
    factory: str
    kwargs: dict[str, Any]


def is_overcooked_ref(env: str) -> bool:
    """Whether ``env`` names a layout of the ``overcooked`` package (``overcooked:NAME``)."""
    return env.startswith(OVERCOOKED_PREFIX)


def is_factory_ref(env: str) -> bool:
    """Whether ``env`` is a ``module:factory`` reference (not a file that exists, not ``overcooked:``)."""
    return ":" in env and not is_overcooked_ref(env) and not Path(env).exists()


def overcooked_layouts_dir() -> Path:
    """The ``overcooked`` package's own layout directory (``PrcliError`` naming the install if it is missing)."""
    try:
        from overcooked.static import LAYOUTS_DIR
    except ImportError as e:
        raise PrcliError(f"overcooked: layouts need the 'overcooked' package: pip install 'overcooked>=0.2.1' ({e})") from e
    return Path(LAYOUTS_DIR)


def overcooked_layouts() -> dict[str, Path]:
    """Every layout the ``overcooked`` package ships, by name."""
    return {p.stem: p for p in sorted(overcooked_layouts_dir().glob("*.layout"))}


def overcooked_layout_path(env: str) -> Path:
    """The file behind ``overcooked:NAME`` (``PrcliError`` listing the shipped names for an unknown one)."""
    name = env.removeprefix(OVERCOOKED_PREFIX)
    known = overcooked_layouts()
    if name not in known:
        import difflib

        usable = sorted(n for n, p in known.items() if _two_chef_literal(p))
        close = difflib.get_close_matches(name, usable, n=3, cutoff=0.6)
        mean = f"did you mean {' or '.join(repr(OVERCOOKED_PREFIX + c) for c in close)}? " if close else ""
        raise PrcliError(
            f"unknown overcooked layout {name!r}; {mean}the {len(usable)} of the package's {len(known)} layouts that "
            f"prcli loads (two chefs, literals only): {', '.join(usable)}"
        )
    return known[name]


def _two_chef_literal(path: Path) -> bool:
    """Whether a shipped layout is one prcli loads: a dict literal whose grid has exactly chefs 1 and 2."""
    try:
        spec = ast.literal_eval(path.read_text())
    except (SyntaxError, ValueError, TypeError, MemoryError, RecursionError, UnicodeDecodeError):
        return False
    grid = spec.get("grid") if isinstance(spec, dict) else None
    return isinstance(grid, str) and sorted(c for c in grid if c.isdigit()) == ["1", "2"]


def parse_factory_ref(env: str) -> FactoryRef:
    """``module:factory`` or ``module:factory(k=v, ...)`` with literal values (``PrcliError`` otherwise)."""
    m = _FACTORY.match(env.strip())
    if m is None:
        raise PrcliError(
            f"env {env!r}: expected a game name, a game file, overcooked:LAYOUT or module:factory[(key=value, ...)]"
        )
    kwargs: dict[str, Any] = {}
    if m["args"] is not None and m["args"].strip():
        try:
            call = ast.parse(f"f({m['args']})", mode="eval").body
        except SyntaxError as e:
            raise PrcliError(f"env {env!r}: the factory arguments are not valid Python: {e.msg}") from None
        assert isinstance(call, ast.Call)
        if call.args or any(k.arg is None for k in call.keywords):
            raise PrcliError(f"env {env!r}: give the factory's arguments by keyword (key=value)")
        for k in call.keywords:
            try:
                kwargs[str(k.arg)] = ast.literal_eval(k.value)
            except ValueError:
                raise PrcliError(
                    f"env {env!r}: argument {k.arg}={ast.unparse(k.value)} is not a literal (numbers, strings, "
                    "booleans, None, lists, dicts; nothing is evaluated)"
                ) from None
    return FactoryRef(m["module"], m["attr"], kwargs)


def env_slug(env: str) -> str:
    """A file-name-safe label for ``env``: a file's stem, ``overcooked-cramped_room``, ``mpe2.simple_spread_v3-parallel_env``."""
    if is_overcooked_ref(env):
        return "overcooked-" + env.removeprefix(OVERCOOKED_PREFIX)
    if is_factory_ref(env):
        ref = _FACTORY.match(env.strip())
        if ref is None:
            return re.sub(r"[^\w.-]+", "-", env).strip("-")
        args = re.sub(r"[^\w.]+", "-", ref["args"] or "").strip("-")
        return f"{ref['module']}-{ref['attr']}" + (f"-{args}" if args else "")
    return Path(env).stem
