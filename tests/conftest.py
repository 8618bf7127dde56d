from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _envs_dir(monkeypatch: pytest.MonkeyPatch) -> None:
    """Resolve game names against the repository's envs/ whatever the working directory."""
    monkeypatch.setenv("PRCLI_ENVS", str(ROOT / "envs"))
