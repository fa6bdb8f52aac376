name: x
datasets: []
locomotion: {}
