# walker2d-medium-expert at the CPU budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-cpu-walker2d-medium-expert
datasets: [walker2d-medium-expert]
locomotion:
  align: {beta: 0.3}
