# Issue 25: aligned-ranking.yaml on walker2d-medium-replay with four times the states (256),
# to tell whether the top-Q pick among EDA's own candidates loses return (-1.0 +- 1.3 over 64
# states, against +0.6 +- 1.3 among the BDM's) by more than the states' noise. Record-only:
# every artifact is aligned-ranking.yaml's. 3 seeds.
include: aligned-ranking.yaml
name: locomotion-cpu-diagnostic-aligned-ranking-states
datasets: [walker2d-medium-replay]
locomotion:
  critic_ranking: {states: 256}
