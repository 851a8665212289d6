"""The reward of eq. (27) and its normalisation.

Raw: r = -w_c * collision - w_v * (v - v_max)^2 - w_L * (L - 1)^2, with L = 1 + |lane - preferred|
(so L = 1 on the preferred lane). Every raw step is negative and the speed term (down to
-w_v * v_max^2 = -160 at rest) dwarfs the collision term (-1): under raw eq. (27) ending the
episode early by crashing *raises* the return. It stays available (``normalise: false``) for
reproducing the paper's formula, documented as such.

Normalised (the default): each step is mapped linearly from [r_min, 0] to [0, 1], r_min being
the worst step (a collision at rest on the farthest lane). Every step the ego survives then earns
a positive reward, a crash forfeits the rest of the episode, and a perfect 100-step episode
scores 100 (as the paper's Fig. 11 reads).

Arrival: with a positive step reward, reaching the destination early would lose the remaining
steps. With ``credit_remaining_on_arrival`` (default) the arrival step also earns the remaining
steps at its own reward, so arriving is worth what driving on like that would have been. The
paper road (5000 m) is not reached within 100 s at 40 m/s anyway.

Headway (``headway_weight`` > 0, off by default): a shaping term beyond the paper, for training
only: each step loses up to ``headway_weight`` as the time gap to the leader shrinks below
``headway_threshold_s``. ``info["normalised_reward"]``, from which every reported return is
summed, stays eq. (27) alone, so shaped and unshaped agents compare on the paper's reward.
``follower_headway_weight`` does the same for the time gap of the follower behind the ego (a lane
change that cuts in front of a close, fast car costs), ``lane_change_cost`` is taken from each
step whose action starts a lane change, and ``unsafe_lane_change_cost`` from each step whose action
starts one that is unsafe (MOBIL's criterion 3, or the ego's own braking behind its new leader).
``ttc_weight`` takes up to that much from each step as the time to collision with the leader falls
below ``ttc_threshold_s`` (the headway terms see a close car, this one a fast-closing one), and
``forced_braking_weight`` charges each m/s2 by which the braking the ego forces on a vehicle it moved
in front of exceeds ``forced_braking_threshold_mps2``, as the critical scenarios measure it
(sim/safety.py), once, where the episode's worst grows; ``rear_braking_weight`` does the same for the
braking the ego asks of the car behind it in its lane (the judge's cut-in measure: a layer that brakes
hard for a cutter makes the car behind brake too). ``traffic_speed_weight`` takes up to that much from
each step as the mean speed of every car on the road falls below ``ego.max_speed_mps`` (the whole
traffic's speed, Flow's mixed-autonomy objective: on the ring, damping its waves pays the ego at once,
not only laps later). The sum of the eight is ``info["shaping"]``.

:class:`Reward` is the one object the env asks (highway-env's ``_reward``/``_rewards``): ``reset()`` at
each episode's start, then ``step(...)`` with what the step measured, which returns the reward and its
parts (:class:`StepReward`) and keeps the running state itself (the episode's forced braking so far). A new
term is a weight in ``RewardConfig`` and a line here; the env passes what it measures.
"""

from __future__ import annotations

from dataclasses import dataclass

from highway_sumo.config import EnvConfig
from highway_sumo.sim.safety import SafetyRecord
from highway_sumo.sim.vehicle_table import VehicleTable


@dataclass(frozen=True)
class RewardTerms:
    collision: float
    speed: float
    lane: float

    @property
    def raw(self) -> float:
        return self.collision + self.speed + self.lane


@dataclass(frozen=True)
class StepReward:
    reward: float  # what the agent gets: eq. (27) (normalised or raw), less the shaping, plus the arrival bonus
    normalised: float  # eq. (27) alone, normalised: what every reported return sums
    terms: RewardTerms
    shaping: float  # the training-only terms taken from it
    arrival_bonus: float


def needs_safety_measures(config: EnvConfig) -> bool:
    """Whether the forced-braking term needs sim/safety.py's measure of the braking forced on others."""
    return config.reward.forced_braking_weight > 0


def needs_rear_braking(config: EnvConfig) -> bool:
    """Whether the rear-braking term needs sim/safety.py's every measure at every step."""
    return config.reward.rear_braking_weight > 0


