"""Fake finished runs for the report tests (no training): the ``eval.json`` a finished run leaves."""

from __future__ import annotations

from typing import Any

AGENTS = ("player_0", "player_1")


def final_eval(task: float, power: tuple[float, float], lam: float, elapsed: float = 10.0) -> dict[str, Any]:
    """``eval.json`` of a finished two-chef run: task, power per agent, PR objective ``task − λ·power``, training."""
    return {
        "task_reward": task,
        "task_reward_per_agent": dict.fromkeys(AGENTS, task),
        "power": dict(zip(AGENTS, power, strict=True)),
        "pr_objective": {a: task - lam * p for a, p in zip(AGENTS, power, strict=True)},
        "lambda": lam,
        "training": {"iterations": 3, "env_steps": dict.fromkeys(AGENTS, 1000), "elapsed_s": elapsed, "stopped": "completed"},
    }
