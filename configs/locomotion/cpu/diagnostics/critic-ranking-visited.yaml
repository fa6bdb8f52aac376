# diagnostics/critic-ranking.yaml on the states best-of-4 visits instead of the dataset's: its
# own evaluation episodes (the same seeds), one state every 100 steps, 32 of them spread over
# the episodes, each with 16 fresh BDM candidates labelled by the critic. Question: does the
# critic rank worse where repeated best-of-4 choices lead (off the data) than on the data's
# states? hopper-medium at the 25k-step BDM, where best-of-4 halves the score. 3 seeds.
include: critic-ranking.yaml
name: locomotion-cpu-diagnostic-critic-ranking-visited
datasets: [hopper-medium]
locomotion:
  critic_ranking: {visited: true}
