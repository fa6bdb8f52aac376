# Issue 25, line 3b: on the two medium-expert rows every pick by the table's critic is harmful
# (recipe/remove-lean-table-rest.yaml: best-of-4 by the lean-free Q takes the BDM from 22.5 to
# 6.8 on hopper-medium-expert and from 14.9 to 1.1 on walker2d-medium-expert). Does the 20k-step
# critic rank these rows' candidates against their simulated returns worse than chance
# (Spearman <= 0, Q's pick below the candidates' mean return)? If it ranks them well, the harm
# is elsewhere (the continuation, or states the episodes visit). The table's budget, the lean
# removed as in the runs above, 32 states x 16 candidates x 100 steps per run, 3 seeds.
include: ../recipe/table.yaml
name: locomotion-cpu-diagnostic-critic-ranking-expert
datasets: [hopper-medium-expert, walker2d-medium-expert]
locomotion:
  methods: [best-of-n]
  remove_critic_lean: true
  critic_ranking: {states: 32, horizon: 100}
sweep:
  best_of: [4]
