# Development round 6: ddqn_rss_rear_braking, whose cost never fired in random traffic (round 5: the same
# model.pt as round 4 byte for byte), with a fifth of the training episodes cut_in samples (the training
# sample indices of seeds.py, disjoint from the development and confirmatory ones), where the layer's
# braking for a cutter makes the car behind brake (training seed 0; docs/results/driver/README.md).
base: ddqn_rss_rear_braking.yaml
name: ddqn_rss_rear_braking_cut_in
training:
  scenario_mix:
    share: 0.2
    scenarios: [cut_in]
