# critic-ranking-myopic.yaml at the table's budget (BDM 5000 steps), on the rows of
# critic-ranking-table.yaml, where best-of-4 lifts the BDM: hopper-medium-replay and
# halfcheetah-medium-replay. Does Q's pick lean the same way in every state there too?
# 256 states x 16 candidates, one-step rollouts, dataset and visited states, 3 seeds.
include: critic-ranking-table.yaml
name: locomotion-cpu-diagnostic-critic-ranking-myopic-table
locomotion:
  critic_ranking: {states: 256, horizon: 1}
sweep:
  critic_ranking.visited: [false, true]
