# ddqn_best_v2 (the headline until the closing-rate feature) on a lower level with safety checks (beyond the paper; issue 8): the agent keeps choosing
# lanes and target speeds by meta-actions, and the hierarchical controller refuses a lane change that
# is unsafe for the new follower (MOBIL's criterion 3) or for the ego behind its new leader, and
# accelerates no harder than IDM would behind the ego's leaders (an ACC). With the checks doing its
# job, the lane-change cost of ddqn_best is dropped. The README says what each check does.
base: ablation/ddqn_best_v2.yaml
name: ddqn_safe
env:
  overrides:
    ego:
      lane_change_safety: mobil_and_ego
      longitudinal_safety: idm
    reward:
      lane_change_cost: 0.0
