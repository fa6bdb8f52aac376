# The walker2d rows of the locomotion table (table-base.yaml; the cache is shared, so the table reuses them).
include: table-base.yaml
name: locomotion-cpu-walker2d
datasets: [walker2d-medium, walker2d-medium-replay, walker2d-medium-expert]
