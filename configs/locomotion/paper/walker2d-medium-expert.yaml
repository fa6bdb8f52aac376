# walker2d-medium-expert at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-walker2d-medium-expert
datasets: [walker2d-medium-expert]
locomotion:
  align: {beta: 0.3}
