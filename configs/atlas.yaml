# A power atlas of the classic Overcooked layouts (issue 21, point 3): which benchmark kitchens concentrate power,
# and what power regularisation costs in each. NOT RUN YET: it waits for the other sweeps (CPU), and its budget
# needs a baseline pilot first (the issue asks for a budget at which the baseline reaches the soups the layout
# allows; on cramped_room at horizon 105 a 322k-step baseline delivered about one soup an episode).
# The layouts as the overcooked package ships them (overcooked:NAME: horizon 400, cook time 20, reward 20, one
# order of 3 onions); the set-up is configs/close_pot_far_pot.yaml scaled to horizon 400, as `prcli train` gives
# a kitchen without a config of its own (prcli/train/kitchen_defaults.py): one 400-step episode per env per PPO
# update, minibatches of four episodes, 8 updates per iteration, 18 iterations, shaping annealed over the run.
# The table's columns then come from prcli table (task, power, PR objective), prcli eval --stochastic (stochastic
# power) and prcli stress (the loss under faults); one row per layout x method, 3 seeds:
#   git worktree add --detach ../snap HEAD && cd ../snap
#   PYTHONPATH=. prcli sweep configs/atlas.yaml --dry-run
#   PYTHONPATH=. prcli sweep configs/atlas.yaml --export-dir ../main/results/sweeps/atlas --git-commit
name: atlas
export_dir: results/sweeps/atlas
base: configs/close_pot_far_pot.yaml
lambda: 0.25
seeds: [0, 1, 2]
overrides:
  threads: 1
  total_steps: 921_600          # 18 iterations of 51,200 steps per chef (the base's 241,920 at T = 105, scaled)
  agent_phase_steps: 51_200     # 8 PPO updates of 16 envs x 400 steps
  shaping_anneal_steps: 921_600
  ppo:
    n_steps: 400                # one episode of T = 400 per env per update
    batch_size: 1_600           # 4 minibatches of one update
rows:
  cramped_room.baseline:
    display: "cramped_room: Task-only baseline"
    method: baseline
    env: overcooked:cramped_room
  cramped_room.sbpr:
    display: "cramped_room: SBPR"
    method: sbpr
    env: overcooked:cramped_room
  cramped_room.prim:
    display: "cramped_room: PRIM"
    method: prim
    env: overcooked:cramped_room
  asymmetric_advantages.baseline:
    display: "asymmetric_advantages: Task-only baseline"
    method: baseline
    env: overcooked:asymmetric_advantages
  asymmetric_advantages.sbpr:
    display: "asymmetric_advantages: SBPR"
    method: sbpr
    env: overcooked:asymmetric_advantages
  asymmetric_advantages.prim:
    display: "asymmetric_advantages: PRIM"
    method: prim
    env: overcooked:asymmetric_advantages
  coordination_ring.baseline:
    display: "coordination_ring: Task-only baseline"
    method: baseline
    env: overcooked:coordination_ring
  coordination_ring.sbpr:
    display: "coordination_ring: SBPR"
    method: sbpr
    env: overcooked:coordination_ring
  coordination_ring.prim:
    display: "coordination_ring: PRIM"
    method: prim
    env: overcooked:coordination_ring
  forced_coordination.baseline:
    display: "forced_coordination: Task-only baseline"
    method: baseline
    env: overcooked:forced_coordination
  forced_coordination.sbpr:
    display: "forced_coordination: SBPR"
    method: sbpr
    env: overcooked:forced_coordination
  forced_coordination.prim:
    display: "forced_coordination: PRIM"
    method: prim
    env: overcooked:forced_coordination
  counter_circuit_o_1order.baseline:
    display: "counter_circuit_o_1order: Task-only baseline"
    method: baseline
    env: overcooked:counter_circuit_o_1order
  counter_circuit_o_1order.sbpr:
    display: "counter_circuit_o_1order: SBPR"
    method: sbpr
    env: overcooked:counter_circuit_o_1order
  counter_circuit_o_1order.prim:
    display: "counter_circuit_o_1order: PRIM"
    method: prim
    env: overcooked:counter_circuit_o_1order
