# halfcheetah-medium-expert at the CPU budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-cpu-halfcheetah-medium-expert
datasets: [halfcheetah-medium-expert]
locomotion:
  align: {beta: 2.0}
