from __future__ import annotations

import json
from pathlib import Path

import pytest

from prcli.errors import PrcliError
from prcli.exact.solve import solve
from prcli.games import load_game
from prcli.train.config import load_config
from prcli.train.runs import resume_run, start_run
from prcli.train.trainer import AlternatingTrainer

ASSETS = Path(__file__).parent / "assets"


def _cfg(**over):  # type: ignore[no-untyped-def]
    return load_config(ASSETS / "tiny.yaml", over)


@pytest.mark.parametrize(("method", "lam", "expected"), [("baseline", 0.0, "X"), ("prim", 0.5, "Y"), ("sbpr", 0.5, "Y")])
def test_learned_action_on_attack_defense_matches_solve(tmp_path: Path, method: str, lam: float, expected: str) -> None:
    best = solve(load_game("attack_defense"), [lam]).best(lam).name
    assert best == expected
    out = start_run(_cfg(method=method, **{"lambda": lam}), tmp_path / "run", progress=False)
    assert out["greedy_actions"] == {"player_0": expected, "player_1": expected}
    # the final evaluation equals the exact solution for the learned actions
    ref = {a.name: a for a in solve(load_game("attack_defense"), [lam]).actions}[expected]
    assert out["task_reward"] == ref.task and out["power"]["player_0"] == ref.power
    run = tmp_path / "run"
    assert json.loads((run / "eval.json").read_text()) == out
    assert out["training"]["stopped"] == "completed" and out["training"]["iterations"] == 3
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2, 3]
    assert "eval" in rows[1] and "eval" in rows[2]
    assert (run / "models" / "agent_player_0.zip").is_file()
    assert list((run / "logs" / "agent_player_0").glob("progress.csv"))
    assert list((run / "logs" / "agent_player_0").glob("events.out.tfevents*"))
    if method == "sbpr":  # p = λ = 0.5 of each iteration's steps, logged per iteration
        steps = out["training"]["env_steps"]["player_0"] // 3
        assert all(0.3 * steps < r["sbpr/injected_steps/player_0"] < 0.7 * steps for r in rows)
    else:
        assert not any(k.startswith("sbpr/") for k in rows[-1])
    if method != "baseline":
        assert (run / "models" / "adversary_player_1_vs_player_0.zip").is_file()
        assert rows[-1]["adversary/agreement/player_1_vs_player_0"] >= 0.0


def test_interrupted_run_resumes_from_checkpoint(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    run = tmp_path / "run"
    calls = {"n": 0}
    original = AlternatingTrainer._train_adversaries

    def flaky(self, row):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        original(self, row)

    monkeypatch.setattr(AlternatingTrainer, "_train_adversaries", flaky)
    with pytest.raises(KeyboardInterrupt):
        start_run(_cfg(method="prim", **{"lambda": 0.5}), run, progress=False)
    state = json.loads((run / "models" / "state.json").read_text())
    assert state["iteration"] == 1 and not (run / "eval.json").exists()
    monkeypatch.setattr(AlternatingTrainer, "_train_adversaries", original)
    out = resume_run(run, progress=False)
    assert out["greedy_actions"]["player_0"] in {"X", "Y"}
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2, 3]
    assert json.loads((run / "models" / "state.json").read_text())["iteration"] == 3
    with pytest.raises(PrcliError, match="is finished"):
        resume_run(run, progress=False)
    with pytest.raises(PrcliError, match="already holds a finished run; evaluate it with `prcli eval") as e:
        start_run(_cfg(), run, progress=False)
    assert "--resume" not in str(e.value)  # resuming a finished run is a dead end


