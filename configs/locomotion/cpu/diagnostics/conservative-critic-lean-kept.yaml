# With the conservative critic (recipe/conservative-critic-hopper-medium.yaml) the pick leans
# toward a larger foot torque in every state (t = 9-10.5, critic-ranking-conservative.yaml),
# the direction that wrecks best-of-4 on hopper-medium. That lean is measured on Q minus the
# linear slope that `remove_critic_lean` fits, and that slope's foot component is negative
# (-60 to -168 per unit of torque) while carrying under 1 % of the within-state Q variance: a
# slope fitted to a Q with a heavy lower tail. Hypothesis: removing it is what makes the pick
# lean toward larger foot torques. The same critics and BDMs with the lean kept, best-of-n and
# EDA value, plainly and at best-of-4 under the five streams; the ranking's lean with the lean
# kept is critic-ranking-conservative-lean-kept.yaml. Refuted if the pick still leans toward a larger foot
# torque with t > 5 in all three seeds. 3 seeds x 10 episodes.
include: ../recipe/conservative-critic-hopper-medium.yaml
name: locomotion-cpu-diagnostic-conservative-critic-lean-kept
locomotion:
  remove_critic_lean: false
