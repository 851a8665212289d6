"""A Stable-Baselines3 (or sb3-contrib) model saved as a ``.zip`` (``model.save(...)``), as a policy: its greedy
meta-action (``deterministic=True``) for each observation, MaskablePPO's given the env's action mask.

The algorithm is found from the model's own policy class (stored in the zip), among the discrete-action ones a
user trains on this env: MaskablePPO, QRDQN and TRPO (sb3-contrib), DQN, PPO and A2C. The model drives in
whatever env it is put in (as a fixed policy does), unless its env config was saved beside it
(``NAME.env.yaml`` for ``NAME.zip``, :func:`sb3_env_file`): then it drives with that config's observation and
controller in any scenario, as a trained run does. An observation of another shape than it was trained on is
refused at the first step, naming both. ``pip install 'highway-sumo[sb3]'``.
"""

from __future__ import annotations

import importlib
import zipfile
from pathlib import Path

import numpy as np

from highway_sumo.env.actions import Policy
from highway_sumo.errors import ConfigError

ALGORITHMS = (("sb3_contrib", "MaskablePPO"), ("sb3_contrib", "QRDQN"), ("sb3_contrib", "TRPO"),
              ("stable_baselines3", "DQN"), ("stable_baselines3", "PPO"), ("stable_baselines3", "A2C"))


def sb3_env_file(path: Path) -> Path:
    """Where the env config a model was trained in is kept, beside it: ``NAME.env.yaml`` for ``NAME.zip``."""
    return path.with_name(f"{path.stem}.env.yaml")


def check_sb3_model(path: Path) -> None:
    """That ``path`` is a saved SB3 model (a zip holding its ``data``), without importing SB3 or torch."""
    if not path.is_file():
        raise ConfigError(f"{path}: no such SB3 model file")
    try:
        with zipfile.ZipFile(path) as archive:
            names = set(archive.namelist())
    except zipfile.BadZipFile:
        raise ConfigError(f"{path} is not a zip: an SB3 model is the .zip that model.save() writes") from None
    if "data" not in names or "policy.pth" not in names:
        raise ConfigError(f"{path} is a zip but not an SB3 model (it has no data and policy.pth)")


def sb3_algorithm(path: Path):
    """The SB3 algorithm class that saved ``path``: the one whose policy classes hold the model's."""
    try:
        from stable_baselines3.common.save_util import load_from_zip_file
    except ImportError:
        raise ConfigError(f"{path} is an SB3 model, and Stable-Baselines3 is not installed: "
                          "pip install 'highway-sumo[sb3]'") from None
    data, _, _ = load_from_zip_file(path, load_data=True, device="cpu")
    policy_class = data.get("policy_class")
    for module, name in ALGORITHMS:
        try:
            algorithm = getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError):
            continue
        if policy_class in algorithm.policy_aliases.values():
            return algorithm
    names = ", ".join(name for _, name in ALGORITHMS)
    raise ConfigError(f"{path}: its policy class {getattr(policy_class, '__name__', policy_class)} belongs to none "
                      f"of the discrete-action algorithms {names}")


def sb3_policy(path: str | Path) -> Policy:
    """The greedy policy of the SB3 model saved at ``path``."""
    path = Path(path)
    check_sb3_model(path)
    algorithm = sb3_algorithm(path)
    model = algorithm.load(path, device="cpu")
    masked = algorithm.__name__ == "MaskablePPO"
    shape = model.observation_space.shape

    def act(obs: np.ndarray, info: dict) -> int:
        if obs.shape != shape:
            raise ConfigError(f"{path} observes shape {shape}, and this env gives {obs.shape}: evaluate it in the "
                              "env config it was trained in (--config, --set observation...)")
        extra = {"action_masks": np.asarray(info["action_mask"], dtype=bool)} if masked else {}
        action, _ = model.predict(obs, deterministic=True, **extra)
        return int(action)

    return act
