# The hopper rows of the locomotion table (table-base.yaml; the cache is shared, so the table reuses them).
include: table-base.yaml
name: locomotion-cpu-hopper
datasets: [hopper-medium, hopper-medium-replay, hopper-medium-expert]
