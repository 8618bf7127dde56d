"""YAML config files: strict pydantic models, finding a config by name, one-line validation errors.

The machinery every config of prcli shares (training runs, sweeps, fault models); the models
themselves live beside what they configure (:mod:`prcli.train.config`, :mod:`prcli.evaluate.stress`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from prcli.errors import PrcliError
from prcli.io import REPO_ROOT


class Strict(BaseModel):
    """Base: reject unknown keys, validate on assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)


def format_validation_error(e: ValidationError, flags: Mapping[str, str] | None = None, where: str = "") -> str:
    """One ``dotted.loc: message`` clause per problem, joined on one line.

    ``flags`` maps the dotted keys that command-line options set to the options (``{"lambda": "--lambda"}``):
    their problems name the option, not the key, and come after ``where`` (the config file)'s own. A model
    check's ``key: message`` clauses (one error, several clauses) are told apart the same way.
    """
    flags = flags or {}
    own: list[str] = []
    given: list[str] = []

    def add(loc: str, msg: str) -> None:
        (given if loc in flags else own).append(f"{flags.get(loc, loc)}: {msg}")

    for err in e.errors():
        loc = ".".join(str(x) for x in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        if loc:
            add(loc, msg)
            continue
        rest = []
        for clause in msg.split("; "):  # a model check's "key: message" clauses
            key, sep, text = clause.partition(": ")
            if sep and key in flags:
                add(key, text)
            else:
                rest.append(clause)
        if rest:
            own.append("config: " + "; ".join(rest))
    text = "; ".join(own)
    return "; ".join(filter(None, [f"{where}{text}" if text else "", *given]))


def merge_mappings(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``over`` merged in, nested mappings key by key (``over`` wins)."""
    out = dict(base)
    for k, v in over.items():
        out[k] = merge_mappings(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def find_config(name: str) -> Path:
    """A config by path, or by name in ``./configs`` or the ``configs/`` beside the package."""
    for cand in [Path(name), Path("configs") / f"{name}.yaml", REPO_ROOT / "configs" / f"{name}.yaml"]:
        if cand.is_file():
            return cand
    raise PrcliError(f"config {name!r} not found (looked in ./configs and the repository's configs/)")
