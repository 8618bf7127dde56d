"""The ``prcli diagnose --out`` figure: true power vs PRIM's estimate over the episode, one panel per ego."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from prcli.evaluate.diagnose import Diagnosis  # noqa: E402
from prcli.report.diagnosis import CATASTROPHE, by_agent, catastrophic_steps  # noqa: E402


def diagnosis_png(diag: Diagnosis) -> bytes:
    """The figure as PNG bytes (no timestamp in the metadata, so equal diagnoses give equal files)."""
    egos = [diag.game.agents[i] for i in diag.egos]
    rows = by_agent(diag.episode, egos)
    marks = catastrophic_steps(diag)
    fig, axes = plt.subplots(len(egos), 1, figsize=(10, 3.2 * len(egos)), sharex=True, squeeze=False)
    urgency = getattr(diag.game, "mdp", None) is not None  # kitchens: the urgency layer is on when T - t < 40
    for ax, agent in zip(axes[:, 0], egos, strict=True):
        r = rows[agent]
        t = [x.t for x in r]
        ax.plot(t, [x.true_power for x in r], color="black", lw=1.8, label="true power (prcli eval)")
        if diag.setup.get("adversaries"):
            ax.plot(t, [x.estimated_power for x in r], color="tab:red", lw=1.2, label="PRIM estimate (learned adversary)")
        ax.plot(t, [x.exhaustive_estimate for x in r], color="tab:blue", lw=1.2, ls="--", label="estimate, exhaustive over j")
        hot = set(marks[agent])
        hx = [x.t for x in r if x.t in hot]
        if hx:
            ax.scatter(hx, [x.true_power for x in r if x.t in hot], marker="v", s=36, color="tab:orange", zorder=3,
                       label=f"true power ≥ {CATASTROPHE:g} × return-to-go")  # fmt: skip
        if urgency and diag.game.horizon > 40:
            ax.axvline(diag.game.horizon - 40, color="grey", ls=":", lw=1, label="urgency bit on (T − t < 40)")
        ax.axhline(0, color="grey", lw=0.5)
        ax.set_ylabel(f"1-step power on {agent}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("time step t of the determinised episode")
    method = diag.setup.get("method", "")
    fig.suptitle(f"{diag.run or diag.game.name}: true vs estimated power ({method}, γ = {diag.setup.get('gamma')})")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()
