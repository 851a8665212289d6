# The paper task driven by the paper highway's former tuned reference (configs/policies/tuned_reference.yaml,
# 0.9 s time headway), to judge it: evaluate --task THIS --policy tuned_reference. Keys: src/highway_sumo/config/task.py.
description: the paper highway judged, driven by the former tuned_reference (configs/policies/tuned_reference.yaml)
env: paper
tuned_reference: {desired_speed_mps: 38.16, time_headway_s: 0.9, min_gap_m: 6.25, a_max: 5.05, b: 5.2, politeness: 0.16, a_threshold: 0.48, b_safe: 1.68}
