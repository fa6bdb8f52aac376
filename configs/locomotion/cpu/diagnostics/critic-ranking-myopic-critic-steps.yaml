# critic-ranking-myopic.yaml on hopper-medium with the critic trained 100k steps instead of 20k
# (recipe/critic-steps-hopper-medium.yaml's runs). With 20k steps, Q's pick leans toward
# larger foot torque in every state (t = 8.3 over 256 states), and that lean alone gives
# best-of-4's halved score (hopper-medium-lean.yaml). Does the longer-trained critic lean less,
# or the other way? 256 states, one-step rollouts, dataset and visited states, 3 seeds.
include: ../recipe/critic-steps-hopper-medium.yaml
name: locomotion-cpu-diagnostic-critic-ranking-myopic-critic-steps
locomotion:
  methods: [best-of-n]
  critic_ranking: {states: 256, horizon: 1}
sweep:
  best_of: [4]
  critic_ranking.visited: [false, true]
