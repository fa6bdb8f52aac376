name: x
datasets: [hopper-medium]
locomotion: {k: 1e400}
