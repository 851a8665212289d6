# Beyond the paper: denser, slower traffic than any training episode of the paper scenario (the
# study's "adaptability" test; registered as HighwaySumo-dense-v0). Every other key is paper.yaml's.
traffic:
  vehicles: 40
  density: 1.5
  initial_speed_mps: [17.0, 21.0]
