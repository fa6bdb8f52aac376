# beta ablation on walker2d-medium-replay (CPU budget), a log grid around the Appendix E value 0.1.
include: table-base.yaml
datasets: [walker2d-medium-replay]
name: locomotion-cpu-ablation-walker2d-medium-replay-beta
locomotion:
  methods: [eda-value]
sweep:
  align.beta: [0.03, 0.1, 0.3, 1.0, 3.0]
ablation: align.beta
