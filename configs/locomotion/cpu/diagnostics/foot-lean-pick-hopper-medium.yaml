# On 32 dataset states the conservative critic's pick (lean kept) leans mildly toward a smaller
# foot torque in every seed (shift t -1.52 / -1.65 / -1.43, critic-ranking-conservative-lean-kept.yaml),
# while it ranks candidates at chance by their 100-step returns, on dataset states and on the
# states its own best-of-4 visits (critic-ranking-conservative-visited.yaml). On an earlier
# hopper-medium BDM (25k steps, hopper-medium-lean.yaml) a critic-free pick of the smallest
# foot torque scored 74.1 and the largest 22.9. Hypothesis: the conservative critic's best-of-4
# gain (70.6 against 37.9 plainly) is that consistent lean. On the same 5000-step BDMs,
# best-of-4 by the smallest foot torque (`best_of_lean: {dimension: 2, sign: -1}`, no critic);
# the largest as the opposite control. Pre-registered: refuted if the smallest-foot pick's
# five-stream mean is below 54.3 (as critic-free-pick-hopper-medium.yaml), or if the largest's
# is not below the plain BDM's 37.9. 3 seeds x 10 episodes x 5 streams.
include: conservative-critic-lean-kept.yaml
name: locomotion-cpu-diagnostic-foot-lean-pick-hopper-medium
locomotion:
  methods: [best-of-n]
  best_of_lean: {dimension: 2}
sweep:
  best_of: [4]
  best_of_lean.sign: [-1, 1]
  eval_noise: [0, 1, 2, 3, 4]
