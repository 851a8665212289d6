# The safety layer of the driver study's rounds 4 and 6 (configs/agent/ddqn_rss.yaml and
# docs/results/driver/configs/ddqn_rss_advantage_3.yaml), for the blind controls that drive on it alone
# (--policy idle_layer, timer_layer): RSS's distance with UN R157's numbers in the lower level, lane
# changes checked by MOBIL and RSS both ways, at most one every 10 s, and the cut-in caution with a 3 m/s
# advantage. What a learned driver on this layer adds is what it drives beyond these controls.
env_overrides:
  ego.longitudinal_safety: rss
  ego.lane_change_safety: mobil_and_rss
  ego.lane_change_interval_s: 10.0
  safety_layer.cut_in_caution: true
  safety_layer.cut_in_speed_advantage_mps: 3.0
