# Ablation (critical scenarios): ddqn_critical plus the headway term for the follower behind the ego
# (training only): most of ddqn_critical's failed samples are lane changes that make the new
# follower brake harder than 3 m/s2 (docs/results/critical_scenarios/).
base: ddqn_critical
name: ddqn_critical_follower_headway
env:
  overrides:
    reward:
      follower_headway_weight: 0.5
