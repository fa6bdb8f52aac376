# The walker2d rows of the locomotion table (table.yaml; the cache is shared, so the table reuses them).
include: table.yaml
name: locomotion-cpu-walker2d
datasets: [walker2d-medium, walker2d-medium-replay, walker2d-medium-expert]