def test_resume_and_reuse_take_the_callers_threads(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Threads are a resource: a run started on 2 resumes on the caller's 1, and a finished run is reused."""
    import torch

    from prcli.train.runs import run_or_reuse

    run, seen = tmp_path / "run", []
    original, log = AlternatingTrainer.train, AlternatingTrainer._log_metrics

    def counted(self):  # type: ignore[no-untyped-def]
        seen.append(torch.get_num_threads())
        return original(self)

    def interrupted_after_the_first_checkpoint(self, row):  # type: ignore[no-untyped-def]
        log(self, row)
        if len(seen) == 1:
            raise KeyboardInterrupt

    monkeypatch.setattr(AlternatingTrainer, "train", counted)
    monkeypatch.setattr(AlternatingTrainer, "_log_metrics", interrupted_after_the_first_checkpoint)
    with pytest.raises(KeyboardInterrupt):
        start_run(_cfg(threads=2), run, progress=False)
    out, how = run_or_reuse(_cfg(threads=1), run)
    assert how == "resumed" and seen == [2, 1]
    assert run_or_reuse(_cfg(threads=2), run) == (out, "reused")


def _snapshot(run: Path) -> dict[str, bytes]:
    return {str(p.relative_to(run)): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}


@pytest.mark.parametrize(
    ("victim", "content"),
    [
        ("agent_player_1.zip", None),
        ("adversary_player_1_vs_player_0.zip", None),
        ("state.json", None),
        ("agent_player_0.zip", b"not a zip"),
    ],
)
def test_corrupt_checkpoint_is_reported_and_touches_nothing(tmp_path: Path, victim: str, content: bytes | None) -> None:
    """A bad checkpoint fails before any log is opened: every file in the run directory stays byte-identical."""
    run = tmp_path / "run"
    cfg = _cfg(method="prim", total_steps=512)
    start_run(cfg, run, progress=False)
    (run / "eval.json").unlink()
    path = run / "models" / victim
    path.write_bytes(content if content is not None else path.read_bytes()[: path.stat().st_size // 2])  # truncated
    before = _snapshot(run)
    assert any(k.endswith("progress.csv") and v for k, v in before.items())
    with pytest.raises(PrcliError, match="corrupt or incomplete checkpoint"):
        resume_run(run, progress=False)
    assert _snapshot(run) == before


def test_resume_without_models_refuses_and_touches_nothing(tmp_path: Path) -> None:
    import shutil

    run = tmp_path / "run"
    start_run(_cfg(method="prim", total_steps=512), run, progress=False)
    (run / "eval.json").unlink()
    shutil.rmtree(run / "models")
    before = _snapshot(run)
    with pytest.raises(PrcliError, match="no checkpoint to resume from"):
        resume_run(run, progress=False)
    assert _snapshot(run) == before


def _progress_steps(path: Path) -> list[int]:
    import csv

    rows = list(csv.DictReader(path.open()))
    return [int(float(r["time/total_timesteps"])) for r in rows if r.get("time/total_timesteps")]


def _event_steps(folder: Path) -> list[tuple[str, int]]:
    """Every (tag, step) of the scalar summaries in the TensorBoard event files of ``folder``."""
    from tensorboard.backend.event_processing.event_file_loader import EventFileLoader

    out = []
    for path in sorted(folder.glob("events.out.tfevents*")):
        for event in EventFileLoader(str(path)).Load():
            out += [(v.tag, int(event.step)) for v in event.summary.value]
    return sorted(out)


def test_resume_continues_sb3_progress_csv(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """An interrupted run and its resume leave one progress.csv per model, as an uninterrupted run would."""
    whole = tmp_path / "whole"
    start_run(_cfg(method="prim", **{"lambda": 0.5}), whole, progress=False)
    run, calls = tmp_path / "run", {"n": 0}
    original = AlternatingTrainer._train_adversaries

    def flaky(self, row):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        if calls["n"] == 2:  # iteration 2: the agents have logged rows past the checkpoint
            raise KeyboardInterrupt
        original(self, row)

    monkeypatch.setattr(AlternatingTrainer, "_train_adversaries", flaky)
    with pytest.raises(KeyboardInterrupt):
        start_run(_cfg(method="prim", **{"lambda": 0.5}), run, progress=False)
    monkeypatch.setattr(AlternatingTrainer, "_train_adversaries", original)
    resume_run(run, progress=False)
    for name in ["agent_player_0", "agent_player_1", "adversary_player_1_vs_player_0"]:
        steps = _progress_steps(run / "logs" / name / "progress.csv")
        assert steps and steps == _progress_steps(whole / "logs" / name / "progress.csv"), name
        # TensorBoard: one event file per model however often it was resumed, each step logged once, as in the
        # uninterrupted run (less the train/* statistics of the update just before the checkpoint, which SB3
        # keeps to log with the next step: a resumed model starts without them, in progress.csv too)
        assert len(list((run / "logs" / name).glob("events.out.tfevents*"))) == 1, name
        got, want = _event_steps(run / "logs" / name), _event_steps(whole / "logs" / name)
        assert len(got) == len(set(got)) and set(got) <= set(want), name
        assert {step for _, step in got} == {step for _, step in want}, name
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2, 3]


@pytest.mark.parametrize(
    ("over", "match"),
    [
        ({"learning_rat": 1}, "learning_rat: unknown key"),
        ({"ppo": {"clip": 0.1}}, "ppo.clip: unknown key"),
        ({"lambda": -1}, "lambda: Input should be greater than or equal to 0"),
        ({"method": "sbpr", "lambda": 2}, "SBPR injects with probability p"),
        ({"method": "sbpr", "ablation": {"no_value_function": True}}, "applies to PRIM only"),
        ({"method": "baseline", "ablation": {"no_adversary": True}}, "baseline has no adversary"),
    ],
)
def test_bad_configs_name_the_problem(over: dict, match: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(PrcliError, match=match):
        load_config(ASSETS / "tiny.yaml", over)


def test_fixed_adversary_action_must_exist(tmp_path: Path) -> None:
    with pytest.raises(PrcliError, match="unknown action for player_1 'INTERACT'"):
        start_run(_cfg(method="sbpr", ablation={"fixed_adversary_action": "INTERACT"}), tmp_path / "r", progress=False)
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    "ablation",
    [{"no_adversary": True}, {"no_adversary_norm": True}, {"no_value_function": True}, {"fixed_adversary_action": "Z"}],
)
def test_prim_ablations_run_and_learn_the_3x3_game(tmp_path: Path, ablation: dict) -> None:  # type: ignore[type-arg]
    out = start_run(_cfg(method="prim", ablation=ablation, **{"lambda": 0.5}), tmp_path / "r", progress=False)
    assert out["greedy_actions"] == {"player_0": "Y", "player_1": "Y"}


def test_task_value_option_learns_task_values(tmp_path: Path) -> None:
    run = tmp_path / "r"
    out = start_run(_cfg(method="prim", power_value="task", **{"lambda": 0.5}), run, progress=False)
    assert out["greedy_actions"] == {"player_0": "Y", "player_1": "Y"}
    assert (run / "models" / "task_value_player_0.pt").is_file()


def test_entropy_and_learning_rate_schedules_are_linear_over_the_run(tmp_path: Path) -> None:
    ppo = {"n_steps": 16, "ent_coef": 0.1, "ent_coef_final": 0.0, "learning_rate": 1e-3, "learning_rate_final": 1e-4}
    cfg = _cfg(method="baseline", ppo=ppo)
    trainer = AlternatingTrainer(cfg, tmp_path / "r", progress=False)
    trainer.train()
    total = cfg.iterations * cfg.phase_steps
    frac = (total - 16 * cfg.n_envs) / total  # at the last rollout start
    model = trainer.agents[0]
    assert model.ent_coef == pytest.approx(0.1 * (1 - frac))
    lr = 1e-3 + (1e-4 - 1e-3) * frac
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(lr)


def test_time_budget_stops_early_and_evaluates(tmp_path: Path) -> None:
    out = start_run(_cfg(method="prim", time_budget_s=0.01, total_steps=5120), tmp_path / "r", progress=False)
    assert out["training"]["stopped"] == "time_budget"
    assert out["training"]["iterations"] == 1  # the first iteration always runs, then the budget is spent
    assert out["greedy_actions"]["player_0"] in {"X", "Y", "Z"}


def test_dr_schedule_reaches_every_env(tmp_path: Path) -> None:
    """dr_prob → dr_prob_final linearly over the iterations, in the agents' and the adversaries' envs."""
    cfg = _cfg(env="two_step_trust", method="prim", dr_prob=1.0, dr_prob_final=0.0)
    assert [cfg.dr_prob_at(k) for k in range(cfg.iterations)] == [1.0, 0.5, 0.0]
    trainer = AlternatingTrainer(cfg, tmp_path / "run", progress=False)
    trainer.train()
    rows = [json.loads(line) for line in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    assert [r["train/dr_prob"] for r in rows] == [1.0, 0.5, 0.0]
    envs = [m.get_env() for m in [*trainer.agents.values(), *trainer.adversaries.values()]]
    assert len(envs) == 4 and all(e.dr_prob == 0.0 for e in envs)  # type: ignore[union-attr]


def test_stop_at_task_reward_ends_after_the_first_evaluation_that_reaches_it(tmp_path: Path) -> None:
    # attack_defense's baseline reaches its task optimum (X, X) quickly: stop at the first evaluation that shows it
    cfg = _cfg(method="baseline", total_steps=512 * 8, eval_every=1, stop_at_task_reward=-1e9)
    out = start_run(cfg, tmp_path / "run", progress=False)
    assert out["training"]["stopped"] == "task_reward_reached" and out["training"]["iterations"] == 1
    full = start_run(cfg.model_copy(update={"stop_at_task_reward": None}), tmp_path / "full", progress=False)
    assert full["training"]["iterations"] == 8 and full["training"]["stopped"] == "completed"


def test_deviation_dr_trains_and_starts_episodes_off_policy(tmp_path: Path) -> None:
    cfg = _cfg(env="two_step_trust", method="prim", dr_prob=0.5, dr_source="deviation")
    trainer = AlternatingTrainer(cfg, tmp_path / "run", progress=False)
    trainer.train()
    env = trainer.agents[0].get_env()
    assert env.dr_source == "deviation" and len(env.state_buffer) > 0  # type: ignore[union-attr]
    assert all(adv.get_env().dr_prob == 0.0 for adv in trainer.adversaries.values())  # type: ignore[union-attr]


def _agent_weights(run: Path, agent: str) -> dict:  # type: ignore[type-arg]
    from prcli.train.model_files import load_ppo
    from prcli.train.rundir import RunDir, agent_model_name

    return load_ppo(RunDir(run).model(agent_model_name(agent))).policy.state_dict()


def test_init_policies_starts_the_learners_from_another_runs_policies(tmp_path: Path) -> None:
    """``init_policies``: weights from a (slim, exported) run of the same seed; bad sources named in one line."""
    import torch

    from prcli.train.model_files import slim_zip_bytes

    source = tmp_path / "source_seed3"
    start_run(_cfg(method="baseline", seed=3, total_steps=512), source)
    exported = tmp_path / "exported_seed3" / "models"
    exported.mkdir(parents=True)
    for zipped in (source / "models").glob("agent_*.zip"):
        (exported / zipped.name).write_bytes(slim_zip_bytes(zipped))
    fresh = AlternatingTrainer(_cfg(method="prim", seed=3), tmp_path / "fresh")
    warm_cfg = _cfg(method="prim", seed=3, init_policies=str(tmp_path / "exported_seed{seed}"))
    warm = AlternatingTrainer(warm_cfg, tmp_path / "warm")
    for i, agent in warm.agents.items():
        want = _agent_weights(source, warm.game.agents[i])
        got, untouched = agent.policy.state_dict(), fresh.agents[i].policy.state_dict()
        assert all(torch.equal(got[k], want[k]) for k in want)
        assert not all(torch.equal(untouched[k], want[k]) for k in want)
    assert start_run(warm_cfg, tmp_path / "warm_run")["task_reward"] is not None  # and trains on from there
    with pytest.raises(PrcliError, match="is not a run directory with models/"):
        AlternatingTrainer(_cfg(method="prim", init_policies=str(tmp_path / "nowhere")), tmp_path / "bad")
    with pytest.raises(PrcliError, match="does not fit this run's network"):
        AlternatingTrainer(_cfg(method="prim", init_policies=str(source), network={"hidden": [8]}), tmp_path / "bad")
    partial = tmp_path / "partial" / "models"
    partial.mkdir(parents=True)
    first = sorted(exported.glob("agent_*.zip"))[0]
    (partial / first.name).write_bytes(first.read_bytes())  # one agent's policy only
    with pytest.raises(PrcliError, match="is missing \\(the run must have trained agent"):
        AlternatingTrainer(_cfg(method="prim", init_policies=str(tmp_path / "partial")), tmp_path / "bad")
    assert not (tmp_path / "bad").exists()
