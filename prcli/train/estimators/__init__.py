"""PRIM's power estimators, registered in one place: ``REGISTRY`` maps a config's ``power_estimator:`` to its plug-in.

| power_estimator | module | ``power_t`` at a visited step |
|---|---|---|
| ``counterfactual`` | :mod:`~.counterfactual` | the paper's: one counterfactual step, ``V_i``, the learned adversary |
| ``ground_truth`` | :mod:`~.ground_truth` | the current determinised policies' ground truth (branch engine) |
| ``distilled`` | :mod:`~.distilled` | a power net fitted to ground-truth labels of a fraction of the steps |

Exhaustive search (Table 4, "PRIM ablate adversary") is ``counterfactual`` with ``ablation.no_adversary``:
every action of co-player j tried instead of the adversary's.

``ground_truth`` was called ``exact`` (the committed runs' ``config.yaml`` say so): :data:`RENAMED` maps
the old value when a config is read (:data:`EstimatorName`, the config field's type), and nowhere else.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import AfterValidator, BeforeValidator

from prcli.errors import unknown_choice
from prcli.train.estimators.base import Estimator
from prcli.train.estimators.counterfactual import Counterfactual
from prcli.train.estimators.distilled import Distilled
from prcli.train.estimators.ground_truth import GroundTruth

REGISTRY: dict[str, Estimator] = {e.name: e for e in (Counterfactual(), GroundTruth(), Distilled())}
#: the estimator names, in the order the docs and ``--help`` list them
ESTIMATORS: tuple[str, ...] = tuple(REGISTRY)
#: the estimator of a config that names none (the paper's); the only one methods other than PRIM accept
DEFAULT_ESTIMATOR = Counterfactual.name
#: earlier config values, by the name that replaced them (read in committed runs' and sweeps' configs)
RENAMED: dict[str, str] = {"exact": GroundTruth.name}


def renamed_estimator(name: Any) -> Any:
    """``name``, or the estimator that replaced it (``exact`` → ``ground_truth``): the one mapping of old values."""
    return RENAMED.get(name, name) if isinstance(name, str) else name


def known_estimator(name: str) -> str:
    """``name`` if an estimator of that name is registered, else ``ValueError`` naming the choices (config validation)."""
    if name not in REGISTRY:
        raise ValueError(f"unknown power estimator {name!r}; expected one of {list(ESTIMATORS)}")
    return name


#: a config field holding a registered estimator's name (an old name read as its new one)
EstimatorName = Annotated[str, BeforeValidator(renamed_estimator), AfterValidator(known_estimator)]


def get_estimator(name: str) -> Estimator:
    """The registered estimator called ``name`` (``PrcliError`` naming the choices otherwise)."""
    if name not in REGISTRY:
        raise unknown_choice("power estimator", name, ESTIMATORS)
    return REGISTRY[name]


__all__ = [
    "DEFAULT_ESTIMATOR",
    "ESTIMATORS",
    "REGISTRY",
    "RENAMED",
    "Estimator",
    "EstimatorName",
    "get_estimator",
    "known_estimator",
    "renamed_estimator",
]
