name: x
tasks: [moons]
sweep:
  align.beta: []
