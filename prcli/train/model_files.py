"""SB3 model zips with and without their optimizer state ("full" and "slim"), and one loader for both.

A PPO zip written by ``model.save`` holds ``data``, ``policy.pth``, ``policy.optimizer.pth`` (Adam's two
moment tensors per parameter: about twice the weights), ``pytorch_variables.pth``,
``_stable_baselines3_version`` and ``system_info.txt``. An exported run (``prcli sweep --export-dir``,
``prcli export --models``) keeps every entry but the optimizer's: enough to act, evaluate and diagnose
(policy and critic), not to continue training.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

from stable_baselines3 import PPO

from prcli.errors import PrcliError

#: the zip entry a slim model drops (SB3's name for the policy's optimizer state)
OPTIMIZER_ENTRY = "policy.optimizer.pth"


def is_slim(path: Path) -> bool:
    """Whether ``path`` is an SB3 zip without its optimizer state (``zipfile.BadZipFile`` if it is no zip).

    Anything but an SB3 zip (its ``data`` and ``policy.pth``) is not slim: a truncated file can still
    open as a zip, the torch archive of one of its entries, and its load then reports it corrupt.
    """
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
    return {"data", "policy.pth"} <= names and OPTIMIZER_ENTRY not in names


def slim_zip_bytes(path: Path) -> bytes:
    """The SB3 zip at ``path`` without ``policy.optimizer.pth``; every other entry byte-identical.

    Entries keep their names, order, timestamps and compression, so slimming the same file twice gives
    the same bytes (an export repeated is a no-op, not a conflict).
    """
    out = io.BytesIO()
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            if info.filename != OPTIMIZER_ENTRY:
                dst.writestr(info, src.read(info))
    return out.getvalue()


class _PolicyOnlyPPO(PPO):
    """PPO whose saved state is the policy alone: SB3's hook for what ``load`` must find in the zip."""

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy"], []


def load_ppo(path: Path, device: str = "cpu") -> PPO:
    """Load a full or a slim PPO zip (a slim one comes back with a fresh, unused optimizer)."""
    cls = _PolicyOnlyPPO if is_slim(path) else PPO
    return cls.load(path, device=device)


def refuse_slim(path: Path) -> None:
    """``PrcliError`` if ``path`` is a slim model: training cannot continue without its optimizer state."""
    try:
        slim = is_slim(path)
    except (OSError, zipfile.BadZipFile):
        return  # missing or corrupt: the load that follows says so
    if slim:
        raise PrcliError(
            f"{path} is an exported model without its optimizer state (slim): an exported run can be evaluated, "
            "rendered and diagnosed, not resumed; retrain it, or resume from the original run directory"
        )
