"""Training episodes that are sometimes critical scenarios (``training.scenario_mix``).

:class:`ScenarioMix` wraps the environment: at each reset, the episode's seed decides whether the
episode is random traffic (the base config) or a sample of one of the critical scenarios, played
with the base config's observation, controller and reward. Where the config changes, the inner
environment is rebuilt (one SUMO at a time: the old one is closed first).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from highway_sumo.config import EnvConfig, ScenarioMixConfig
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.scenarios import load_scenarios, sample, scenario_config
from highway_sumo.seeds import TRAINING_SAMPLE_BASE

MIX_STREAM = 0x5CE7A  # keeps the mix draw apart from the episode's own random stream


class ScenarioMix(gym.Wrapper):
    def __init__(self, base: EnvConfig, mix: ScenarioMixConfig):
        self.base = base
        self.share = mix.share
        self.scenarios = load_scenarios(list(mix.scenarios)) if mix.share > 0 else []
        self.current = base
        super().__init__(HighwaySumoEnv(base))

    def episode_config(self, seed: int) -> tuple[EnvConfig, str]:
        """The config of the episode of reset seed ``seed``, and its scenario label ("" for random traffic)."""
        rng = np.random.default_rng([MIX_STREAM, seed])
        if not self.scenarios or rng.random() >= self.share:
            return self.base, ""
        concrete = sample(self.scenarios[int(rng.integers(len(self.scenarios)))], TRAINING_SAMPLE_BASE + seed)
        return scenario_config(self.base, concrete), concrete.label

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            config, _ = self.episode_config(int(seed))
            if config != self.current:
                self.env.close()
                self.env = HighwaySumoEnv(config)
                self.current = config
        return self.env.reset(seed=seed, options=options)

    def action_mask(self) -> np.ndarray:
        return self.env.action_mask()
