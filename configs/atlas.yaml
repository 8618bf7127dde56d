# A power atlas of the classic Overcooked layouts (issue 21, point 3): which benchmark kitchens concentrate power,
# and what power regularisation costs in each. The layouts as the overcooked package ships them (overcooked:NAME:
# horizon 400, cook time 20, reward 20, one order of 3 onions, the layout's own shaping weights).
#
# Procedure: Table 4's at 1.2M (configs/table4_close_pot_far_pot.yaml: configs/close_pot_far_pot.yaml with DR 0.5 -> 0.1,
# target KL 0.02, entropy floor 0.005, 90 iterations of 8 PPO updates of 16 envs x one episode) scaled to the horizon:
# the same episodes, updates and schedules, so 90 iterations of 51,200 steps = 4,608,000 steps per chef.
# Why this budget (the issue asks for one at which the baseline reaches the soups the layout allows): the 2-seed
# pilot at the 242k procedure's equivalent, 921,600 steps (what `prcli train` gives a kitchen without a config,
# prcli/train/kitchen_defaults.py), is in results/pilots/atlas_921k: its training task return was still rising on
# cramped_room (148) and asymmetric_advantages (175), had barely begun on coordination_ring (24), and was 0
# throughout on forced_coordination; as on Close-Pot-Far-Pot, where 242k did not converge and 1.2M did.
# Rows: the task-only baseline and SBPR, the power regulariser that moves Table 4's teams (5 of 5 to two pots;
# PRIM moves none, and PRIM with exact power costs ~horizon^2, 14x Close-Pot-Far-Pot's, here); and one SBPR row
# at λ = 0.1 on forced_coordination, where SBPR at 0.25 never cooks (below).
# Stochastic ground truth (the greedy chefs of these shared rooms often deadlock at 0: the pilot's determinised
# task was 0 on 3 of 4 layouts) in the worker, with fewer episodes and rollouts than the tables' (5 x 16): its
# cost grows with horizon^2.
# Measured cost (2026-12-18, cramped_room seed 0, two runs at once): 26.5 min (baseline) and 33.9 min (SBPR) of training,
# then 10-19 min of stochastic evaluation in the worker; so the 30 runs take about 12 h with two workers.
# Seed 0 of every layout (2026-12-18, seventh session): 29-41 min of training, 10-28 min of evaluation (about 13-14 h
# for the 30). counter_circuit_o_1order's baseline and forced_coordination's SBPR never cooked on seed 0.
# All 33 runs (2026-12-18 to 2026-12-22, seventh to thirteenth sessions): 26-70 min of training and 10-35 min of
# stochastic evaluation per run, about 16 h with two workers; every run committed under results/sweeps/atlas.
#   git worktree add --detach ../snap HEAD && cd ../snap
#   PYTHONPATH=. prcli sweep configs/atlas.yaml --dry-run
#   PYTHONPATH=. prcli sweep configs/atlas.yaml --workers 2 --export-dir ../main/results/sweeps/atlas --git-commit
#   prcli stress RUN_seed0 RUN_seed1 RUN_seed2 --stochastic --drawn-time-only --fault random --fault frozen --fault adversarial \
#       --fault adversarial_2 --episodes 20 --seed 0 --out results/stress/atlas/<layout>__<row>.json   (per row: baseline, sbpr, sbpr_p0.1)
#   prcli atlas results/sweeps/atlas --stress results/stress/atlas --figure results/figures/atlas.png
name: atlas
export_dir: results/sweeps/atlas
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0, 1, 2]
evaluate_stochastic: {episodes: 3, samples: 8}
overrides:
  threads: 1
  total_steps: 4_608_000        # 90 iterations of 51,200 steps per chef (Table 4's 1,209,600 at T = 105, scaled)
  agent_phase_steps: 51_200     # 8 PPO updates of 16 envs x 400 steps
  shaping_anneal_steps: 921_600   # Table 4 kept the base's 241,920 (shaping gone after a fifth of the run), scaled
  eval_every: 10
  dr_prob: 0.5
  dr_prob_final: 0.1
  ppo:
    n_steps: 400                # one episode of T = 400 per env per update
    batch_size: 1_600           # 4 minibatches of one update
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  cramped_room.baseline:
    display: "cramped_room: Task-only baseline"
    method: baseline
    env: overcooked:cramped_room
  cramped_room.sbpr:
    display: "cramped_room: SBPR"
    method: sbpr
    env: overcooked:cramped_room
  asymmetric_advantages.baseline:
    display: "asymmetric_advantages: Task-only baseline"
    method: baseline
    env: overcooked:asymmetric_advantages
  asymmetric_advantages.sbpr:
    display: "asymmetric_advantages: SBPR"
    method: sbpr
    env: overcooked:asymmetric_advantages
  coordination_ring.baseline:
    display: "coordination_ring: Task-only baseline"
    method: baseline
    env: overcooked:coordination_ring
  coordination_ring.sbpr:
    display: "coordination_ring: SBPR"
    method: sbpr
    env: overcooked:coordination_ring
  forced_coordination.baseline:
    display: "forced_coordination: Task-only baseline"
    method: baseline
    env: overcooked:forced_coordination
  forced_coordination.sbpr:
    display: "forced_coordination: SBPR"
    method: sbpr
    env: overcooked:forced_coordination
  # forced_coordination at a lower λ (added 2026-12-21, ninth session): at p = λ = 0.25 SBPR's seed 0 never cooked
  # (training task return <= 3.9 throughout; every soup needs a hand-over across the counter, and a partner
  # that is the adversary a quarter of the time breaks it). By the PR objective at 0.25 that idle team even beats
  # the baseline (0 against -48 stochastic), so this row asks what power regularisation buys where a team does
  # cook: p = 0.1, otherwise the same procedure. Its PR objective is at its own λ.
  forced_coordination.sbpr_p0.1:
    display: "forced_coordination: SBPR (λ = 0.1)"
    method: sbpr
    lambda: 0.1
    env: overcooked:forced_coordination
  # counter_circuit_o_1order: the shaping anneals over the whole run, not its first fifth. With the other layouts'
  # 921,600 its baseline never cooked in 4.6M steps (seed 0, training task return <= 1.5 throughout; moved to
  # results/pilots/atlas_counter_circuit_shaping921k). The overcooked package's authors annealed this layout's
  # shaping over 5e6 of about 7.8e6 self-play steps (Carroll et al. 2019, Appendix Table 3). With it both of the
  # first two seeds cook (2026-12-21: training task return rising from iteration 9-12; determinised 120 and 140,
  # stochastic 127 +- 7; 49 min of training and 26-29 min of stochastic evaluation per run, two at once).
  counter_circuit_o_1order.baseline:
    display: "counter_circuit_o_1order: Task-only baseline"
    method: baseline
    env: overcooked:counter_circuit_o_1order
    shaping_anneal_steps: 4_608_000
  counter_circuit_o_1order.sbpr:
    display: "counter_circuit_o_1order: SBPR"
    method: sbpr
    env: overcooked:counter_circuit_o_1order
    shaping_anneal_steps: 4_608_000
