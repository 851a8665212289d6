# ddqn_ring_shared with the learner's schedule per simulated second of ddqn_ring: a third of a gradient step
# per frame (three frames a step) and epsilon annealed over three times the frames, so that the only
# difference from one car's training is the data: three cars' transitions instead of one.
base: ../../../../configs/agent/ddqn_ring_shared.yaml
name: ddqn_ring_shared_per_second
dqn:
  updates_per_frame: 0.3333333333333333
  epsilon_anneal_frames: 18000
