# critic-ranking-conservative-lean-kept.yaml found that on 32 dataset states the conservative
# critic (lean kept) ranks the BDM's 16 candidates at chance against their 100-step returns
# (Spearman -0.07 / -0.04 / -0.04), though best-of-4 by it lifts hopper-medium from 37.9 to
# 70.6, and neither a central, a likelihood nor a gentle-action pick explains that
# (critic-free-pick-hopper-medium.yaml, label_comparison.rs). Hypothesis: its ranking matters
# on the states its own episodes reach, not on the data's: on 32 states visited by best-of-4
# by this critic, Q ranks the candidates by their 100-step returns. Pre-registered: refuted if
# the 3-seed mean Spearman is at most 0.1 or any seed's is at most 0. Same BDMs and critics
# (from the cache), 3 seeds.
include: critic-ranking-conservative-lean-kept.yaml
name: locomotion-cpu-diagnostic-critic-ranking-conservative-visited
locomotion:
  best_of: 4
  critic_ranking: {states: 32, horizon: 100, visited: true}
