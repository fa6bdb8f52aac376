# walker2d-medium at the CPU budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-cpu-walker2d-medium
datasets: [walker2d-medium]
locomotion:
  align: {beta: 0.5}
