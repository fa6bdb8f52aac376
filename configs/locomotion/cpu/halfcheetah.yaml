# The halfcheetah rows of the locomotion table (table-base.yaml; the cache is shared, so the table reuses them).
include: table-base.yaml
name: locomotion-cpu-halfcheetah
datasets: [halfcheetah-medium, halfcheetah-medium-replay, halfcheetah-medium-expert]
