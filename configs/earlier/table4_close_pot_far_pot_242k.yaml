# THE EARLIER ATTEMPT (issue 5): Table 4 at 242k steps per chef with DR off, as committed in
# results/sweeps/table4_close_pot_far_pot/ (results/tables/earlier_242k/close_pot_far_pot.md). Kept so that those runs stay reproducible;
# the tables' current procedure is configs/table4_close_pot_far_pot.yaml (issue 13).
name: table4_close_pot_far_pot   # its runs dir results/runs/table4_close_pot_far_pot/, as when it ran
# Table 4 and Fig. 4a/4b of Li & Dennis (AAMAS 2023): Overcooked Close-Pot-Far-Pot at λ = 0.25, 5 seeds for every
# row, as in the paper.
#   prcli sweep configs/earlier/table4_close_pot_far_pot_242k.yaml          # runs in results/runs/table4_close_pot_far_pot/
#   prcli table results/runs/table4_close_pot_far_pot --reference paper
#   prcli plot curves results/runs/table4_close_pot_far_pot --rows baseline,sbpr,prim                      # Fig. 4a
#   prcli plot curves results/runs/table4_close_pot_far_pot --rows prim,prim_ablate_adv_norm,prim_ablate_adv  # Fig. 4b
# Row keys match results/paper_reference.yaml (close_pot_far_pot), so the table can show the paper's values.
base: configs/close_pot_far_pot.yaml
lambda: 0.25          # the baseline trains without power, but is evaluated at the same λ (its PR objective column)
seeds: [0, 1, 2, 3, 4]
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
    # The paper ran this ablation "for the same amount of time as the other experiments" (Sec. 7.2).
    # The budget is the PRIM row's measured wall time per run, fixed before the sweep from the PRIM
    # pilot (~29 s per iteration × 18 iterations with both cores busy); `prcli table` shows every row's
    # "Train time (s)", so the comparison can be checked. Changing it changes these runs' config, so
    # finished ablate-VF runs must be moved away to rerun them.
    time_budget_s: 540
