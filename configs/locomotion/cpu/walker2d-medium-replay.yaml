# walker2d-medium-replay at the CPU budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-cpu-walker2d-medium-replay
datasets: [walker2d-medium-replay]
locomotion:
  align: {beta: 0.1}
