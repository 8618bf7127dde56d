"""YAML config files: strict pydantic models, finding a config by name, one-line validation errors.

The machinery every config of prcli shares (training runs, sweeps, fault models); the models
themselves live beside what they configure (:mod:`prcli.train.config`, :mod:`prcli.evaluate.stress`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from prcli.errors import PrcliError
from prcli.io import REPO_ROOT


class Strict(BaseModel):
    """Base: reject unknown keys, validate on assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)


def format_validation_error(e: ValidationError) -> str:
    """One ``dotted.loc: message`` clause per problem, joined on one line."""
    parts = []
    for err in e.errors():
        loc = ".".join(str(x) for x in err["loc"]) or "config"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        parts.append(f"{loc}: {msg}")
    return "; ".join(parts)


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
