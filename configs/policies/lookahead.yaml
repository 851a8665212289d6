# The look-ahead planner (--policy lookahead, src/highway_sumo/agents/lookahead.py): at each decision it
# plays every meta-action horizon_s ahead in SUMO and takes the fastest that keeps the criteria below.
planner:
  horizon_s: 8.0                  # the action, then the continuation, this long
  continuation: faster            # faster: as fast as the lower level lets it (a lane's potential); or idle
  lane_change_gain_m: 2.0         # a lane change must get this much further than staying in lane
  lane_change_interval_s: 10.0    # no lane change within this long of the last (the families' bound)
  min_ttc_s: 1.0                  # the critical scenarios' criteria, over the horizon
  min_gap_m: 2.0
  max_forced_braking_mps2: 3.0
  max_rear_braking_mps2: 3.0
# The lower level it drives through: a speed grid down to a standstill, and the safety layer's RSS distance
# (ego.longitudinal_safety: rss; about 1 s at 25 m/s, where IDM's ACC keeps 1.5 s + 5 m); its tactics
# (lanes, target speed) are the look-ahead's: the frontier of tactics on that layer.
env_overrides:
  ego.target_speeds_mps: [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0]
  ego.longitudinal_safety: rss
