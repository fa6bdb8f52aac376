# critic-layer-norm.yaml on hopper-medium-replay, where table.yaml's critic ranks best and EDA
# gains most over its BDM (59.5 against best-of-4's 48.8): does the LayerNorm critic keep that
# gain? Same settings; the BDMs come from table.yaml's cache.
include: critic-layer-norm.yaml
name: locomotion-cpu-diagnostic-critic-layer-norm-control
datasets: [hopper-medium-replay]
