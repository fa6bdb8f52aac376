# critic-layer-norm.yaml on the four rows it has not been run on. With it and the other
# critic-layer-norm configs every row of table.yaml has best-of-4 and EDA value by the LayerNorm
# critic, which is what the table line would read if the recipe used that critic. Same
# settings; the BDMs come from table.yaml's cache.
include: critic-layer-norm.yaml
name: locomotion-cpu-diagnostic-critic-layer-norm-rest
datasets: [walker2d-medium-replay, halfcheetah-medium-replay, walker2d-medium, halfcheetah-medium]
