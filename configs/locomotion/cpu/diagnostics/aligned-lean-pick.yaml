# Issue 25: does the lean left in the lean-free pick explain why best-of-4 lowers the aligned
# policy on walker2d-medium-replay (17.2 plainly, 8.1 at best-of-4; recipe/remove-lean-rows.yaml)
# while it leaves the BDM (10.8 and 9.9)? The lean-free Q's top candidate still sits -0.4 to
# -0.6 candidate standard deviations along action coordinate 1 in every seed, for the BDM's
# candidates and for the aligned model's (t = 5.3-8.3 over 256 states,
# aligned-ranking-states.yaml). Here best-of-4 picks by that coordinate alone (smallest a1),
# no critic, from the same BDM and the same lean-free EDA value models. If the lean is the
# cause, EDA falls below its plain 17.2 as far as with the critic's pick (8.1), more than the
# BDM falls from its 10.8; if not, EDA stays near 17. 3 seeds x 10 episodes.
include: ../recipe/remove-lean-rows.yaml
name: locomotion-cpu-diagnostic-aligned-lean-pick
datasets: [walker2d-medium-replay]
locomotion:
  best_of_lean: {dimension: 1, sign: -1}
sweep:
  best_of: [4]
