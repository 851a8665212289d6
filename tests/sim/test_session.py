"""An episode is the same bit for bit whatever episodes ran before it in the process, and SUMO's
own random numbers do not enter these scenarios (its --seed changes nothing)."""

import json
import subprocess
import sys

import numpy as np
import highway_sumo.sim.simulation as simulation

ACTIONS = [3, 0, 1, 2, 4, 3, 1, 0, 1, 1, 2, 3]


def episode(env, seed):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for action in ACTIONS:
        obs, reward, terminated, truncated, info = env.step(action)
        out.append(np.append(obs.ravel(), [reward, info["distance"]]))
        if terminated or truncated:
            break
    return np.concatenate([o.ravel() for o in out])


def test_sumo_seed_does_not_change_an_episode(make_env, monkeypatch):
    first = make_env(mobil={"model": "lc2013"})
    a = episode(first, 5)
    first.close()
    make_env_args = simulation.sumo_arguments
    monkeypatch.setattr(simulation, "sumo_arguments", lambda cfg, files, seed, fcd, ssm=None: make_env_args(cfg, files, 99, fcd, ssm))
    b = episode(make_env(mobil={"model": "lc2013"}), 5)
    np.testing.assert_array_equal(a, b)


def test_an_episode_after_five_others_equals_it_in_a_fresh_process(make_env):
    env = make_env()
    for seed in range(5):
        episode(env, 100 + seed)
    here = episode(env, 42)
    code = ("import json, sys; sys.path.insert(0, 'tests/sim'); from test_session import episode; "
            "from highway_sumo.env.highway_env import HighwaySumoEnv; "
            "print(json.dumps(episode(HighwaySumoEnv(), 42).tolist()))")
    fresh = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    np.testing.assert_array_equal(np.array(json.loads(fresh.stdout.splitlines()[-1]), dtype=here.dtype), here)
