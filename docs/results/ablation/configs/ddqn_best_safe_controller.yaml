# Ablation: ddqn_best on a lower level with both safety checks (beyond the paper): lane changes that
# MOBIL's safety criterion refuses are refused (ego.lane_change_safety: mobil), and the speed
# controller accelerates no harder than IDM would behind the ego's leaders (ego.longitudinal_safety:
# idm, an ACC). The agent keeps choosing lanes and target speeds; no lane-change cost (the checks
# do its job).
base: ddqn_best_v2.yaml
name: ddqn_best_safe_controller
env:
  overrides:
    ego:
      lane_change_safety: mobil
      longitudinal_safety: idm
    reward:
      lane_change_cost: 0.0
