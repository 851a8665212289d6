# The ego enters from the on-ramp and must merge into 2400 cars/h before the acceleration lane ends (or be
# stranded). Keys: src/highway_sumo/config/task.py.
description: the ego on the on-ramp, merging into 2400 cars/h before its lane ends
env: merge_from_ramp
episode_s: 100.0
progress: distance
seeds:
  confirmatory_first: 1250020000
