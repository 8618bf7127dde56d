"""The training methods, registered in one place: ``REGISTRY`` maps a config's ``method:`` to its plug-in.

| method | module | what it plugs into the ego's env |
|---|---|---|
| ``baseline`` | :mod:`prcli.train.methods.baseline` | nothing (task reward only) |
| ``sbpr`` | :mod:`prcli.train.methods.sbpr` | an action hook: the adversary's action injected with p = λ |
| ``prim`` | :mod:`prcli.train.methods.prim` | a reward hook: ``−λ·power`` from its estimator (:mod:`prcli.train.estimators`) |

To add a method, write its module (a :class:`~prcli.train.methods.base.Method` subclass) and add it here.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator

from prcli.errors import unknown_choice
from prcli.train.methods.base import EgoContext, Method
from prcli.train.methods.baseline import Baseline
from prcli.train.methods.prim import PRIM
from prcli.train.methods.sbpr import SBPR

REGISTRY: dict[str, Method] = {m.name: m for m in (Baseline(), SBPR(), PRIM())}
#: the method names, in the order the docs and ``--help`` list them
METHODS: tuple[str, ...] = tuple(REGISTRY)


def known_method(name: str) -> str:
    """``name`` if a method of that name is registered, else ``ValueError`` naming the choices (config validation)."""
    if name not in REGISTRY:
        raise ValueError(f"unknown method {name!r}; expected one of {sorted(METHODS)}")
    return name


#: a config field holding a registered method's name
MethodName = Annotated[str, AfterValidator(known_method)]


def get_method(name: str) -> Method:
    """The registered method called ``name`` (``PrcliError`` naming the choices otherwise)."""
    if name not in REGISTRY:
        raise unknown_choice("method", name, METHODS)
    return REGISTRY[name]


__all__ = ["METHODS", "REGISTRY", "EgoContext", "Method", "MethodName", "get_method", "known_method"]
