"""Training configs: YAML files in ``configs/`` validated by pydantic models (unknown keys are errors)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import ConfigDict, Field, ValidationError, model_validator

from prcli.config_files import Strict, find_config, format_validation_error, merge_mappings
from prcli.errors import PrcliError
from prcli.games import Game, load_game
from prcli.games.base import KitchenEngine
from prcli.train.estimators import DEFAULT_ESTIMATOR, EstimatorName
from prcli.train.estimators import REGISTRY as ESTIMATORS
from prcli.train.methods import REGISTRY, MethodName
from prcli.train.schedule import Schedule


class PPOConfig(Strict):
    """PPO hyper-parameters (SB3 names); the paper tuned clip and grad norm for SBPR."""

    learning_rate: float = Field(3e-4, gt=0, description="Adam step size.")
    n_steps: int = Field(32, ge=1, description="Rollout length per env per update.")
    batch_size: int = Field(64, ge=1, description="Minibatch size.")
    n_epochs: int = Field(4, ge=1, description="Optimisation epochs per update.")
    gamma: float = Field(0.99, gt=0, le=1, description="Discount factor.")
    gae_lambda: float = Field(0.95, ge=0, le=1, description="GAE λ.")
    clip_range: float = Field(0.2, gt=0, description="PPO clip parameter.")
    max_grad_norm: float = Field(0.5, gt=0, description="Gradient clipping norm.")
    ent_coef: float = Field(0.01, ge=0, description="Entropy bonus at the start of training.")
    ent_coef_final: float | None = Field(None, ge=0, description="Entropy bonus at the end (linear schedule); None = constant.")
    learning_rate_final: float | None = Field(
        None, gt=0, description="Learning rate at the end of the run (linear schedule over all phases); None = constant."
    )
    vf_coef: float = Field(0.5, ge=0, description="Value loss weight.")
    target_kl: float | None = Field(
        None, gt=0, description="Stop an update's epochs once the approximate KL passes 1.5× this (SB3); None = never."
    )


class NetworkConfig(Strict):
    """Policy/value network: MLP by default; ``cnn`` for grid observations."""

    arch: Literal["mlp", "cnn"] = Field("mlp", description="Feature extractor.")
    hidden: list[int] = Field(default_factory=lambda: [64, 64], description="Hidden layer sizes.")


class AblationConfig(Strict):
    """Table 4/5 ablations; each applies to some methods only (checked below)."""

    no_adversary: bool = Field(False, description="PRIM/SBPR: exhaustive search over j's actions instead of a learned adversary.")
    no_adversary_norm: bool = Field(False, description="Adversary reward without the V_i(s) normalisation.")
    no_value_function: bool = Field(False, description="PRIM: estimate continuations by rollouts to the episode end.")
    fixed_adversary_action: str | None = Field(
        None, description="Adversary replaced by one named action (Table 5's interact oracle)."
    )


class TrainConfig(Strict):
    """Everything ``prcli train`` needs; the resolved copy is written to the run directory."""

    env: str = Field(
        "larger_attack_defense",
        description="The game: a name in envs/ or a game file's path, overcooked:LAYOUT, or module:factory "
        "(a PettingZoo ParallelEnv).",
    )
    method: MethodName = Field(
        "prim", description="Training method: " + "; ".join(f"{m.name}, {m.summary}" for m in REGISTRY.values())
    )
    lam: float = Field(0.25, ge=0, alias="lambda", description="λ: PRIM penalty weight / SBPR injection probability.")
    seed: int = Field(0, description="Seed for every RNG.")
    total_steps: int = Field(20_000, ge=1, description="Environment steps per learning agent over the whole run.")
    agent_phase_steps: int = Field(2_048, ge=1, description="Env steps per agent per iteration.")
    adversary_phase_steps: int = Field(1_024, ge=0, description="One-step episodes per adversary per iteration.")
    n_envs: int = Field(8, ge=1, description="Vectorised envs per agent (DummyVecEnv-style, one process).")
    learners: list[str] | None = Field(None, description="Agents that learn; others follow the game file's policy. None = all.")
    dr_prob: float = Field(0.0, ge=0, le=1, description="Probability of a domain-randomised episode start.")
    dr_source: Literal["random", "deviation"] = Field(
        "random",
        description="Where domain-randomised episodes start: random valid states (game.random_state), or "
        "'deviation': a visited state one step after a random co-player's random action (the off-policy "
        "states PRIM's estimate values; the agents' episodes only).",
    )
    dr_prob_final: float | None = Field(
        None,
        ge=0,
        le=1,
        description="DR probability in the last iteration (linear schedule from dr_prob over the iterations, for the "
        "agents' and the adversaries' episodes); None = dr_prob throughout.",
    )
    aggregate: Literal["mean", "max", "sum"] = Field("mean", description="Power aggregation over co-players.")
    adversary_sampling: Literal["greedy", "sample"] = Field(
        "greedy", description="How PRIM's counterfactual and SBPR's injection use the adversary: its argmax or a draw."
    )
    power_value: Literal["critic", "task"] = Field(
        "critic",
        description="V_i in PRIM's power estimate and the adversary reward: the ego's PPO critic (the paper) "
        "or a task-only value net (Definition 1).",
    )
    power_estimator: EstimatorName = Field(
        DEFAULT_ESTIMATOR,
        description="PRIM: how the power in its reward −λ·power is estimated: "
        + "; ".join(f"'{e.name}', {e.summary}" for e in ESTIMATORS.values())
        + " (docs/methods.md). The old value 'exact' is read as 'ground_truth'.",
    )
    exact_power_fraction: float = Field(
        1.0,
        gt=0,
        le=1,
        description="power_estimator: ground_truth or distilled: the fraction of visited steps whose ground-truth power "
        "is computed. ground_truth: each gets −λ·power/fraction and the others 0, so the penalty is unbiased for every "
        "fraction (more variance below 1); distilled: the labels of the power network, which predicts the other steps.",
    )
    init_policies: str | None = Field(
        None,
        description="A run directory (full or exported) whose agents' policies (actor and critic weights) the learners "
        "start from, instead of fresh networks; '{seed}' in it is replaced by this run's seed, so a sweep row can start "
        "each seed from the same seed of another row. The optimizer starts fresh; the schedules restart. None: fresh.",
    )
    lambda_ramp_steps: int = Field(
        0,
        ge=0,
        description="PRIM: env steps per agent over which the penalty weight rises linearly from 0 to λ, so the "
        "team learns the task before the penalty bites (0: λ from the start). Evaluations always use λ.",
    )
    lambda_ramp_start: int = Field(
        0,
        ge=0,
        description="PRIM: env steps per agent with no penalty before the λ ramp (or, without one, λ itself) begins, "
        "so the team learns the task first; the ground-truth and distilled estimators compute nothing there.",
    )
    task_floor: float | None = Field(
        None,
        gt=0,
        le=1,
        description="PRIM and SBPR: keep the team's task return at or above this share of a reference and lower the "
        "power as far as that allows: λ (SBPR's p) is a multiplier set every iteration from the gap (docs/methods.md, "
        "'The task floor'); the config's lambda is then only the λ the evaluations score at. The reference is the task "
        "before lambda_ramp_start (which the floor needs), or task_reference. None: the fixed lambda.",
    )
    task_reference: float | str | None = Field(
        None,
        description="task_floor: the task return to keep a share of: a number, or a finished run directory whose "
        "eval.json task reward is used. None: the team's own, averaged over the last iterations before lambda_ramp_start.",
    )
    task_value_lambda: float = Field(
        0.0,
        ge=0,
        le=1,
        description="power_value: task only: λ of the task-value net's TD(λ) targets (0 = TD(0), the first version; "
        "0.95 = the PPO critic's GAE λ).",
    )
    eval_every: int = Field(5, ge=1, description="Ground-truth evaluation every K iterations.")
    eval_episodes: int = Field(1, ge=1, description="Episodes per evaluation (exact on enumerable games).")
    shaping: float = Field(0.0, ge=0, description="Kitchens: initial weight of the training-only shaping reward (0 = off).")
    shaping_anneal_steps: int = Field(
        1_000_000, ge=1, description="Env steps per agent over which the shaping weight falls linearly to 0."
    )
    penalty_ramp_steps: int = Field(
        0,
        ge=0,
        description="Kitchens with an explosion penalty: env steps per agent over which the penalty in the training "
        "reward rises linearly from 0 to full (0: full from the start). Training-only; evaluations use the full penalty.",
    )
    penalty_ramp_start: int = Field(
        0,
        ge=0,
        description="Kitchens with an explosion penalty: env steps per agent with no penalty in the training reward "
        "before the penalty ramp (or, without one, the full penalty) begins, so the team learns to cook first. "
        "Training-only; evaluations use the full penalty.",
    )
    time_budget_s: float | None = Field(
        None, gt=0, description="Stop after the iteration that exceeds this training wall time (s), then evaluate."
    )
    time_feature: bool = Field(
        False,
        description="Kitchens: a time-left layer (T − t)/T in the observation (finite-horizon values are not Markov "
        "without it; the simulator's encoding has only the urgency bit).",
    )
    stop_at_task_reward: float | None = Field(
        None,
        description="Stop after the first ground-truth evaluation whose task reward reaches this (time-to-result "
        "benchmarks, e.g. 140 = 7 soups in Close-Pot-Far-Pot); None = train the whole budget.",
    )
    threads: int = Field(1, ge=1, description="torch threads for this run.")
    kitchen_engine: KitchenEngine = Field(
        "fast",
        description="Kitchens: how a joint step is computed: 'fast' (prcli's step-exact engine) or 'simulator' (the "
        "overcooked simulator, the reference). Same results either way; a layout the fast engine cannot model "
        "exactly uses the simulator, with a notice. Other games ignore it.",
    )
    ppo: PPOConfig = Field(default_factory=PPOConfig)  # type: ignore[arg-type]
    adversary_ppo: PPOConfig = Field(
        default_factory=lambda: PPOConfig(n_steps=16, batch_size=64, gamma=0.99, ent_coef=0.01)  # type: ignore[call-arg]
    )
    network: NetworkConfig = Field(default_factory=NetworkConfig)  # type: ignore[arg-type]
    ablation: AblationConfig = Field(default_factory=AblationConfig)  # type: ignore[arg-type]

    model_config = ConfigDict(extra="forbid", validate_assignment=True, populate_by_name=True)

    @model_validator(mode="after")
    def _check_method_options(self) -> TrainConfig:
        problems = REGISTRY[self.method].check(self)
        ab = self.ablation
        if self.task_reference is not None and self.task_floor is None:
            problems.append("task_reference: applies with task_floor only")
        elif self.task_reference is not None:
            from prcli.train.task_floor import reference_from

            try:
                reference_from(self.task_reference, self.seed)  # found and readable before anything is written
            except PrcliError as e:
                problems.append(str(e))
        if self.task_floor is not None and self.task_reference is None and self.lambda_ramp_start <= 0:
            problems.append(
                "task_floor: needs lambda_ramp_start > 0 (the phase whose task is the reference) or a task_reference"
            )
        if ab.no_adversary and (ab.fixed_adversary_action or ab.no_adversary_norm):
            problems.append("ablation.no_adversary: exhaustive search has no learned adversary to fix or normalise")
        if problems:
            raise ValueError("; ".join(problems))
        return self

    @property
    def iterations(self) -> int:
        """Number of alternation iterations implied by ``total_steps`` (derived, never written back)."""
        return max(1, -(-self.total_steps // self.phase_steps))

    def load_game(self, kitchen_engine: str | None = None) -> Game:
        """The run's game as it was trained: its engine (or ``kitchen_engine``) and observation options."""
        return load_game(self.env, kitchen_engine=kitchen_engine or self.kitchen_engine, time_feature=self.time_feature)

    def problems_with(self, game: Game) -> list[str]:
        """What this config asks of ``game`` that the game lacks, each in one line (empty: none).

        The checks a config cannot make alone: agent and action names, a shaping reward, an explosion
        penalty to ramp. ``prcli train`` and ``prcli sweep`` make them before anything is written, and the
        trainer once at construction; the shaping and penalty hooks keep only their own class guards.
        """
        problems: list[str] = []
        for name in self.learners or []:
            try:
                game.agent_index(name)
            except PrcliError as e:
                problems.append(f"learners: {e}")
        if (action := self.ablation.fixed_adversary_action) is not None:
            for j in range(game.num_agents):
                try:
                    game.action_index(j, action)
                except PrcliError as e:
                    problems.append(f"ablation.fixed_adversary_action: {e}")
        if self.shaping > 0 and not game.has_shaping:
            problems.append(f"shaping: game {game.name!r} has no shaping reward; set shaping: 0")
        if (self.penalty_ramp_steps > 0 or self.penalty_ramp_start > 0) and game.explosion_penalty == 0:
            problems.append(
                f"penalty_ramp_steps: game {game.name!r} has no explosion penalty to ramp; "
                "set penalty_ramp_steps: 0 and penalty_ramp_start: 0"
            )
        return problems

    # The schedules, each built from its flat keys here (prcli/train/schedule.py); None: not scheduled.

    @property
    def lambda_schedule(self) -> Schedule:
        """λ's (SBPR's p's) factor over the ego's env steps: 0 before ``lambda_ramp_start``, then to 1 over ``lambda_ramp_steps``.

        (0 steps: a step to 1 at the start.) The level is ``lam``, or a task floor's λ.
        """
        return Schedule(start=self.lambda_ramp_start, ramp=self.lambda_ramp_steps)

    @property
    def penalty_schedule(self) -> Schedule | None:
        """The share of the explosion penalty in the training reward over the ego's env steps (None: the full penalty)."""
        if self.penalty_ramp_steps == 0 and self.penalty_ramp_start == 0:
            return None
        return Schedule(start=self.penalty_ramp_start, ramp=self.penalty_ramp_steps)

    @property
    def shaping_schedule(self) -> Schedule | None:
        """The shaping weight's factor over the ego's env steps: 1 → 0 over ``shaping_anneal_steps`` (None: no shaping)."""
        if self.shaping <= 0:
            return None
        return Schedule(ramp=max(1, self.shaping_anneal_steps), initial=1.0, final=0.0)

    @property
    def ent_coef_schedule(self) -> Schedule | None:
        """The entropy coefficient over the model's total steps (all phases); None: ``ppo.ent_coef`` throughout."""
        if self.ppo.ent_coef_final is None:
            return None
        total = max(1, self.iterations * self.phase_steps)
        return Schedule(ramp=total, initial=self.ppo.ent_coef, final=self.ppo.ent_coef_final)

    @property
    def learning_rate_schedule(self) -> Schedule | None:
        """The learning rate over the model's total steps (all phases); None: ``ppo.learning_rate`` throughout."""
        if self.ppo.learning_rate_final is None:
            return None
        total = max(1, self.iterations * self.phase_steps)
        return Schedule(ramp=total, initial=self.ppo.learning_rate, final=self.ppo.learning_rate_final)

    @property
    def dr_schedule(self) -> Schedule | None:
        """The DR probability over the (0-based) iterations, ``dr_prob`` to ``dr_prob_final``; None: ``dr_prob`` throughout."""
        if self.dr_prob_final is None:
            return None
        if self.iterations <= 1:
            return Schedule.constant(self.dr_prob)
        return Schedule(ramp=self.iterations - 1, initial=self.dr_prob, final=self.dr_prob_final)

    def dr_prob_at(self, iteration: int) -> float:
        """The DR probability of (0-based) ``iteration`` under the schedule."""
        schedule = self.dr_schedule
        return self.dr_prob if schedule is None else schedule.value(iteration)

    @property
    def phase_steps(self) -> int:
        """Env steps per agent per iteration: ``agent_phase_steps``, capped by ``total_steps`` (derived)."""
        return min(self.agent_phase_steps, self.total_steps)

    @property
    def uses_adversary(self) -> bool:
        """Whether learned adversaries are trained (the method's say, after the ablations)."""
        return REGISTRY[self.method].uses_adversary(self)

    def to_yaml(self) -> str:
        """The resolved config as YAML (``lambda`` spelled out)."""
        return yaml.safe_dump(self.model_dump(by_alias=True), sort_keys=False)


def default_config_for(env: str) -> Path | None:
    """``configs/<game>.yaml`` for a game name, if the project ships one (the game's base config)."""
    try:
        return find_config(Path(env).stem)
    except PrcliError:
        return None


def load_config(
    path: Path | None = None, overrides: dict[str, Any] | None = None, *, flags: dict[str, str] | None = None
) -> TrainConfig:
    """Load a YAML config (or the defaults), apply nested ``overrides`` and validate everything at once.

    ``flags``: the command-line option behind each override's dotted key (``{"lambda": "--lambda"}``), which
    an error in that value names instead of the config file.
    """
    data: dict[str, Any] = {}
    if path is not None:
        from prcli.io import read_yaml_mapping

        data = read_yaml_mapping(Path(path), "config file")
    data = merge_mappings(data, overrides or {})
    try:
        return TrainConfig.model_validate(data)
    except ValidationError as e:
        raise PrcliError(format_validation_error(e, flags, f"{path}: " if path else "")) from None
