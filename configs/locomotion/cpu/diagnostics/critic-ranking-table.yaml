# diagnostics/critic-ranking.yaml at the table's budget (BDM 5000 steps, recipe/table.yaml's
# runs): the critic's ranking of the BDM's candidates against simulator rollouts on the two
# rows whose table runs were cached this session: hopper-medium-replay, where best-of-4 lifts
# the BDM (16.9 against 9.2 plain), and halfcheetah-medium-replay (7.2 against 5.3). 32 states x 16 candidates x 100 steps per run, 3 seeds.
include: ../recipe/table.yaml
name: locomotion-cpu-diagnostic-critic-ranking-table
datasets: [hopper-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [best-of-n]
  critic_ranking: {states: 32, horizon: 100}
