# critic-layer-norm.yaml on the other two medium-expert rows, where EDA is below best-of-4 from
# its BDM (halfcheetah-medium-expert 26.5 against 31.0, walker2d-medium-expert 16.3 against
# 22.6). On hopper-medium-expert the LayerNorm critic turned EDA's labels from harmful to
# harmless (13.7 to 34.1 at best-of-4). Does it do the same on these rows? Refuted if EDA value
# with the new critic stays below EDA value with table.yaml's critic on both rows' means.
# Same settings; the BDMs come from table.yaml's cache.
include: critic-layer-norm.yaml
name: locomotion-cpu-diagnostic-critic-layer-norm-expert
datasets: [halfcheetah-medium-expert, walker2d-medium-expert]
