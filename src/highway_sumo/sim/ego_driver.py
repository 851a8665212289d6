"""Who chooses the ego's target lane and acceleration at each simulation step, chosen once.

- :class:`AgentDriver`: the targets the meta-actions set (env/actions.py), tracked by the lower
  level's P control on speed (sim/ego.py), or an acceleration action's acceleration
  (env/acceleration_actions.py); with ``ego.longitudinal_safety: idm`` never harder than IDM would
  accelerate behind the ego's leaders, with ``rss`` never faster than RSS's safe speed behind them
  (sim/rss.py: the safety layer; beyond the paper);
- :class:`ReferenceDriver`: the paper's reference model, IDM for speed and MOBIL for lanes with the
  traffic's parameters (or ``reference_driver``'s own, the tuned reference), at every step (IDM) and
  on MOBIL's decision period (lanes); on a network
  also the strategic changes its route needs (toward a lane that leads on, within
  ``mobil.strategic_lookahead_m`` of its lane's end, where MOBIL's safety criterion allows) and
  IDM braking for the end of its lane as for a stopped car;
- :class:`CompetentDriver`: UN R157's careful and competent human driver (``competent_driver``):
  its lane and start speed, and R157's perception, reaction and braking at a hazard ahead.
- :class:`FollowerStopperDriver`: Stern et al.'s wave-damping rule (``follower_stopper``), in its lane;
- :class:`HumanRingDriver`: on the ring, the ego drives as its traffic does (IDM with noise).
"""

from __future__ import annotations

import math
from typing import Protocol

from highway_sumo.config import EnvConfig
from highway_sumo.sim.ego import EgoLowLevel
from highway_sumo.sim.idm import Idm
from highway_sumo.sim.mobil import Mobil
from highway_sumo.sim.sumo_files import EGO_ID
from highway_sumo.sim.rss import Rss
from highway_sumo.sim.snapshot import TrafficSnapshot, VehicleState
from highway_sumo.sim.view import SimulationView
from highway_sumo.sim.traffic_plan import decision_period_steps



class EgoDriver(Protocol):
    needs_snapshot: bool  # whether control() reads the traffic snapshot

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        """The target lane and the acceleration for the next simulation step."""


def leaders_accel(mobil: Mobil, snap: TrafficSnapshot, sim: SimulationView) -> float:
    """IDM's acceleration for the ego behind the nearer leader of the lanes it occupies (both while
    it changes lane), with the ego's desired speed (its top speed) as v0."""
    ego = snap.by_id[EGO_ID]
    changing = sim.maneuvers.get(EGO_ID)
    lanes = {ego.lane} | ({changing.to_lane} if changing else set())
    return min(mobil.own_accel(snap, ego, snap.leader(lane, ego.position, exclude=EGO_ID)) for lane in lanes)


def occupied_leaders(snap: TrafficSnapshot, sim: SimulationView) -> list[VehicleState]:
    """The leaders of the lanes the ego occupies (both while it changes lane)."""
    ego = snap.by_id[EGO_ID]
    changing = sim.maneuvers.get(EGO_ID)
    lanes = {ego.lane} | ({changing.to_lane} if changing else set())
    leaders = (snap.leader(lane, ego.position, exclude=EGO_ID) for lane in lanes)
    return [leader for leader in leaders if leader is not None]


def rss_accel(rss: Rss, snap: TrafficSnapshot, sim: SimulationView, speed: float, dt: float,
              cut_in_caution: bool = False, advantage: float | None = None) -> float:
    """The acceleration that brings the ego to RSS's safe speed behind its leaders by the next step (inf:
    nobody ahead); with ``cut_in_caution`` also to the speed from which it could still match a slower car
    ahead in the next lane before reaching it, were that car to cut in now, or to that car's speed plus
    ``advantage`` where that is higher (so that the ego can still overtake it)."""
    ego = snap.by_id[EGO_ID]
    safe = min((rss.safe_speed(snap.gap(ego, leader), leader.speed) for leader in occupied_leaders(snap, sim)),
               default=math.inf)
    if cut_in_caution:
        for lane in (ego.lane - 1, ego.lane + 1):
            if 0 <= lane < snap.lanes:
                beside = snap.leader(lane, ego.position, exclude=EGO_ID)
                gap = snap.gap(ego, beside) if beside is not None else -1.0
                if gap >= 0:
                    bound = rss.cut_in_safe_speed(gap, beside.speed)
                    if advantage is not None:
                        bound = max(bound, beside.speed + advantage)
                    safe = min(safe, bound)
    return (safe - speed) / dt


