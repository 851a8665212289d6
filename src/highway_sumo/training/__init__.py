"""Training: the torchrl DQN loop, its run folder (files that survive a kill, one lock) and its loggers."""
