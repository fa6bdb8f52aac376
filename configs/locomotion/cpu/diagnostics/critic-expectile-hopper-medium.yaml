# Is the critic's lean on hopper-medium (Q's pick leans toward larger foot torque in every
# state, and that lean alone halves best-of-4's score: hopper-medium-lean.yaml) a product of
# IQL's expectile? With expectile 0.7, Q is an optimistic in-data value; with 0.5 it is the
# behavior policy's own Q (SARSA), which is what picking among the BDM's candidates and then
# following the BDM asks for. The 25k-step BDM, IQL 20k steps at expectile 0.5 instead of 0.7;
# best-of-4 by Q, and the critic's ranking and lean with one-step rollouts on 256 dataset
# states. 3 seeds x 10 episodes.
include: critic-ranking-myopic.yaml
name: locomotion-cpu-diagnostic-critic-expectile-hopper-medium
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n]
  critic: {expectile: 0.5}
sweep:
  best_of: [4]
  critic_ranking.visited: [false]
