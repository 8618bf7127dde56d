"""Markdown tables of ``prcli stress --out`` results: rows = policies (methods), columns = fault models."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from prcli.errors import PrcliError


def _cell(stats: dict[str, Any] | None) -> str:
    return "—" if stats is None else f"{stats['mean']:.4g} ± {stats['std']:.3g}"


def load_results(paths: list[Path]) -> list[tuple[str, dict[str, Any]]]:
    """``(label, result)`` per file (label: the file stem's part after ``__``, else the stem); one game only."""
    out = []
    for p in paths:
        try:
            res = json.loads(p.read_text())
            res["faults"], res["game"]  # noqa: B018 - schema check
        except (OSError, json.JSONDecodeError, KeyError, TypeError) as e:
            raise PrcliError(f"{p}: not a `prcli stress --out` result ({type(e).__name__})") from None
        out.append((p.stem.split("__", 1)[-1], res))
    games = {r["game"] for _, r in out}
    if len(games) != 1:
        raise PrcliError(f"stress results from different games in one table: {sorted(games)}")
    return out


def stress_markdown(results: list[tuple[str, dict[str, Any]]], command: str) -> str:
    """One row per (policy, ego): fault-free return, then per fault the faulted return, drop and worst case."""
    game = results[0][1]["game"]
    faults = [f["name"] for f in results[0][1]["faults"]]
    head = ["policy", "ego", "fault-free"] + [f"{f}: return (drop) [worst]" for f in faults] + ["power_k (adversarial)"]
    lines = [
        f"# Stress test: {game}",
        "",
        f"Regenerate with `{command}`. Mean ± std over episodes (and runs); *drop* = fault-free − faulted,",
        "paired per episode; *worst* = the ego's return at the worst fault time (timed faults).",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for label, res in results:
        by_name = {f["name"]: f for f in res["faults"]}
        for ego in res["faults"][0]["egos"]:
            row = [label, ego, _cell(res["faults"][0]["egos"][ego]["fault_free"])]
            powers = []
            for name in faults:
                e = by_name[name]["egos"][ego]
                worst = f" [{e['worst_over_times']['mean']:.4g}]" if e.get("worst_over_times") else ""
                row.append(f"{_cell(e['faulted'])} ({e['drop']['mean']:.3g}){worst}")
                if e.get("power"):
                    powers.append(f"k={by_name[name]['params'].get('k')}: {e['power']['mean']:.4g}")
            row.append(", ".join(powers) or "—")
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"