class AgentDriver:
    def __init__(self, config: EnvConfig, mobil: Mobil, low: EgoLowLevel):
        self.mobil = mobil
        self.low = low
        self.keeps_distance = config.ego.longitudinal_safety
        self.needs_snapshot = self.keeps_distance != "none"
        self.rss = Rss.of(config)
        self.cut_in_caution = config.safety_layer.cut_in_caution
        self.advantage = config.safety_layer.cut_in_speed_advantage_mps
        self.dt = config.simulation.step_s

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        if sim.target_accel is not None:  # an acceleration action (env/acceleration_actions.py)
            accel = self.low.clip_accel(sim.target_accel)
        else:
            accel = self.low.speed_accel(speed, sim.target_speed)
        if self.keeps_distance == "idm":  # a safety function: it may brake like the car can
            accel = self.low.clip_emergency(min(accel, leaders_accel(self.mobil, snap, sim)))
        elif self.keeps_distance == "rss":  # the safety layer: RSS's safe speed, braking like the car can
            accel = self.low.clip_emergency(min(accel, rss_accel(self.rss, snap, sim, speed, self.dt,
                                                                 self.cut_in_caution, self.advantage)))
        return sim.target_lane, accel


class ReferenceDriver:
    needs_snapshot = True

    def __init__(self, config: EnvConfig, mobil: Mobil, low: EgoLowLevel):
        self.mobil = Mobil.for_reference_ego(config, mobil.idm)  # reference_driver's parameters, where set
        self.low = low
        self.decision_period = decision_period_steps(config)
        self.lookahead = config.mobil.strategic_lookahead_m
        self.b_safe_mandatory = config.mobil.b_safe_mandatory
        self.gap_seeking_decel = config.mobil.gap_seeking_decel_mps2
        self.seeking_gap = False  # a strategic change it needs is not safe yet: it drops back to find a gap

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        ego = snap.by_id[EGO_ID]
        accel = leaders_accel(self.mobil, snap, sim)
        if sim.step_index == 0:
            self.seeking_gap = False
        ends = sim.road.lane_ends(sim.traci.vehicle, EGO_ID)  # a straight road's lanes all lead on
        lane_end, _ = ends.get(ego.lane, (math.inf, 0))
        if lane_end < math.inf:  # the end of its lane is a stopped car to IDM
            wall = VehicleState("lane end", ego.lane, ego.position + lane_end + snap.vehicle_length, 0.0, 0.0)
            accel = min(accel, self.mobil.own_accel(snap, ego, wall))
        target_lane = ego.lane
        if sim.step_index % self.decision_period == 0 and EGO_ID not in sim.maneuvers:
            decided = self._route_lane(snap, ends)
            target_lane = ego.lane if decided is None else decided
        if self.seeking_gap:
            accel = min(accel, -self.gap_seeking_decel)
        return target_lane, self.low.clip_emergency(accel)  # IDM brakes as hard as it needs, as the car can

    def _route_lane(self, snap: TrafficSnapshot, ends: dict[int, tuple[float, int]]) -> int | None:
        """A strategic change where its lane ends within the lookahead (per change it needs),
        else MOBIL's choice among the lanes that do not, and never away from the lane its route needs
        (None: stay). Where the strategic change is not safe yet, it drops back to find a gap, as LC2013
        adapts its speed: a car alongside at its own speed would block it to the lane's end."""
        lane = snap.by_id[EGO_ID].lane
        end, needed = ends.get(lane, (math.inf, 0))
        self.seeking_gap = False
        if needed and end <= self.lookahead * abs(needed):
            target = lane + (1 if needed > 0 else -1)
            if target in ends and self._safe_for_both(snap, target):
                return target
            self.seeking_gap = True
            return None
        decided = self.mobil.decide(snap, EGO_ID)
        if decided is None or decided not in ends or ends[decided][0] < math.inf:
            return None  # no discretionary change into a lane that does not lead on along its route
        if needed and (decided - lane) * needed < 0:
            return None
        return decided

    def _safe_for_both(self, snap: TrafficSnapshot, target: int) -> bool:
        """MOBIL's safety criterion (3) with the mandatory change's limit, for the new follower and for the
        ego itself behind its new leader: a strategic change has no incentive term to keep it from cutting
        in behind a slower car."""
        limit = self.b_safe_mandatory
        return self.mobil.is_safe(snap, EGO_ID, target, limit) and not self.mobil.brakes_behind(snap, EGO_ID, target, limit)


