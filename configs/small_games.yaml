# `prcli validate configs/small_games.yaml`: PRIM and SBPR on the paper's small games, checked against
# the exact `prcli solve` answer (issue 3, section 6). Writes results/small_games.{md,json}.
methods: [prim, sbpr]
seeds: [0, 1, 2]
games:
  - config: configs/larger_attack_defense.yaml
    lambdas: [0.0, 0.1, 0.3, 0.5, 0.8]
    criterion: action      # every learner's greedy action must be solve's best action
  - config: configs/coin_division.yaml
    lambdas: [0.1, 0.4]
    criterion: objective   # the divider's greedy allocation must reach the optimal objective (ties count)
