# The hopper rows of the locomotion table (table.yaml; the cache is shared, so the table reuses them).
include: table.yaml
name: locomotion-cpu-hopper
datasets: [hopper-medium, hopper-medium-replay, hopper-medium-expert]
