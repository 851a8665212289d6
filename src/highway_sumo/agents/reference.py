"""Fixed policies: the baselines a learner must beat (the paper's reference model, the tuned reference,
R157's competent driver, the look-ahead planner) and the degenerate drivers that every verdict is
checked against (always IDLE, always braking, crawling, uniformly random).

The reference model is the ego driven by IDM + MOBIL with the traffic's parameters (paper Fig. 3);
``tuned_reference`` is the same model with the ego's own parameters, tuned on the development seeds as
hard as the learner was (scripts/results/tune_reference.py, configs/policies/tuned_reference.yaml);
``lookahead`` plans each decision by playing every meta-action ahead in SUMO (agents/lookahead.py).
Its upper level lives in the simulation (sim/simulation.py, ``ego.driver: reference``) because IDM
acts at every 20 Hz step, not once a second; through the environment it is then a policy whose
action is ignored, and ``info["action"]`` records the meta-action matching what it did.

The degenerate drivers are negative controls: a judge that any of them passes is broken.
``brake`` presses SLOWER every second on a speed grid down to 0 m/s, so it stops dead wherever it
is; ``crawl`` presses SLOWER on the paper's grid, so it settles at its lowest speed, 10 m/s, and
holds it in its lane; ``idle`` keeps its lane and start speed whatever happens; ``random`` acts
uniformly at random.

On the ring road, ``human`` lets the ring's human model (IDM with its noise) drive the ego, and
``follower_stopper`` Stern et al.'s wave-damping rule (sim/ego_driver.py).
"""

from __future__ import annotations

import numpy as np

from highway_sumo.config import PACKAGED_CONFIGS, load_yaml
from highway_sumo.env.actions import MetaAction, Policy
from highway_sumo.errors import ConfigError

REFERENCE_OVERRIDES = {"ego.driver": "reference"}
COMPETENT_OVERRIDES = {"ego.driver": "competent"}  # also the judge's baseline of every sample (rollout/samples.py)
BRAKING_GRID_MPS = (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0)  # brake's: down to a standstill
TUNED_REFERENCE_FILE = PACKAGED_CONFIGS / "policies" / "tuned_reference.yaml"
RING_DRIVERS = ("human", "follower_stopper")  # the ring road's (configs/env/ring.yaml): the ego's driver by name
LAYER_FILE = PACKAGED_CONFIGS / "policies" / "layer.yaml"  # the driver study's safety layer
# blind controls: drivers that decide nothing from what they see; on the layer they drive its lower level alone
BLIND_CONTROLS = ("timer", "idle_layer", "timer_layer")
FIXED_POLICIES = ("reference", "tuned_reference", "competent", "lookahead", "frontier", "idle", "random", "brake",
                  "crawl", *BLIND_CONTROLS, *RING_DRIVERS)
BASELINES = ("reference", "tuned_reference", "competent", "lookahead")  # what a learner must beat
DEGENERATE_POLICIES = ("idle", "random", "brake", "crawl")
TIMER_INTERVAL_S = 10.0  # timer: one lane change asked this often, the families' bound on lane changes


# fixed policies that do not fit a road kind, and why (refused by name before any episode: run, they stood
# still or failed deep in the config with a speed the road does not allow)
UNFIT = {
    ("ring", "competent"): "UN R157's careful driver is a model of a highway lane: on the ring it stops behind "
                           "a wave and freezes the ring",
    ("ring", "lookahead"): "the planner's speed grid (up to 40 m/s) is a highway's, above the ring's 12 m/s",
    ("ring", "frontier"): "the planner's speed grid (up to 40 m/s) is a highway's, above the ring's 12 m/s",
    ("ring", "brake"): "its speed grid (up to 40 m/s) is a highway's, above the ring's 12 m/s",
    ("ring", "tuned_reference"): "its parameters were tuned on the paper highway (a desired speed of 38 m/s, "
                                 "above the ring's 12 m/s)",
}


def check_fits(name: str, road_network: str) -> None:
    """A ConfigError naming the road where the fixed policy ``name`` does not fit it (:data:`UNFIT`)."""
    reason = UNFIT.get((road_network, name))
    if reason:
        fitting = [p for p in FIXED_POLICIES if (road_network, p) not in UNFIT]
        raise ConfigError(f"--policy {name} does not fit the road {road_network!r}: {reason}; there use one of "
                          f"{', '.join(fitting)}")


