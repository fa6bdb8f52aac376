# beta ablation on hopper-medium (CPU budget), a log grid around the Appendix E value 0.2.
include: table-base.yaml
datasets: [hopper-medium]
name: locomotion-cpu-ablation-hopper-medium-beta
locomotion:
  methods: [eda-value]
sweep:
  align.beta: [0.03, 0.1, 0.3, 1.0, 3.0]
ablation: align.beta
