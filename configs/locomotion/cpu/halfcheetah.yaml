# The halfcheetah rows of the locomotion table (table.yaml; the cache is shared, so the table reuses them).
include: table.yaml
name: locomotion-cpu-halfcheetah
datasets: [halfcheetah-medium, halfcheetah-medium-replay, halfcheetah-medium-expert]
