# critic-ranking-conservative.yaml with the critic's lean kept in the pick: the ranking and the
# pick's lean that conservative-critic-lean-kept.yaml's hypothesis is refuted by. Same BDMs and
# critics (from the cache), 32 dataset states x 16 candidates x 100 steps, 3 seeds.
include: critic-ranking-conservative.yaml
name: locomotion-cpu-diagnostic-critic-ranking-conservative-lean-kept
locomotion:
  remove_critic_lean: false
