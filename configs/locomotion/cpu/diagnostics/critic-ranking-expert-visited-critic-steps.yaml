# diagnostics/critic-ranking-expert-visited.yaml with recipe/critic-steps-expert.yaml's IQL
# trained 100k steps: on dataset states the longer critic ranks these rows' candidates no better
# than the 20k one (Spearman about 0), yet its best-of-4 no longer wrecks walker2d-medium-expert.
# Does it rank better, or lean less, on the states its picks visit? 3 seeds.
include: critic-ranking-expert-visited.yaml
name: locomotion-cpu-diagnostic-critic-ranking-expert-visited-critic-steps
locomotion:
  critic: {steps: 100000}
