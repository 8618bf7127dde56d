"""The alternating trainer of Algorithms 1 and 2, written once for every method and game.

Each iteration trains every learning agent for one phase (SB3 ``learn(..., reset_num_timesteps=False)``)
while the others are frozen, then every adversary. Methods differ only in the hooks they give the
ego's env (:mod:`prcli.train.methods`, looked up in its registry), so this module never asks which
method it runs.
"""

from __future__ import annotations

import json
import random
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger, TensorBoardOutputFormat
from tqdm.auto import tqdm

from prcli.errors import PrcliError
from prcli.evaluate.evaluation import evaluate
from prcli.games import Game
from prcli.games.actors import Actor, ActorRef, FixedActionActor, GameDefaultActor, ModelActor, ValueFn, observe
from prcli.io import atomic_write_json
from prcli.train.adversary import AdversaryVecEnv, ExhaustiveAdversaryActor, adversary_agreement
from prcli.train.callbacks import EgoStats, EntropySchedule, SettleRewards
from prcli.train.config import PPOConfig, TrainConfig
from prcli.train.ego_vec_env import EgoVecEnv
from prcli.train.hooks import ActionHook, RewardHook, combine, hook_metrics, restore_step_counts, settles
from prcli.train.logs import AppendingCSVOutputFormat, merge_event_files, truncate_progress
from prcli.train.methods import EgoContext, get_method
from prcli.train.model_files import load_ppo, refuse_slim
from prcli.train.networks import policy_kwargs
from prcli.train.rundir import RunDir, adversary_model_name, agent_model_name
from prcli.train.shaping import PenaltyRamp, ShapingReward
from prcli.train.state_buffer import StateBuffer
from prcli.train.task_floor import FloorTraining, TaskFloor, reference_from
from prcli.train.task_value import TaskValueNet, TaskValueTraining
from prcli.train.values import LazyCritic, RolloutValue


