# ddqn_ring with parameter sharing: one policy drives 3 cars of the ring at once (the ego and 2 of the
# traffic's, spread evenly) and learns from all three cars' transitions (training.controlled_vehicles: a
# batch of agents in one SUMO, agents/agent_batch_env.py). 450 agent episodes are ddqn_ring's 150
# simulated episodes, three cars each. On two training seeds it did worse than ddqn_ring trained on one
# car, whether it then drives one car or three (docs/results/ring/, "Trained from three cars at once"):
# the recipe to start from, not a better driver.
base: ddqn_ring.yaml
name: ddqn_ring_shared
training:
  controlled_vehicles: 3
  episodes: 450
  checkpoint_every_episodes: 75
