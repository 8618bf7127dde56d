# The paper's end-of-training numbers, typed by hand from Li & Dennis, "Power Regularization in
# Cooperative Reinforcement Learning" (AAMAS 2023), for `prcli table --reference paper`.
# Keyed by kitchen (game name), then by sweep row name (the row keys of configs/table4_*.yaml and
# configs/table5_*.yaml). Every value is [mean, std] over the paper's trials; `power` and
# `pr_objective` list Agent 0 then Agent 1 (player_0, player_1).
# This is the one hand-written file in results/: it is input to `prcli table`, not output.

close_pot_far_pot:
  # Table 4 (tab:results): "End-of-training metrics in Overcooked Close-Pot-Far-Pot. Error values are
  # standard deviations over 5 trials." λ = 0.25 (Sec. 7.2).
  table: Table 4
  caption: End-of-training metrics in Overcooked Close-Pot-Far-Pot
  lambda: 0.25
  rows:
    baseline:
      display: Task-only baseline
      trials: 5
      task_reward: [104.9, 0.2]
      power: [[217.1, 47.9], [203.8, 26.1]]
      pr_objective: [[50.6, 12.1], [53.9, 6.6]]
    sbpr:
      display: SBPR
      trials: 5
      task_reward: [94.2, 0.0]
      power: [[118.4, 40.3], [71.1, 13.8]]
      pr_objective: [[64.6, 10.1], [76.4, 3.4]]
    prim:
      display: PRIM
      trials: 5
      task_reward: [94.4, 0.1]
      power: [[86.0, 9.2], [76.6, 18.6]]
      pr_objective: [[72.9, 2.2], [75.2, 4.7]]
    prim_ablate_adv_norm:
      display: PRIM ablate adversary norm
      trials: 5
      task_reward: [94.3, 0.1]
      power: [[80.8, 14.5], [59.1, 17.2]]
      pr_objective: [[74.0, 3.5], [79.5, 4.3]]
    prim_ablate_adv:
      display: PRIM ablate adversary
      trials: 5
      task_reward: [94.5, 0.2]
      power: [[93.6, 20.3], [97.4, 27.1]]
      pr_objective: [[71.1, 5.1], [70.1, 6.6]]
    prim_ablate_vf:
      # The paper prints zeros: run for the same time as the others, it reached only 2e6 agent steps
      # and 0 task reward (Sec. 7.2).
      display: PRIM ablate VF
      trials: 5
      task_reward: [0.0, 0.0]
      power: [[0.0, 0.0], [0.0, 0.0]]
      pr_objective: [[0.0, 0.0], [0.0, 0.0]]

explosion:
  # Table 5 (tab:results_explosion): "Experimental Results in Explosion Environment. Error values are
  # standard deviations over 5 trials except for SBPR interact oracle which only has 3 trials."
  # λ = 0.0001 (Sec. 7.3, Fig. 5).
  table: Table 5
  caption: Experimental Results in Explosion Environment
  lambda: 0.0001
  rows:
    baseline:
      display: Task-only baseline
      trials: 5
      task_reward: [104.7, 0.4]
      power: [[139949.5, 171647.1], [242363.6, 182484.0]]
      pr_objective: [[90.7, 17.3], [80.5, 18.1]]
    sbpr:
      display: SBPR
      trials: 5
      task_reward: [105.0, 0.0]
      power: [[297351.0, 148585.0], [78369.8, 156414.3]]
      pr_objective: [[75.2, 14.8], [97.1, 15.7]]
    sbpr_interact_oracle:
      display: SBPR INTERACT adversary
      trials: 3
      task_reward: [65.5, 16.2]
      power: [[174.0, 176.0], [217.8, 212.6]]
      pr_objective: [[65.5, 16.2], [65.5, 16.2]]
    prim:
      display: PRIM
      trials: 5
      task_reward: [94.2, 0.0]
      power: [[138.4, 2.7], [132.3, 40.5]]
      pr_objective: [[94.2, 2.2], [94.2, 0.0]]
