name: x
tasks: [moons]
toy: {k: 18446744073709551616}
