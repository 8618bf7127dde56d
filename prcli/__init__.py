"""prcli: power regularisation in cooperative multi-agent RL (Li & Dennis, AAMAS 2023)."""

from __future__ import annotations

__version__ = "0.1.0"