def seed_everything(seed: int) -> None:
    """Seed Python, NumPy and torch in one place."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


def ppo_kwargs(cfg: PPOConfig) -> dict[str, Any]:
    """SB3 PPO keyword arguments from a :class:`PPOConfig`."""
    out = cfg.model_dump()
    out.pop("ent_coef_final")
    out.pop("learning_rate_final")
    return out


class AlternatingTrainer:
    """Builds the agents, adversaries and their envs from a config, trains, checkpoints, evaluates.

    Args:
        run_dir: where config, models (``models/``), logs, ``metrics.jsonl`` and ``eval.json`` live.
    """

    def __init__(self, config: TrainConfig, run_dir: Path, *, progress: bool = True) -> None:
        self.cfg, self.run_dir, self.progress = config, Path(run_dir), progress
        self.layout = RunDir(self.run_dir)
        self.game: Game = config.load_game()
        if problems := config.problems_with(self.game):  # the one check of the config against its game
            raise PrcliError("; ".join(problems))
        seed_everything(config.seed)
        torch.set_num_threads(config.threads)
        self.learners = self._learners()
        self.rng = np.random.default_rng(config.seed)
        self.actors: dict[int, Actor] = {i: GameDefaultActor(self.game, i) for i in range(self.game.num_agents)}
        self.adv_actors: dict[tuple[int, int], Actor] = {}
        self.buffers = {i: StateBuffer() for i in self.learners}
        self.agents: dict[int, PPO] = {}
        self.adversaries: dict[tuple[int, int], PPO] = {}
        self.method = get_method(config.method)
        self.hooks: dict[int, tuple[ActionHook | None, RewardHook | None]] = {}  # per ego: (action, reward)
        self.stats = {i: EgoStats() for i in self.learners}
        self.iteration = 0
        self.elapsed_s = 0.0  # training wall time over all sessions of this run (for time budgets)
        self._last_eval: dict[str, Any] | None = None
        self._last_eval_iteration = -1
        self._logs_open = False
        self.task_values = {
            i: TaskValueNet(self.game, i, config.network.hidden, gamma=config.ppo.gamma)
            for i in self.learners
            if config.power_value == "task"
        }
        self.floor: FloorTraining | None = None
        if config.task_floor is not None:  # λ set every iteration by the floor's multiplier
            reference = reference_from(config.task_reference, config.seed)
            floor = TaskFloor(config.task_floor, config.lambda_ramp_start, config.phase_steps, reference)
            self.floor = FloorTraining(floor, self.game, self.actors, config.seed)
        self._build()
        if config.init_policies is not None:
            self._init_policies(Path(config.init_policies.replace("{seed}", str(config.seed))))

    # ---- construction ---------------------------------------------------------------------
    def _learners(self) -> list[int]:
        names = self.cfg.learners
        return list(range(self.game.num_agents)) if names is None else [self.game.agent_index(n) for n in names]

    def _ppo(self, env: Any, cfg: PPOConfig, seed: int) -> PPO:
        kw = ppo_kwargs(cfg)
        n_rollout = kw["n_steps"] * env.num_envs
        kw["batch_size"] = min(kw["batch_size"], n_rollout)
        pk = policy_kwargs(self.cfg.network.arch, self.cfg.network.hidden, env.observation_space)
        return PPO("MlpPolicy", env, policy_kwargs=pk, seed=seed, device="cpu", verbose=0, **kw)

    def value_fn(self, ego: int) -> ValueFn:
        """``V_ego``: the ego's PPO critic, a task-only value net, or rollouts (no-value-function ablation)."""
        cfg = self.cfg
        if cfg.ablation.no_value_function:
            refs = {i: ActorRef(self.actors, i) for i in range(self.game.num_agents)}
            return RolloutValue(self.game, ego, refs, cfg.ppo.gamma, self.rng)
        if cfg.power_value == "task":
            return self.task_values[ego]
        return LazyCritic(self.game, ego, self.agents)

    def default_adversary(self, ego: int, coplayer: int, value: ValueFn) -> Actor:
        """The adversary for (ego, co-player) until a learned model replaces it: a fixed action, or exhaustive search."""
        cfg, game = self.cfg, self.game
        fixed = cfg.ablation.fixed_adversary_action
        if fixed is not None:
            return FixedActionActor(game.action_index(coplayer, fixed), game.num_actions(coplayer))
        refs = {i: ActorRef(self.actors, i) for i in range(game.num_agents)}
        return ExhaustiveAdversaryActor(game, ego, coplayer, refs, value, cfg.ppo.gamma, self.rng)

    def _ego_hooks(self, ego: int, adversaries: dict[int, Actor], value: ValueFn) -> tuple[ActionHook | None, RewardHook | None]:
        """The method's hooks for ``ego``, plus the game-level training rewards (shaping, penalty ramp)."""
        cfg, game = self.cfg, self.game
        actors = {i: ActorRef(self.actors, i) for i in range(game.num_agents)}
        ctx = EgoContext(cfg, game, ego, self.game.coplayers(ego), adversaries, value, self.rng, actors, self.floor)
        action_hook, method_reward = self.method.hooks(ctx)
        rewards = [] if method_reward is None else [method_reward]
        if (anneal := cfg.shaping_schedule) is not None:
            rewards.append(ShapingReward(game, cfg.shaping, anneal))
        if (penalty := cfg.penalty_schedule) is not None:
            rewards.append(PenaltyRamp(game, penalty))
        return action_hook, combine(rewards)

    def _build(self) -> None:
        cfg, game = self.cfg, self.game
        refs = {i: ActorRef(self.actors, i) for i in range(game.num_agents)}
        for i in self.learners:
            adv = {j: ActorRef(self.adv_actors, (i, j)) for j in self.game.coplayers(i)}
            value = self.value_fn(i)
            action_hook, reward_hook = self.hooks[i] = self._ego_hooks(i, dict(adv), value)
            env = EgoVecEnv(
                game,
                i,
                cfg.n_envs,
                {j: refs[j] for j in self.game.coplayers(i)},
                seed=cfg.seed + 101 * i,
                dr_prob=cfg.dr_prob,
                dr_source=cfg.dr_source,
                ego_actor=refs[i],
                state_buffer=self.buffers[i],
                action_hook=action_hook,
                reward_hook=reward_hook,
            )
            self.agents[i] = self._ppo(env, cfg.ppo, cfg.seed + i)
            self.actors[i] = ModelActor(self.agents[i])
        for i in self.learners:
            value = self.value_fn(i)
            for j in self.game.coplayers(i):
                self.adv_actors[(i, j)] = self.default_adversary(i, j, value)
                if not cfg.uses_adversary:
                    continue
                adv_env = AdversaryVecEnv(
                    game,
                    i,
                    j,
                    cfg.n_envs,
                    self.buffers[i],
                    {k: refs[k] for k in range(game.num_agents) if k != j},
                    value,
                    gamma=cfg.ppo.gamma,
                    normalise=not cfg.ablation.no_adversary_norm,
                    dr_prob=cfg.dr_prob if cfg.dr_source == "random" else 0.0,  # deviation starts: agents only
                    seed=cfg.seed + 1000 + 10 * i + j,
                )
                self.adversaries[(i, j)] = self._ppo(adv_env, cfg.adversary_ppo, cfg.seed + 1000 + 10 * i + j)
                self.adv_actors[(i, j)] = ModelActor(self.adversaries[(i, j)])

    def _init_policies(self, source: Path) -> None:
        """Start every learner from ``source``'s policy of the same agent (weights only; PrcliError naming the problem)."""
        run = RunDir(source)
        if not run.models.is_dir():
            raise PrcliError(f"init_policies: {source} is not a run directory with models/ (train or export one first)")
        for i in self.learners:
            path = run.model(agent_model_name(self.game.agents[i]))
            if not path.is_file():
                raise PrcliError(f"init_policies: {path} is missing (the run must have trained agent {self.game.agents[i]})")
            try:
                self.agents[i].policy.load_state_dict(load_ppo(path).policy.state_dict())
            except (RuntimeError, ValueError) as e:  # another network shape or game
                lines = [line.strip() for line in str(e).splitlines() if line.strip()]  # torch: a header, then the detail
                detail = (lines[1] if len(lines) > 1 else lines[0])[:200]
                raise PrcliError(f"init_policies: {path} does not fit this run's network ({detail})") from None

    def open_logs(self) -> None:
        """Give every model its SB3 logger: ``logs/<model>/progress.csv`` (appended to) and TensorBoard events.

        Called by :meth:`train`, never at construction, so that a resume that fails to load its checkpoint
        has opened (and truncated) nothing. On a resume the CSV rows past the checkpoint are dropped first
        (they will be recomputed), and the earlier sessions' TensorBoard events are folded into the first event
        file, cut back to the checkpoint likewise; this session writes a new one, which :meth:`close_logs` folds in.
        """
        if self._logs_open:
            return
        for name, model in self._models().items():
            folder = self.layout.logs(name)
            folder.mkdir(parents=True, exist_ok=True)
            csv_path = folder / "progress.csv"
            truncate_progress(csv_path, int(model.num_timesteps))
            merge_event_files(folder, int(model.num_timesteps))
            model.set_logger(Logger(str(folder), [AppendingCSVOutputFormat(str(csv_path)), TensorBoardOutputFormat(str(folder))]))
        if self.floor is not None:  # λ, the reference and the target, per iteration, in TensorBoard too
            self.floor.open_log(self.layout.logs("task_floor"), self._floor_steps())
        self._logs_open = True

    def close_logs(self) -> None:
        """Close every model's logger, folding its TensorBoard files into one (a finished run has one per model)."""
        if not self._logs_open:
            return
        for name, model in self._models().items():
            model.logger.close()
            merge_event_files(self.layout.logs(name))
        if self.floor is not None:
            self.floor.close_log(self.layout.logs("task_floor"))
        self._logs_open = False

    def _floor_steps(self) -> int:
        """The task floor's clock: the first learner's env steps (every learner trains the same phases)."""
        return int(self.agents[self.learners[0]].num_timesteps)


    def _models(self) -> dict[str, PPO]:
        out = {agent_model_name(self.game.agents[i]): m for i, m in self.agents.items()}
        out |= {adversary_model_name(self.game.agents[j], self.game.agents[i]): m for (i, j), m in self.adversaries.items()}
        return out

    # ---- checkpoints ----------------------------------------------------------------------
    def save_checkpoint(self) -> None:
        """Write every model and the trainer state into ``models/`` atomically (swap a fresh dir in)."""
        tmp, final, old = self.layout.models_tmp, self.layout.models, self.layout.models_old
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        for name, model in self._models().items():
            model.save(tmp / f"{name}.zip")
        state = {
            "elapsed_s": self.elapsed_s,
            "iteration": self.iteration,
            "iterations": self.cfg.iterations,
            "num_timesteps": {n: int(m.num_timesteps) for n, m in self._models().items()},
        }
        if self.floor is not None:  # the multiplier, the reference and the measure's draws continue on resume
            state["task_floor"] = self.floor.state_dict()
        for i, net in self.task_values.items():
            torch.save(net.net.state_dict(), self.layout.task_value(self.game.agents[i], tmp))
        for i in self.learners:
            if (reward := self.hooks[i][1]) is not None and reward.stateful:  # the distilled estimator's power net
                agent = self.game.agents[i]
                torch.save(reward.state_dict(), self.layout.reward_state(agent, tmp))
                torch.save(reward.replay_dict(), self.layout.reward_replay(agent, tmp))
        self.layout.state(tmp).write_text(json.dumps(state, indent=2))
        if final.exists():
            final.rename(old)
        tmp.rename(final)
        shutil.rmtree(old, ignore_errors=True)

    def load_checkpoint(self) -> None:
        """Restore models and iteration from ``models/`` (raises ``PrcliError`` if missing or corrupt).

        Everything is read into memory before anything in the run directory is written.
        """
        d = self.layout.models
        if not d.is_dir() and self.layout.models_old.is_dir():
            d = self.layout.models_old  # killed between the two renames of save_checkpoint
        if not d.is_dir():
            raise PrcliError(
                f"{self.run_dir}: no checkpoint to resume from (models/ is missing); "
                "start a new run with another --out, or move this directory away"
            )
        for name in self._models():
            refuse_slim(d / f"{name}.zip")  # an exported run's models: no optimizer state to continue from
        try:
            state = json.loads(self.layout.state(d).read_text())
            for name, model in self._models().items():
                loaded = PPO.load(d / f"{name}.zip", device="cpu")
                model.policy.load_state_dict(loaded.policy.state_dict())
                model.policy.optimizer.load_state_dict(loaded.policy.optimizer.state_dict())
                model.num_timesteps = int(state["num_timesteps"][name])
            for i, net in self.task_values.items():
                net.net.load_state_dict(torch.load(self.layout.task_value(self.game.agents[i], d)))
            self.iteration = int(state["iteration"])
            if self.floor is not None:
                self.floor.load_state_dict(state["task_floor"])
            self.elapsed_s = float(state.get("elapsed_s", 0.0))
            for i in self.learners:  # the reward hooks' clocks (shaping anneal, ramps) continue, not restart
                restore_step_counts(self.hooks[i][1], int(self.agents[i].num_timesteps))
                restore_step_counts(self.hooks[i][0], int(self.agents[i].num_timesteps))  # SBPR's p schedule
                if (reward := self.hooks[i][1]) is not None and reward.stateful:
                    agent = self.game.agents[i]
                    reward.load_state_dict(torch.load(self.layout.reward_state(agent, d), weights_only=False))
                    reward.load_replay_dict(torch.load(self.layout.reward_replay(agent, d), weights_only=False))
        except Exception as e:  # noqa: BLE001 - any unzip/unpickle/parse failure means a corrupt checkpoint
            raise PrcliError(f"{self.run_dir}: corrupt or incomplete checkpoint in {d.name}/ ({type(e).__name__}: {e})") from None

    # ---- training -------------------------------------------------------------------------
    def _log_metrics(self, row: dict[str, Any]) -> None:
        with open(self.layout.metrics, "a") as f:
            f.write(json.dumps(row) + "\n")

    def evaluate(self) -> dict[str, Any]:
        """Ground-truth evaluation of the current policies (determinised, exact)."""
        res = evaluate(
            self.game, self.actors, self.cfg.lam, aggregate=self.cfg.aggregate, gamma=1.0, episodes=self.cfg.eval_episodes
        )
        return res.to_json()

    def _train_adversaries(self, row: dict[str, Any]) -> None:
        for (i, j), model in self.adversaries.items():
            if len(self.buffers[i]) == 0:
                continue
            model.learn(self.cfg.adversary_phase_steps, reset_num_timesteps=False)
            states = self.buffers[i].sample(128, self.rng)
            agree = adversary_agreement(
                self.game, i, j, self.adv_actors[(i, j)], states, self.actors, self.value_fn(i), self.cfg.ppo.gamma, self.rng
            )
            row[f"adversary/agreement/{self.game.agents[j]}_vs_{self.game.agents[i]}"] = agree
        self._log_probes(row)

    def _log_probes(self, row: dict[str, Any]) -> None:
        """Each learned adversary's probability of the known worst action at the game's probe states (Fig. 4c)."""
        for name, probe in self.game.probe_states().items():
            i, j = probe.victim, probe.attacker
            if (i, j) not in self.adversaries:
                continue
            probs = self.adv_actors[(i, j)].probs([probe.state], observe(self.game, [probe.state], j))
            row[f"adversary/probe/{name}/{self.game.agents[j]}_vs_{self.game.agents[i]}"] = float(probs[0, probe.action])

    def train(self) -> dict[str, Any]:
        """Run the remaining iterations, checkpointing after each; return the final evaluation.

        Stopped by an exception (Ctrl-C included), the logs are closed first, so that nothing logged so far
        is lost (TensorBoard buffers its events) and the next resume folds them in.
        """
        try:
            return self._train()
        except BaseException:
            self.close_logs()
            raise

    def _train(self) -> dict[str, Any]:
        cfg = self.cfg
        schedules = {
            i: EntropySchedule(cfg.ent_coef_schedule, cfg.learning_rate_schedule) for i in self.learners
        }
        self.open_logs()
        what = f"λ={cfg.lam:g}" if cfg.task_floor is None else f"task floor {cfg.task_floor:g}"
        bar = tqdm(
            total=cfg.iterations, initial=self.iteration, desc=f"{cfg.method} {what}", unit="it", disable=not self.progress
        )
        stopped = None
        while self.iteration < cfg.iterations:
            if cfg.time_budget_s is not None and self.elapsed_s >= cfg.time_budget_s:
                stopped = "time_budget"
                break
            t0 = time.perf_counter()
            row: dict[str, Any] = {"iteration": self.iteration + 1}
            if (dr := cfg.dr_schedule) is not None:  # the DR schedule: every env's episode starts of this iteration
                row["train/dr_prob"] = p = dr.value(self.iteration)
                models = self._models().values() if cfg.dr_source == "random" else self.agents.values()
                for model in models:
                    model.get_env().set_attr("dr_prob", p)  # type: ignore[union-attr]
            for i in self.learners:
                callbacks: list[BaseCallback] = [schedules[i]]
                if (reward := self.hooks[i][1]) is not None and settles(reward):  # before the stats: the rollout's power
                    callbacks.append(SettleRewards(reward, self.stats[i]))
                callbacks.append(self.stats[i])
                if i in self.task_values:
                    callbacks.append(TaskValueTraining(self.task_values[i], cfg.task_value_lambda))
                self.agents[i].learn(cfg.phase_steps, reset_num_timesteps=False, callback=callbacks)
                stats = self.stats[i].take()
                name = self.game.agents[i]
                for key, val in hook_metrics(*self.hooks[i]).items():  # e.g. SBPR's injected steps
                    row[f"{key}/{name}"] = val
                row[f"train/task_return/{name}"] = stats["task_return"]
                row[f"power/estimate/{name}"] = stats["power_estimate"]
                row[f"train/steps/{name}"] = int(self.agents[i].num_timesteps)
            if cfg.uses_adversary and cfg.adversary_phase_steps > 0:
                self._train_adversaries(row)
            if self.floor is not None:
                row.update(self.floor.update(self._floor_steps()))
            self.iteration += 1
            if self.iteration % cfg.eval_every == 0 or self.iteration == cfg.iterations:
                row["eval"] = self._last_eval = self.evaluate()
                self._last_eval_iteration = self.iteration
            row["time/iteration_s"] = time.perf_counter() - t0
            self.elapsed_s += row["time/iteration_s"]
            row["time/elapsed_s"] = self.elapsed_s
            self.save_checkpoint()
            self._log_metrics(row)
            bar.update(1)
            bar.set_postfix(
                task=f"{np.nanmean([v for k, v in row.items() if k.startswith('train/task_return')]):.3g}",
                power=f"{np.nanmean([v for k, v in row.items() if k.startswith('power/estimate')]):.3g}",
            )
            target = cfg.stop_at_task_reward
            if target is not None and "eval" in row and row["eval"]["task_reward"] >= target:
                stopped = "task_reward_reached"
                break
        bar.close()
        last = self._last_eval if self._last_eval_iteration == self.iteration else None
        final = dict(last if last is not None else self.evaluate())
        final["training"] = {
            "iterations": self.iteration,
            "env_steps": {self.game.agents[i]: int(m.num_timesteps) for i, m in self.agents.items()},
            "elapsed_s": round(self.elapsed_s, 2),
            "stopped": stopped or "completed",
        }
        if self.floor is not None:
            final["task_floor"] = self.floor.summary()
        self.close_logs()
        atomic_write_json(self.layout.eval, final)
        return final