class Reward:
    def __init__(self, config: EnvConfig, lanes: int | None = None):
        """``lanes``: the road's lanes in all (sim/road/frame.py; default ``road.lanes``), at least as many as
        any edge has: on a network the lane term counts lanes from the rightmost lane of the ego's edge
        that leads on, and the worst step, which the normalisation needs, is on the farthest lane."""
        self.weights = config.reward
        self.v_max = config.ego.max_speed_mps
        self.preferred_lane = config.ego.preferred_lane
        lanes = config.road.lanes if lanes is None else lanes
        farthest = max(self.preferred_lane, lanes - 1 - self.preferred_lane)
        self.needs_safety_measures = needs_safety_measures(config)
        self.needs_rear_braking = needs_rear_braking(config)
        w = self.weights
        self.worst = -(w.collision_weight + w.speed_weight * self.v_max**2 + w.lane_weight * farthest**2)
        self.vehicle_length = config.vehicle.length_m
        self._forced_braking_excess = 0.0  # the episode's so far, for forced_braking_weight
        self._rear_braking_excess = 0.0  # the episode's so far, for rear_braking_weight

    def reset(self) -> None:
        """A new episode: no forced or rear braking yet."""
        self._forced_braking_excess = self._rear_braking_excess = 0.0

    def step(self, collided: bool, speed: float, lane: int, table: VehicleTable, lane_change_started: bool,
             unsafe_lane_change: bool, safety: SafetyRecord | None, arrived: bool, remaining_steps: int,
             stranded: bool = False) -> StepReward:
        """One policy step's reward from what it measured: the collision, the ego's speed and lane from the right
        (eq. 27); for the shaping, this instant's vehicle ``table``, whether the step's action started a lane
        change and whether into a lane where it was unsafe, and the episode's safety measures so far (sim/safety.py;
        None where nothing measures them): its worst forced and rear braking, read where their terms are on;
        whether it arrived and how many steps the episode had left (the arrival bonus); whether it was stranded
        at a lane's end (the stranding cost)."""
        terms = self.terms(collided, speed, lane)
        reward = self.step_reward(terms)
        shaping = 0.0
        if self.shaped:
            length = self.vehicle_length
            growth = 0.0
            if self.needs_safety_measures:
                excess = self.forced_braking_excess(safety.forced_braking_mps2)
                growth, self._forced_braking_excess = excess - self._forced_braking_excess, excess
            shaping = self.shaping_penalty(table.ego_time_gap(length), table.follower_time_gap(length),
                                           lane_change_started, unsafe_lane_change, table.ego_time_to_collision(length),
                                           growth)
            if self.needs_rear_braking:  # added apart: without it the other terms' floats stay as they were
                excess = max(0.0, safety.rear_braking_mps2 - self.weights.rear_braking_threshold_mps2)
                growth, self._rear_braking_excess = excess - self._rear_braking_excess, excess
                shaping += self.weights.rear_braking_weight * growth
            if self.weights.traffic_speed_weight > 0:  # apart, as the rear-braking term
                shaping += self.weights.traffic_speed_weight * (1.0 - float(table.vx.mean()) / self.v_max)
            if self.weights.stranded_cost > 0:  # apart, as the rear-braking term
                shaping += self.weights.stranded_cost * float(stranded)
            reward -= shaping
        bonus = self.arrival_bonus(reward, remaining_steps) if arrived else 0.0
        return StepReward(float(reward + bonus), self.normalised(terms), terms, shaping, bonus)

    def terms(self, collided: bool, speed: float, lane: int) -> RewardTerms:
        w = self.weights
        big_l = 1 + abs(lane - self.preferred_lane)
        return RewardTerms(
            collision=-w.collision_weight * float(collided),
            speed=-w.speed_weight * (speed - self.v_max) ** 2,
            lane=-w.lane_weight * (big_l - 1) ** 2,
        )

    def normalised(self, terms: RewardTerms) -> float:
        return 1.0 if self.worst == 0 else 1.0 - terms.raw / self.worst

    def step_reward(self, terms: RewardTerms) -> float:
        return self.normalised(terms) if self.weights.normalise else terms.raw

    @property
    def shaped(self) -> bool:
        w = self.weights
        return (w.headway_weight > 0 or w.follower_headway_weight > 0 or w.lane_change_cost > 0
                or w.unsafe_lane_change_cost > 0 or w.ttc_weight > 0 or w.forced_braking_weight > 0
                or w.rear_braking_weight > 0 or w.traffic_speed_weight > 0 or w.stranded_cost > 0)

    def headway_penalty(self, time_gap_s: float, weight: float | None = None) -> float:
        """Grows linearly to ``weight`` (default ``headway_weight``) as a time gap falls below
        ``headway_threshold_s`` (inf = no such car)."""
        w = self.weights
        return _shortfall(time_gap_s, w.headway_threshold_s) * (w.headway_weight if weight is None else weight)

    def forced_braking_excess(self, forced_braking_mps2: float) -> float:
        """How far (m/s2) a forced braking lies above ``forced_braking_threshold_mps2``."""
        return max(0.0, forced_braking_mps2 - self.weights.forced_braking_threshold_mps2)

    def shaping_penalty(self, leader_gap_s: float, follower_gap_s: float, lane_change_started: bool,
                        unsafe_lane_change: bool = False, ttc_s: float = float("inf"),
                        forced_braking_growth_mps2: float = 0.0) -> float:
        """The training-only terms beyond eq. (27), to subtract from the step reward;
        ``forced_braking_growth_mps2``: how much the episode's forced-braking excess grew in this step."""
        w = self.weights
        return (self.headway_penalty(leader_gap_s)
                + self.headway_penalty(follower_gap_s, w.follower_headway_weight)
                + w.lane_change_cost * float(lane_change_started)
                + w.unsafe_lane_change_cost * float(lane_change_started and unsafe_lane_change)
                + w.ttc_weight * _shortfall(ttc_s, w.ttc_threshold_s)
                + w.forced_braking_weight * forced_braking_growth_mps2)

    def arrival_bonus(self, step_reward: float, remaining_steps: int) -> float:
        if not self.weights.credit_remaining_on_arrival:
            return 0.0
        return step_reward * remaining_steps


def _shortfall(seconds: float, threshold_s: float) -> float:
    """0 at or above ``threshold_s`` (and for inf: no such car), rising linearly to 1 at 0 s."""
    return max(0.0, 1.0 - seconds / threshold_s)
