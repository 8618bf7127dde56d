"""configs/atlas.yaml (issue 21, point 3): it loads, dry-runs, and is Table 4's 1.2M procedure scaled to T = 400."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from prcli.cli import app
from prcli.experiments.sweep_spec import load_sweep
from prcli.train.kitchen_defaults import scaled_kitchen_config

ROOT = Path(__file__).resolve().parents[1]
LAYOUTS = ("cramped_room", "asymmetric_advantages", "coordination_ring", "forced_coordination", "counter_circuit_o_1order")


def test_the_atlas_grid_is_table_4s_procedure_scaled_to_the_horizon() -> None:
    """5 layouts x (baseline, SBPR) x 3 seeds, and SBPR at λ = 0.1 on forced_coordination; every schedule of Table
    4's 1.2M runs, in episodes, at T = 400.

    counter_circuit_o_1order anneals the shaping over the whole run (configs/atlas.yaml says why).
    """
    sweep = load_sweep(ROOT / "configs" / "atlas.yaml")
    assert len(sweep.runs) == (5 * 2 + 1) * 3
    lams = {(run.row.name, run.config.lam) for run in sweep.runs}
    assert {x for x in lams if x[1] != 0.25} == {("forced_coordination.sbpr_p0.1", 0.1)}
    assert {run.config.env for run in sweep.runs} == {f"overcooked:{name}" for name in LAYOUTS}
    assert {run.row.method for run in sweep.runs} == {"baseline", "sbpr"}
    assert sweep.stochastic_eval is not None
    table4 = load_sweep(ROOT / "configs" / "table4_close_pot_far_pot.yaml").runs[0].config
    scaled = scaled_kitchen_config("overcooked:cramped_room", 400)  # the base's per-iteration set-up at T = 400
    for run in sweep.runs:
        cfg = run.config
        assert (cfg.ppo.n_steps, cfg.ppo.batch_size) == (scaled["ppo"]["n_steps"], scaled["ppo"]["batch_size"])
        assert cfg.agent_phase_steps == scaled["agent_phase_steps"]
        if cfg.env == "overcooked:counter_circuit_o_1order":  # the one exception: shaping over the whole run
            assert cfg.shaping_anneal_steps == cfg.total_steps  # (its baseline never cooked with the others' anneal)
        else:
            assert cfg.shaping_anneal_steps == scaled["shaping_anneal_steps"]  # Table 4 kept the base's anneal
        assert cfg.total_steps / 400 == table4.total_steps / 105  # the same number of episodes
        assert cfg.total_steps // cfg.agent_phase_steps == table4.total_steps // table4.agent_phase_steps == 90
        assert (cfg.dr_prob, cfg.dr_prob_final, cfg.ppo.target_kl, cfg.ppo.ent_coef_final) == (
            table4.dr_prob,
            table4.dr_prob_final,
            table4.ppo.target_kl,
            table4.ppo.ent_coef_final,
        )


def test_the_atlas_dry_run_lists_every_run_and_writes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["sweep", str(ROOT / "configs" / "atlas.yaml"), "--dry-run"])
    assert result.exit_code == 0, result.output
    assert sum(line.rstrip().endswith(": new") for line in result.output.splitlines()) == 33
    assert list(tmp_path.iterdir()) == []