def fixed_policy(name: str, seed: int, task: str | None = None) -> tuple[Policy, dict]:
    """A policy by name, with the env overrides it needs. ``reference`` lets IDM + MOBIL drive the ego. On a
    benchmark ``task`` (a shipped name or a task file), ``tuned_reference`` drives with the parameters tuned on
    that task and ``frontier`` searches as the task says (config/task.py)."""
    if name == "reference":
        return (lambda obs, info: int(MetaAction.IDLE)), dict(REFERENCE_OVERRIDES)
    if name == "tuned_reference":
        return (lambda obs, info: int(MetaAction.IDLE)), tuned_reference_overrides(task)
    if name == "lookahead":
        from highway_sumo.agents.lookahead import LookaheadPolicy, load_settings

        settings, overrides = load_settings()
        return LookaheadPolicy(settings), overrides
    if name == "frontier":
        from highway_sumo.agents.lookahead import LookaheadPolicy, frontier_settings

        settings, overrides = frontier_settings(task)
        return LookaheadPolicy(settings), overrides
    if name == "competent":
        return (lambda obs, info: int(MetaAction.IDLE)), dict(COMPETENT_OVERRIDES)
    if name in RING_DRIVERS:
        return (lambda obs, info: int(MetaAction.IDLE)), {"ego.driver": name}
    if name == "idle":
        return (lambda obs, info: int(MetaAction.IDLE)), {}
    if name == "idle_layer":
        return (lambda obs, info: int(MetaAction.IDLE)), layer_overrides()
    if name == "timer":
        return TimerPolicy(), {}
    if name == "timer_layer":
        return TimerPolicy(), layer_overrides()
    if name == "random":
        return RandomPolicy(seed), {}
    if name == "brake":
        return (lambda obs, info: int(MetaAction.SLOWER)), {"ego.target_speeds_mps": BRAKING_GRID_MPS}
    if name == "crawl":
        return (lambda obs, info: int(MetaAction.SLOWER)), {}
    raise ValueError(f"unknown policy {name!r}: one of {', '.join(FIXED_POLICIES)}")


def tuned_reference_overrides(task: str | None = None) -> dict:
    """The reference model with the ego's own tuned parameters (configs/policies/tuned_reference.yaml, tuned
    on the paper highway; on a ``task``, that task's own ``tuned_reference``)."""
    if task is not None:
        from highway_sumo.config.task import load_task

        tuned = load_task(task).tuned_reference
        if tuned is None:
            raise ConfigError(f"task {task} has no tuned_reference yet: tune it with python "
                              f"scripts/results/tune_reference.py --task {task} --write-policy")
        return {**REFERENCE_OVERRIDES, "reference_driver": dict(tuned)}
    data = load_yaml(TUNED_REFERENCE_FILE)
    if set(data) != {"reference_driver"}:
        raise ConfigError(f"{TUNED_REFERENCE_FILE}: expected one section, reference_driver")
    return {**REFERENCE_OVERRIDES, "reference_driver": data["reference_driver"]}


def layer_overrides() -> dict:
    """The driver study's safety layer (configs/policies/layer.yaml) as env overrides."""
    data = load_yaml(LAYER_FILE)
    if set(data) != {"env_overrides"} or not isinstance(data["env_overrides"], dict):
        raise ConfigError(f"{LAYER_FILE}: expected one section, env_overrides")
    return dict(data["env_overrides"])


class TimerPolicy:
    """A blind control: one lane change asked every TIMER_INTERVAL_S from the start, left then right by turns, and IDLE
    (its lane and speed held) otherwise; it sees nothing. Where the asked change is not allowed it acts
    as IDLE (env/actions.py), and the next one is asked 10 s later. On the safety layer (``timer_layer``)
    the layer decides whether each change is safe: what a learned driver there must beat."""

    def __init__(self, interval_s: float = TIMER_INTERVAL_S):
        self.interval_s, self.period_s, self.step, self.asked = interval_s, 1.0, 0, 0

    def start_episode(self, config, episode_seed: int) -> None:
        self.period_s = config.simulation.policy_period_s
        self.step, self.asked = 0, 0

    def __call__(self, obs, info) -> int:
        now, self.step = self.step, self.step + 1  # the decision at now * period_s into the episode
        every = max(1, round(self.interval_s / self.period_s))
        if now % every:  # asked at 0, 10, 20 s ... (the run of issue 44: 2124 m on the layer, 1.82 changes)
            return int(MetaAction.IDLE)
        self.asked += 1
        return int(MetaAction.LANE_LEFT if self.asked % 2 else MetaAction.LANE_RIGHT)


class RandomPolicy:
    """Uniformly random meta-actions, drawn from a stream of each episode's own (``seed`` and the episode's
    reset seed): an episode plays the same whichever process drives it, and after whichever others."""

    def __init__(self, seed: int):
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def start_episode(self, config, episode_seed: int) -> None:
        self.rng = np.random.default_rng([self.seed, int(episode_seed)])

    def __call__(self, obs, info) -> int:
        return int(self.rng.integers(len(MetaAction)))
