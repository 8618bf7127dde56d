# Table 4 and Fig. 4a-c of Li & Dennis (AAMAS 2023): Overcooked Close-Pot-Far-Pot at λ = 0.25, 5 seeds for every
# row, as in the paper, with the paper's procedure at a budget that converges (issue 13):
#   * 1.2M env steps per chef (90 iterations): on the 2-seed pilots (configs/pilots/budget.yaml, stability.yaml)
#     the start-state task reward is flat over the last 20% of training in every run that did not collapse;
#   * domain randomisation as Sec. 6.3 describes it: episodes start from random states with probability
#     0.5, annealed to 0.1 (off-policy values early; the real start state dominates late);
#   * target KL 0.02 and an entropy floor (0.01 -> 0.005), which kept the long pilots from collapsing
#     (configs/pilots/stability.yaml; without them one of two 1.2M baselines collapsed);
#   * the adversary normalisation and the value-function approximation, as the paper.
# Every finished run is exported (slim models, provenance.json) and committed as it finishes:
#   git worktree add --detach ../snap HEAD && cd ../snap
#   PYTHONPATH=. prcli sweep configs/table4_close_pot_far_pot.yaml --export-dir ../main/results/sweeps/table4_close_pot_far_pot_1200k --git-commit
#   prcli table results/sweeps/table4_close_pot_far_pot_1200k --reference paper
#   prcli plot curves results/sweeps/table4_close_pot_far_pot_1200k --rows baseline,sbpr,prim                      # Fig. 4a
#   prcli plot curves results/sweeps/table4_close_pot_far_pot_1200k --rows prim,prim_ablate_adv_norm,prim_ablate_adv  # Fig. 4b
#   prcli plot adversary results/sweeps/table4_close_pot_far_pot_1200k --rows prim,prim_ablate_adv_norm              # Fig. 4c
# The earlier attempt (242k steps, DR off): configs/earlier/table4_close_pot_far_pot_242k.yaml.
# Row keys match results/paper_reference.yaml (close_pot_far_pot), so the table can show the paper's values.
name: table4_close_pot_far_pot_1200k
export_dir: results/sweeps/table4_close_pot_far_pot_1200k
base: configs/close_pot_far_pot.yaml
lambda: 0.25          # the baseline trains without power, but is evaluated at the same λ (its PR objective column)
seeds: [0, 1, 2, 3, 4]
overrides:
  threads: 1          # one torch thread per run: two runs at once on 2 cores
  total_steps: 1_209_600
  eval_every: 4
  dr_prob: 0.5
  dr_prob_final: 0.1
  ppo:
    target_kl: 0.02
    ent_coef_final: 0.005
rows:
  baseline:
    display: Task-only baseline
    method: baseline
  sbpr:
    display: SBPR
    method: sbpr
  prim:
    display: PRIM
    method: prim
  prim_ablate_adv_norm:
    display: PRIM ablate adversary norm
    method: prim
    ablation: {no_adversary_norm: true}    # adversary reward without subtracting V_i(s) (Sec. 6, normalisation)
  prim_ablate_adv:
    display: PRIM ablate adversary (exhaustive search)
    method: prim
    ablation: {no_adversary: true}         # exhaustive search over the co-player's actions instead of a learned adversary
  prim_ablate_vf:
    display: PRIM ablate VF
    method: prim
    ablation: {no_value_function: true}    # rollouts to the episode end instead of the critic
    # The paper ran this ablation "for the same amount of time as the other experiments" (Sec. 7.2): the
    # PRIM pilot's measured wall time at this budget with both cores busy (configs/pilots/stability.yaml,
    # prim seed 0: 1,171 s). `prcli table` shows every row's "Train time (s)".
    time_budget_s: 1170
