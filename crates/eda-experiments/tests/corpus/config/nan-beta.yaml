name: x
tasks: [moons]
toy: {align: {beta: .nan}}
