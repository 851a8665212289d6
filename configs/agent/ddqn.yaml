# Dueling DQN with the paper's hyperparameters (section III.D); keys documented in src/highway_sumo/config/.
name: ddqn
env:
  config: ../env/paper.yaml
  overrides: {}
network:
  kind: dueling
  trunk: [256, 128]
  stream_units: 128        # value and advantage streams of 128 units
  aggregation: max         # eq. (19): Q = V + A - max A
dqn:
  gamma: 0.8
  learning_rate: 0.0005    # Adam; the paper's 0.2 is a tabular Q-learning rate
  batch_size: 64
  buffer_size: 15000
  warmup_frames: 256
  updates_per_frame: 1.0
  loss: l2
  double_dqn: false
  target_update: hard
  hard_update_period: 50
  soft_update_tau: 0.005
  grad_clip_norm: 10.0
  epsilon_start: 1.0
  epsilon_end: 0.05
  epsilon_schedule: exponential  # rl-agents: 0.05 + 0.95 exp(-t / 6000); linear: torchrl's, 0.05 at frame 6000
  epsilon_anneal_frames: 6000
  prioritized_replay: false
  priority_alpha: 0.6
  priority_beta: 0.4
  n_step: 1
  mask_actions: false       # true: explore and choose among meaningful actions only
training:
  episodes: 2000
  seed: 0
  workers: 1
  frames_per_batch: 10
  checkpoint_every_episodes: 100
  checkpoint_every_s: 60.0   # and at least this often: a kill loses at most a minute
  torch_threads: 1
  loggers: [csv]            # torchrl loggers in RUN/logs (csv, tensorboard, wandb), beside metrics.csv
evaluation:
  episodes: 50
