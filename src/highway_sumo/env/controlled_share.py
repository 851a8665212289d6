"""Mixed autonomy on a network (``traffic.controlled_share``): a share of a merge's cars driven by one policy.

Of the cars of the flows that drive the ego's route (the main road of configs/env/merge.yaml), car ``n``
of its flow is controlled when ``floor((n + 1) share) > floor(n share)``: the share, spread evenly in
the order SUMO inserts them. Each controlled car is driven, from its own observation (the vehicle table
seen from it, sim/simulation.py), by a policy of the caller's, its meta-actions stepping a target speed
along the speed grid as the ego's do: longitudinal control only, as the automated cars of Flow's merge
benchmark (Vinitsky et al. 2018). The target is SUMO's speed command (``setSpeed``) under SUMO's own
car-following checks, so that no controlled car is driven into its leader; its lane changes stay
LC2013's (the lane meta-actions are masked and act as IDLE). The other cars stay human: SUMO's IDM and
LC2013. The ego is driven as ever (scripts/results/merge_share.py drives it by the reference model, a
human car).

A car is controlled from the first policy step it is on the road (cars inserted during the warm-up
included), until it leaves the road; until the policy's first action it drives as a human.

    share = ControlledShare(env, view)   # view: the policy's own observation and speed grid (its EnvConfig)
    obs, info = env.reset(seed=s); share.reset()
    while ...:
        share.apply({car: policy(o, i) for car, (o, i) in share.observe().items()})
        obs, reward, terminated, truncated, info = env.step(ego_policy(obs, info))

The rollout layer's episodes (rollout/episode.py) do this with the evaluated policy for the cars, so that
``evaluate``, ``benchmark`` and the study drive a share as they drive the ego.
"""

from __future__ import annotations

import math

import numpy as np

from highway_sumo.config import EnvConfig, with_agent_view
from highway_sumo.env.actions import UpperLevel, action_index
from highway_sumo.env.highway_env import HighwaySumoEnv
from highway_sumo.env.observation import make_observer
from highway_sumo.errors import ConfigError


# fixed policies that cannot drive a share's cars: they drive the ego through the simulation (ego.driver), or
# plan with the ego's privileged view
NOT_SHARE_DRIVERS = ("reference", "tuned_reference", "competent", "lookahead", "frontier", "human",
                     "follower_stopper")


def refuse_controlled_share(config: EnvConfig, command: str) -> None:
    """A ConfigError where ``command`` (train) would run ``config`` with a controlled share it does not drive:
    those cars would silently stay human."""
    share = config.traffic.controlled_share
    if share:
        raise ConfigError(f"traffic.controlled_share {share:g}: {command} drives the ego only, and the share's cars "
                          "would stay human; evaluate drives them with the policy, or set it to 0")


def check_share_driver(spec, config: EnvConfig) -> None:
    """A ConfigError where the policy of ``spec`` (evaluation/policy.py's PolicySpec) cannot drive the cars of
    ``config``'s controlled share: a network or a fixed policy from its observation can, those that drive
    through the simulation or plan cannot."""
    share = config.traffic.controlled_share
    if share and spec.fixed in NOT_SHARE_DRIVERS:
        raise ConfigError(f"traffic.controlled_share {share:g}: --policy {spec.fixed} drives the ego through the "
                          "simulation or plans for it, and cannot drive the share's cars from their observations; "
                          "use a run folder, an SB3 model or a fixed policy such as idle or crawl (or set it to 0)")