class CompetentDriver:
    """UN R157's careful and competent human driver (Annex 4, Appendix 3; the JRC's and esmini's models),
    in its lane, with ``competent_driver``'s parameters.

    It cruises at its start speed, or behind the car it sees ahead at IDM's speed if that is less (IDM
    toward the car's top speed, so that it keeps its two-second gap; braking gently). What it sees
    ahead: the leader in its lane; a car cutting in once it has moved the wandering threshold plus
    the cut-in perception distance sideways (R157: 0.375 + 0.72 m); a leader
    cutting out until that is perceived (the wandering threshold, then the perception time), after
    which it looks beyond it. A hazard: a car cut in (perceived), a car revealed by a cut-out, a leader
    braking harder than ``hazard_decel_mps2``, or closing in with a time to collision under
    ``hazard_ttc_s`` (the last two after ``perception_time_s``, during which it drives on as it was).
    ``reaction_time_s`` after perceiving it (the foot off the accelerator), it brakes, its deceleration
    building up at ``jerk_mps3`` to ``max_decel_mps2``, while it still closes in or is nearer than its
    standstill gap; then it cruises again. It never changes lanes.
    """

    needs_snapshot = True

    def __init__(self, config: EnvConfig, mobil: Mobil, low: EgoLowLevel):
        p = self.params = config.competent_driver
        self.low = low
        self.dt = config.simulation.step_s
        self.lane_width = config.road.lane_width_m
        self.cut_in_lateral_m = p.wandering_threshold_m + p.cut_in_perception_m
        self.max_speed = config.ego.max_speed_mps
        self.cruise = Idm.with_parameters(p.cruise_accel_mps2, p.cruise_decel_mps2, p.cruise_time_headway_s,
                                          p.cruise_min_gap_m, config.idm.delta)
        self._new_episode(0.0)

    def _new_episode(self, speed: float) -> None:
        self.set_speed = speed
        self.phase = "cruise"  # -> perceive -> react -> brake -> cruise
        self.phase_start = 0  # the step the phase began
        self.accel = 0.0  # the last step's, from which braking builds up
        self.focus_id: str | None = None
        self.cut_out_seen: dict[str, int] = {}  # a leader moving out: the step it passed the wandering threshold

    def _focus(self, sim: SimulationView, snap: TrafficSnapshot,
               ego: VehicleState) -> tuple[VehicleState | None, bool, bool]:
        """The nearest car ahead that it sees in its lane, whether that car just cut in, and whether it was
        just revealed (each a hazard on its own)."""
        p, step = self.params, sim.step_index
        nearest, nearest_gap, cutting_in, revealed = None, math.inf, False, False
        for v in snap.by_id.values():
            if v.id == EGO_ID or v.position < ego.position:
                continue
            change = sim.maneuvers.get(v.id)
            moved = 0.0 if change is None else change.progress(step) * self.lane_width
            if change is None:
                if v.lane != ego.lane:
                    continue
            elif change.to_lane == ego.lane:  # cutting in: seen once the movement is perceived
                if moved < self.cut_in_lateral_m:
                    continue
            elif change.from_lane == ego.lane:  # cutting out: seen until the movement is perceived
                if moved > p.wandering_threshold_m:
                    first = self.cut_out_seen.setdefault(v.id, step)
                    if (step - first) * self.dt >= p.perception_time_s - 1e-9:
                        revealed = True  # whatever is beyond it is new to the driver
                        continue
            else:
                continue
            gap = snap.gap(ego, v)
            if gap < nearest_gap:
                nearest, nearest_gap = v, gap
                cutting_in = change is not None and change.to_lane == ego.lane
        is_new = nearest is not None and nearest.id != self.focus_id
        return nearest, is_new and cutting_in, is_new and revealed and not cutting_in

    def _enter(self, phase: str, step: int) -> None:
        self.phase, self.phase_start = phase, step

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        step = sim.step_index
        if step == 0:
            self._new_episode(speed)
        p, ego = self.params, snap.by_id[EGO_ID]
        focus, cut_in, revealed = self._focus(sim, snap, ego)
        self.focus_id = focus.id if focus is not None else None
        gap = snap.gap(ego, focus) if focus is not None else math.inf
        closing = speed - focus.speed if focus is not None else 0.0
        elapsed = (step - self.phase_start) * self.dt + 1e-9
        if cut_in and p.cut_in_reaction_ttc_s is not None:  # esmini's: a cut-in far enough ahead is no hazard
            cut_in = closing > 0 and gap / closing < p.cut_in_reaction_ttc_s
        if self.phase == "cruise" and focus is not None:
            if cut_in or revealed:  # a cut-in is perceived by its lateral movement, a revealed car by the cut-out's
                self._enter("react", step)
            elif (closing > 0 and gap / closing < p.hazard_ttc_s) or \
                    sim.traci.vehicle.getAcceleration(focus.id) < -p.hazard_decel_mps2:
                self._enter("perceive", step)
        elif self.phase == "perceive" and elapsed >= p.perception_time_s:
            self._enter("react", step)
        elif self.phase == "react" and elapsed >= p.reaction_time_s:
            self._enter("brake", step)
        if self.phase == "brake" and not (focus is not None and (closing > 0 or gap < p.cruise_min_gap_m)):
            self._enter("cruise", step)
        if self.phase == "perceive":  # not perceived yet: it drives on as it was
            accel = self.accel
        elif self.phase == "react":  # the foot off the accelerator
            accel = min(self.accel, -p.release_decel_mps2)
        elif self.phase == "brake":
            accel = max(self.accel - p.jerk_mps3 * self.dt, -p.max_decel_mps2)
        else:  # cruise: its start speed (the lower level's P control), or IDM's gap to the car ahead if less
            accel = self.low.speed_accel(speed, self.set_speed)
            if focus is not None:  # IDM toward the car's top speed: it keeps the time gap, not IDM's slow approach
                accel = min(accel, self.cruise.acceleration(speed, self.max_speed, gap, focus.speed))
        if self.phase == "cruise":
            accel = min(p.cruise_accel_mps2, max(-p.cruise_decel_mps2, accel))
        self.accel = self.low.clip_emergency(accel)
        return ego.lane, self.accel


