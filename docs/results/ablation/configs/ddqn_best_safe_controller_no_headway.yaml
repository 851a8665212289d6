# Ablation: ddqn_best_safe_controller without the headway term: with an IDM-limited speed controller
# keeping the distance, does the training-only headway cost only hold the agent back?
base: ddqn_best_safe_controller.yaml
name: ddqn_best_safe_controller_no_headway
env:
  overrides:
    reward:
      headway_weight: 0.0