class ControlledShare:
    def __init__(self, env: HighwaySumoEnv, view: EnvConfig | None = None):
        """The controlled cars of ``env`` (``traffic.controlled_share`` of its config), seen and driven as
        ``view`` says: the env config a policy was trained in, whose observation and speed grid (its
        AGENT_VIEW_KEYS) the cars take on this road, as evaluate gives a policy another scenario; default
        the env's own."""
        config = env.config
        if config.traffic.source != "flows" or not config.traffic.controlled_share:
            raise ConfigError("ControlledShare needs a network's flows (traffic.source flows) and "
                              f"traffic.controlled_share > 0 (here {config.traffic.source}, "
                              f"{config.traffic.controlled_share:g}); start from configs/env/merge.yaml")
        self.env, self.share = env, config.traffic.controlled_share
        self.view = config if view is None else with_agent_view(config, view)
        if self.view.observation.type != "kinematics":
            raise ConfigError(f"ControlledShare: observation.type {self.view.observation.type}: the controlled cars "
                              "see the kinematics rows only")
        route = tuple(env.sim.road.route)
        self.flows = {f"flow{k}" for k, flow in enumerate(config.traffic.flows) if tuple(flow.route) == route}
        if not self.flows:
            raise ConfigError(f"traffic.controlled_share: no flow of traffic.flows drives the ego's route "
                              f"{list(route)}; the controlled cars are drawn from those (their observation is along it)")
        self.observer = make_observer(self.view, env.sim.road)
        self.grid = tuple(self.view.ego.target_speeds_mps)
        self.upper: dict[str, UpperLevel] = {}
        self.start: dict[str, float] = {}  # where each controlled car was first seen (its observation's x)
        self.seen: set[str] = set()  # every controlled car of the episode

    def is_controlled(self, vid: str) -> bool:
        flow, _, index = vid.rpartition(".")
        if flow not in self.flows or not index.isdigit():
            return False
        n = int(index)
        return math.floor((n + 1) * self.share) > math.floor(n * self.share)

    def reset(self) -> None:
        """After the env's reset: forget the episode before."""
        self.upper, self.start, self.seen = {}, {}, set()

    def observe(self) -> dict[str, tuple[np.ndarray, dict]]:
        """Each controlled car on the road now: its observation and an info with its speed, target and mask."""
        sim = self.env.sim
        with sim.one_read_per_instant():  # SUMO read once for every car's table
            return {vid: self._observe(vid) for vid in self._on_road(sim.vehicle_table().ids)}

    def _on_road(self, ids: list[str]) -> list[str]:
        on_road = [vid for vid in ids if self.is_controlled(vid)]
        for vid in set(self.upper) - set(on_road):  # it left the road
            del self.upper[vid], self.start[vid]
            self.env.sim.controlled.release(vid)
        return on_road

    def _observe(self, vid: str) -> tuple[np.ndarray, dict]:
        sim = self.env.sim
        seen = sim.vehicle_table(seen_from=vid)
        lane = int(seen.lane[0])
        upper = self.upper.get(vid)
        if upper is None:
            upper = self.upper[vid] = UpperLevel(sim.road.lanes, self.grid)
            upper.reset(lane, float(seen.vx[0]))
            self.start[vid] = float(seen.x[0])
            self.seen.add(vid)
        upper.lane = lane  # LC2013's lane changes: the car is where SUMO put it
        obs = self.observer.observe(seen, self.start[vid], upper.speed_index)
        return obs, {"speed": float(seen.vx[0]), "lane": lane, "target_speed": upper.target_speed,
                     "action_mask": upper.action_mask(False, lane=lane, lane_bounds=(lane, lane))}

    def apply(self, actions: dict[str, int]) -> None:
        """Each car's meta-action: its new target speed, told SUMO (a lane action acts as IDLE)."""
        unknown = sorted(set(actions) - set(self.upper))
        if unknown:
            raise ValueError(f"ControlledShare.apply: {', '.join(unknown)} is not a controlled car on the road "
                             f"(observe() gives them: {', '.join(sorted(self.upper)) or 'none yet'})")
        # every action checked before any is applied (1.7 is no action, not 1)
        indices = {vid: action_index(action) for vid, action in actions.items()}
        cars = self.env.sim.controlled  # the flows' source tells SUMO each new target (sim/flow_traffic.py)
        for vid, index in indices.items():
            upper = self.upper[vid]
            lane = upper.lane
            upper.apply(index, lane, False, lane_bounds=(lane, lane))
            cars.set_target(vid, upper.target_speed)