class FollowerStopperDriver:
    """Stern et al.'s (2018) FollowerStopper, in its lane (``follower_stopper``): the speed it commands from
    the bumper gap dx to its leader and the leader's speed, tracked by the lower level's P control (braking
    as the car can). With dv_- = min(v_leader - v, 0), each dx_k = dx0_k + dv_-**2 / (2 d_k) and
    w = min(max(v_leader, 0), U):

        v_cmd = 0                                 for dx <= dx_1
                w (dx - dx_1) / (dx_2 - dx_1)     for dx_1 < dx <= dx_2
                w + (U - w) (dx - dx_2) / (dx_3 - dx_2)   for dx_2 < dx <= dx_3
                U                                 beyond
    """

    needs_snapshot = True

    def __init__(self, config: EnvConfig, low: EgoLowLevel):
        p = config.follower_stopper
        self.low = low
        self.desired_speed = p.desired_speed_mps
        self.dx0, self.decel = p.dx0_m, p.decel_mps2

    def command(self, gap: float, speed: float, leader_speed: float) -> float:
        """v_cmd for a bumper ``gap`` to a leader at ``leader_speed``."""
        closing = min(leader_speed - speed, 0.0)
        dx1, dx2, dx3 = (x0 + closing ** 2 / (2 * d) for x0, d in zip(self.dx0, self.decel))
        w = min(max(leader_speed, 0.0), self.desired_speed)
        if gap <= dx1:
            return 0.0
        if gap <= dx2:
            return w * (gap - dx1) / (dx2 - dx1)
        if gap <= dx3:
            return w + (self.desired_speed - w) * (gap - dx2) / (dx3 - dx2)
        return self.desired_speed

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        ego = snap.by_id[EGO_ID]
        leader = snap.leader(ego.lane, ego.position, exclude=EGO_ID)
        target = (self.desired_speed if leader is None else
                  self.command(snap.gap(ego, leader), speed, leader.speed))
        # The P control's pull toward v_cmd, braking harder where it must, as the car can.
        return ego.lane, self.low.clip_emergency(self.low.gain * (target - speed))


class HumanRingDriver:
    """The ring's human model at the wheel of the ego (``ego.driver: human``): the acceleration the ring's
    traffic (sim/ring_traffic.py) computed for the ego's slot this step, its noise included."""

    needs_snapshot = False

    def __init__(self, traffic):
        self.traffic = traffic

    def control(self, sim: SimulationView, snap: TrafficSnapshot | None, speed: float) -> tuple[int, float]:
        return 0, self.traffic.ego_accel


def make_ego_driver(config: EnvConfig, mobil: Mobil, low: EgoLowLevel, traffic=None) -> EgoDriver:
    """The ego's driver; ``traffic`` (the traffic source) is what ``human`` drives by."""
    if config.ego.driver == "reference":
        return ReferenceDriver(config, mobil, low)
    if config.ego.driver == "competent":
        return CompetentDriver(config, mobil, low)
    if config.ego.driver == "follower_stopper":
        return FollowerStopperDriver(config, low)
    if config.ego.driver == "human":
        return HumanRingDriver(traffic)
    return AgentDriver(config, mobil, low)
