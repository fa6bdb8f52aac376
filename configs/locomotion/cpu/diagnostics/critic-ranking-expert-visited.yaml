# diagnostics/critic-ranking-expert.yaml on the states best-of-4's own evaluation episodes visit
# (one every 100 steps, 32 spread over the episodes, 16 fresh BDM candidates each). On the
# dataset's states the 20k critic ranks these rows' candidates about as well as chance
# (Spearman -0.31 to 0.18); does it rank worse, or lean harder, where its picks lead? 3 seeds.
include: critic-ranking-expert.yaml
name: locomotion-cpu-diagnostic-critic-ranking-expert-visited
locomotion:
  critic_ranking: {visited: true}
