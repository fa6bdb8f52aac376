# diagnostics/critic-ranking.yaml with rollouts of 300 steps instead of 100 (0.99^300 = 0.05 of
# the discounted weight left beyond them), on hopper-medium: does a candidate's choice matter
# later (a fall after 100 steps) where it hardly matters within 100 steps? 3 seeds.
include: critic-ranking.yaml
name: locomotion-cpu-diagnostic-critic-ranking-horizon
datasets: [hopper-medium]
locomotion:
  critic_ranking: {horizon: 300}
