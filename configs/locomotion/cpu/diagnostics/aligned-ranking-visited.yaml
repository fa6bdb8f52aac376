# Issue 25: aligned-ranking.yaml on walker2d-medium-replay on the states each method's own
# best-of-4 episodes visit (one every 100 steps per live episode, at most 256), each with 16
# fresh candidates of the model it acts with. On dataset states the top-Q pick among EDA's
# candidates gains as much as among the BDM's (aligned-ranking-states.yaml); does it on the
# states where best-of-4 on the aligned policy actually acts? Record-only. 3 seeds.
include: aligned-ranking.yaml
name: locomotion-cpu-diagnostic-aligned-ranking-visited
datasets: [walker2d-medium-replay]
locomotion:
  critic_ranking: {states: 256, visited: true}
